// fri-latency: loopback round-trip latency of FRI at 1 kHz (docs/fri.md, "Benchmarks").
//   fri-latency [seconds=60]
// The emulated KRC (paced, SCHED_FIFO when permitted) sends both arms' measurements every 1 ms; the
// remote (FriRobotPort over FriUdpTransport, a gravity + joint PD law) answers each. The round trip of
// every on-time answer (KRC send -> command arrived at the KRC) is recorded; prints median, p99, p99.9,
// max, and the answer counters.
#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include "coop/hal/fri/posix/fri_udp_transport.hpp"
#include "coop/hal/sim/model_plant.hpp"
#include "coop/hal/sim/scene.hpp"
#include "coop/model/bimanual_model.hpp"
#include "../../tests/support/hold_law.hpp"
#include "krc_emulator.hpp"
#include "krc_udp.hpp"
#include "round_trips.hpp"

using namespace coop;

using fri_sim::percentile;

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 60.0;
  const std::uint64_t cycles = std::uint64_t(seconds * 1000.0);
  const hal::sim::SceneParams scene = hal::sim::default_scene();
  std::unique_ptr<hal::sim::ModelPlant> plant(new hal::sim::ModelPlant);
  if (!ok(plant->configure(scene))) return 1;
  std::unique_ptr<fri_sim::KrcEmulator> krc(new fri_sim::KrcEmulator);
  if (!ok(krc->configure(*plant, scene.model, fri_sim::KrcEmulatorConfig{}))) return 1;
  Vec14 q0;
  q0 << scene.model.q_home[0], scene.model.q_home[1];
  if (!ok(krc->reset(q0))) return 1;
  fri_sim::RoundTrips samples;
  samples.s.reserve(std::size_t(2 * cycles + 16));
  krc->set_latency_sink(&fri_sim::record_round_trip, &samples);

  hal::fri::FriUdpConfig uc;
  for (auto& a : uc.arm) {
    a.local_address = "127.0.0.1";
    a.local_port = 0;
  }
  hal::fri::FriUdpTransport transport;
  if (!ok(transport.open(uc))) return 1;
  fri_sim::KrcUdpConfig kc;
  kc.remote_port[0] = transport.local_port(0);
  kc.remote_port[1] = transport.local_port(1);
  fri_sim::KrcUdpDriver driver;
  if (!ok(driver.open(kc))) return 1;
  std::atomic<bool> stop{false};
  std::atomic<bool> krc_rt{false};
  std::thread krc_thread([&] {
    krc_rt = fri_sim::request_realtime(80);
    (void)driver.run(*krc, cycles + 500, &stop);
    stop = true;
  });
  const bool rt = fri_sim::request_realtime(70);
  hal::fri::FriPortConfig pc;
  pc.max_consecutive_bad_cycles = 1000000;  // measure, never stop
  hal::fri::FriRobotPort port(transport, pc);
  coop::test::HoldLaw law;  // gravity of the scene's model + joint PD to the start posture
  law.model = scene.model;
  law.q_ref = q0;
  hal::RobotState s;
  hal::RobotCommand c;
  while (!stop.load()) {
    (void)port.read(s);
    c.tau = law.tau(s);
    (void)port.write(c);
  }
  krc_thread.join();
  std::vector<double> v = samples.s;
  std::sort(v.begin(), v.end());
  std::printf("fri-latency: %.0f s at 1 kHz on loopback, SCHED_FIFO remote %s, KRC %s\n", seconds, rt ? "yes" : "no",
              krc_rt.load() ? "yes" : "no");
  std::printf("  round trip (KRC send -> answer at KRC), %zu answers: median %.1f us, p99 %.1f us, p99.9 %.1f us, "
              "max %.1f us\n",
              v.size(), 1e6 * percentile(v, 0.5), 1e6 * percentile(v, 0.99), 1e6 * percentile(v, 0.999), v.empty() ? 0.0 : 1e6 * v.back());
  for (std::size_t a = 0; a < 2; ++a) {
    const auto& k = krc->stats(a);
    std::printf("  arm %zu: sent %llu, answered on time %llu, missing %llu, late %llu\n", a + 1,
                (unsigned long long)k.msr_sent, (unsigned long long)(k.msr_sent - k.cmd_missing),
                (unsigned long long)k.cmd_missing, (unsigned long long)k.cmd_late);
  }
  std::printf("  KRC driver: %llu cycles, %llu overruns, max tick lateness %.3f ms\n",
              (unsigned long long)driver.stats().cycles, (unsigned long long)driver.stats().overruns,
              driver.stats().max_tick_lateness_s * 1e3);
  return 0;
}
