// The paper's section V in simulation (experiment.hpp, docs/experiment.md).
#include "experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "coop/adapt/skill_store.hpp"
#include "rig.hpp"

namespace coop::experiment {
namespace fs = std::filesystem;
using namespace detail;

namespace {

// --- scenario (JSON) ----------------------------------------------------------------------------------

template <typename T>
bool take(const nlohmann::json& j, const char* key, T& out, std::string& error) {
  if (!j.contains(key)) return true;
  try {
    out = j.at(key).get<T>();
  } catch (const std::exception& e) {
    error = std::string("scenario key '") + key + "': " + e.what();
    return false;
  }
  return true;
}

const char* const kScenarioKeys[] = {
    "plant", "transport", "seed", "repetitions", "max_relearn_repetitions", "displacement_y_m", "sloppy", "sloppy_check", "sloppy_scope",
    "realtime", "output_dir", "write_files", "csv_decimation", "zeta", "zeta_sigma", "covariance_about_updated_mean", "spread_from_impedance_force", "K_rp", "K_aq", "K_rq", "K_ap_initial", "v0",
    "preferred_duration_s", "demo_slowness", "dwell_s", "max_repetition_s", "stiffness_mode", "across_path_form", "speed_switch", "force_damping", "damping_ratio", "k_ao", "eps",
    "gamma1", "gamma2", "gamma3", "lambda", "free_lead_m", "stop_lead_m", "lead_bound_gate", "hold_force_start_N", "hold_force_full_N", "goal_from_settled_pose", "joint_limit_gain", "joint_limit_zone_rad", "friction_scale", "friction_compensation", "friction_smoothing_velocity_radps", "coworker_stiffness_Npm", "coworker_damping_Nspm",
    "coworker_max_force_N", "coworker_grip", "coworker_placement", "release_phases",
    "goal_drift_m_per_repetition"};

}  // namespace

bool scenario_from_json(const nlohmann::json& j, Scenario& scenario, std::string& error) {
  if (!j.is_object()) {
    error = "the scenario must be a JSON object";
    return false;
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (std::find_if(std::begin(kScenarioKeys), std::end(kScenarioKeys),
                     [&](const char* k) { return it.key() == k; }) == std::end(kScenarioKeys)) {
      error = "unknown scenario key '" + it.key() + "'";
      return false;
    }
  }
  Scenario s = scenario;
  const bool ok_all =
      take(j, "plant", s.plant, error) && take(j, "transport", s.transport, error) && take(j, "seed", s.seed, error) && take(j, "repetitions", s.repetitions, error) &&
      take(j, "max_relearn_repetitions", s.max_relearn_repetitions, error) &&
      take(j, "displacement_y_m", s.displacement_y_m, error) && take(j, "sloppy", s.sloppy, error) &&
      take(j, "sloppy_check", s.sloppy_check, error) && take(j, "sloppy_scope", s.sloppy_scope, error) &&
      take(j, "realtime", s.realtime, error) &&
      take(j, "output_dir", s.output_dir, error) && take(j, "write_files", s.write_files, error) &&
      take(j, "csv_decimation", s.csv_decimation, error) && take(j, "zeta", s.zeta, error) &&
      take(j, "zeta_sigma", s.zeta_sigma, error) &&
      take(j, "covariance_about_updated_mean", s.covariance_about_updated_mean, error) &&
      take(j, "spread_from_impedance_force", s.spread_from_impedance_force, error) &&
      take(j, "K_rp", s.K_rp, error) && take(j, "K_aq", s.K_aq, error) && take(j, "K_rq", s.K_rq, error) && take(j, "K_ap_initial", s.K_ap_initial, error) && take(j, "v0", s.v0, error) &&
      take(j, "preferred_duration_s", s.preferred_duration_s, error) &&
      take(j, "demo_slowness", s.demo_slowness, error) && take(j, "dwell_s", s.dwell_s, error) &&
      take(j, "max_repetition_s", s.max_repetition_s, error) && take(j, "stiffness_mode", s.stiffness_mode, error) &&
      take(j, "across_path_form", s.across_path_form, error) && take(j, "speed_switch", s.speed_switch, error) &&
      take(j, "force_damping", s.force_damping, error) &&
      take(j, "damping_ratio", s.damping_ratio, error) &&
      take(j, "k_ao", s.k_ao, error) && take(j, "eps", s.eps, error) && take(j, "gamma1", s.gamma1, error) &&
      take(j, "gamma2", s.gamma2, error) && take(j, "gamma3", s.gamma3, error) && take(j, "lambda", s.lambda, error) &&
      take(j, "free_lead_m", s.free_lead_m, error) && take(j, "stop_lead_m", s.stop_lead_m, error) &&
      take(j, "lead_bound_gate", s.lead_bound_gate, error) &&
      take(j, "hold_force_start_N", s.hold_force_start_N, error) && take(j, "hold_force_full_N", s.hold_force_full_N, error) &&
      take(j, "goal_from_settled_pose", s.goal_from_settled_pose, error) &&
      take(j, "joint_limit_gain", s.joint_limit_gain, error) &&
      take(j, "joint_limit_zone_rad", s.joint_limit_zone_rad, error) &&
      take(j, "friction_scale", s.friction_scale, error) &&
      take(j, "friction_compensation", s.friction_compensation, error) &&
      take(j, "friction_smoothing_velocity_radps", s.friction_smoothing_velocity_radps, error) &&
      take(j, "coworker_stiffness_Npm", s.coworker_stiffness_Npm, error) &&
      take(j, "coworker_damping_Nspm", s.coworker_damping_Nspm, error) &&
      take(j, "coworker_max_force_N", s.coworker_max_force_N, error) &&
      take(j, "coworker_grip", s.coworker_grip, error) && take(j, "coworker_placement", s.coworker_placement, error) &&
      take(j, "release_phases", s.release_phases, error) &&
      take(j, "goal_drift_m_per_repetition", s.goal_drift_m_per_repetition, error);
  if (!ok_all) return false;
  if (s.plant != "mujoco" && s.plant != "model") {
    error = "plant must be \"mujoco\" or \"model\"";
    return false;
  }
  if (!is_transport_name(s.transport)) {
    error = "transport must be one of sim, fri, can-fd, can-classic, can-fd-factory, can-classic-factory, ethercat-udp, ethercat-raw";
    return false;
  }
  if (s.sloppy_scope != "near-goal" && s.sloppy_scope != "precision" && s.sloppy_scope != "all") {
    error = "sloppy_scope must be \"near-goal\", \"precision\" or \"all\"";
    return false;
  }
  if (s.lead_bound_gate != "person-force" && s.lead_bound_gate != "always") {
    error = "lead_bound_gate must be \"person-force\" or \"always\"";
    return false;
  }
  if (!std::isfinite(s.hold_force_start_N) || !std::isfinite(s.hold_force_full_N) || s.hold_force_start_N < 0 ||
      !(s.hold_force_full_N > s.hold_force_start_N)) {
    error = "hold_force_start_N must be >= 0 and below hold_force_full_N";
    return false;
  }
  if (s.speed_switch != "absolute" && s.speed_switch != "relative") {
    error = "speed_switch must be \"absolute\" or \"relative\"";
    return false;
  }
  if (s.across_path_form != "principal" && s.across_path_form != "path-frame") {
    error = "across_path_form must be \"principal\" or \"path-frame\"";
    return false;
  }
  if (s.force_damping != "inertia" && s.force_damping != "gains") {
    error = "force_damping must be \"inertia\" or \"gains\"";
    return false;
  }
  if (!(s.damping_ratio > 0) || !std::isfinite(s.damping_ratio)) {
    error = "damping_ratio must be positive and finite";
    return false;
  }
  if (s.stiffness_mode != "acceleration" && s.stiffness_mode != "force") {
    error = "stiffness_mode must be \"acceleration\" or \"force\"";
    return false;
  }
  if (s.coworker_grip != "centre" && s.coworker_grip != "edge") {
    error = "coworker_grip must be \"centre\" or \"edge\"";
    return false;
  }
  if (!(s.k_ao > 0) || !(s.eps > 0) || !(s.gamma1 > 0) || !(s.gamma2 > 0) || !(s.gamma3 > 0) || !(s.lambda > 0) ||
      !(s.friction_scale >= 0) || !(s.friction_compensation >= 0 && s.friction_compensation <= 1) ||
      !(s.friction_smoothing_velocity_radps > 0) || !std::isfinite(s.friction_smoothing_velocity_radps) ||
      !(s.coworker_stiffness_Npm > 0) || !(s.coworker_damping_Nspm >= 0) ||
      !(s.coworker_max_force_N > 0) || !(s.joint_limit_gain >= 0) || !std::isfinite(s.joint_limit_gain) ||
      !(s.joint_limit_zone_rad > 0 && s.joint_limit_zone_rad <= 1)) {
    error = "scenario value out of range (gains, gammas, friction, co-worker)";
    return false;
  }
  if (!std::isfinite(s.free_lead_m) || !std::isfinite(s.stop_lead_m) ||
      !(s.free_lead_m == 0 || (s.free_lead_m > 0 && s.stop_lead_m > s.free_lead_m))) {
    error = "free_lead_m must be 0 (off) or positive and below stop_lead_m";
    return false;
  }
  if (s.repetitions < 1 || s.repetitions > 1000 || s.max_relearn_repetitions < 0 || s.max_relearn_repetitions > 100) {
    error = "repetitions must be 1..1000 and max_relearn_repetitions 0..100";
    return false;
  }
  if (!(s.zeta >= 0 && s.zeta <= 1) || !(s.K_rp > 0) || !(s.K_aq > 0) || !(s.K_rq > 0) || !std::isfinite(s.K_aq) || !std::isfinite(s.K_rq) || !(s.K_ap_initial > 0) || !(s.v0 > 0) ||
      !(s.preferred_duration_s > 0) || !(s.demo_slowness >= 1.5) || !(s.dwell_s >= 0) || !(s.max_repetition_s > 0) ||
      !std::isfinite(s.displacement_y_m) || s.csv_decimation < 1) {
    error = "scenario value out of range (zeta in [0,1], gains, v0, durations > 0, demo_slowness >= 1.5)";
    return false;
  }
  if (!std::isfinite(s.goal_drift_m_per_repetition) || std::fabs(s.goal_drift_m_per_repetition) > 0.005) {
    error = "goal_drift_m_per_repetition must be within +-0.005 m";
    return false;
  }
  for (double phase : s.release_phases) {
    if (!(phase > 0 && phase < 1)) {
      error = "release_phases: every phase must be in (0, 1)";
      return false;
    }
  }
  if (s.release_phases.size() > 100) {
    error = "release_phases: at most 100";
    return false;
  }
  scenario = s;
  return true;
}

nlohmann::json scenario_to_json(const Scenario& s) {
  return nlohmann::json{{"plant", s.plant},
                        {"transport", s.transport},
                        {"seed", s.seed},
                        {"repetitions", s.repetitions},
                        {"max_relearn_repetitions", s.max_relearn_repetitions},
                        {"displacement_y_m", s.displacement_y_m},
                        {"sloppy", s.sloppy},
                        {"sloppy_check", s.sloppy_check},
                        {"sloppy_scope", s.sloppy_scope},
                        {"realtime", s.realtime},
                        {"output_dir", s.output_dir},
                        {"write_files", s.write_files},
                        {"csv_decimation", s.csv_decimation},
                        {"zeta", s.zeta},
                        {"zeta_sigma", s.zeta_sigma},
                        {"covariance_about_updated_mean", s.covariance_about_updated_mean},
                        {"spread_from_impedance_force", s.spread_from_impedance_force},
                        {"K_rp", s.K_rp},
                        {"K_aq", s.K_aq},
                        {"K_rq", s.K_rq},
                        {"K_ap_initial", s.K_ap_initial},
                        {"v0", s.v0},
                        {"preferred_duration_s", s.preferred_duration_s},
                        {"demo_slowness", s.demo_slowness},
                        {"dwell_s", s.dwell_s},
                        {"max_repetition_s", s.max_repetition_s},
                        {"stiffness_mode", s.stiffness_mode},
                        {"across_path_form", s.across_path_form},
                        {"speed_switch", s.speed_switch},
                        {"force_damping", s.force_damping},
                        {"damping_ratio", s.damping_ratio},
                        {"k_ao", s.k_ao},
                        {"eps", s.eps},
                        {"gamma1", s.gamma1},
                        {"gamma2", s.gamma2},
                        {"gamma3", s.gamma3},
                        {"lambda", s.lambda},
                        {"free_lead_m", s.free_lead_m},
                        {"stop_lead_m", s.stop_lead_m},
                        {"lead_bound_gate", s.lead_bound_gate},
                        {"hold_force_start_N", s.hold_force_start_N},
                        {"hold_force_full_N", s.hold_force_full_N},
                        {"goal_from_settled_pose", s.goal_from_settled_pose},
                        {"joint_limit_gain", s.joint_limit_gain},
                        {"joint_limit_zone_rad", s.joint_limit_zone_rad},
                        {"friction_scale", s.friction_scale},
                        {"friction_compensation", s.friction_compensation},
                        {"friction_smoothing_velocity_radps", s.friction_smoothing_velocity_radps},
                        {"coworker_stiffness_Npm", s.coworker_stiffness_Npm},
                        {"coworker_damping_Nspm", s.coworker_damping_Nspm},
                        {"coworker_max_force_N", s.coworker_max_force_N},
                        {"coworker_grip", s.coworker_grip},
                        {"coworker_placement", s.coworker_placement},
                        {"release_phases", s.release_phases},
                        {"goal_drift_m_per_repetition", s.goal_drift_m_per_repetition}};
}

nlohmann::json summary_json(const ExperimentResult& r) {
  nlohmann::json reps = nlohmann::json::array();
  for (const RepetitionResult& x : r.repetitions) {
    reps.push_back({{"index", x.index},
                    {"after_displacement", x.after_displacement},
                    {"duration_s", x.duration_s},
                    {"final_error_m", x.final_error_m},
                    {"learned_goal_error_m", x.learned_goal_error_m},
                    {"human_effort_Ns", x.human_effort_Ns},
                    {"human_peak_force_N", x.human_peak_force_N},
                    {"max_command_lead_m", x.max_command_lead_m},
                    {"min_phase_rate_factor", x.min_phase_rate_factor},
                    {"stiffness_orthogonal_precise_Npm", x.stiffness_orthogonal_precise_Npm},
                    {"stiffness_orthogonal_free_Npm", x.stiffness_orthogonal_free_Npm},
                    {"stiffness_orthogonal_min_final_approach_Npm", x.stiffness_orthogonal_min_final_approach_Npm},
                    {"stiffness_tangent_Npm", x.stiffness_tangent_Npm},
                    {"max_relative_position_error_m", x.max_relative_position_error_m},
                    {"max_relative_orientation_error_deg", x.max_relative_orientation_error_deg},
                    {"precision_deviation_rms_m", x.precision_deviation_rms_m},
                    {"precision_deviation_max_m", x.precision_deviation_max_m},
                    {"free_deviation_rms_m", x.free_deviation_rms_m},
                    {"free_deviation_max_m", x.free_deviation_max_m},
                    {"precision_tracking_across_rms_m", x.precision_tracking_across_rms_m},
                    {"free_tracking_across_rms_m", x.free_tracking_across_rms_m},
                    {"human_effort_along_Ns", x.human_effort_along_Ns},
                    {"human_effort_across_Ns", x.human_effort_across_Ns}});
  }
  nlohmann::json j;
  j["repetitions"] = reps;
  j["initial_stiffness_Npm"] = r.initial_stiffness_Npm;
  j["demonstration_duration_s"] = r.demonstration_duration_s;
  j["preferred_duration_s"] = r.preferred_duration_s;
  j["max_stiffness_step_Npm"] = r.law.max_stiffness_step_Npm;
  j["max_torque_rate_Nm_per_s"] = r.law.max_torque_rate_Nm_per_s;
  j["wrench_limited_ticks"] = r.law.wrench_limited_ticks;
  j["torque_limited_ticks"] = r.law.torque_limited_ticks;
  j["min_absolute_damping_ratio"] =
      r.law.min_absolute_damping_ratio ? nlohmann::json(*r.law.min_absolute_damping_ratio) : nlohmann::json(nullptr);
  nlohmann::json releases = nlohmann::json::array();
  for (const ReleaseResult& x : r.releases) {
    releases.push_back({{"phase", x.phase},
                        {"initial_offset_m", x.initial_offset_m},
                        {"overshoot_ratio", x.overshoot_ratio},
                        {"settle_s", x.settle_s},
                        {"max_lag_m", x.max_lag_m},
                        {"final_speed_mps", x.final_speed_mps},
                        {"final_error_m", x.final_error_m},
                        {"max_torque_ratio", x.max_torque_ratio},
                        {"max_torque_rate_Nm_per_s", x.max_torque_rate_Nm_per_s},
                        {"min_joint_limit_margin_deg", x.min_joint_limit_margin_deg},
                        {"max_relative_position_error_m", x.max_relative_position_error_m},
                        {"max_relative_orientation_error_deg", x.max_relative_orientation_error_deg}});
  }
  j["release"] = releases;
  j["relearn_repetitions"] = r.relearn_repetitions ? nlohmann::json(*r.relearn_repetitions) : nlohmann::json(nullptr);
  j["scene"] = r.scene;
  if (r.yield_after_displacement) {
    const YieldResult& y = *r.yield_after_displacement;
    j["yield_after_displacement"] = {{"stiffness_ratio", y.stiffness_ratio},
                                     {"delay_s", y.delay_s ? nlohmann::json(*y.delay_s) : nlohmann::json(nullptr)},
                                     {"stiffness_ratio_at_start", y.stiffness_ratio_at_start},
                                     {"delay_at_start_s",
                                      y.delay_at_start_s ? nlohmann::json(*y.delay_at_start_s) : nlohmann::json(nullptr)},
                                     {"earlier_ratio_at_start", y.earlier_ratio_at_start},
                                     {"hold_back_t_s", y.hold_back_t_s},
                                     {"hold_back_s_m", y.hold_back_s_m}};
  } else {
    j["yield_after_displacement"] = nullptr;
  }
  auto sloppy_pair = [&](double RepetitionResult::*field) {
    return nlohmann::json{
        {"learned", r.sloppy_learned ? nlohmann::json((*r.sloppy_learned).*field) : nlohmann::json(nullptr)},
        {"unlearned", r.sloppy_unlearned ? nlohmann::json((*r.sloppy_unlearned).*field) : nlohmann::json(nullptr)}};
  };
  j["sloppy_precision_deviation_rms_m"] = sloppy_pair(&RepetitionResult::precision_deviation_rms_m);
  j["sloppy_precision_deviation_max_m"] = sloppy_pair(&RepetitionResult::precision_deviation_max_m);
  j["sloppy_free_deviation_rms_m"] = sloppy_pair(&RepetitionResult::free_deviation_rms_m);
  j["sloppy_precision_tracking_across_rms_m"] = sloppy_pair(&RepetitionResult::precision_tracking_across_rms_m);
  j["sloppy_final_error_m"] = {
      {"learned", r.sloppy_final_error_learned_m ? nlohmann::json(*r.sloppy_final_error_learned_m) : nlohmann::json(nullptr)},
      {"unlearned",
       r.sloppy_final_error_unlearned_m ? nlohmann::json(*r.sloppy_final_error_unlearned_m) : nlohmann::json(nullptr)}};
  return j;
}

std::string table_header() {
  return "  rep  disp  duration   final err  goal err   effort    peak F   K_precise  K_free  K_min_appr  K_tangent  "
         "rel err   rel rot  q margin\n"
         "                  [s]        [mm]      [mm]     [Ns]       [N]      [N/m]   [N/m]       [N/m]      [N/m]  "
         "   [mm]     [deg]     [deg]";
}

std::string table_row(const RepetitionResult& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "  %3d  %4s  %8.2f  %10.1f  %8.1f  %7.1f  %8.1f  %9.0f  %6.0f  %10.0f  %9.1f  %7.3f  %8.3f  %8.1f",
                r.index, r.after_displacement ? "yes" : "no", r.duration_s, 1e3 * r.final_error_m,
                1e3 * r.learned_goal_error_m, r.human_effort_Ns, r.human_peak_force_N,
                r.stiffness_orthogonal_precise_Npm, r.stiffness_orthogonal_free_Npm,
                r.stiffness_orthogonal_min_final_approach_Npm, r.stiffness_tangent_Npm,
                1e3 * r.max_relative_position_error_m, r.max_relative_orientation_error_deg,
                r.min_joint_limit_margin_deg);
  return buf;
}

