// coop-run: the controller on the real robots (docs/deployment-config.md).
//
//   coop-run --config FILE [--skill FILE] [--control-socket PATH] [--allow-non-rt] [--seconds S] [--quiet]
//
// The configuration is validated whole first; then the skill file (when given) is loaded and checked, the
// robot port opened, and the 1 kHz loop started on its real-time thread (hal::posix::RealTimeLoop): the start
// is refused when the system does not grant the real-time setup, unless --allow-non-rt. Operator commands, one
// per line, come from the terminal (standard input) and from the optional control socket; each gets one answer
// line. The main thread is the console and the log writer: it drains the loop's records into ticks.csv and
// prints a status line once a second. Transports: FRI (both arms over UDP), CiA 402 drives over SocketCAN or
// over the EtherCAT-style link (UDP on the loopback to the drive simulator; no EtherCAT master, docs/fieldbus.md).
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <deque>
#include <iostream>

#include <poll.h>
#include <unistd.h>

#include "coop/controller/controller.hpp"
#include "coop/hal/can/canopen.hpp"
#include "coop/hal/can/drive_setup.hpp"
#include "coop/hal/can/posix/socket_carriers.hpp"
#include "coop/hal/cia402/cia402_port.hpp"
#include "coop/hal/cia402/posix/monotonic_clock.hpp"
#include "coop/hal/ethercat/ethercat.hpp"
#include "coop/hal/ethercat/posix/socket_carriers.hpp"
#include "coop/hal/fri/fri_robot_port.hpp"
#include "coop/hal/fri/posix/fri_udp_transport.hpp"
#include "coop/hal/posix/real_time_loop.hpp"
#include "coop/hal/posix/skill_file.hpp"
#include "coop/math/quaternion.hpp"
#include "coop/model/bimanual_model.hpp"
#include "coop/platform/posix/control_socket.hpp"
#include "coop/tools/cli.hpp"
#include "coop/tools/run_log.hpp"
#include "drive_description.hpp"
#include "run_config.hpp"

using namespace coop;
namespace cli = coop::tools::cli;
namespace fs = std::filesystem;
using coop::hal::posix::LoopAnswer;
using coop::hal::posix::LoopCommand;
using coop::hal::posix::RealTimeLoop;
using coop::hal::posix::TickRecord;
using coop::hal::ArmStatus;

