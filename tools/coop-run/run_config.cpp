// coop-run's configuration: parsing and validation (run_config.hpp).
#include "run_config.hpp"

#include <arpa/inet.h>
#include <net/if.h>

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <sstream>

namespace coop::tools::run {

namespace {

using nlohmann::json;

std::string number_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

/// Reads one JSON object at `path` ("" for the top level), each accessor checking the type and the range and
/// setting `error` (naming the key) on the first problem; later calls then do nothing and return false.
class Reader {
 public:
  Reader(const json& j, std::string path, std::string& error) : j_(j), path_(std::move(path)), error_(error) {}

  /// The object holds only these keys.
  bool only(std::initializer_list<const char*> keys) {
    if (!error_.empty()) return false;
    if (!j_.is_object()) return fail(path_.empty() ? "the configuration" : "'" + path_ + "'", "must be a JSON object");
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      bool known = false;
      for (const char* k : keys) known = known || it.key() == k;
      if (!known) {
        std::string allowed;
        for (const char* k : keys) allowed += std::string(allowed.empty() ? "" : ", ") + k;
        return fail("'" + name(it.key().c_str()) + "'", "is not a key here (allowed: " + allowed + ")");
      }
    }
    return true;
  }
  [[nodiscard]] bool has(const char* key) const { return error_.empty() && j_.contains(key); }

  bool real(const char* key, double lo, double hi, double& out, bool lo_open = false) {
    if (!has(key)) return error_.empty();
    const json& v = j_.at(key);
    const std::string range = std::string(lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + "]";
    if (!v.is_number()) return fail(quoted(key), "must be a number in " + range);
    const double x = v.get<double>();
    if (!std::isfinite(x) || x > hi || x < lo || (lo_open && x == lo)) {
      return fail(quoted(key), number_text(x) + " is not in " + range);
    }
    out = x;
    return true;
  }
  template <class T>
  bool integer(const char* key, std::int64_t lo, std::int64_t hi, T& out) {
    if (!has(key)) return error_.empty();
    const json& v = j_.at(key);
    const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!v.is_number_integer()) return fail(quoted(key), "must be an integer in " + range);
    const std::int64_t x = v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(INT64_MAX)
                               ? INT64_MAX
                               : v.get<std::int64_t>();
    if (x < lo || x > hi) return fail(quoted(key), std::to_string(x) + " is not in " + range);
    out = static_cast<T>(x);
    return true;
  }
  bool boolean(const char* key, bool& out) {
    if (!has(key)) return error_.empty();
    if (!j_.at(key).is_boolean()) return fail(quoted(key), "must be true or false");
    out = j_.at(key).get<bool>();
    return true;
  }
  bool text(const char* key, std::string& out, bool required = false) {
    if (!error_.empty()) return false;
    if (!j_.contains(key)) return required ? fail(quoted(key), "is required") : true;
    if (!j_.at(key).is_string() || j_.at(key).get<std::string>().empty()) {
      return fail(quoted(key), "must be a non-empty string");
    }
    out = j_.at(key).get<std::string>();
    return true;
  }
  bool choice(const char* key, std::initializer_list<const char*> values, std::string& out, bool required = false) {
    std::string v = out;
    if (!text(key, v, required)) return false;
    for (const char* c : values) {
      if (v == c) {
        out = v;
        return true;
      }
    }
    std::string allowed;
    for (const char* c : values) allowed += std::string(allowed.empty() ? "" : ", ") + "\"" + c + "\"";
    return fail(quoted(key), "\"" + v + "\" is not one of " + allowed);
  }
  bool ipv4(const char* key, std::string& out, bool required = false) {
    std::string v = out;
    if (!text(key, v, required)) return false;
    in_addr a{};
    if (inet_pton(AF_INET, v.c_str(), &a) != 1) return fail(quoted(key), "\"" + v + "\" is not an IPv4 address");
    out = v;
    return true;
  }
  bool interface_name(const char* key, std::string& out, bool required = false) {
    std::string v = out;
    if (!text(key, v, required)) return false;
    if (v.size() >= IFNAMSIZ || v.find('/') != std::string::npos || v.find(' ') != std::string::npos) {
      return fail(quoted(key), "\"" + v + "\" is not a network interface name (at most " +
                                   std::to_string(IFNAMSIZ - 1) + " characters, no '/' or space)");
    }
    out = v;
    return true;
  }
  bool vec3(const char* key, double lo, double hi, Vec3& out) {
    if (!has(key)) return error_.empty();
    const json& v = j_.at(key);
    const std::string what = "must be 3 numbers in [" + number_text(lo) + ", " + number_text(hi) + "]";
    if (!v.is_array() || v.size() != 3) return fail(quoted(key), what);
    Vec3 x;
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number()) return fail(quoted(key), what);
      x[i] = v[i].get<double>();
      if (!std::isfinite(x[i]) || x[i] < lo || x[i] > hi) return fail(quoted(key), what);
    }
    out = x;
    return true;
  }
  /// The object under `key` (which must be one) as a Reader; absent: a Reader of an empty object.
  Reader child(const char* key) {
    static const json empty = json::object();
    if (!has(key)) return Reader(empty, name(key), error_);
    return Reader(j_.at(key), name(key), error_);
  }
  /// Element i of the array under `key` (of exactly n elements).
  bool array_of(const char* key, std::size_t n, bool required) {
    if (!error_.empty()) return false;
    if (!j_.contains(key)) return required ? fail(quoted(key), "is required") : true;
    if (!j_.at(key).is_array() || j_.at(key).size() != n) {
      return fail(quoted(key), "must be an array of " + std::to_string(n) + " elements");
    }
    return true;
  }
  Reader element(const char* key, std::size_t i) {
    return Reader(j_.at(key).at(i), name(key) + "[" + std::to_string(i) + "]", error_);
  }
  const json& raw(const char* key) const { return j_.at(key); }
  bool fail(const std::string& what, const std::string& why) {
    if (error_.empty()) error_ = what + " " + why;
    return false;
  }
  std::string quoted(const char* key) const { return "'" + name(key) + "'"; }
  std::string name(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  const json& j_;
  std::string path_;
  std::string& error_;
};

