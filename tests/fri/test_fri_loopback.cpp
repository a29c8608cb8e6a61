// End to end over real sockets on loopback (127.0.0.1): every datagram passes the kernel between the
// remote's FriUdpTransport and the emulated KRC's KrcUdpDriver, stepped on simulated time
// (SteppedUdpTransport: the KRC ticks when the remote waits past the cycle boundary), so the run is
// deterministic and independent of the machine's load; the controller runs over the FRI port, unchanged,
// with the KRC's and the port's default supervision limits. The same short scenario runs in-process on
// the simulation port (same model plant, same person); the final errors must agree within the tolerance
// of docs/fri.md ("End-to-end tolerance"); it runs in optimized builds (minutes under the sanitizers). In
// every build: the sockets add nothing, a 1 s hold-and-move run over UDP is bit for bit the run over the
// in-memory LockstepTransport. Paced real-time figures: fri-latency (docs/fri.md).
#include <CppUTest/TestHarness.h>

#include <cstdio>
#include <cstring>

#include "coop/hal/fri/posix/fri_udp_transport.hpp"
#include "coop/hal/sim/sim_robot_port.hpp"
#include "fri_rig.hpp"
#include "krc_udp.hpp"
#include "stepped_udp_transport.hpp"

using namespace coop;
using namespace coop::hal;

namespace {

// Tolerances (docs/fri.md): the FRI run differs from the in-process one by float32 positions, velocities
// differentiated from them and the KRC's start-up hold.
constexpr double kFinalPositionTolerance_m = 0.005;
constexpr double kGoalErrorTolerance_m = 0.005;

struct InProcess {
  hal::sim::ModelPlant plant;
  coop::test::Guide guide;
  static void pre_write(void* self) {
    auto* p = static_cast<InProcess*>(self);
    p->guide.apply(p->plant);
  }
};

}  // namespace

TEST_GROUP(FriLoopback){};

namespace {

/// `cycles` cycles of HoldLaw with the reference moving (0.1 rad on every joint over the run); q after each.
template <class Port>
void hold_and_move(Port& port, Vec14* q_out, int cycles) {
  coop::test::HoldLaw law;
  const Vec14 q_home = law.q_ref;
  hal::RobotState s;
  hal::RobotCommand c;
  for (int k = 0; k < cycles; ++k) {
    (void)port.read(s);
    law.q_ref = q_home + Vec14::Constant(0.1 * double(k) / double(cycles));
    c.tau = law.tau(s);
    (void)port.write(c);
    q_out[k] << s.arm[0].q, s.arm[1].q;
  }
}

constexpr int kHoldCycles = 1000;

/// The emulated KRC on a model plant with the scenario's person, and the FRI port over real UDP sockets on
/// 127.0.0.1 (free ports: several test runs may share the machine), stepped on simulated time.
struct UdpRig {
  hal::sim::SceneParams scene = hal::sim::default_scene();
  std::unique_ptr<hal::sim::ModelPlant> plant{new hal::sim::ModelPlant};
  std::unique_ptr<fri_sim::KrcEmulator> krc{new fri_sim::KrcEmulator};
  coop::test::Guide guide;
  fri::FriUdpTransport remote;
  fri_sim::KrcUdpDriver driver;
  std::unique_ptr<fri_sim::SteppedUdpTransport> transport;
  std::unique_ptr<fri::FriRobotPort> port;

  UdpRig() {
    CHECK(ok(plant->configure(scene)));
    CHECK(ok(krc->configure(*plant, scene.model, fri_sim::KrcEmulatorConfig{})));
    CHECK(ok(krc->reset(coop::test::home_q(scene.model))));
    guide.start = plant->state().plate_b.p;
    krc->set_step_hook(&coop::test::Guide::hook, &guide);
    fri::FriUdpConfig uc;
    for (auto& a : uc.arm) {
      a.local_address = "127.0.0.1";
      a.local_port = 0;
    }
    CHECK(ok(remote.open(uc)));
    fri_sim::KrcUdpConfig kc;
    kc.remote_port[0] = remote.local_port(0);
    kc.remote_port[1] = remote.local_port(1);
    CHECK(ok(driver.open(kc)));
    transport.reset(new fri_sim::SteppedUdpTransport(*krc, driver, remote));
    port.reset(new fri::FriRobotPort(*transport, fri::FriPortConfig{}));
  }
};

}  // namespace

TEST(FriLoopback, OverTheSocketsBitForBitAsInMemory) {
  static Vec14 q_memory[kHoldCycles], q_udp[kHoldCycles];
  {
    coop::test::LockstepRig rig;
    hold_and_move(*rig.port, q_memory, kHoldCycles);
    CHECK(rig.port->phase() == fri::FriPortPhase::kCommanding);
  }
  UdpRig rig;  // the person's guide stays off, as in the lock-step rig
  fri::FriRobotPort& port = *rig.port;
  const fri_sim::SteppedUdpTransport& transport = *rig.transport;
  hold_and_move(port, q_udp, kHoldCycles);
  CHECK(port.phase() == fri::FriPortPhase::kCommanding);
  CHECK_EQUAL(0, std::memcmp(q_memory, q_udp, sizeof q_udp));
  CHECK_EQUAL(0u, transport.stats().lost_in_transit);
  CHECK_EQUAL(transport.stats().measurements_sent, transport.stats().measurements_received);
  CHECK_EQUAL(transport.stats().commands_sent, transport.stats().commands_received);
  // it moved: the comparison is not of two resting arms
  const double moved = (q_udp[kHoldCycles - 1] - q_udp[0]).cwiseAbs().maxCoeff();
  std::printf("\n  bit for bit over %d cycles; the arms moved up to %.3f rad\n", kHoldCycles, moved);
  CHECK(moved > 0.05);
}