namespace {

std::atomic<bool> g_quit{false};
void on_signal(int) { g_quit.store(true); }

const char* const kHelp =
    "commands: demonstrate, stop, repeat, return, abort, clear, save, status, help, quit";

Pose pose_from(const Vec3& p, const Vec3& rpy) {
  Pose pose;
  pose.p = p;
  pose.R = (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
            Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
               .toRotationMatrix();
  return pose;
}

/// Lines typed in the terminal, read by a thread of their own (a blocking read never holds the console).
class StdinLines {
 public:
  void start() {
    thread_ = std::thread([this] {
      std::string line;
      while (std::getline(std::cin, line)) {
        std::lock_guard<std::mutex> lock(mutex_);
        lines_.push_back(line);
      }
    });
    thread_.detach();  // ends with the process (a blocking read cannot be interrupted portably)
  }
  bool next(std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (lines_.empty()) return false;
    line = lines_.front();
    lines_.pop_front();
    return true;
  }

 private:
  std::thread thread_;
  std::mutex mutex_;
  std::deque<std::string> lines_;
};

struct Program {
  coop::tools::run::RunConfig config;
  std::string skill_path;
  std::unique_ptr<Controller> controller = std::make_unique<Controller>();
  RealTimeLoop* loop = nullptr;
  TickRecord last{};
  bool has_last = false;
  std::ofstream ticks;
  coop::tools::PhaseLog phases;  ///< demonstration.csv, repetition_NN.csv, summary.json: what tools/plot reads
  bool phases_open = false;
  std::int64_t t0_ns = -1;       ///< the first record's time: the phase files' t_s starts there
  std::uint32_t saved_repetition = 0;

  /// Post a command and wait (up to timeout_ms) for its answer.
  bool run_command(LoopCommand c, LoopAnswer& a, int timeout_ms = 2000) {
    if (!loop->post(c)) return false;
    for (int i = 0; i < timeout_ms; ++i) {
      drain_records();
      if (loop->answer(a)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }

  std::string save_skill() {
    if (skill_path.empty()) return "error save: no skill_file in the configuration and no --skill";
    LoopAnswer a;
    if (!run_command(LoopCommand::kSnapshotSkill, a)) return "error save: the loop did not answer";
    if (!ok(a.status)) return "error save: no skill yet";
    const hal::posix::SkillFileOutcome o = hal::posix::save_skill_file(skill_path.c_str(), loop->skill_snapshot());
    if (!o.file.ok()) return std::string("error save: ") + o.file.step + ": " + std::strerror(o.file.error);
    if (!ok(o.skill)) return std::string("error save: the skill store refused it: ") + to_string(o.skill);
    saved_repetition = loop->skill_snapshot().repetitions;
    return "ok save " + skill_path + " (" + std::to_string(saved_repetition) + " repetitions learned)";
  }

  bool quiet = false;

  std::string status_line() const {
    if (!has_last) return "ok status: no cycle yet";
    char b[384];
    std::snprintf(b, sizeof b,
                  "ok status: %s, repetition %u, x %.3f, nu %.2f, k_n/k_b/k_t %.0f/%.0f/%.0f N/m, arms %s/%s, cycle %llu",
                  to_string(last.state), last.repetition, last.x, last.nu, last.k_path[0], last.k_path[1],
                  last.k_path[2], hal::to_string(last.arm[0]), hal::to_string(last.arm[1]),
                  static_cast<unsigned long long>(last.cycle));
    std::string line = b;
    if (last.state == ControllerState::kFaulted) line += std::string(", fault: ") + to_string(last.last_error);
    return line;
  }

  /// A link dropout shorter than this many cycles (one lost datagram or frame) is not an event: the status
  /// line and run.json count them.
  static constexpr std::uint64_t kDropoutEventCycles = 10;
  std::uint64_t offline_since[2] = {0, 0};
  bool offline_reported[2] = {false, false};

  /// A change of the controller's state or of an arm's link, printed as it happens, with the reason.
  void report_change(const TickRecord& r) {
    if (quiet || !has_last) return;
    if (r.state != last.state) {
      std::printf("event: cycle %llu: %s -> %s", static_cast<unsigned long long>(r.cycle), to_string(last.state),
                  to_string(r.state));
      if (r.last_error != last.last_error || r.state == ControllerState::kFaulted)
        std::printf(" (%s)", to_string(r.last_error));
      std::printf("\n");
    }
    for (std::size_t a = 0; a < 2; ++a) {
      const auto cycle = static_cast<unsigned long long>(r.cycle);
      if (r.arm[a] == ArmStatus::kOffline) {
        if (last.arm[a] != ArmStatus::kOffline) {
          offline_since[a] = r.cycle;
          offline_reported[a] = false;
        } else if (!offline_reported[a] && r.cycle - offline_since[a] >= kDropoutEventCycles) {
          std::printf("event: cycle %llu: arm %zu offline since cycle %llu\n", cycle, a + 1,
                      static_cast<unsigned long long>(offline_since[a]));
          offline_reported[a] = true;
        }
        continue;
      }
      if (r.arm[a] == last.arm[a]) continue;
      if (last.arm[a] == ArmStatus::kOffline) {
        if (!offline_reported[a] && r.arm[a] == arm_before_offline[a]) continue;  // a short dropout
        std::printf("event: cycle %llu: arm %zu offline -> %s\n", cycle, a + 1, hal::to_string(r.arm[a]));
        continue;
      }
      std::printf("event: cycle %llu: arm %zu %s -> %s\n", cycle, a + 1, hal::to_string(last.arm[a]),
                  hal::to_string(r.arm[a]));
    }
    for (std::size_t a = 0; a < 2; ++a)
      if (r.arm[a] != ArmStatus::kOffline) arm_before_offline[a] = r.arm[a];
  }
  ArmStatus arm_before_offline[2] = {ArmStatus::kOffline, ArmStatus::kOffline};

  /// One operator line to its answer.
  std::string handle(const std::string& line, bool& quit) {
    struct Entry {
      const char* word;
      LoopCommand command;
    };
    static const Entry kCommands[] = {{"demonstrate", LoopCommand::kStartDemonstration},
                                      {"stop", LoopCommand::kStopDemonstration},
                                      {"repeat", LoopCommand::kStartRepetition},
                                      {"return", LoopCommand::kStartReturn},
                                      {"abort", LoopCommand::kAbort},
                                      {"clear", LoopCommand::kClearFault}};
    if (line == "quit") {
      quit = true;
      return "ok quit";
    }
    if (line == "help" || line.empty()) return std::string("ok ") + kHelp;
    if (line == "status") return status_line();
    if (line == "save") return save_skill();
    for (const Entry& e : kCommands) {
      if (line != e.word) continue;
      LoopAnswer a;
      if (!run_command(e.command, a)) return std::string("error ") + e.word + ": the loop did not answer";
      if (ok(a.status)) return std::string("ok ") + e.word;
      return std::string("error ") + e.word + ": " + to_string(a.status) + " (state " + to_string(a.state_before) +
             ", arms " + to_string(a.arm[0]) + "/" + to_string(a.arm[1]) + ")";
    }
    return "error: unknown command '" + line + "' (" + kHelp + ")";
  }

  void drain_records() {
    TickRecord r;
    while (loop->record(r)) {
      if (ticks.is_open()) {
        char b[512];
        std::snprintf(b, sizeof b,
                      "%llu,%.6f,%s,%u,%.6f,%.4f,%.5f,%.2f,%.2f,%.2f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.1f,%.1f,%s,%s,%s\n",
                      static_cast<unsigned long long>(r.cycle), double(r.t_ns) * 1e-9, to_string(r.state),
                      r.repetition, r.x, r.nu, r.v_a, r.k_path[0], r.k_path[1], r.k_path[2], r.p_desired[0],
                      r.p_desired[1], r.p_desired[2], r.p_measured[0], r.p_measured[1], r.p_measured[2],
                      double(r.work_ns) * 1e-3, double(r.lateness_ns) * 1e-3, hal::to_string(r.arm[0]),
                      hal::to_string(r.arm[1]), to_string(r.last_error));
        ticks << b;
      }
      if (phases_open) {
        if (t0_ns < 0) t0_ns = r.t_ns;
        coop::tools::PhaseRow row;  // the person's force, the hole, the intention: unknown on the robot
        row.t_s = double(r.t_ns - t0_ns) * 1e-9;
        row.state = to_string(r.state);
        row.x = r.x;
        row.nu = r.nu;
        for (int i = 0; i < 3; ++i) {
          row.p_desired[i] = r.p_desired[i];
          row.p_measured[i] = r.p_measured[i];
          row.k_path[i] = r.k_path[i];
        }
        row.v_a = r.v_a;
        row.e_rp_m = r.e_rp_m;
        row.e_rq_deg = r.e_rq_rad * coop::tools::kDegreesPerRadian;
        phases.add(row, r.repetition);
      }
      report_change(r);
      last = r;
      has_last = true;
    }
  }
};

/// The robot port the configuration names, with everything it runs on (owned here, outliving the loop).
struct Robot {
  std::unique_ptr<hal::fri::FriUdpTransport> fri_transport;
  std::unique_ptr<hal::fri::FriRobotPort> fri;
  hal::cia402::PosixMonotonicClock clock;
  std::unique_ptr<hal::can::SocketCanCarrier> can_bus[2];
  std::unique_ptr<hal::can::DatagramCanCarrier> can_udp[2];
  hal::can::DriveDescription can_description;
  hal::can::DescriptionSummary can_summary;  ///< the layout the link runs (it points here)
  double setup_ms = -1;                      ///< the drives' start-up configuration's duration (-1: none)
  std::unique_ptr<hal::can::CanopenLink> can_link;
  std::unique_ptr<hal::ethercat::DatagramEthercatCarrier> ecat_udp;
  std::unique_ptr<hal::ethercat::EthercatLink> ecat_link;
  std::unique_ptr<hal::cia402::Cia402RobotPort> cia402;
  hal::RobotPort* port = nullptr;
  bool paced_by_port = false;  ///< FRI: the KRC's measurement paces the loop; CiA 402: the loop's own clock
};

/// The start-up configuration of factory drives (docs/fieldbus.md, "Drives from the factory"): the description
/// written by SDO into all 14 drives (PRE-OPERATIONAL), one step per millisecond, before the control loop
/// starts; then the port's scaling from the rated and maximum torque each drive reports, limited by the joint's
/// torque limit from the robot model. A refusal names the drive, the object and the abort text.
bool configure_drives(hal::can::CanCarrier* const* buses, const hal::can::CanopenLinkConfig& lc,
                      const hal::can::DriveDescription& d, hal::cia402::Cia402PortConfig& pc, bool quiet,
                      double& setup_ms, std::string& error) {
  const hal::can::DriveDescription* per_drive[hal::cia402::kDrives];
  for (auto& p : per_drive) p = &d;
  hal::can::DriveConfigurator setup(buses, lc, per_drive);
  const auto t0 = std::chrono::steady_clock::now();
  Status s = setup.start();
  if (!ok(s)) {
    error = std::string("the drive start-up could not begin: ") + to_string(s);
    return false;
  }
  auto next = t0;
  for (std::uint64_t k = 0; k < 600'000 && (s = setup.step()) == Status::kBusy; ++k) {
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  setup_ms = ms;
  if (setup.failed()) {
    char text[320];
    (void)hal::can::format_failure(setup.failure(), text, sizeof text);
    error = std::string("drive start-up stopped: ") + text;
    return false;
  }
  if (!ok(s)) {
    error = std::string("drive start-up: the CAN carrier failed: ") + to_string(s);
    return false;
  }
  for (std::size_t i = 0; i < hal::cia402::kDrives; ++i) {
    const hal::can::DriveIdentity& id = setup.identity(i);
    const double model_limit_Nm = pc.scaling[i].torque_limit_Nm;
    bool limited = false;
    if (!ok(hal::can::scaling_from_identity(d, id, pc.scaling[i], limited))) {
      error = "drive " + std::to_string(i) + ": rated torque " + std::to_string(id.rated_torque_mNm) +
              " mNm and maximum torque " + std::to_string(id.max_torque_permille) +
              " per mille give no usable scaling (the joint's limit must be at most 32.767 x rated)";
      return false;
    }
    if (limited)
      std::printf("coop-run: drive %zu: its maximum torque %.2f Nm (0x6072) is below the joint's limit %.2f Nm: "
                  "commands are clipped there\n", i, pc.scaling[i].torque_limit_Nm, model_limit_Nm);
  }
  if (!quiet)
    std::printf("coop-run: %zu drives configured by SDO from \"%s\" in %.0f ms (%llu transfers, %llu cycles)\n",
                hal::cia402::kDrives, d.name, ms, static_cast<unsigned long long>(setup.transfers()),
                static_cast<unsigned long long>(setup.cycles()));
  return true;
}

/// Open the configured transport: FRI (datagrams only from the configured KRCs), CiA 402 over SocketCAN
/// (PF_CAN raw sockets, or UDP on the loopback to the drive simulator) or over the EtherCAT-style link (UDP).
bool open_robot(const coop::tools::run::RunConfig& cfg, Robot& r, bool quiet, std::string& error) {
  if (cfg.transport == "fri") {
    hal::fri::FriUdpConfig udp;
    for (std::size_t a = 0; a < 2; ++a) {
      udp.arm[a].local_address = cfg.fri.arms[a].local_address.c_str();
      udp.arm[a].local_port = cfg.fri.arms[a].local_port;
      udp.arm[a].peer_address = cfg.fri.arms[a].krc_address.c_str();
      udp.arm[a].peer_port = cfg.fri.arms[a].krc_port;
    }
    r.fri_transport = std::make_unique<hal::fri::FriUdpTransport>();
    if (!ok(r.fri_transport->open(udp))) {
      error = "cannot open the FRI sockets (" + cfg.fri.arms[0].local_address + ":" +
              std::to_string(cfg.fri.arms[0].local_port) + ", " + cfg.fri.arms[1].local_address + ":" +
              std::to_string(cfg.fri.arms[1].local_port) + ")";
      return false;
    }
    hal::fri::FriPortConfig pc;
    pc.cycle_s = cfg.fri.cycle_time_s;
    r.fri = std::make_unique<hal::fri::FriRobotPort>(*r.fri_transport, pc);
    r.port = r.fri.get();
    r.paced_by_port = true;
    return true;
  }
  hal::cia402::ProcessDataLink* link = nullptr;
  hal::cia402::Cia402PortConfig port_config = hal::cia402::lwr4_config();
  if (cfg.transport == "cia402-can") {
    hal::can::CanCarrier* buses[2];
    for (std::size_t b = 0; b < 2; ++b) {
      if (cfg.can.carrier == "udp") {
        int fd = -1;
        const int local = cfg.can.udp_local_port + int(b), peer = cfg.can.udp_peer_port + int(b);
        if (!ok(hal::can::open_udp_loopback(std::uint16_t(local), std::uint16_t(peer), fd))) {
          error = "cannot bind UDP 127.0.0.1:" + std::to_string(local) + " for CAN bus " + std::to_string(b);
          return false;
        }
        r.can_udp[b] = std::make_unique<hal::can::DatagramCanCarrier>(fd);
        buses[b] = r.can_udp[b].get();
        continue;
      }
      r.can_bus[b] = std::make_unique<hal::can::SocketCanCarrier>();
      const Status s = r.can_bus[b]->open(cfg.can.interfaces[b].c_str(), cfg.can.fd);
      if (!ok(s)) {
        error = "cannot open CAN interface " + cfg.can.interfaces[b] + ": " +
                (s == Status::kNotReady ? std::string("no PF_CAN or no such interface (ip link show)")
                                        : std::string(std::strerror(r.can_bus[b]->last_errno())));
        return false;
      }
      buses[b] = r.can_bus[b].get();
    }
    hal::can::CanopenLinkConfig lc;
    lc.fd = cfg.can.fd;
    lc.first_node = std::uint8_t(cfg.can.first_node);
    lc.clock = &r.clock;
    if (!cfg.can.drive_description.empty()) {
      if (!coop::tools::run::load_drive_description(cfg.can.drive_description, cfg.can.fd, r.can_description, r.can_summary, error)) return false;
      if (!configure_drives(buses, lc, r.can_description, port_config, quiet, r.setup_ms, error)) return false;
      lc.layout = &r.can_summary.layout;
      // the drives' heartbeat, as the description sets it, supervised at three periods
      if (r.can_summary.heartbeat_ms > 0)
        lc.heartbeat_timeout_cycles = std::uint32_t(3.0 * r.can_summary.heartbeat_ms * 1e-3 / config::kControlPeriod_s + 0.5);
    }
    r.can_link = std::make_unique<hal::can::CanopenLink>(buses, lc);
    link = r.can_link.get();
  } else {
    // the EtherCAT-over-UDP payload to coop's drive simulator (the configuration refuses real Ethernet: the
    // link is no EtherCAT master, docs/fieldbus.md)
    int fd = -1;
    if (!ok(hal::ethercat::open_udp(std::uint16_t(cfg.ethercat.local_port), std::uint16_t(cfg.ethercat.peer_port), fd))) {
      error = "cannot bind UDP 127.0.0.1:" + std::to_string(cfg.ethercat.local_port);
      return false;
    }
    r.ecat_udp = std::make_unique<hal::ethercat::DatagramEthercatCarrier>(fd);
    hal::ethercat::EthercatCarrier* carrier = r.ecat_udp.get();
    hal::ethercat::EthercatLinkConfig lc;
    lc.clock = &r.clock;
    lc.master_mac = hal::ethercat::Mac{{0x02, 0x00, 0x00, 0x00, 0x00, 0x00}};  // locally administered
    r.ecat_link = std::make_unique<hal::ethercat::EthercatLink>(*carrier, lc);
    link = r.ecat_link.get();
  }
  r.cia402 = std::make_unique<hal::cia402::Cia402RobotPort>(*link, port_config);
  const Status s = r.cia402->start();
  if (!ok(s)) {
    error = std::string("the CiA 402 port did not start: ") + to_string(s);
    return false;
  }
  r.port = r.cia402.get();
  r.paced_by_port = false;
  return true;
}

/// The CiA 402 port's and its link's counters as the "cia402" object of run.json.
void write_cia402_counters(std::ostream& out, const Robot& r) {
  const hal::cia402::Cia402RobotPort& p = *r.cia402;
  out << "  \"cia402\": {\"cycles\": " << p.cycle() << ", \"phase\": \"" << hal::cia402::to_string(p.phase())
      << "\", \"safe_reason\": \"" << hal::cia402::to_string(p.safe_reason()) << "\", \"safe_cycle\": "
      << p.safe_cycle() << ", \"missed_commands\": " << p.missed_commands() << ", \"saturated_cycles\": "
      << p.saturated_cycles();
  if (r.ecat_link) {
    const hal::ethercat::EthercatStats& e = r.ecat_link->stats();
    out << ",\n    \"ethercat\": {\"cycles\": " << e.cycles << ", \"bad_cycles\": " << e.bad_cycles
        << ", \"lost_frames\": " << e.lost_frames << ", \"wkc_mismatches\": " << e.wkc_mismatches
        << ", \"late_frames\": " << e.late_frames << ", \"malformed_frames\": " << e.malformed_frames << "}";
  }
  if (r.can_link) {
    const hal::can::CanLinkStats& c = r.can_link->stats();
    out << ",\n    \"can\": {\"cycles\": " << c.cycles << ", \"missing_inputs\": " << c.missing_inputs
        << ", \"late_frames\": " << c.late_frames << ", \"malformed_frames\": " << c.malformed_frames
        << ", \"emcy\": " << c.emcy << ", \"heartbeat_faults\": " << c.heartbeat_faults
        << ", \"duplicate_frames\": " << c.duplicate_frames << ", \"sync_echo\": "
        << (hal::can::has_sync_echo(r.can_link->layout()) ? "true" : "false") << ", \"setup_ms\": " << r.setup_ms
        << "}";
  }
  out << "}\n";
}

/// The FRI port's counters (docs/fri.md) as the "fri" object of run.json.
void write_fri_counters(std::ostream& out, const hal::fri::FriRobotPort& port) {
  const hal::fri::FriPortCounters& p = port.port_counters();
  out << "  \"fri\": {\"cycles\": " << p.cycles << ", \"missed_writes\": " << p.missed_writes
      << ", \"rejected_writes\": " << p.rejected_writes << ", \"saturated_writes\": " << p.saturated_writes
      << ", \"safe_entries\": " << p.safe_entries << ",\n    \"arms\": [";
  for (std::size_t a = 0; a < 2; ++a) {
    const hal::fri::FriArmCounters& c = port.counters(a);
    out << (a ? ",\n             " : "") << "{\"received\": " << c.received << ", \"accepted\": " << c.accepted
        << ", \"invalid\": " << c.invalid << ", \"implausible\": " << c.implausible << ", \"lost\": " << c.lost
        << ", \"duplicate\": " << c.duplicate << ", \"reordered\": " << c.reordered << ", \"late\": " << c.late
        << ", \"resyncs\": " << c.resyncs << ", \"timeouts\": " << c.timeouts << ", \"low_quality\": "
        << c.low_quality << ", \"not_commanding\": " << c.not_commanding << ", \"krc_missed\": " << c.krc_missed
        << ", \"bad_cycles\": " << c.bad_cycles << ", \"max_consecutive_bad\": " << c.max_consecutive_bad
        << ", \"commands_sent\": " << c.commands_sent << ", \"send_errors\": " << c.send_errors << "}";
  }
  out << "]}\n";
}

}  // namespace

int main(int argc, char** argv) {
  Program prog;
  std::string config_path, socket_path;
  bool allow_non_rt = false, quiet = false;
  double seconds = 0;
  {
    cli::Args args("coop-run", argc, argv);
    while (args.more()) {
      const std::string o = args.option();
      const char* text = nullptr;
      bool good = true;
      if (o == "--config") good = args.text_value(text) && (config_path = text, true);
      else if (o == "--skill") good = args.text_value(text) && (prog.skill_path = text, true);
      else if (o == "--control-socket") good = args.text_value(text) && (socket_path = text, true);
      else if (o == "--allow-non-rt") allow_non_rt = true;
      else if (o == "--seconds") good = args.real_value(seconds, 0, 1e7);
      else if (o == "--quiet") quiet = prog.quiet = true;
      else if (o == "--help" || o == "-h") {
        std::printf("usage: coop-run --config FILE [--skill FILE] [--control-socket PATH] [--allow-non-rt] "
                    "[--seconds S] [--quiet]\n%s\n", kHelp);
        return 0;
      } else {
        return args.unknown();
      }
      if (!good) return args.fail();
    }
  }
  if (config_path.empty()) {
    std::fprintf(stderr, "coop-run: --config FILE is required (docs/deployment-config.md)\n");
    return 2;
  }
  std::string error;
  if (!coop::tools::run::load_config(config_path, prog.config, error)) {
    std::fprintf(stderr, "coop-run: %s\n", error.c_str());
    return 2;
  }
  coop::tools::run::RunConfig& cfg = prog.config;
  if (allow_non_rt) cfg.real_time.allow_non_rt = true;
  if (prog.skill_path.empty()) prog.skill_path = cfg.skill_file;
  if (cfg.save_skill_after_repetition && prog.skill_path.empty()) {
    std::fprintf(stderr, "coop-run: save_skill_after_repetition needs a skill file ('skill_file' or --skill)\n");
    return 2;
  }
  // the model (the default layout, with the configured grasp) and the controller
  BimanualModel model = make_default_bimanual_model();
  if (cfg.has_grasp) {
    RigidBodyInertia object;
    object.mass = cfg.grasp.mass_kg;
    object.com = cfg.grasp.com_m;
    object.inertia_com = cfg.grasp.inertia_kgm2.asDiagonal();
    if (!ok(set_carried_object(model, object, pose_from(cfg.grasp.object_in_tcp1_m, cfg.grasp.object_in_tcp1_rpy_rad),
                               pose_from(cfg.grasp.object_in_tcp2_m, cfg.grasp.object_in_tcp2_rpy_rad),
                               cfg.grasp.share_arm1))) {
      std::fprintf(stderr, "coop-run: the model refused the grasp\n");
      return 2;
    }
  }
  if (!ok(prog.controller->init(model, cfg.controller))) {
    std::fprintf(stderr, "coop-run: the controller refused its parameters\n");
    return 2;
  }
  if (!prog.skill_path.empty() && fs::exists(prog.skill_path)) {
    auto skill = std::make_unique<Skill>();
    const hal::posix::SkillFileOutcome o = hal::posix::load_skill_file(prog.skill_path.c_str(), *skill);
    if (!o.ok()) {
      std::fprintf(stderr, "coop-run: skill %s refused: %s\n", prog.skill_path.c_str(),
                   !o.file.ok() ? (std::string(o.file.step) + ": " + std::strerror(o.file.error)).c_str()
                                : to_string(o.skill));
      return 2;
    }
    const Status s = prog.controller->reset_to_skill(*skill);
    if (!ok(s)) {
      std::fprintf(stderr, "coop-run: skill %s refused by the controller: %s\n", prog.skill_path.c_str(), to_string(s));
      return 2;
    }
    prog.saved_repetition = skill->repetitions;
    if (!quiet) std::printf("skill %s loaded (%u repetitions learned)\n", prog.skill_path.c_str(), skill->repetitions);
  }

  // the robot port
  Robot robot;
  if (!open_robot(cfg, robot, quiet, error)) {
    std::fprintf(stderr, "coop-run: %s\n", error.c_str());
    return 1;
  }

  // logs
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  const fs::path run_dir = fs::path(cfg.log_dir) / (std::string("coop-run-") + stamp);
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) {
    std::fprintf(stderr, "coop-run: cannot create %s: %s\n", run_dir.c_str(), ec.message().c_str());
    return 1;
  }
  prog.ticks.open(run_dir / "ticks.csv");
  prog.phases_open = prog.phases.open(run_dir.string(), coop::tools::kPhaseCsvDecimation, "coop-run");
  prog.ticks << "cycle,t_s,state,repetition,x,nu,v_a,k_n,k_b,k_t,pd_x,pd_y,pd_z,pm_x,pm_y,pm_z,work_us,lateness_us,arm1,arm2,last_error\n";

  coop::posix::ControlSocket control;
  if (!socket_path.empty() && !control.open(socket_path, error)) {
    std::fprintf(stderr, "coop-run: control socket: %s\n", error.c_str());
    return 1;
  }

  // the loop: FRI: the KRC's measurements pace it (read() waits for them); CiA 402: its own clock
  hal::posix::LoopConfig loop_config;
  loop_config.real_time.fifo_priority = cfg.real_time.priority;
  loop_config.real_time.cpu = cfg.real_time.cpu;
  loop_config.real_time.lock_memory = cfg.real_time.lock_memory;
  loop_config.require_real_time = !cfg.real_time.allow_non_rt;
  loop_config.pace = !robot.paced_by_port;
  auto loop = std::make_unique<RealTimeLoop>(*robot.port, *prog.controller);
  prog.loop = loop.get();
  if (!loop->start(loop_config, error)) {
    std::fprintf(stderr, "coop-run: %s (--allow-non-rt runs without it)\n", error.c_str());
    return 1;
  }
  char rt_text[256];
  (void)coop::posix::describe(loop_config.real_time, loop->setup(), rt_text, sizeof rt_text);
  if (!quiet) std::printf("coop-run: real time: %s\n%s\n", rt_text, kHelp);
  std::fflush(stdout);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  StdinLines input;
  input.start();
  const auto t0 = std::chrono::steady_clock::now();
  auto next_status = t0 + std::chrono::seconds(1);
  bool quit = false;
  while (!quit && !g_quit.load()) {
    std::string line;
    while (!quit && input.next(line)) std::printf("%s\n", prog.handle(line, quit).c_str());
    coop::posix::ControlLine cl;
    while (!quit && !socket_path.empty() && control.poll(cl, 0)) control.answer(cl.client, prog.handle(cl.text, quit));
    prog.drain_records();
    if (cfg.save_skill_after_repetition && prog.has_last && prog.last.state == ControllerState::kReady &&
        prog.last.repetition > prog.saved_repetition + 1) {
      std::printf("%s\n", prog.save_skill().c_str());  // a repetition was learned since the last save
    }
    const auto t = std::chrono::steady_clock::now();
    if (!quiet && t >= next_status) {
      std::printf("%s\n", prog.status_line().c_str() + 3);
      next_status += std::chrono::seconds(1);
    }
    std::fflush(stdout);
    if (seconds > 0 && t - t0 >= std::chrono::duration<double>(seconds)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  // controlled stop: the controller holds where the plate is; FRI: the start request is cleared in the KRL data
  // and the loop keeps answering until both KRCs have called friStop (they hold the arms); CiA 402: quick stop,
  // then disable voltage; then the loop stops
  LoopAnswer a;
  const bool answered = prog.run_command(LoopCommand::kStopRobot, a, 3000);
  const bool confirmed = answered && ok(a.status);
  if (!quiet) {
    if (robot.fri) {
      std::printf(confirmed ? "coop-run: both KRCs left COMMAND (friStop)\n"
                            : "coop-run: the KRCs did not confirm friStop within 2 s: their own supervision stops them\n");
    } else {
      std::printf(confirmed ? "coop-run: the drives left operation enabled (quick stop, disable voltage)\n"
                            : "coop-run: the drives did not confirm the stop within 2 s\n");
    }
  }
  loop->stop();
  prog.drain_records();
  const hal::posix::LoopStats s = loop->stats();
  prog.ticks.close();
  const bool phases_written = prog.phases_open && prog.phases.finish();
  control.close();
  std::ofstream run_json(run_dir / "run.json");
  run_json << "{\n  \"transport\": \"" << cfg.transport << "\",\n  \"cycles\": " << s.cycles
           << ",\n  \"overruns\": " << s.overruns << ",\n  \"worst_work_us\": " << double(s.worst_work_ns) * 1e-3
           << ",\n  \"dropped_records\": " << s.dropped_records << ",\n  \"real_time\": \"" << rt_text << "\",\n";
  if (robot.fri) {  // read after the loop's thread has ended
    run_json << "  \"foreign_datagrams\": [" << robot.fri_transport->foreign_datagrams(0) << ", "
             << robot.fri_transport->foreign_datagrams(1) << "],\n";
    write_fri_counters(run_json, *robot.fri);
  } else {
    write_cia402_counters(run_json, robot);
  }
  run_json << "}\n";
  run_json.close();
  if (!phases_written) std::fprintf(stderr, "coop-run: the phase logs (summary.json) in %s could not be written\n", run_dir.c_str());
  if (!quiet) {
    std::printf("coop-run: %llu cycles, %llu overruns, worst cycle %.0f us; logs in %s\n",
                static_cast<unsigned long long>(s.cycles), static_cast<unsigned long long>(s.overruns),
                double(s.worst_work_ns) * 1e-3, run_dir.c_str());
  }
  std::fflush(stdout);
  std::_Exit(0);  // the terminal's reading thread may still block in read(): end without joining it
}