bool read_fri(Reader r, FriSettings& f) {
  if (!r.only({"arms", "cycle_time_s"})) return false;
  if (!r.real("cycle_time_s", 0.001, 0.1, f.cycle_time_s)) return false;
  if (!r.array_of("arms", 2, true)) return false;
  for (std::size_t i = 0; i < 2; ++i) {
    Reader a = r.element("arms", i);
    FriArmEndpoint& e = f.arms[i];
    if (!a.only({"local_address", "local_port", "krc_address", "krc_port"}) || !a.ipv4("local_address", e.local_address) ||
        !a.integer("local_port", 1, 65535, e.local_port) || !a.ipv4("krc_address", e.krc_address, true) ||
        !a.integer("krc_port", 0, 65535, e.krc_port)) {
      return false;
    }
  }
  if (f.arms[0].local_port == f.arms[1].local_port && f.arms[0].local_address == f.arms[1].local_address) {
    return r.fail("'fri.arms[1].local_port'", "must differ from arm 1's (both arms on " + f.arms[0].local_address + ":" +
                                                  std::to_string(f.arms[0].local_port) + ")");
  }
  return true;
}

bool read_can(Reader r, CanSettings& c) {
  if (!r.only({"carrier", "interfaces", "udp_local_port", "udp_peer_port", "fd", "first_node", "drive_description"}))
    return false;
  if (!r.choice("carrier", {"socketcan", "udp"}, c.carrier)) return false;
  if (!r.boolean("fd", c.fd) || !r.integer("first_node", 1, 127 - 6, c.first_node)) return false;
  if (!r.text("drive_description", c.drive_description)) return false;
  if (c.carrier == "udp") {
    if (r.has("interfaces")) return r.fail("'can.interfaces'", "is for carrier \"socketcan\" (udp uses udp_local_port, udp_peer_port)");
    if (!r.integer("udp_local_port", 1, 65534, c.udp_local_port) || !r.integer("udp_peer_port", 1, 65534, c.udp_peer_port))
      return false;
    if (std::abs(c.udp_local_port - c.udp_peer_port) < 2)
      return r.fail("'can.udp_peer_port'", "must be at least 2 away from 'can.udp_local_port' (one port per bus)");
    return true;
  }
  if (r.has("udp_local_port") || r.has("udp_peer_port"))
    return r.fail("'can.udp_local_port'", "is for carrier \"udp\"");
  if (!r.array_of("interfaces", 2, true)) return false;
  for (std::size_t i = 0; i < 2; ++i) {
    const json& v = r.raw("interfaces").at(i);
    const std::string key = "'can.interfaces[" + std::to_string(i) + "]'";
    if (!v.is_string() || v.get<std::string>().empty() || v.get<std::string>().size() >= IFNAMSIZ) {
      return r.fail(key, "must be a network interface name such as \"can0\"");
    }
    c.interfaces[i] = v.get<std::string>();
  }
  if (c.interfaces[0] == c.interfaces[1]) return r.fail("'can.interfaces'", "must name two different interfaces");
  return true;
}

