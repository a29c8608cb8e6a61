// fri-robot-sim: the emulated KUKA controller of both LWR-4 arms on loopback (docs/fri.md).
//
//   fri-robot-sim [--remote 127.0.0.1] [--port1 49938] [--port2 49939] [--seconds 60] [--plant model|mujoco]
//                 [--auto-start] [--loss R] [--cmd-loss R] [--burst START:LEN] [--duplicate R]
//                 [--reorder R] [--delay R:CYCLES] [--corrupt R] [--truncate R] [--arms MASK] [--seed N]
//
// Sends each arm's measurement every 1 ms to the remote's port, applies the answers to the simulated
// plant, prints the per-arm state, quality and counters once a second and a summary at the end.
#include <atomic>
#include <csignal>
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
#include "krc_emulator.hpp"
#include "krc_udp.hpp"

using namespace coop;
using namespace coop::fri_sim;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

void usage() {
  std::fprintf(stderr,
               "usage: fri-robot-sim [--remote IP] [--port1 N] [--port2 N] [--seconds S] [--plant model|mujoco]\n"
               "                     [--auto-start] [--loss R] [--cmd-loss R] [--burst START:LEN] [--duplicate R]\n"
               "                     [--reorder R] [--delay R:CYCLES] [--corrupt R] [--truncate R] [--arms MASK]\n"
               "                     [--seed N]\n");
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
  const char* plant_name = "model";
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    auto need = [&]() {
      if (v == nullptr) {
        usage();
        std::exit(2);
      }
      ++i;
      return v;
    };
    if (!std::strcmp(a, "--remote")) udp.remote_address = need();
    else if (!std::strcmp(a, "--port1")) udp.remote_port[0] = std::uint16_t(std::atoi(need()));
    else if (!std::strcmp(a, "--port2")) udp.remote_port[1] = std::uint16_t(std::atoi(need()));
    else if (!std::strcmp(a, "--seconds")) seconds = std::atof(need());
    else if (!std::strcmp(a, "--plant")) plant_name = need();
    else if (!std::strcmp(a, "--auto-start")) cfg.auto_start = true;
    else if (!std::strcmp(a, "--loss")) cfg.faults.loss_rate = std::atof(need());
    else if (!std::strcmp(a, "--cmd-loss")) cfg.faults.command_loss_rate = std::atof(need());
    else if (!std::strcmp(a, "--burst")) {
      const char* s = need();
      cfg.faults.burst_start_cycle = std::strtoull(s, nullptr, 10);
      const char* colon = std::strchr(s, ':');
      cfg.faults.burst_length = colon ? std::uint32_t(std::atoi(colon + 1)) : 0;
    } else if (!std::strcmp(a, "--duplicate")) cfg.faults.duplicate_rate = std::atof(need());
    else if (!std::strcmp(a, "--reorder")) cfg.faults.reorder_rate = std::atof(need());
    else if (!std::strcmp(a, "--delay")) {
      const char* s = need();
      cfg.faults.delay_rate = std::atof(s);
      const char* colon = std::strchr(s, ':');
      if (colon) cfg.faults.delay_cycles = std::uint32_t(std::atoi(colon + 1));
    } else if (!std::strcmp(a, "--corrupt")) cfg.faults.corrupt_rate = std::atof(need());
    else if (!std::strcmp(a, "--truncate")) cfg.faults.truncate_rate = std::atof(need());
    else if (!std::strcmp(a, "--arms")) cfg.faults.arm_mask = std::uint8_t(std::atoi(need()));
    else if (!std::strcmp(a, "--seed")) cfg.faults.seed = std::strtoull(need(), nullptr, 10);
    else {
      usage();
      return 2;
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const hal::sim::SceneParams scene = hal::sim::default_scene();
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
  const std::uint64_t chunk = std::uint64_t(1.0 / cfg.cycle_s);
  for (std::uint64_t done = 0; done < total && !g_stop;) {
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
  return 0;
}
