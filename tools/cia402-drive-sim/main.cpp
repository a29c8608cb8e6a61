// coop-cia402-drive-sim: 14 simulated CiA 402 drives on the model plant, served over a carrier, or the
// bus-load budget table, or a loopback latency measurement (master and drives in one process).
//
//   coop-cia402-drive-sim --bus-budget
//   coop-cia402-drive-sim --serve ethercat-udp [--port 34980] [--peer 34981] [--seconds S | --forever]
//   coop-cia402-drive-sim --serve can-udp [--port 35100] [--peer 35110] [--fd] [--seconds S | --forever]
//     (bus b = arm b+1: a UDP socket on 127.0.0.1:port+b connected to 127.0.0.1:peer+b, one SocketCAN wire
//     frame per datagram)
//   coop-cia402-drive-sim --serve can-vcan [--fd] (vcan0 = arm 1, vcan1 = arm 2) [--seconds S | --forever]
//   coop-cia402-drive-sim --latency can-fd|can-classic|ethercat-udp [--seconds 60]
//   CANopen drives straight from the factory (--serve can-udp|can-vcan): --factory (SDO server, the
//   vendor's PDO mappings, no mode, no heartbeat, rated torque half the joint's limit: the master has to
//   configure them, docs/fieldbus.md "Simulated drives"), --sdo-fail DRIVE:INDEX:SUB[:CODE] (a download to
//   that object of that drive is aborted with CODE, default 0x06090030; INDEX, SUB, CODE decimal or 0x hex)
//   fault injection for --serve: --fault-drive I --fault-cycle C, --lost FROM:COUNT, --wrong-wkc FROM:COUNT,
//   --late FROM:COUNT
//   a scripted session for --serve (coop/tools/scripted_session.hpp, docs/deployment-config.md "Scripted
//   sessions"): --scenario FILE --session STEPS --control-socket PATH [--session-report FILE]: the person of the
//   coop-sim scenario FILE (plant "model") guides the plate, an operator drives coop-run through its control
//   socket; the program ends when the session has ended (exit 3 when a step failed)
// Options are parsed strictly (coop/tools/cli.hpp): an unknown option or a malformed value exits with 2.
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "coop/hal/can/posix/socket_carriers.hpp"
#include "coop/hal/cia402/posix/monotonic_clock.hpp"
#include "coop/hal/ethercat/posix/socket_carriers.hpp"
#include "coop/hal/sim/model_plant.hpp"
#include "coop/platform/posix/periodic_clock.hpp"
#include "coop/tools/cia402_drive_sim.hpp"
#include "coop/tools/cli.hpp"
#ifdef COOP_DRIVE_SIM_SESSION
#include "coop/tools/scripted_session.hpp"
#endif

using namespace coop;
using namespace coop::hal;
namespace cli = coop::tools::cli;