bool read_ethercat(Reader r, EthercatSettings& e) {
  if (!r.only({"carrier", "interface", "peer_mac", "local_port", "peer_port"})) return false;
  if (!r.choice("carrier", {"raw", "udp"}, e.carrier)) return false;
  if (e.carrier == "raw")
    return r.fail("'ethercat.carrier'",
                  "\"raw\" is refused: coop's EtherCAT-style link is a stand-in for its drive simulator (no EtherCAT "
                  "state machine, no CoE mailbox, no SII, FMMU or SyncManager set-up), not an EtherCAT master; real "
                  "EtherCAT drives need a master such as SOEM or IgH behind cia402::ProcessDataLink (docs/fieldbus.md, "
                  "\"Adapter boundary\"), or use CANopen (transport \"cia402-can\" with a drive description)");
  for (const char* raw_only : {"interface", "peer_mac"})
    if (r.has(raw_only)) return r.fail(r.quoted(raw_only), "is not used with carrier \"udp\" (remove it)");
  if (!r.integer("local_port", 1, 65535, e.local_port) || !r.integer("peer_port", 1, 65535, e.peer_port)) return false;
  if (e.local_port == e.peer_port) return r.fail("'ethercat.peer_port'", "must differ from 'ethercat.local_port'");
  return true;
}