// --- the run ------------------------------------------------------------------------------------------

namespace {

/// What the rest of a repetition does to the plate once the person has let go (ReleaseResult), tick by tick.
class ReleaseMonitor {
 public:
  ReleaseMonitor(const Rig& rig, double phase) : rig_(rig) { res_.phase = phase; }
  /// Called after each tick from the release on.
  void record(const Vec14& tau_max) {
    const ControllerOutput& o = rig_.cycle.output();
    if (!started_) {
      started_ = true;
      res_.min_joint_limit_margin_deg = INFINITY;
    } else {
      res_.max_torque_rate_Nm_per_s = std::max(res_.max_torque_rate_Nm_per_s, (o.tau - tau_prev_).cwiseAbs().maxCoeff() / kDt);
    }
    tau_prev_ = o.tau;
    if (t_stop_ < 0 && o.state == ControllerState::kReady) t_stop_ = rig_.t;
    p_.push_back(o.task.p_a);
    speed_.push_back(o.task.v_a.norm());
    t_.push_back(rig_.t);
    res_.max_lag_m = std::max(res_.max_lag_m, std::fabs(o.R_bp.col(2).dot(o.task.e_ap)));
    res_.max_torque_ratio = std::max(res_.max_torque_ratio, o.tau.cwiseAbs().cwiseQuotient(tau_max).maxCoeff());
    res_.min_joint_limit_margin_deg = std::min(res_.min_joint_limit_margin_deg, o.joint_limit_margin * 180.0 / kPi);
    res_.max_relative_position_error_m = std::max(res_.max_relative_position_error_m, o.task.e_rp.norm());
    res_.max_relative_orientation_error_deg = std::max(res_.max_relative_orientation_error_deg, o.task.e_rq.norm() * 180.0 / kPi);
  }
  /// After the last tick: the rest position is where the plate ended; overshoot and settling against it.
  void finish() {
    if (p_.empty()) return;
    const Vec3 p_rest = p_.back();
    const Vec3 d = p_rest - p_.front();
    res_.initial_offset_m = d.norm();
    if (res_.initial_offset_m > 0) {
      const Vec3 u = d / res_.initial_offset_m;
      for (const Vec3& p : p_) res_.overshoot_ratio = std::max(res_.overshoot_ratio, (p - p_rest).dot(u) / res_.initial_offset_m);
    }
    const double t_stop = t_stop_ >= 0 ? t_stop_ : t_.back();
    for (std::size_t i = 0; i < p_.size(); ++i) {
      if (speed_[i] >= kRestSpeed_mps) res_.settle_s = std::max(0.0, t_[i] - t_stop);
    }
    res_.final_speed_mps = speed_.back();
  }
  bool started() const { return started_; }
  ReleaseResult& result() { return res_; }
  /// The plate is at rest below this speed.
  static constexpr double kRestSpeed_mps = 0.005;