namespace {

/// SIGTERM / SIGINT: the serving loops end as at --seconds, so the run's report (frames served, the largest gap
/// between two frames) is printed and the output flushed; the end-to-end tests read it.
volatile std::sig_atomic_t g_terminate = 0;
void on_terminate(int) { g_terminate = 1; }

int bus_budget() {
  std::printf("bus time of one 1 kHz cycle per bus (SYNC + per drive RPDO and TPDO(s)), worst-case stuffing\n");
  std::printf("%-34s %7s %12s %8s  %s\n", "configuration", "drives", "cycle [us]", "load", "fits 1 kHz");
  struct Row { const char* name; bool fd; double nominal, data; };
  const Row rows[] = {{"classic CAN 1 Mbit/s", false, 1e6, 1e6},
                      {"CAN FD 500 kbit/s / 2 Mbit/s", true, 500e3, 2e6},
                      {"CAN FD 1 Mbit/s / 2 Mbit/s", true, 1e6, 2e6},
                      {"CAN FD 1 Mbit/s / 4 Mbit/s", true, 1e6, 4e6},
                      {"CAN FD 1 Mbit/s / 5 Mbit/s", true, 1e6, 5e6},
                      {"CAN FD 1 Mbit/s / 8 Mbit/s", true, 1e6, 8e6}};
  for (const Row& r : rows) {
    for (std::size_t n : {1u, 2u, 3u, 7u}) {
      const double t = can::cycle_bus_time_s(r.fd, n, r.nominal, r.data);
      std::printf("%-34s %7zu %12.1f %7.0f%%  %s\n", r.name, n, t * 1e6, t * 1e5, t <= 1e-3 ? "yes" : "no");
    }
  }
  return 0;
}

struct Percentiles {
  double median_us, p99_us, max_us;
  std::size_t n;
};

Percentiles percentiles(std::vector<double>& v) {
  std::sort(v.begin(), v.end());
  if (v.empty()) return {0, 0, 0, 0};
  return {v[v.size() / 2], v[std::min(v.size() - 1, std::size_t(double(v.size()) * 0.99))], v.back(), v.size()};
}

int latency(const char* transport, double seconds) {
  static sim::ModelPlant plant;
  (void)plant.configure(sim::default_scene());
  const BimanualModel m = make_default_bimanual_model();
  Vec14 q;
  q << m.q_home[0], m.q_home[1];
  (void)plant.reset(q);
  cia402::Cia402PortConfig pc = cia402::lwr4_config();
  // Measure, don't supervise: cycles whose inputs miss the deadline are counted, not turned into a safe state.
  pc.max_missed_inputs = 1u << 30;
  pc.max_missed_commands = 1u << 30;
  tools::FaultPlan faults;
  tools::SimDrives drives(plant, pc.scaling, faults);
  cia402::PosixMonotonicClock clock;
  const bool is_can = std::strncmp(transport, "can", 3) == 0;
  const bool fd = std::strcmp(transport, "can-fd") == 0;
  int fds[4] = {-1, -1, -1, -1};
  can::DatagramCanCarrier *mb[2] = {}, *db[2] = {};
  ethercat::DatagramEthercatCarrier *me = nullptr, *de = nullptr;
  cia402::ProcessDataLink* link = nullptr;
  can::CanopenLink* can_link = nullptr;
  ethercat::EthercatLink* ecat_link = nullptr;
  tools::CanDriveSim* can_sim = nullptr;
  tools::EthercatDriveSim* ecat_sim = nullptr;
  if (is_can) {
    for (int b = 0; b < 2; ++b) {
      if (!ok(can::make_socketpair(fds[2 * b], fds[2 * b + 1]))) return 1;
      mb[b] = new can::DatagramCanCarrier(fds[2 * b]);
      db[b] = new can::DatagramCanCarrier(fds[2 * b + 1]);
    }
    can::CanopenLinkConfig lc;
    lc.fd = fd;
    lc.clock = &clock;
    lc.receive_timeout_ns = 900'000;
    can::CanCarrier* mbc[2] = {mb[0], mb[1]};
    can::CanCarrier* dbc[2] = {db[0], db[1]};
    can_link = new can::CanopenLink(mbc, lc);
    tools::CanSimConfig sc;
    sc.fd = fd;
    can_sim = new tools::CanDriveSim(drives, dbc, sc);
    can_sim->power_on();
    link = can_link;
  } else if (std::strcmp(transport, "ethercat-udp") == 0) {
    if (!ok(ethercat::open_udp(ethercat::kUdpPort, 34981, fds[1])) || !ok(ethercat::open_udp(34981, ethercat::kUdpPort, fds[0])))
      return 1;
    me = new ethercat::DatagramEthercatCarrier(fds[0]);
    de = new ethercat::DatagramEthercatCarrier(fds[1]);
    ethercat::EthercatLinkConfig lc;
    lc.clock = &clock;
    lc.max_bad_cycles = 1u << 30;
    ecat_link = new ethercat::EthercatLink(*me, lc);
    ecat_sim = new tools::EthercatDriveSim(drives, *de);
    drives.power_on();
    link = ecat_link;
  } else {
    std::fprintf(stderr, "unknown transport %s\n", transport);
    return 2;
  }
  std::atomic<bool> stop{false};
  std::thread server([&] {
    for (long k = 0; k < 100'000'000 && !stop; ++k) {
      const Status s = can_sim ? can_sim->poll(2'000'000) : ecat_sim->poll(2'000'000);
      if (s == Status::kWrongState) break;
    }
  });
  (void)posix::enter_real_time({});
  posix::PeriodicClock pacer;
  (void)pacer.start(1'000'000);
  cia402::Cia402RobotPort port(*link, pc);
  if (!ok(port.start())) return 1;
  std::vector<double> rtt;
  const std::size_t cycles = std::size_t(seconds * 1000.0);
  rtt.reserve(cycles);
  RobotState s;
  std::size_t bad = 0;
  for (std::size_t k = 0; k < cycles; ++k) {
    pacer.wait_next_cycle();
    const std::int64_t t0 = clock.now_ns();
    (void)port.read(s);  // SYNC / frame out, all inputs back
    const std::int64_t t1 = clock.now_ns();
    if (port.phase() == cia402::PortPhase::kOperational) rtt.push_back(double(t1 - t0) * 1e-3);
    if (!s.commanding()) ++bad;
    RobotCommand c;  // zero torque beyond gravity: the plant moves, the exchange is what is measured
    (void)port.write(c);
  }
  stop = true;
  server.join();
  const Percentiles p = percentiles(rtt);
  std::printf("latency %s: %zu cycles at 1 kHz, round trip (read: request out, all inputs back) median %.1f us, "
              "p99 %.1f us, max %.1f us; cycles without all inputs in time %zu; late pacer cycles %llu; phase %s (%s)\n",
              transport, p.n, p.median_us, p.p99_us, p.max_us, bad, (unsigned long long)pacer.stats().late_cycles,
              cia402::to_string(port.phase()), cia402::to_string(port.safe_reason()));
  return 0;
}

/// A UDP socket whose pending error is "connection refused": frames (the boot-up heartbeats) went out
/// before the master's socket was up. Reading the error clears it; the drives go on serving.
bool peer_absent(int fd) {
  int err = 0;
  socklen_t len = sizeof err;
  return ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err == ECONNREFUSED;
}

/// One unsigned number, decimal or 0x hex, within [0, max].
bool parse_number(const std::string& t, std::uint64_t max, std::uint64_t& out) {
  const bool hex = t.size() > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X');
  const std::string digits = hex ? t.substr(2) : t;
  if (digits.empty() || digits.size() > 16) return false;
  std::uint64_t v = 0;
  for (const char c : digits) {
    int d = -1;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (hex && c >= 'a' && c <= 'f') d = c - 'a' + 10;
    else if (hex && c >= 'A' && c <= 'F') d = c - 'A' + 10;
    if (d < 0 || std::uint64_t(d) > max) return false;
    const std::uint64_t base = hex ? 16 : 10;
    if (v > (max - std::uint64_t(d)) / base) return false;  // v * base + d > max
    v = v * base + std::uint64_t(d);
  }
  out = v;
  return true;
}

/// --sdo-fail DRIVE:INDEX:SUB[:CODE]
bool parse_sdo_fail(const char* text, tools::FaultPlan& faults) {
  std::string parts[4];
  std::size_t n = 0;
  for (const char* p = text; ; ++p) {
    if (*p == ':' || *p == '\0') {
      if (++n > 4) return false;
      if (*p == '\0') break;
    } else {
      parts[n] += *p;
    }
  }
  if (n < 3) return false;
  std::uint64_t drive = 0, index = 0, sub = 0, code = faults.sdo_fail_code;
  if (!parse_number(parts[0], cia402::kDrives - 1, drive) || !parse_number(parts[1], 0xFFFF, index) ||
      !parse_number(parts[2], 0xFF, sub) || (n == 4 && !parse_number(parts[3], 0xFFFFFFFFu, code)))
    return false;
  faults.sdo_fail_drive = std::size_t(drive);
  faults.sdo_fail_index = std::uint16_t(index);
  faults.sdo_fail_subindex = std::uint8_t(sub);
  faults.sdo_fail_code = std::uint32_t(code);
  return true;
}

int serve(int argc, char** argv, const char* what) {
  tools::FaultPlan faults;
  double seconds = 0;
  const bool can_udp = !std::strcmp(what, "can-udp");
  std::uint16_t port = can_udp ? 35100 : ethercat::kUdpPort, peer = can_udp ? 35110 : 34981;
  bool fd = false;
  bool factory = false;
  const char* scenario_path = nullptr;
  const char* session_text = nullptr;
  const char* socket_path = nullptr;
  const char* report_path = nullptr;
  cli::Args args("coop-cia402-drive-sim", argc, argv, 3);
  while (args.more()) {
    const std::string a = args.option();
    bool good = true;
    std::uint64_t from = 0, count = 0;
    if (a == "--seconds") good = args.real_value(seconds, 1e-3, 1e7);
    else if (a == "--forever") seconds = 0;
    else if (a == "--port") good = args.unsigned_value(port, 1, 65535);
    else if (a == "--peer") good = args.unsigned_value(peer, 1, 65535);
    else if (a == "--fd") fd = true;
    else if (a == "--factory") factory = true;
    else if (a == "--sdo-fail") {
      const char* t = nullptr;
      good = args.text_value(t);
      if (good && !parse_sdo_fail(t, faults)) {
        std::fprintf(stderr, "coop-cia402-drive-sim: --sdo-fail: '%s' is not DRIVE:INDEX:SUB[:CODE] (drive 0..13; "
                     "index, sub-index, code decimal or 0x hex)\n", t);
        return 2;
      }
    }
    else if (a == "--fault-drive") good = args.unsigned_value(faults.drive_fault_drive, 0, cia402::kDrives - 1);
    else if (a == "--fault-cycle") good = args.unsigned_value(faults.drive_fault_cycle, 0, INT64_MAX);
    else if (a == "--lost" || a == "--wrong-wkc" || a == "--late") {
      good = args.count_and_count(from, 0, INT64_MAX, count, 1, UINT32_MAX);
      std::int64_t& f = a == "--lost" ? faults.lost_from : a == "--late" ? faults.late_from : faults.wrong_wkc_from;
      std::uint32_t& c = a == "--lost" ? faults.lost_count : a == "--late" ? faults.late_count : faults.wrong_wkc_count;
      f = std::int64_t(from);
      c = std::uint32_t(count);
    } else if (a == "--scenario") good = args.text_value(scenario_path);
    else if (a == "--session") good = args.text_value(session_text);
    else if (a == "--control-socket") good = args.text_value(socket_path);
    else if (a == "--session-report") good = args.text_value(report_path);
    else return args.unknown();
    if (!good) return args.fail();
  }
  sim::SceneParams scene = sim::default_scene();
  if ((scenario_path != nullptr) != (session_text != nullptr) || (session_text != nullptr) != (socket_path != nullptr)) {
    std::fprintf(stderr, "coop-cia402-drive-sim: --scenario, --session and --control-socket go together\n");
    return 2;
  }
#ifdef COOP_DRIVE_SIM_SESSION
  tools::session::SimulatorSession scripted;
  if (scenario_path != nullptr) {
    std::string why;
    if (!scripted.load(scenario_path, session_text, socket_path, report_path, why)) {
      std::fprintf(stderr, "coop-cia402-drive-sim: %s\n", why.c_str());
      return 2;
    }
    if (scripted.scenario().plant != "model") {
      std::fprintf(stderr, "coop-cia402-drive-sim: the drives move the model plant: the scenario's plant must be \"model\"\n");
      return 2;
    }
    scene = experiment::scene_params(scripted.scenario());
  }
  auto session_over = [&] { return scripted.finished(); };
#else
  if (scenario_path != nullptr) {
    std::fprintf(stderr, "coop-cia402-drive-sim: this build has no scripted sessions (coop-sim's library is missing)\n");
    return 2;
  }
  auto session_over = [] { return false; };
#endif
  static sim::ModelPlant plant;
  (void)plant.configure(scene);
  const BimanualModel m = make_default_bimanual_model();
  Vec14 q;
  q << m.q_home[0], m.q_home[1];
  (void)plant.reset(q);
  if ((factory || faults.sdo_fail_drive < cia402::kDrives) && std::strncmp(what, "can-", 4) != 0) {
    std::fprintf(stderr, "coop-cia402-drive-sim: --factory and --sdo-fail are for the CANopen drives (can-udp, can-vcan)\n");
    return 2;
  }
  if (faults.sdo_fail_drive < cia402::kDrives && !factory) {
    std::fprintf(stderr, "coop-cia402-drive-sim: --sdo-fail needs --factory (only factory drives have an SDO server)\n");
    return 2;
  }
  cia402::Cia402PortConfig pc = cia402::lwr4_config();
  // factory drives: rated torque half the joint's limit (0x6076), the master has to read it
  if (factory)
    for (std::size_t i = 0; i < cia402::kDrives; ++i) pc.scaling[i] = tools::factory_scaling(i);
  tools::SimDrives drives(plant, pc.scaling, faults);
#ifdef COOP_DRIVE_SIM_SESSION
  if (scenario_path != nullptr) {
    if (!ok(scripted.start(scene))) return 1;
    drives.set_step_hook(&tools::session::SimulatorSession::hook, scripted.user());
  }
  // the session's end: the report, exit 3 when a step failed
  auto finish = [&](int rc) {
    const int session_rc = scripted.finish("coop-cia402-drive-sim");
    return rc != 0 ? rc : session_rc;
  };
#else
  auto finish = [](int rc) { return rc; };
#endif
  // The drives are real-time devices: the serving thread asks for SCHED_FIFO and locked memory (after the
  // session's operator thread has started: that one is no real-time thread)
  if (!posix::enter_real_time({}).sched_fifo)
    std::printf("coop-cia402-drive-sim: no SCHED_FIFO (not permitted): the drives' answers may be late\n");
  const std::int64_t end = seconds > 0 ? tools::monotonic_ns() + std::int64_t(seconds * 1e9) : INT64_MAX;
  std::signal(SIGTERM, on_terminate);
  std::signal(SIGINT, on_terminate);
  // Serve until the end or the session's end. The master sends a frame every cycle: a longer gap between two
  // frames served in the cyclic exchange means that one of the two processes did not run in time (printed at
  // the end; the end-to-end tests read it). A carrier error ends the run with 1 unless carrier_error_ok() says it is harmless.
  // A gap counts when it began with a drive out of switch on disabled: the master has started the drives. The
  // pause between one master's quit (quick stop, disable voltage) and the next master's start is no stall.
  auto master_started_drives = [&] {
    for (std::size_t i = 0; i < cia402::kDrives; ++i)
      if (drives.device(i).state() != cia402::DriveState::kSwitchOnDisabled) return true;
    return false;
  };
  auto serve_frames = [&](auto& sim, auto carrier_error_ok) {
    std::uint64_t frames = 0;
    std::int64_t last_frame_ns = 0, max_gap_ns = 0;
    bool counting = false;
    int rc = 0;
    while (tools::monotonic_ns() < end && !session_over() && !g_terminate) {
      if (sim.poll(10'000'000) == Status::kWrongState && !carrier_error_ok()) {
        rc = 1;
        break;
      }
      // gaps count once the cyclic exchange has begun (CAN factory drives: after the start-up's SDO transfers)
      if (sim.frames_in() != frames) {
        frames = sim.frames_in();
        if (drives.cycles() > 0) {
          const std::int64_t now = tools::monotonic_ns();
          if (counting && now - last_frame_ns > max_gap_ns) max_gap_ns = now - last_frame_ns;
          last_frame_ns = now;
          counting = master_started_drives();
        }
      }
    }
    std::printf("coop-cia402-drive-sim: %llu frames served, %llu plant steps, largest gap between two %.3f ms\n",
                static_cast<unsigned long long>(frames), static_cast<unsigned long long>(drives.plant_steps()),
                double(max_gap_ns) * 1e-6);
    return finish(rc);
  };
  if (!std::strcmp(what, "ethercat-udp")) {
    int f = -1;
    if (!ok(ethercat::open_udp(port, peer, f))) { std::fprintf(stderr, "cannot bind 127.0.0.1:%u\n", port); return 1; }
    ethercat::DatagramEthercatCarrier carrier(f);
    tools::EthercatDriveSim sim(drives, carrier);
    drives.power_on();
    std::printf("serving 14 drives, EtherCAT-style over UDP 127.0.0.1:%u -> :%u\n", port, peer);
    return serve_frames(sim, [] { return false; });
  }
  if (!std::strcmp(what, "can-vcan")) {
    can::SocketCanCarrier b0, b1;
    if (b0.open("vcan0", fd) != Status::kOk || b1.open("vcan1", fd) != Status::kOk) {
      std::fprintf(stderr, "vcan0/vcan1 not available (modprobe vcan; ip link add vcan0 type vcan ...)\n");
      return 1;
    }
    can::CanCarrier* buses[2] = {&b0, &b1};
    tools::CanSimConfig sc;
    sc.fd = fd;
    sc.factory = factory;
    tools::CanDriveSim sim(drives, buses, sc);
    sim.power_on();
    while (tools::monotonic_ns() < end && !session_over() && !g_terminate)
      if (sim.poll(10'000'000) == Status::kWrongState) return finish(1);
    return finish(0);
  }
  if (can_udp) {
    if (port > 65534 || peer > 65534) {
      std::fprintf(stderr, "coop-cia402-drive-sim: --port and --peer: bus 2 uses port + 1, at most 65535\n");
      return 2;
    }
    int f0 = -1, f1 = -1;
    if (!ok(can::open_udp_loopback(port, peer, f0)) || !ok(can::open_udp_loopback(std::uint16_t(port + 1), std::uint16_t(peer + 1), f1))) {
      std::fprintf(stderr, "cannot bind 127.0.0.1:%u and :%u\n", port, port + 1);
      return 1;
    }
    can::DatagramCanCarrier b0(f0), b1(f1);
    can::CanCarrier* buses[2] = {&b0, &b1};
    tools::CanSimConfig sc;
    sc.fd = fd;
    sc.factory = factory;
    tools::CanDriveSim sim(drives, buses, sc);
    sim.power_on();
    std::printf("serving 14 drives (%s%s), CANopen over UDP 127.0.0.1:%u,%u -> :%u,%u\n", fd ? "CAN FD" : "classic CAN",
                factory ? ", factory defaults" : "", port, port + 1, peer, peer + 1);
    // a peer that is not up (yet) or has gone is no error of the drives
    return serve_frames(sim, [&] { return peer_absent(f0) || peer_absent(f1); });
  }
  std::fprintf(stderr, "unknown --serve %s\n", what);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && !std::strcmp(argv[1], "--bus-budget")) return bus_budget();
  if (argc >= 3 && !std::strcmp(argv[1], "--latency")) {
    double seconds = 60;
    cli::Args args("coop-cia402-drive-sim", argc, argv, 3);
    while (args.more()) {
      const std::string a = args.option();
      if (a != "--seconds") return args.unknown();
      if (!args.real_value(seconds, 1e-3, 1e7)) return args.fail();
    }
    return latency(argv[2], seconds);
  }
  if (argc >= 3 && !std::strcmp(argv[1], "--serve")) return serve(argc, argv, argv[2]);
  std::fprintf(stderr,
               "usage: coop-cia402-drive-sim --bus-budget | --latency can-fd|can-classic|ethercat-udp [--seconds S]\n"
               "       | --serve ethercat-udp|can-udp|can-vcan [--port N] [--peer N] [--fd] [--seconds S | --forever]\n"
               "         [--factory] [--sdo-fail DRIVE:INDEX:SUB[:CODE]] (CANopen)\n"
               "         [--fault-drive I] [--fault-cycle C] [--lost FROM:COUNT] [--wrong-wkc FROM:COUNT] [--late FROM:COUNT]\n"
               "         [--scenario FILE --session STEPS --control-socket PATH [--session-report FILE]]\n");
  return 2;
}