bool read_controller(Reader r, ControllerParams& p) {
  if (!r.only({"stiffness_mode", "force_damping", "damping_ratio", "zeta", "k_az", "k_min", "max_stiffness_rate",
               "max_absolute_force_N", "max_absolute_moment_Nm", "max_relative_force_N", "max_relative_moment_Nm",
               "tau_rate_max", "K_rp", "K_aq", "K_rq", "demo_absolute_damping", "return_duration_s", "adapt_speed",
               "friction_compensation", "goal_from_settled_pose", "free_lead_m", "stop_lead_m", "k_ao", "eps",
               "spread_from_impedance_force", "lead_bound_gate", "external_torques_include_object"})) {
    return false;
  }
  std::string mode = p.control.mode == StiffnessMode::kForce ? "force" : "acceleration";
  std::string damping = p.control.force_damping == ForceModeDamping::kInertia ? "inertia" : "gains";
  std::string gate = p.lead_bound.gate == LeadBoundGate::kAlways ? "always" : "person-force";
  double K_rp = p.gains.K_rp.x(), K_aq = p.gains.K_aq.x(), K_rq = p.gains.K_rq.x();
  // the initial across-path stiffness k_a,o / (s_0 + eps) stays what it is when k_a,o or eps change
  const double initial_stiffness_Npm = p.stiffness.k_ao / (p.stiffness.s0 + p.stiffness.eps);
  const bool good =
      r.choice("stiffness_mode", {"force", "acceleration"}, mode) && r.choice("force_damping", {"inertia", "gains"}, damping) &&
      r.real("damping_ratio", 0, 4, p.control.damping_ratio, true) && r.real("zeta", 0, 1, p.zeta) &&
      r.real("k_az", 0, 5000, p.stiffness.k_az, true) && r.real("k_min", 0, 5000, p.stiffness.k_min, true) &&
      r.real("max_stiffness_rate", 0, 1e6, p.stiffness.max_rate, true) &&
      r.real("max_absolute_force_N", 0, 500, p.control.max_absolute_force_N, true) &&
      r.real("max_absolute_moment_Nm", 0, 100, p.control.max_absolute_moment_Nm, true) &&
      r.real("max_relative_force_N", 0, 500, p.control.max_relative_force_N, true) &&
      r.real("max_relative_moment_Nm", 0, 100, p.control.max_relative_moment_Nm, true) &&
      r.real("tau_rate_max", 0, 10000, p.control.tau_rate_max) && r.real("K_rp", 0, 20000, K_rp, true) &&
      r.real("K_aq", 0, 5000, K_aq, true) && r.real("K_rq", 0, 5000, K_rq, true) &&
      r.real("demo_absolute_damping", 0, 1000, p.demo_absolute_damping) &&
      r.real("return_duration_s", 0.5, 60, p.return_duration_s) && r.boolean("adapt_speed", p.adapt_speed) &&
      r.real("friction_compensation", 0, 1, p.control.friction_compensation) &&
      r.boolean("goal_from_settled_pose", p.goal_from_settled_pose) &&
      r.real("free_lead_m", 0, 0.5, p.lead_bound.free_lead_m) && r.real("stop_lead_m", 0, 1, p.lead_bound.stop_lead_m, true) &&
      r.real("k_ao", 0, 1, p.stiffness.k_ao, true) && r.real("eps", 0, 1e-2, p.stiffness.eps, true) &&
      r.boolean("spread_from_impedance_force", p.spread_from_impedance_force) &&
      r.choice("lead_bound_gate", {"person-force", "always"}, gate) &&
      r.boolean("external_torques_include_object", p.external_torques_include_object);
  if (!good) return false;
  p.stiffness.s0 = p.stiffness.k_ao / initial_stiffness_Npm - p.stiffness.eps;
  if (!(p.stiffness.s0 > 0)) {
    return r.fail("'controller.k_ao'", "over 'controller.eps' must give more than the initial " +
                                           std::to_string(int(initial_stiffness_Npm)) + " N/m");
  }
  p.control.mode = mode == "force" ? StiffnessMode::kForce : StiffnessMode::kAcceleration;
  p.control.force_damping = damping == "inertia" ? ForceModeDamping::kInertia : ForceModeDamping::kGains;
  p.lead_bound.gate = gate == "always" ? LeadBoundGate::kAlways : LeadBoundGate::kPersonForce;
  p.gains.K_rp = Vec3::Constant(K_rp);
  p.gains.D_rp = Vec3::Constant(2 * std::sqrt(K_rp));  // (37); the force mode's default takes it from the inertia
  p.gains.K_aq = Vec3::Constant(K_aq);
  p.gains.D_aq = Vec3::Constant(2 * std::sqrt(K_aq));
  p.gains.K_rq = Vec3::Constant(K_rq);
  p.gains.D_rq = Vec3::Constant(2 * std::sqrt(K_rq));
  if (!ok(validate(p))) {  // the core's own checks (combinations the ranges above do not see)
    const char* which = invalid_parameter(p.control);
    return r.fail("'controller'", std::string("is refused by the controller's validation") +
                                      (which != nullptr ? std::string(" (control.") + which + ")" : std::string()));
  }
  return true;
}