#ifndef COOP_FRI_LOOPBACK_SHORT
TEST(FriLoopback, TheControllerOverFriTracksTheInProcessScenario) {
  const hal::sim::SceneParams scene = hal::sim::default_scene();
  // --- in-process reference ---
  std::unique_ptr<InProcess> ref(new InProcess);
  CHECK(ok(ref->plant.configure(scene)));
  CHECK(ok(ref->plant.reset(coop::test::home_q(scene.model))));
  ref->guide.start = ref->plant.state().plate_b.p;
  hal::sim::SimRobotPort sim_port(ref->plant, hal::sim::SimPortConfig{});
  auto c_ref = coop::test::make_controller(scene.model);
  const coop::test::ScenarioResult r_ref =
      coop::test::run_scenario(sim_port, *c_ref, ref->guide, &InProcess::pre_write, ref.get());
  CHECK(r_ref.completed);

  // --- over FRI on loopback ---
  UdpRig rig;
  fri::FriRobotPort& port = *rig.port;
  const fri_sim::SteppedUdpTransport& transport = *rig.transport;
  fri_sim::KrcEmulator* krc = rig.krc.get();
  coop::test::Guide& guide = rig.guide;
  auto c_fri = coop::test::make_controller(scene.model);
  const coop::test::ScenarioResult r = coop::test::run_scenario(port, *c_fri, guide);
  CHECK(ok(transport.last_tick_status()));

  std::printf("\n  in-process: %d ticks, final p_a (%.4f %.4f %.4f), goal error %.2f mm, max e_rp %.2f mm\n",
              r_ref.ticks, r_ref.final_p_a.x(), r_ref.final_p_a.y(), r_ref.final_p_a.z(),
              1e3 * r_ref.final_goal_error, 1e3 * r_ref.max_rel_error);
  std::printf("  over FRI:   %d ticks, final p_a (%.4f %.4f %.4f), goal error %.2f mm, max e_rp %.2f mm\n", r.ticks,
              r.final_p_a.x(), r.final_p_a.y(), r.final_p_a.z(), 1e3 * r.final_goal_error, 1e3 * r.max_rel_error);
  for (std::size_t a = 0; a < 2; ++a) {
    const fri::FriArmCounters& k = port.counters(a);
    std::printf("  arm %zu: accepted %llu lost %llu late %llu timeouts %llu bad %llu (max run %u), KRC missed %llu, "
                "max latency %.3f ms\n",
                a + 1, (unsigned long long)k.accepted, (unsigned long long)k.lost, (unsigned long long)k.late,
                (unsigned long long)k.timeouts, (unsigned long long)k.bad_cycles, k.max_consecutive_bad,
                (unsigned long long)k.krc_missed, krc->stats(a).max_latency_s * 1e3);
  }
  const fri_sim::SteppedUdpStats& u = transport.stats();
  std::printf("  UDP: %llu KRC ticks, measurements %llu sent %llu received, commands %llu sent %llu received, "
              "%llu lost in transit\n",
              (unsigned long long)u.krc_ticks, (unsigned long long)u.measurements_sent,
              (unsigned long long)u.measurements_received, (unsigned long long)u.commands_sent,
              (unsigned long long)u.commands_received, (unsigned long long)u.lost_in_transit);

  CHECK(r.reached_commanding);
  CHECK(r.completed);
  CHECK(!port.in_safe_state());
  CHECK((r.final_p_a - r_ref.final_p_a).norm() < kFinalPositionTolerance_m);
  CHECK(std::fabs(r.final_goal_error - r_ref.final_goal_error) < kGoalErrorTolerance_m);
  CHECK(r.max_rel_error < 5e-3);
  // Every datagram crossed the sockets, none late or lost: the verdict does not depend on the scheduler.
  CHECK_EQUAL(0u, u.lost_in_transit);
  CHECK_EQUAL(u.measurements_sent, u.measurements_received);
  CHECK_EQUAL(u.commands_sent, u.commands_received);
  for (std::size_t a = 0; a < 2; ++a) {
    CHECK_EQUAL(0u, port.counters(a).lost);
    CHECK_EQUAL(0u, port.counters(a).late);
    CHECK_EQUAL(0u, port.counters(a).timeouts);
    CHECK_EQUAL(0u, krc->stats(a).cmd_missing);
    CHECK_EQUAL(0u, krc->stats(a).cmd_invalid);
    CHECK_EQUAL(0u, krc->stats(a).limit_violations);
    CHECK_EQUAL(0u, krc->stats(a).position_jumps);
  }
}
#endif
