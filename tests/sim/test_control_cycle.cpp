// hal::ControlCycle: the robot state becomes the controller's input with each arm's link, the controller's
// torque is written, and what the port answers is counted. Over a scripted port (what a transport reports
// is set per cycle) and over the simulation port on the model plant.
#include <memory>

#include "coop/hal/control_cycle.hpp"
#include "coop/hal/sim/model_plant.hpp"
#include "coop/hal/sim/scene.hpp"
#include "coop/hal/sim/sim_robot_port.hpp"
#include "test_helpers.hpp"

using namespace coop;
using namespace coop::hal;

namespace {

/// A port whose answers the test sets: arm statuses, read and write results; q = the cycle index per joint.
class ScriptedPort final : public RobotPort {
 public:
  ArmStatus status[kArms] = {ArmStatus::kCommanding, ArmStatus::kCommanding};
  Status read_result = Status::kOk;
  Status write_result = Status::kOk;
  Vec14 q_home = Vec14::Zero();
  RobotCommand last{};
  int writes = 0;

  Status read(RobotState& s) noexcept override {
    for (std::size_t a = 0; a < kArms; ++a) {
      s.arm[a].q = q_home.segment<kJointsPerArm>(Eigen::Index(a * kJointsPerArm));
      s.arm[a].qd = Vec7::Constant(0.0);
      s.arm[a].status = status[a];
    }
    s.cycle = cycle_++;
    return read_result;
  }
  Status write(const RobotCommand& c) noexcept override {
    last = c;
    ++writes;
    return write_result;
  }
  Status reenable() noexcept override {
    for (ArmStatus& a : status)
      if (a == ArmStatus::kFault) a = ArmStatus::kMonitoring;
    ++reenables;
    return Status::kOk;
  }
  int reenables = 0;
  Status request_stop() noexcept override {
    for (ArmStatus& a : status) a = ArmStatus::kFault;
    return Status::kOk;
  }

 private:
  std::uint64_t cycle_ = 0;
};

}  // namespace

TEST_GROUP(ControlCycle){};

TEST(ControlCycle, ArmStatusMapsOntoTheControllersLinks) {
  CHECK(to_arm_link(ArmStatus::kCommanding) == ArmLink::kCommanding);
  CHECK(to_arm_link(ArmStatus::kMonitoring) == ArmLink::kMonitoring);
  CHECK(to_arm_link(ArmStatus::kOffline) == ArmLink::kStale);
  CHECK(to_arm_link(ArmStatus::kFault) == ArmLink::kStopped);
  CHECK(to_arm_link(static_cast<ArmStatus>(200)) == ArmLink::kStopped);  // unknown: the worst case
}

TEST(ControlCycle, InputKeepsTheJointOrderArmOneThenArmTwo) {
  RobotState s;
  for (int j = 0; j < 7; ++j) {
    s.arm[0].q(j) = 0.1 * j;
    s.arm[1].q(j) = 1.0 + 0.1 * j;
    s.arm[0].qd(j) = -0.1 * j;
    s.arm[1].qd(j) = -1.0 - 0.1 * j;
  }
  s.arm[0].status = ArmStatus::kOffline;
  s.arm[1].status = ArmStatus::kMonitoring;
  ControllerInput in;
  to_controller_input(s, in);
  for (int j = 0; j < 7; ++j) {
    DOUBLES_EQUAL(0.1 * j, in.q(j), 0);
    DOUBLES_EQUAL(1.0 + 0.1 * j, in.q(7 + j), 0);
    DOUBLES_EQUAL(-0.1 * j, in.qd(j), 0);
    DOUBLES_EQUAL(-1.0 - 0.1 * j, in.qd(7 + j), 0);
  }
  CHECK(in.arm[0] == ArmLink::kStale && in.arm[1] == ArmLink::kMonitoring);
}

TEST(ControlCycle, WritesTheControllersTorqueAndCountsWhatThePortAnswers) {
  std::unique_ptr<Controller> controller(new Controller);
  const BimanualModel model = make_default_bimanual_model();
  CHECK(ok(controller->init(model, ControllerParams{})));
  ScriptedPort port;
  port.q_home << model.q_home[0], model.q_home[1];
  ControlCycle cycle;
  CHECK(ok(cycle.run(port, *controller)));
  CHECK_EQUAL(1, port.writes);
  CHECK((port.last.tau - cycle.output().tau).cwiseAbs().maxCoeff() == 0.0);
  CHECK(port.last.tau.norm() > 1.0);  // gravity of the idle arms
  port.write_result = Status::kSaturated;
  CHECK(ok(cycle.run(port, *controller)));  // clipped: counted, not an error
  port.write_result = Status::kNotReady;
  CHECK(cycle.run(port, *controller) == Status::kNotReady);
  port.write_result = Status::kNonFinite;
  CHECK(cycle.run(port, *controller) == Status::kNonFinite);
  port.write_result = Status::kOk;
  port.status[1] = ArmStatus::kOffline;
  CHECK(ok(cycle.run(port, *controller)));
  CHECK(controller->state() == ControllerState::kIdle);  // a stale arm changes no state
  const CycleCounters& n = cycle.counters();
  CHECK_EQUAL(5u, n.cycles);
  CHECK_EQUAL(1u, n.saturated);
  CHECK_EQUAL(1u, n.not_applied);
  CHECK_EQUAL(1u, n.write_refused);
  CHECK_EQUAL(1u, n.stale_arm_cycles);
  CHECK_EQUAL(0u, n.read_refused);
  CHECK_EQUAL(0u, n.controller_faulted);
  // The port in fault: read refuses, the arms report kFault, and the controller faults in the same cycle.
  port.read_result = Status::kWrongState;
  port.status[0] = port.status[1] = ArmStatus::kFault;
  CHECK(cycle.run(port, *controller) == Status::kWrongState);
  CHECK(controller->state() == ControllerState::kFaulted);
  CHECK(controller->last_error() == Status::kArmStopped);
  CHECK(cycle.output().tau.allFinite());
  CHECK_EQUAL(1u, cycle.counters().read_refused);
  CHECK_EQUAL(1u, cycle.counters().controller_faulted);
  cycle.reset_counters();
  CHECK_EQUAL(0u, cycle.counters().cycles);
}

TEST(ControlCycle, SimulationPortFaultStopsTheControllerWithinTheCycle) {
  hal::sim::SceneParams scene = hal::sim::default_scene();
  std::unique_ptr<hal::sim::ModelPlant> plant(new hal::sim::ModelPlant);
  CHECK(ok(plant->configure(scene)));
  hal::sim::SimPortConfig config;
  config.max_missed_cycles = 3;
  hal::sim::SimRobotPort port(*plant, config);
  std::unique_ptr<Controller> controller(new Controller);
  CHECK(ok(controller->init(scene.model, ControllerParams{})));
  ControlCycle cycle;
  for (int k = 0; k < 50; ++k) CHECK(ok(cycle.run(port, *controller)));
  CHECK(cycle.state().commanding());
  CHECK(ok(controller->start_demonstration()));
  // Cycles without a write: after the port's limit the arms report kFault, and the controller faults on the
  // first read that says so.
  int reads = 0;
  while (controller->state() != ControllerState::kFaulted && reads < 10) {
    (void)cycle.read(port);
    (void)cycle.control(*controller);
    ++reads;
  }
  CHECK(controller->state() == ControllerState::kFaulted);
  CHECK(controller->last_error() == Status::kArmStopped);
  CHECK(reads == int(config.max_missed_cycles) + 2);
}
