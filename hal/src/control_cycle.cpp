#include "coop/hal/control_cycle.hpp"

namespace coop::hal {

ArmLink to_arm_link(ArmStatus status) noexcept {
  switch (status) {
    case ArmStatus::kCommanding: return ArmLink::kCommanding;
    case ArmStatus::kMonitoring: return ArmLink::kMonitoring;
    case ArmStatus::kOffline: return ArmLink::kStale;
    case ArmStatus::kFault: return ArmLink::kStopped;
  }
  return ArmLink::kStopped;  // an unknown value is treated as the worst case
}

void to_controller_input(const RobotState& state, ControllerInput& in) noexcept {
  for (std::size_t a = 0; a < kArms; ++a) {
    const Eigen::Index first = Eigen::Index(a * kJointsPerArm);
    in.q.segment<kJointsPerArm>(first) = state.arm[a].q;
    in.qd.segment<kJointsPerArm>(first) = state.arm[a].qd;
    in.arm[a] = to_arm_link(state.arm[a].status);
    in.tau_external.segment<kJointsPerArm>(first) = state.arm[a].tau_external;
  }
  in.has_tau_external = state.arm[0].has_tau_external && state.arm[1].has_tau_external;
}

Status ControlCycle::read(RobotPort& port) noexcept {
  const Status s = port.read(state_);
  ++counters_.cycles;
  if (!ok(s)) ++counters_.read_refused;
  to_controller_input(state_, input_);
  for (const ArmLink link : input_.arm) {
    if (link == ArmLink::kStale) {
      ++counters_.stale_arm_cycles;
      break;
    }
  }
  return s;
}

Status ControlCycle::control(Controller& controller) noexcept {
  background_work_ = 0;
  if (schedule_ == BackgroundSchedule::kBeforeEachTick && controller.learning_pending()) {
    (void)controller.background_step(config::kEncodeSamplesPerSlice, background_work_);
    ++counters_.background_units;
  }
  const Status s = controller.tick(input_, output_);
  if (output_.state == ControllerState::kFaulted) ++counters_.controller_faulted;
  command_.tau = output_.tau;
  return s;
}

Status ControlCycle::write(RobotPort& port) noexcept {
  const Status s = port.write(command_);
  if (s == Status::kSaturated) ++counters_.saturated;
  else if (s == Status::kNotReady) ++counters_.not_applied;
  else if (!ok(s)) ++counters_.write_refused;
  return s;
}

Status ControlCycle::run(RobotPort& port, Controller& controller) noexcept {
  const Status r = read(port);
  (void)control(controller);
  const Status w = write(port);
  if (!ok(r)) return r;
  return w == Status::kSaturated ? Status::kOk : w;
}

}  // namespace coop::hal
