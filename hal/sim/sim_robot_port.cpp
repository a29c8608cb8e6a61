#include "coop/hal/sim/sim_robot_port.hpp"

namespace coop::hal::sim {

Status SimRobotPort::advance(const Vec14& tau) noexcept {
  if (fault_) {
    const Vec14 brake = -config_.brake_damping_Nms * plant_.state().qd;
    return plant_.step(brake);
  }
  return plant_.step(tau);
}

void SimRobotPort::restart() noexcept {
  held_.setZero();
  cycle_ = 0;
  missed_ = consecutive_missed_ = saturated_ = 0;
  cycle_open_ = false;
  fault_ = false;
}

Status SimRobotPort::reenable() noexcept {
  if (cycle_open_) return Status::kWrongState;  // between write() and read() only
  held_.setZero();
  consecutive_missed_ = 0;
  fault_ = false;
  return Status::kOk;
}

Status SimRobotPort::request_stop() noexcept {
  held_.setZero();
  fault_ = true;
  return Status::kOk;
}

Status SimRobotPort::read(RobotState& state) noexcept {
  if (config_.pacer != nullptr) config_.pacer->wait_next_cycle();
  Status result = Status::kOk;
  if (cycle_open_) {
    // The previous cycle got no valid command: hold the last one (or brake) for this period.
    ++missed_;
    ++consecutive_missed_;
    if (consecutive_missed_ > config_.max_missed_cycles) fault_ = true;
    result = advance(held_);
    ++cycle_;
  }
  const PlantState& s = plant_.state();
  for (std::size_t a = 0; a < kArms; ++a) {
    const Eigen::Index o = Eigen::Index(a * kJointsPerArm);
    ArmMeasurement& m = state.arm[a];
    m.q = s.q.segment<kJointsPerArm>(o);
    m.qd = s.qd.segment<kJointsPerArm>(o);
    // A joint torque sensor measures the torque transmitted through the joint: motor minus friction.
    m.tau_measured = s.tau_motor.segment<kJointsPerArm>(o) + s.tau_friction.segment<kJointsPerArm>(o);
    m.has_tau_measured = true;
    m.tau_external = s.tau_external.segment<kJointsPerArm>(o);
    m.has_tau_external = config_.report_tau_external;
    m.status = fault_ ? ArmStatus::kFault : ArmStatus::kCommanding;
  }
  state.time_s = s.time_s;
  state.cycle = cycle_;
  state.missed_cycles = missed_;
  cycle_open_ = true;
  if (!ok(result)) return result;
  return fault_ ? Status::kWrongState : Status::kOk;
}

Status SimRobotPort::write(const RobotCommand& command) noexcept {
  if (!cycle_open_ || fault_) return Status::kWrongState;
  if (!command.tau.allFinite()) return Status::kNonFinite;  // cycle stays open: counted as missed
  Vec14 tau = command.tau;
  bool clipped = false;
  for (Eigen::Index j = 0; j < Eigen::Index(kJoints); ++j) {
    const double limit = config_.tau_max(j);
    if (tau(j) > limit) { tau(j) = limit; clipped = true; }
    if (tau(j) < -limit) { tau(j) = -limit; clipped = true; }
  }
  held_ = tau;
  consecutive_missed_ = 0;
  cycle_open_ = false;
  const Status stepped = advance(held_);
  ++cycle_;
  if (!ok(stepped)) return stepped;
  if (clipped) {
    ++saturated_;
    return Status::kSaturated;
  }
  return Status::kOk;
}

}  // namespace coop::hal::sim
