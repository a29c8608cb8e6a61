// fri-robot-sim: the emulated KUKA controller of both LWR-4 arms on loopback (docs/fri.md).
//
//   fri-robot-sim [--remote 127.0.0.1] [--port1 49938] [--port2 49939] [--seconds 60] [--plant model|mujoco]
//                 [--auto-start] [--loss R] [--cmd-loss R] [--burst START:LEN] [--duplicate R]
//                 [--reorder R] [--delay R:CYCLES] [--corrupt R] [--truncate R] [--arms MASK] [--seed N]
//                 [--scenario FILE --session STEPS --control-socket PATH [--session-report FILE]]
//
// Sends each arm's measurement every 1 ms to the remote's port, applies the answers to the simulated
// plant, prints the per-arm state, quality and counters once a second and a summary at the end.
// With a session (coop/tools/scripted_session.hpp, docs/deployment-config.md "Scripted sessions") the person
// of coop-sim's scenario FILE (a coop-sim scenario JSON; its plant and scene unless --plant is given) guides the
// plate on this plant, and an operator runs STEPS through coop-run's control socket at PATH; the program ends
// when the session has ended (exit 3 when a step failed) and writes the session's report.
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <thread>

#include "coop/hal/sim/model_plant.hpp"
#include "coop/hal/sim/scene.hpp"
#ifdef COOP_FRI_SIM_MUJOCO
#include "coop/hal/sim/mujoco_plant.hpp"
#endif
#include "coop/tools/cli.hpp"
#ifdef COOP_FRI_SIM_SESSION
#include "coop/tools/scripted_session.hpp"
#endif
#include "krc_emulator.hpp"
#include "krc_udp.hpp"
#include "round_trips.hpp"

using namespace coop;
using namespace coop::fri_sim;
namespace cli = coop::tools::cli;
#ifdef COOP_FRI_SIM_SESSION
namespace session = coop::tools::session;
#endif

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

void usage() {
  std::fprintf(stderr,
               "usage: fri-robot-sim [--remote IP] [--port1 N] [--port2 N] [--seconds S] [--plant model|mujoco]\n"
               "                     [--auto-start] [--loss R] [--cmd-loss R] [--burst START:LEN] [--duplicate R]\n"
               "                     [--reorder R] [--delay R:CYCLES] [--corrupt R] [--truncate R] [--arms MASK]\n"
               "                     [--seed N] [--scenario FILE --session STEPS --control-socket PATH\n"
               "                     [--session-report FILE]]\n"
               "  R: a rate in [0, 1]; --seconds S > 0 (default 60); --arms 1, 2 or 3 (bit 0 = arm 1)\n"
               "  STEPS: demonstrate, repeat[:N], save, status, quit, separated by commas\n");
}

void print_arm(const KrcEmulator& krc, std::size_t a) {
  const KrcArmStats& s = krc.stats(a);
  std::printf("  arm %zu: %-8s quality %-12s sent %llu dropped %llu dup %llu reord %llu delayed %llu corrupt %llu "
              "trunc %llu | cmd recv %llu applied %llu missing %llu late %llu invalid %llu limits %llu jumps %llu "
              "max latency %.3f ms\n",
              a + 1, hal::fri::to_string(krc.state(a)), hal::fri::to_string(krc.quality(a)),
              (unsigned long long)s.msr_sent, (unsigned long long)s.msr_dropped,
              (unsigned long long)s.msr_duplicated, (unsigned long long)s.msr_reordered,
              (unsigned long long)s.msr_delayed, (unsigned long long)s.msr_corrupted,
              (unsigned long long)s.msr_truncated, (unsigned long long)s.cmd_received,
              (unsigned long long)s.cmd_applied, (unsigned long long)s.cmd_missing,
              (unsigned long long)s.cmd_late, (unsigned long long)s.cmd_invalid,
              (unsigned long long)s.limit_violations, (unsigned long long)s.position_jumps,
              s.max_latency_s * 1e3);
}

}  // namespace