 private:
  const Rig& rig_;
  ReleaseResult res_;
  bool started_ = false;
  Vec14 tau_prev_ = Vec14::Zero();
  double t_stop_ = -1;  ///< the reference came to rest (the controller Ready again)
  std::vector<Vec3> p_;
  std::vector<double> speed_, t_;
};

/// One cooperative repetition (return, cooperate, adapt, dwell) with co-worker repetition `cw_index`. With a
/// release monitor the person lets go at its phase and the rest of the repetition (and the dwell) runs without
/// the person's hand.
bool cooperative_repetition(Rig& r, const Scenario& sc, CoWorker& cw, std::uint32_t cw_index,
                            const std::string& csv_path, RepetitionResult& res, ReleaseMonitor* release = nullptr) {
  Recorder rec(r, sc, csv_path);
  rec.set_coworker(&cw);
  if (!return_to_start(r, sc, rec)) return false;
  if (!ok(cw.start_repetition(cw_index, r.plant->state().plate_b.R))) {
    r.error = "co-worker start_repetition refused";
    return false;
  }
  if (!ok(r.ctrl->start_repetition())) {
    r.error = "start_repetition refused";
    return false;
  }
  const double t0 = r.t;
  double t_coop_end = -1;
  const Vec14 tau_max = r.ctrl->params().control.tau_max;
  auto let_go = [&]() {  // the release phase progress reached (the phase of the last tick)
    if (release == nullptr) return false;
    if (release->started()) return true;
    const ControllerOutput& o = r.cycle.output();
    return o.state == ControllerState::kCooperating &&
           std::log(1.0 / std::max(o.x, 1e-12)) / config::kAlphaX >= release->result().phase;
  };
  while (r.ctrl->state() != ControllerState::kReady) {
    const bool released = let_go();
    if (!tick(r, released ? nullptr : &cw)) return false;
    rec.record(!released);
    if (released) release->record(tau_max);
    if (t_coop_end < 0 && r.cycle.output().state != ControllerState::kCooperating) t_coop_end = r.t;
    if (r.t - t0 > sc.max_repetition_s) {
      r.error = "repetition did not finish within max_repetition_s";
      return false;
    }
  }
  if (t_coop_end < 0) t_coop_end = r.t;
  // after a release the plate is watched for at least 3 s once the reference is at rest (it settles within 2)
  const int dwell_ticks = int(std::lround((release != nullptr ? std::max(sc.dwell_s, 3.0) : sc.dwell_s) / kDt));
  for (int i = 0; i < dwell_ticks; ++i) {
    const bool released = let_go();
    if (!tick(r, released ? nullptr : &cw)) return false;
    rec.record(!released);
    if (released) release->record(tau_max);
  }
  cw.end_repetition();
  res.duration_s = t_coop_end - t0;
  res.final_error_m = horizontal_distance_to_rod(hole_position(r), r.rod_base);
  res.learned_goal_error_m = horizontal_distance_to_rod(skill_goal_hole(r, r.ctrl->skill()), r.rod_base);
  rec.fill(res);
  if (!rec.good()) {
    r.error = "writing " + csv_path + " failed";
    return false;
  }
  return true;
}

bool demonstrate(Rig& r, const Scenario& sc, CoWorker& cw, double& duration_s) {
  Recorder rec(r, sc, rep_csv_path(sc, "demonstration.csv"));
  rec.set_coworker(&cw);
  if (!ok(cw.start_demonstration(r.plant->state().plate_b.R)) || !ok(r.ctrl->start_demonstration())) {
    r.error = "could not start the demonstration";
    return false;
  }
  const double t0 = r.t;
  DemonstrationEnd end;
  while (true) {
    if (!tick(r, &cw)) return false;
    rec.record(true);
    if (end.step(r.cw_out.finished, r.plant->state().plate_v_b.norm(), kDt)) break;
    if (r.t - t0 > sc.max_repetition_s) {
      r.error = "the demonstration did not end within max_repetition_s";
      return false;
    }
  }
  duration_s = r.t - t0;
  if (!ok(r.ctrl->stop_demonstration())) {
    r.error = "stop_demonstration refused";
    return false;
  }
  while (r.ctrl->state() == ControllerState::kEncoding) {
    if (!tick(r, &cw)) return false;
    rec.record(true);
  }
  cw.end_repetition();
  if (r.ctrl->state() != ControllerState::kReady) {
    r.error = std::string("encoding the demonstration failed: ") + to_string(r.ctrl->last_error());
    return false;
  }
  return true;
}

/// The yield after the task changed (YieldResult): `after`'s stiffness from the person's hold-back start on,
/// over `before`'s at the nearest plate position.
std::optional<YieldResult> yield_after(const RepetitionResult& before, const RepetitionResult& after) {
  const std::vector<StiffnessSample>& a = after.stiffness_profile;
  const std::vector<StiffnessSample>& b = before.stiffness_profile;
  if (a.empty() || b.empty()) return std::nullopt;
  std::size_t start = a.size();
  for (std::size_t i = 0; i < a.size() && start == a.size(); ++i)
    if (a[i].hold_back < 0.95) start = i;
  if (start == a.size()) return std::nullopt;
  auto k_before_at = [&](double s_m) {
    const StiffnessSample* best = &b.front();
    for (const StiffnessSample& x : b)
      if (std::abs(x.s_plate_m - s_m) < std::abs(best->s_plate_m - s_m)) best = &x;
    return best->k_across_Npm;
  };
  YieldResult y;
  y.hold_back_t_s = a[start].t_s;
  y.hold_back_s_m = a[start].s_plate_m;
  y.stiffness_ratio = INFINITY;
  y.stiffness_ratio_at_start = INFINITY;
  const double k_before_at_start = std::max(k_before_at(y.hold_back_s_m), 1e-9);
  for (std::size_t i = start; i < a.size(); ++i) {
    const bool within = a[i].t_s - y.hold_back_t_s <= 0.2 + 1e-9;
    const double ratio = a[i].k_across_Npm / std::max(k_before_at(a[i].s_plate_m), 1e-9);
    if (within) y.stiffness_ratio = std::min(y.stiffness_ratio, ratio);
    if (!y.delay_s && ratio <= 0.5) y.delay_s = a[i].t_s - y.hold_back_t_s;
    const double ratio_at_start = a[i].k_across_Npm / k_before_at_start;
    if (within) y.stiffness_ratio_at_start = std::min(y.stiffness_ratio_at_start, ratio_at_start);
    if (!y.delay_at_start_s && ratio_at_start <= 0.5) y.delay_at_start_s = a[i].t_s - y.hold_back_t_s;
  }
  const auto passed =
      std::find_if(b.begin(), b.end(), [&](const StiffnessSample& x) { return x.s_plate_m >= y.hold_back_s_m; });
  y.earlier_ratio_at_start = passed == b.end() ? 1.0 : INFINITY;  // its plate never got there: nothing to compare
  for (auto x = passed; x != b.end() && x->t_s - passed->t_s <= 0.2 + 1e-9; ++x)
    y.earlier_ratio_at_start = std::min(y.earlier_ratio_at_start, x->k_across_Npm / k_before_at_start);
  return y;
}

/// The sloppy co-worker (fresh person, no hesitation, rod at `rod_base`) once with `skill`.
bool sloppy_run(Rig& r, const Scenario& sc, const Skill& skill, const Vec3& hole_start, const std::string& csv,
                RepetitionResult& res) {
  SceneParams scene = r.scene;
  scene.rod.base_b = r.scene.rod.base_b;  // the original rod
  CoWorkerConfig cfg = coworker_config(sc, scene, hole_start);
  cfg.sloppy = true;
  auto cw = std::make_unique<CoWorker>();
  if (!ok(cw->configure(cfg)) || !ok(r.ctrl->reset_to_skill(skill))) {
    r.error = "sloppy run: could not configure the co-worker or the skill";
    return false;
  }
  const Vec3 rod_saved = r.rod_base;
  r.rod_base = r.scene.rod.base_b;
  const bool ok_run = cooperative_repetition(r, sc, *cw, 1000, csv, res);
  r.rod_base = rod_saved;
  return ok_run;
}

}  // namespace