bool read_grasp(Reader r, GraspSettings& g) {
  return r.only({"mass_kg", "com_m", "inertia_kgm2", "object_in_tcp1_m", "object_in_tcp1_rpy_rad", "object_in_tcp2_m",
                 "object_in_tcp2_rpy_rad", "share_arm1"}) &&
         r.real("mass_kg", 0, 30, g.mass_kg) && r.vec3("com_m", -1, 1, g.com_m) &&
         r.vec3("inertia_kgm2", 0, 10, g.inertia_kgm2) && r.vec3("object_in_tcp1_m", -2, 2, g.object_in_tcp1_m) &&
         r.vec3("object_in_tcp1_rpy_rad", -7, 7, g.object_in_tcp1_rpy_rad) &&
         r.vec3("object_in_tcp2_m", -2, 2, g.object_in_tcp2_m) &&
         r.vec3("object_in_tcp2_rpy_rad", -7, 7, g.object_in_tcp2_rpy_rad) && r.real("share_arm1", 0, 1, g.share_arm1);
}

bool read_real_time(Reader r, RealTimeSettings& t) {
  return r.only({"priority", "cpu", "lock_memory", "allow_non_rt"}) && r.integer("priority", 1, 99, t.priority) &&
         r.integer("cpu", -1, 1023, t.cpu) && r.boolean("lock_memory", t.lock_memory) &&
         r.boolean("allow_non_rt", t.allow_non_rt);
}

}  // namespace

bool config_from_json(const json& j, RunConfig& config, std::string& error) {
  error.clear();
  RunConfig c;
  Reader top(j, "", error);
  if (!top.only({"transport", "fri", "can", "ethercat", "controller", "grasp", "real_time", "log_dir", "skill_file",
                 "save_skill_after_repetition"})) {
    return false;
  }
  if (!top.choice("transport", {"fri", "cia402-can", "cia402-ethercat"}, c.transport, true)) return false;
  const char* section = c.transport == "fri" ? "fri" : c.transport == "cia402-can" ? "can" : "ethercat";
  for (const char* other : {"fri", "can", "ethercat"}) {
    if (std::string(other) != section && top.has(other)) {
      return top.fail("'" + std::string(other) + "'", "is not used with transport \"" + c.transport + "\" (remove it)");
    }
  }
  if (!top.has(section)) return top.fail("'" + std::string(section) + "'", "is required with transport \"" + c.transport + "\"");
  bool good = c.transport == "fri" ? read_fri(top.child("fri"), c.fri)
              : c.transport == "cia402-can" ? read_can(top.child("can"), c.can)
                                           : read_ethercat(top.child("ethercat"), c.ethercat);
  good = good && read_controller(top.child("controller"), c.controller) && read_real_time(top.child("real_time"), c.real_time);
  if (good && top.has("grasp")) {
    c.has_grasp = true;
    good = read_grasp(top.child("grasp"), c.grasp);
  }
  good = good && top.text("log_dir", c.log_dir) && top.text("skill_file", c.skill_file) &&
         top.boolean("save_skill_after_repetition", c.save_skill_after_repetition);
  if (!good) return false;
  config = c;
  return true;
}

bool load_config(const std::string& path, RunConfig& config, std::string& error) {
  std::ifstream f(path);
  if (!f) {
    error = "cannot read " + path;
    return false;
  }
  std::stringstream text;
  text << f.rdbuf();
  const json j = json::parse(text.str(), nullptr, /*allow_exceptions=*/false, /*ignore_comments=*/false);
  if (j.is_discarded()) {
    error = path + " is not valid JSON";
    return false;
  }
  RunConfig c = config;
  if (!config_from_json(j, c, error)) {
    error = path + ": " + error;
    return false;
  }
  // a drive description named relative to the configuration file
  if (!c.can.drive_description.empty() && c.can.drive_description[0] != '/') {
    const std::size_t slash = path.find_last_of('/');
    if (slash != std::string::npos) c.can.drive_description = path.substr(0, slash + 1) + c.can.drive_description;
  }
  config = c;
  return true;
}

}  // namespace coop::tools::run
