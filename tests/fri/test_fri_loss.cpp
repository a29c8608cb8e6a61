// The cooperative scenario (demonstration, encoding, return, repetition) over the FRI port against the
// emulated KRC, lock-step, with 1 % random loss of measurements and of commands: the task completes.
#include <CppUTest/TestHarness.h>

#include <cstdio>

#include "fri_rig.hpp"

using namespace coop;
using namespace coop::hal::fri;
using coop::test::LockstepRig;

TEST_GROUP(FriPort){};

TEST(FriPort, OnePercentLossTheCooperativeTaskCompletes) {
  fri_sim::KrcEmulatorConfig kc;
  kc.faults.loss_rate = 0.01;
  kc.faults.command_loss_rate = 0.01;
  kc.faults.seed = 3;
  LockstepRig rig(kc);
  auto controller = coop::test::make_controller(rig.scene.model);
  const coop::test::ScenarioResult r = coop::test::run_scenario(*rig.port, *controller, rig.guide);
  std::printf("\n  1%% loss: %d ticks, goal error %.2f mm, max relative error %.2f mm, lost %llu/%llu\n", r.ticks,
              1e3 * r.final_goal_error, 1e3 * r.max_rel_error, (unsigned long long)rig.port->counters(0).lost,
              (unsigned long long)rig.port->counters(1).lost);
  CHECK(r.reached_commanding);
  CHECK(r.completed);
  CHECK(r.final_state == ControllerState::kReady);
  CHECK(!rig.port->in_safe_state());
  CHECK(r.final_goal_error < 0.02);
  CHECK(r.max_rel_error < 5e-3);
  for (std::size_t a = 0; a < 2; ++a) {
    CHECK(rig.port->counters(a).lost > 50);  // the loss really happened
    CHECK(rig.krc.stats(a).cmd_lost > 50);
  }
  for (std::size_t a = 0; a < 2; ++a) {
    CHECK_EQUAL(0u, rig.krc.stats(a).cmd_invalid);
    CHECK_EQUAL(0u, rig.krc.stats(a).limit_violations);
    CHECK_EQUAL(0u, rig.krc.stats(a).cmd_duplicate);
  }
}