ControllerParams controller_params(const Scenario& sc) {
  ControllerParams p;
  p.zeta = sc.zeta;
  p.zeta_sigma = sc.zeta_sigma;
  p.covariance_about_updated_mean = sc.covariance_about_updated_mean;
  p.spread_from_impedance_force = sc.spread_from_impedance_force;
  p.gains.K_rp = Vec3::Constant(sc.K_rp);
  p.gains.D_rp = Vec3::Constant(2.0 * std::sqrt(sc.K_rp));
  p.gains.K_aq = Vec3::Constant(sc.K_aq);
  p.gains.D_aq = Vec3::Constant(2.0 * std::sqrt(sc.K_aq));
  p.gains.K_rq = Vec3::Constant(sc.K_rq);
  p.gains.D_rq = Vec3::Constant(2.0 * std::sqrt(sc.K_rq));
  p.stiffness.v0 = sc.v0;
  p.stiffness.k_ao = sc.k_ao;
  p.stiffness.eps = sc.eps;
  p.stiffness.gamma1 = sc.gamma1;
  p.stiffness.gamma2 = sc.gamma2;
  p.stiffness.gamma3 = sc.gamma3;
  p.speed.lambda = sc.lambda;
  p.joint_limits.gain = sc.joint_limit_gain;
  p.joint_limits.zone_rad = sc.joint_limit_zone_rad;
  p.control.mode = sc.stiffness_mode == "force" ? StiffnessMode::kForce : StiffnessMode::kAcceleration;
  p.stiffness.across_form = sc.across_path_form == "path-frame" ? AcrossPathForm::kPathFrame : AcrossPathForm::kPrincipal;
  p.stiffness.speed_form = sc.speed_switch == "relative" ? SpeedSwitchForm::kRelative : SpeedSwitchForm::kAbsolute;
  p.control.force_damping = sc.force_damping == "gains" ? ForceModeDamping::kGains : ForceModeDamping::kInertia;
  p.control.damping_ratio = sc.damping_ratio;
  p.control.friction_compensation = sc.friction_compensation;
  p.lead_bound.free_lead_m = sc.free_lead_m;
  p.lead_bound.stop_lead_m = sc.stop_lead_m;
  p.lead_bound.gate = sc.lead_bound_gate == "always" ? LeadBoundGate::kAlways : LeadBoundGate::kPersonForce;
  p.lead_bound.hold_force_start_N = sc.hold_force_start_N;
  p.lead_bound.hold_force_full_N = sc.hold_force_full_N;
  p.goal_from_settled_pose = sc.goal_from_settled_pose;
  p.control.friction_smoothing_velocity_radps = sc.friction_smoothing_velocity_radps;
  // the initial across-path stiffness k_a,o / (s_0 + eps) = K_ap_initial (34); along the path k_a,z = K_ap_initial
  p.stiffness.s0 = p.stiffness.k_ao / sc.K_ap_initial - p.stiffness.eps;
  p.stiffness.k_az = sc.K_ap_initial;
  return p;
}