int main(int argc, char** argv) {
  KrcUdpConfig udp;
  KrcEmulatorConfig cfg;
  double seconds = 60.0;
  const char* plant_name = nullptr;
  const char* scenario_path = nullptr;
  const char* session_text = nullptr;
  const char* socket_path = nullptr;
  const char* report_path = nullptr;
  cli::Args args("fri-robot-sim", argc, argv);
  while (args.more()) {
    const std::string a = args.option();
    bool good = true;
    std::uint64_t n = 0, m = 0;
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--remote") good = args.text_value(udp.remote_address);
    else if (a == "--port1") good = args.unsigned_value(udp.remote_port[0], 1, 65535);
    else if (a == "--port2") good = args.unsigned_value(udp.remote_port[1], 1, 65535);
    else if (a == "--seconds") good = args.real_value(seconds, 1e-3, 1e7);
    else if (a == "--plant") good = args.text_value(plant_name);
    else if (a == "--auto-start") cfg.auto_start = true;
    else if (a == "--loss") good = args.real_value(cfg.faults.loss_rate, 0, 1);
    else if (a == "--cmd-loss") good = args.real_value(cfg.faults.command_loss_rate, 0, 1);
    else if (a == "--burst") {
      good = args.count_and_count(n, 0, UINT64_MAX, m, 0, UINT32_MAX);
      cfg.faults.burst_start_cycle = n;
      cfg.faults.burst_length = std::uint32_t(m);
    } else if (a == "--duplicate") good = args.real_value(cfg.faults.duplicate_rate, 0, 1);
    else if (a == "--reorder") good = args.real_value(cfg.faults.reorder_rate, 0, 1);
    else if (a == "--delay") {
      good = args.real_and_count(cfg.faults.delay_rate, 0, 1, n, 1, 1000, cfg.faults.delay_cycles);
      cfg.faults.delay_cycles = std::uint32_t(n);
    } else if (a == "--corrupt") good = args.real_value(cfg.faults.corrupt_rate, 0, 1);
    else if (a == "--truncate") good = args.real_value(cfg.faults.truncate_rate, 0, 1);
    else if (a == "--arms") good = args.unsigned_value(cfg.faults.arm_mask, 1, 3);
    else if (a == "--seed") good = args.unsigned_value(cfg.faults.seed, 0, UINT64_MAX);
    else if (a == "--scenario") good = args.text_value(scenario_path);
    else if (a == "--session") good = args.text_value(session_text);
    else if (a == "--control-socket") good = args.text_value(socket_path);
    else if (a == "--session-report") good = args.text_value(report_path);
    else {
      usage();
      return args.unknown();
    }
    if (!good) return args.fail();
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  hal::sim::SceneParams scene = hal::sim::default_scene();
#ifdef COOP_FRI_SIM_SESSION
  session::SimulatorSession scripted;
  if ((scenario_path != nullptr) != (session_text != nullptr) || (session_text != nullptr) != (socket_path != nullptr)) {
    std::fprintf(stderr, "fri-robot-sim: --scenario, --session and --control-socket go together\n");
    return 2;
  }
  if (scenario_path != nullptr) {
    std::string why;
    if (!scripted.load(scenario_path, session_text, socket_path, report_path, why)) {
      std::fprintf(stderr, "fri-robot-sim: %s\n", why.c_str());
      return 2;
    }
    scene = experiment::scene_params(scripted.scenario());
    if (plant_name == nullptr) plant_name = scripted.scenario().plant.c_str();
  }
#else
  if (scenario_path != nullptr || session_text != nullptr || socket_path != nullptr) {
    std::fprintf(stderr, "fri-robot-sim: this build has no scripted sessions (coop-sim's library is missing)\n");
    return 2;
  }
#endif
  if (plant_name == nullptr) plant_name = "model";
  std::unique_ptr<hal::sim::ModelPlant> model_plant(new hal::sim::ModelPlant);
  hal::sim::Plant* plant = nullptr;
#ifdef COOP_FRI_SIM_MUJOCO
  std::unique_ptr<hal::sim::MujocoPlant> mujoco_plant;
#endif
  if (!std::strcmp(plant_name, "model")) {
    if (!ok(model_plant->configure(scene))) return 1;
    plant = model_plant.get();
  }
#ifdef COOP_FRI_SIM_MUJOCO
  else if (!std::strcmp(plant_name, "mujoco")) {
    mujoco_plant.reset(new hal::sim::MujocoPlant);
    if (!ok(mujoco_plant->create(scene))) {
      std::fprintf(stderr, "fri-robot-sim: MuJoCo: %s\n", mujoco_plant->error().c_str());
      return 1;
    }
    plant = mujoco_plant.get();
  }
#endif
  else {
    std::fprintf(stderr, "fri-robot-sim: unknown plant %s\n", plant_name);
    return 2;
  }
  std::unique_ptr<KrcEmulator> krc(new KrcEmulator);
  if (!ok(krc->configure(*plant, scene.model, cfg))) return 1;
  Vec14 q0;
  q0 << scene.model.q_home[0], scene.model.q_home[1];
  if (!ok(krc->reset(q0))) return 1;
#ifdef COOP_FRI_SIM_SESSION
  if (scenario_path != nullptr) {
    if (!ok(scripted.start(scene))) return 1;  // before this thread asks for SCHED_FIFO
    krc->set_step_hook(&session::SimulatorSession::hook, scripted.user());
  }
#endif
  if (!request_realtime(80)) std::printf("fri-robot-sim: no SCHED_FIFO (not root): timing may suffer\n");
  KrcUdpDriver driver;
  if (!ok(driver.open(udp))) {
    std::fprintf(stderr, "fri-robot-sim: cannot open the sockets\n");
    return 1;
  }
  std::printf("fri-robot-sim: plant %s, sending to %s:%u and :%u every %.1f ms for %.0f s\n", plant->name(),
              udp.remote_address, unsigned(udp.remote_port[0]), unsigned(udp.remote_port[1]), cfg.cycle_s * 1e3,
              seconds);
  const std::uint64_t total = std::uint64_t(seconds / cfg.cycle_s);
  RoundTrips trips;
  trips.s.reserve(std::size_t(2 * total + 16));
  krc->set_latency_sink(&record_round_trip, &trips);
  const std::uint64_t chunk = std::uint64_t(1.0 / cfg.cycle_s);
#ifdef COOP_FRI_SIM_SESSION
  auto session_over = [&] { return scripted.finished(); };
#else
  auto session_over = [] { return false; };
#endif
  for (std::uint64_t done = 0; done < total && !g_stop && !session_over();) {
    const std::uint64_t n = total - done < chunk ? total - done : chunk;
    if (!ok(driver.run(*krc, n, &g_stop))) {
      std::fprintf(stderr, "fri-robot-sim: the plant failed\n");
      return 1;
    }
    done += n;
    std::printf("t = %.0f s\n", double(done) * cfg.cycle_s);
    print_arm(*krc, 0);
    print_arm(*krc, 1);
    std::fflush(stdout);
  }
  std::printf("fri-robot-sim: %llu cycles, %llu overruns, max tick lateness %.3f ms\n",
              (unsigned long long)driver.stats().cycles, (unsigned long long)driver.stats().overruns,
              driver.stats().max_tick_lateness_s * 1e3);
  std::sort(trips.s.begin(), trips.s.end());
  std::printf("fri-robot-sim: round trip of the %zu on-time answers: median %.0f us, p99 %.0f us, p99.9 %.0f us, "
              "max %.0f us\n",
              trips.s.size(), 1e6 * percentile(trips.s, 0.5), 1e6 * percentile(trips.s, 0.99),
              1e6 * percentile(trips.s, 0.999), trips.s.empty() ? 0.0 : 1e6 * trips.s.back());
#ifdef COOP_FRI_SIM_SESSION
  if (const int rc = scripted.finish("fri-robot-sim"); rc != 0) return rc;
#endif
  return 0;
}