CoWorkerConfig coworker_config(const Scenario& sc, const SceneParams& scene, const Vec3& hole_start) {
  CoWorkerConfig cfg = hal::sim::default_coworker(scene, hole_start);
  cfg.seed = sc.seed;
  cfg.preferred_duration_s = sc.preferred_duration_s;
  cfg.demo_slowness = sc.demo_slowness;
  cfg.stiffness_Npm = sc.coworker_stiffness_Npm;
  cfg.damping_Nspm = sc.coworker_damping_Nspm;
  cfg.max_force_N = sc.coworker_max_force_N;
  cfg.sloppy = sc.sloppy;
  cfg.sloppy_scope = sc.sloppy_scope == "near-goal" ? hal::sim::SloppyScope::kNearGoal
                     : sc.sloppy_scope == "all"     ? hal::sim::SloppyScope::kAll
                                                    : hal::sim::SloppyScope::kPrecision;
  cfg.placement = sc.coworker_placement;
  if (sc.coworker_grip == "centre") cfg.grip_point_plate = Vec3::Zero();
  return cfg;
}

hal::sim::SceneParams scene_params(const Scenario& sc) {
  SceneParams scene = hal::sim::default_scene();
  scene.extras.friction_scale = sc.friction_scale;
  return scene;
}

Vec3 hole_position_b(const hal::sim::PlantState& state, const SceneParams& scene) {
  return state.plate_b.R * scene.plate.hole_center_plate + state.plate_b.p;
}

bool run_experiment(const Scenario& sc, ExperimentResult& result, const std::function<void(const std::string&)>& progress,
                    RunObserver* observer) {
  const auto wall0 = std::chrono::steady_clock::now();
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  result = ExperimentResult{};
  auto rig = std::make_unique<Rig>();
  Rig& r = *rig;
  if (sc.write_files) {
    std::error_code ec;
    fs::create_directories(sc.output_dir, ec);
    if (ec) {
      result.error = "cannot create " + sc.output_dir + ": " + ec.message();
      return false;
    }
    for (const auto& e : fs::directory_iterator(sc.output_dir)) {  // no stale logs of a longer run
      const std::string n = e.path().filename().string();
      if (n.rfind("repetition_", 0) == 0 || n.rfind("sloppy_", 0) == 0 || n.rfind("release_", 0) == 0) {
        fs::remove(e.path(), ec);
      }
    }
    std::ofstream f(fs::path(sc.output_dir) / "scenario.json");
    f << scenario_to_json(sc).dump(2) << "\n";
  }
  auto fail = [&](const std::string& why) {
    result.error = why.empty() ? r.error : why;
    result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return false;
  };
  int startup_ticks = 0;
  if (!start_rig(r, sc, startup_ticks)) return fail("");
  r.observer = observer;
  result.transport = sc.transport;
  {
    const ControllerParams& params = r.ctrl->params();
    result.initial_stiffness_Npm = params.stiffness.k_ao / (params.stiffness.s0 + params.stiffness.eps);
  }
  if (sc.transport != "sim") say("transport " + sc.transport + ": commanding after " + std::to_string(startup_ticks) + " cycles");

  const Vec3 hole_start = hole_position(r);
  const CoWorkerConfig cfg = coworker_config(sc, r.scene, hole_start);
  auto cw = std::make_unique<CoWorker>();
  if (!ok(cw->configure(cfg))) return fail("co-worker configuration refused");
  result.preferred_duration_s = cfg.preferred_duration_s;

  say("demonstration (kinesthetic guiding, " + std::to_string(cfg.demo_slowness).substr(0, 4) + " x the preferred duration)");
  if (!demonstrate(r, sc, *cw, result.demonstration_duration_s)) return fail("");
  {
    char b[160];
    std::snprintf(b, sizeof b, "demonstration: %.2f s recorded, skill encoded", result.demonstration_duration_s);
    say(b);
  }
  {
    auto v = [](const Vec3& x) { return nlohmann::json::array({x.x(), x.y(), x.z()}); };
    const Vec3 moved = r.scene.rod.base_b + Vec3(0.0, sc.displacement_y_m, 0.0);
    result.scene = {{"rod_base_m", v(r.scene.rod.base_b)},
                    {"moved_rod_base_m", v(moved)},
                    {"rod_height_m", r.scene.rod.height_m},
                    {"obstacle_center_m", v(r.scene.obstacle.center_b)},
                    {"obstacle_size_m", v(r.scene.obstacle.size_m)}};
  }
  auto initial_skill = std::make_unique<Skill>(r.ctrl->skill());
  std::unique_ptr<Skill> learned_skill;

  auto run_rep = [&](int index, bool after) -> bool {
    RepetitionResult res;
    res.index = index;
    res.after_displacement = after;
    char name[64];
    std::snprintf(name, sizeof name, "repetition_%02d.csv", index);
    if (!cooperative_repetition(r, sc, *cw, std::uint32_t(index), rep_csv_path(sc, name), res)) return false;
    if (r.ctrl->last_error() != Status::kOk) {
      r.error = std::string("adaptation failed: ") + to_string(r.ctrl->last_error());
      return false;
    }
    result.repetitions.push_back(res);
    if (observer != nullptr && !observer->on_repetition(res, *r.ctrl, r.error)) return false;
    char line[256];
    std::snprintf(line, sizeof line,
                  "repetition %2d%s: %.2f s, final error %.1f mm, learned goal %.1f mm, effort %.1f Ns, "
                  "K precise/free %.0f/%.0f N/m",
                  index, after ? " (rod moved)" : "", res.duration_s, 1e3 * res.final_error_m,
                  1e3 * res.learned_goal_error_m, res.human_effort_Ns, res.stiffness_orthogonal_precise_Npm,
                  res.stiffness_orthogonal_free_Npm);
    say(line);
    return true;
  };

  int index = 0;
  for (int i = 0; i < sc.repetitions; ++i) {
    if (!run_rep(++index, false)) return fail("");
    if (sc.goal_drift_m_per_repetition != 0.0 && i + 1 < sc.repetitions) {  // the rod creeps; the person follows it
      r.rod_base += Vec3(0.0, sc.goal_drift_m_per_repetition, 0.0);
      SceneParams moved = r.scene;
      moved.rod.base_b = r.rod_base;
      if (!ok(cw->set_goal(hal::sim::goal_hole_position(moved)))) return fail("co-worker refused the drifted goal");
    }
  }
  learned_skill = std::make_unique<Skill>(r.ctrl->skill());
  result.learned_skill_blob.resize(skill_blob_size());
  {
    std::size_t size = 0;
    if (!ok(save_skill(*learned_skill, result.learned_skill_blob.data(), result.learned_skill_blob.size(), size)))
      return fail("the learned skill does not serialise");
    result.learned_skill_blob.resize(size);
  }

  for (std::size_t i = 0; i < sc.release_phases.size(); ++i) {
    if (!ok(r.ctrl->reset_to_skill(*learned_skill))) return fail("letting go: reset_to_skill refused the learned skill");
    ReleaseMonitor monitor(r, sc.release_phases[i]);
    RepetitionResult res;
    char name[64];
    std::snprintf(name, sizeof name, "release_%02zu.csv", i + 1);
    if (!cooperative_repetition(r, sc, *cw, std::uint32_t(sc.repetitions), rep_csv_path(sc, name), res, &monitor)) {
      return fail("");
    }
    monitor.finish();
    ReleaseResult& x = monitor.result();
    x.final_error_m = horizontal_distance_to_rod(hole_position(r), r.rod_base);
    result.releases.push_back(x);
    char line[256];
    std::snprintf(line, sizeof line,
                  "let go at phase %.2f: offset %.1f mm, overshoot %.1f %%, settled after %.2f s, lag %.1f mm, final speed %.1f mm/s, "
                  "final error %.1f mm, grip %.2f mm / %.2f deg",
                  x.phase, 1e3 * x.initial_offset_m, 100 * x.overshoot_ratio, x.settle_s, 1e3 * x.max_lag_m, 1e3 * x.final_speed_mps,
                  1e3 * x.final_error_m, 1e3 * x.max_relative_position_error_m, x.max_relative_orientation_error_deg);
    say(line);
  }
  if (!sc.release_phases.empty() && !ok(r.ctrl->reset_to_skill(*learned_skill))) {
    return fail("letting go: reset_to_skill refused the learned skill");
  }

  if (sc.displacement_y_m != 0.0 && sc.max_relearn_repetitions > 0) {
    r.rod_base = r.scene.rod.base_b + Vec3(0.0, sc.displacement_y_m, 0.0);
    SceneParams moved = r.scene;
    moved.rod.base_b = r.rod_base;
    if (!ok(cw->set_goal(hal::sim::goal_hole_position(moved)))) return fail("co-worker refused the new goal");
    char b[128];
    std::snprintf(b, sizeof b, "the rod moved %+.0f cm in global y", 100.0 * sc.displacement_y_m);
    say(b);
    for (int k = 1; k <= sc.max_relearn_repetitions; ++k) {
      if (!run_rep(++index, true)) return fail("");
      if (k == 1 && result.repetitions.size() >= 2) {
        const RepetitionResult& before = result.repetitions[result.repetitions.size() - 2];
        result.yield_after_displacement = yield_after(before, result.repetitions.back());
        char b2[400];
        if (result.yield_after_displacement) {
          const YieldResult& y = *result.yield_after_displacement;
          // "after 0.260 s" or "never" (the delay until the ratio is <= 0.5)
          auto when = [](const std::optional<double>& delay_s) {
            return delay_s ? "after " + std::to_string(*delay_s).substr(0, 5) + " s" : std::string("never");
          };
          std::snprintf(b2, sizeof b2,
                        "yield: the person holds back from %.2f s (plate at %.3f m); the across stiffness is %.0f %% of "
                        "repetition %d's there within 0.2 s, <= 50 %% %s; of its stiffness where the hold-back "
                        "started %.0f %% within 0.2 s, <= 50 %% %s",
                        y.hold_back_t_s, y.hold_back_s_m, 100.0 * y.stiffness_ratio, before.index,
                        when(y.delay_s).c_str(), 100.0 * y.stiffness_ratio_at_start, when(y.delay_at_start_s).c_str());
        } else {
          std::snprintf(b2, sizeof b2, "yield: the person did not hold back");
        }
        say(b2);
      }
      const RepetitionResult& last = result.repetitions.back();
      if (last.learned_goal_error_m <= 0.01 &&
          last.stiffness_orthogonal_precise_Npm >= 2.0 * last.stiffness_orthogonal_free_Npm) {
        result.relearn_repetitions = k;
        say("relearned after " + std::to_string(k) + " repetition(s)");
        break;
      }
    }
    if (!result.relearn_repetitions) say("not relearned within max_relearn_repetitions");
  }

  if (sc.sloppy_check) {
    RepetitionResult learned, initial;
    if (!sloppy_run(r, sc, *learned_skill, hole_start, rep_csv_path(sc, "sloppy_learned.csv"), learned)) return fail("");
    if (!sloppy_run(r, sc, *initial_skill, hole_start, rep_csv_path(sc, "sloppy_unlearned.csv"), initial)) return fail("");
    result.sloppy_learned = learned;
    result.sloppy_unlearned = initial;
    result.sloppy_final_error_learned_m = learned.final_error_m;
    result.sloppy_final_error_unlearned_m = initial.final_error_m;
    char b[480];
    std::snprintf(b, sizeof b,
                  "sloppy co-worker (%s): final error %.1f mm with the learned skill, %.1f mm with the initial one; "
                  "across-path deviation in the precision segments RMS %.1f vs %.1f mm (max %.1f vs %.1f), in free "
                  "transport RMS %.1f vs %.1f mm; tracking error across the path in the precision segments RMS %.1f "
                  "vs %.1f mm",
                  sc.sloppy_scope.c_str(), 1e3 * learned.final_error_m, 1e3 * initial.final_error_m,
                  1e3 * learned.precision_deviation_rms_m, 1e3 * initial.precision_deviation_rms_m,
                  1e3 * learned.precision_deviation_max_m, 1e3 * initial.precision_deviation_max_m,
                  1e3 * learned.free_deviation_rms_m, 1e3 * initial.free_deviation_rms_m,
                  1e3 * learned.precision_tracking_across_rms_m, 1e3 * initial.precision_tracking_across_rms_m);
    say(b);
  }
  result.law = r.law;
  {
    char b[320];
    std::snprintf(b, sizeof b,
                  "law: largest stiffness step %.2f N/m per tick, largest torque rate %.0f Nm/s, smallest absolute "
                  "damping ratio %s, task wrench bounded in %llu ticks, torques clipped in %llu",
                  r.law.max_stiffness_step_Npm, r.law.max_torque_rate_Nm_per_s,
                  r.law.min_absolute_damping_ratio ? std::to_string(*r.law.min_absolute_damping_ratio).c_str() : "none",
                  static_cast<unsigned long long>(r.law.wrench_limited_ticks),
                  static_cast<unsigned long long>(r.law.torque_limited_ticks));
    say(b);
  }
  result.transport_stats = r.transport->stats();
  result.simulated_s = r.t;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (sc.write_files) {
    std::ofstream f(fs::path(sc.output_dir) / "summary.json");
    f << summary_json(result).dump(2) << "\n";
    if (!f.good()) return fail("writing summary.json failed");
    std::ofstream t(fs::path(sc.output_dir) / "transport.json");
    t << result.transport_stats.dump(2) << "\n";
    if (!t.good()) return fail("writing transport.json failed");
  }
  return true;
}

}  // namespace coop::experiment
