#include "coop/hal/cia402/cia402_port.hpp"

namespace coop::hal::cia402 {

const char* to_string(PortPhase phase) noexcept {
  switch (phase) {
    case PortPhase::kResetFaults: return "reset faults";
    case PortPhase::kBringUp: return "bring-up";
    case PortPhase::kOperational: return "operational";
    case PortPhase::kSafe: return "safe";
  }
  return "unknown";
}

const char* to_string(SafeReason reason) noexcept {
  switch (reason) {
    case SafeReason::kNone: return "none";
    case SafeReason::kDriveFault: return "drive fault";
    case SafeReason::kQuickStop: return "quick stop";
    case SafeReason::kLeftOperation: return "drive left operation enabled";
    case SafeReason::kLinkFault: return "link fault";
    case SafeReason::kLostInputs: return "lost inputs";
    case SafeReason::kMissedCommands: return "missed commands";
    case SafeReason::kBringUpTimeout: return "bring-up timeout";
    case SafeReason::kCarrierError: return "carrier error";
    case SafeReason::kStopRequested: return "stop requested";
  }
  return "unknown";
}

Cia402PortConfig lwr4_config() noexcept {
  Cia402PortConfig c;
  for (std::size_t i = 0; i < kDrives; ++i) c.scaling[i] = lwr4_scaling(i);
  return c;
}

Status Cia402RobotPort::start() noexcept {
  if (cycle_open_) return Status::kWrongState;
  for (std::size_t i = 0; i < kDrives; ++i) {
    const Status s = validate(config_.scaling[i]);
    if (!ok(s)) return s;
  }
  const Status s = link_.start();
  if (!ok(s)) return s;
  for (std::size_t i = 0; i < kDrives; ++i) {
    image_.out[i] = RxPdo{controlword::kDisableVoltage, 0, mode::kCyclicSyncTorque};
    state_[i] = DriveState::kUnknown;
    missing_[i] = 0;
    ever_fresh_[i] = false;
  }
  phase_ = PortPhase::kResetFaults;
  reason_ = SafeReason::kNone;
  reason_drive_ = 0;
  phase_cycles_ = 0;
  consecutive_missed_ = 0;
  started_ = true;
  return Status::kOk;
}

Status Cia402RobotPort::request_stop() noexcept {
  enter_safe(SafeReason::kStopRequested, kDrives);  // keeps an earlier cause
  for (std::size_t i = 0; i < kDrives; ++i)
    if (state_[i] == DriveState::kOperationEnabled) return Status::kBusy;
  return Status::kOk;
}

void Cia402RobotPort::zero_torque() noexcept {
  for (std::size_t i = 0; i < kDrives; ++i) image_.out[i].target_torque = 0;
}

void Cia402RobotPort::enter_safe(SafeReason reason, std::size_t drive) noexcept {
  if (phase_ == PortPhase::kSafe) return;  // keep the first cause
  phase_ = PortPhase::kSafe;
  reason_ = reason;
  reason_drive_ = drive;
  safe_cycle_ = cycle_;
  zero_torque();
}

void Cia402RobotPort::supervise() noexcept {
  if (report_.link_failed) enter_safe(SafeReason::kLinkFault, kDrives);
  for (std::size_t i = 0; i < kDrives; ++i) {
    if (report_.fresh[i]) {
      missing_[i] = 0;
      ever_fresh_[i] = true;
      const TxPdo& in = image_.in[i];
      state_[i] = decode_statusword(in.statusword);
      const JointScaling& s = config_.scaling[i];
      q_[i] = position_rad(s, in.position);
      qd_[i] = velocity_radps(s, in.velocity);
      tau_[i] = torque_Nm(s, in.torque);
    } else if (ever_fresh_[i] || phase_ == PortPhase::kOperational) {
      // Before a drive's first answer the bring-up timeouts apply instead.
      if (++missing_[i] > config_.max_missed_inputs) enter_safe(SafeReason::kLostInputs, i);
    }
    if (report_.drive_fault[i]) enter_safe(SafeReason::kLinkFault, i);
  }
  if (phase_ == PortPhase::kSafe) return;

  bool all_seen = true;
  bool all_clear = true;    // nothing that needs a reset
  bool all_enabled = true;  // operation enabled in CST
  std::size_t first_faulted = kDrives;
  for (std::size_t i = 0; i < kDrives; ++i) {
    const DriveState st = state_[i];
    if (!ever_fresh_[i]) all_seen = false;
    const bool faulted = st == DriveState::kFault || st == DriveState::kFaultReactionActive;
    if (faulted && first_faulted == kDrives) first_faulted = i;
    if (faulted || st == DriveState::kQuickStopActive || st == DriveState::kNotReadyToSwitchOn ||
        st == DriveState::kUnknown)
      all_clear = false;
    if (st != DriveState::kOperationEnabled || image_.in[i].mode_display != mode::kCyclicSyncTorque)
      all_enabled = false;
    if (phase_ != PortPhase::kResetFaults && report_.fresh[i]) {
      if (faulted) enter_safe(SafeReason::kDriveFault, i);
      else if (st == DriveState::kQuickStopActive) enter_safe(SafeReason::kQuickStop, i);
      else if (phase_ == PortPhase::kOperational &&
               (st != DriveState::kOperationEnabled || image_.in[i].mode_display != mode::kCyclicSyncTorque))
        enter_safe(SafeReason::kLeftOperation, i);
    }
  }
  if (phase_ == PortPhase::kSafe) return;

  if (phase_ == PortPhase::kResetFaults) {
    if (all_seen && all_clear) {
      phase_ = PortPhase::kBringUp;
      phase_cycles_ = 0;
    } else if (phase_cycles_ >= config_.reset_timeout_cycles) {
      if (!all_seen) {
        std::size_t i = 0;
        while (i < kDrives && ever_fresh_[i]) ++i;
        enter_safe(SafeReason::kLostInputs, i);
      } else {
        enter_safe(SafeReason::kDriveFault, first_faulted);
      }
    }
  } else if (phase_ == PortPhase::kBringUp) {
    if (all_enabled) {
      phase_ = PortPhase::kOperational;
      phase_cycles_ = 0;
    } else if (phase_cycles_ >= config_.bringup_timeout_cycles) {
      enter_safe(SafeReason::kBringUpTimeout, kDrives);
    }
  }
}

void Cia402RobotPort::compute_controlwords() noexcept {
  // Bring-up in order: drive i is enabled only once drives 0..i-1 are operation enabled.
  std::size_t first_not_enabled = kDrives;
  for (std::size_t i = 0; i < kDrives; ++i) {
    if (state_[i] != DriveState::kOperationEnabled) {
      first_not_enabled = i;
      break;
    }
  }
  for (std::size_t i = 0; i < kDrives; ++i) {
    RxPdo& out = image_.out[i];
    const std::uint16_t prev = out.controlword;
    out.mode = mode::kCyclicSyncTorque;
    switch (phase_) {
      case PortPhase::kResetFaults:
        out.controlword = next_controlword(state_[i], DriveTarget::kDisabled, prev, true);
        out.target_torque = 0;
        break;
      case PortPhase::kBringUp:
        out.controlword = i <= first_not_enabled
                              ? next_controlword(state_[i], DriveTarget::kOperationEnabled, prev, false)
                              : controlword::kDisableVoltage;
        out.target_torque = 0;
        break;
      case PortPhase::kOperational:
        out.controlword = controlword::kEnableOperation;
        break;
      case PortPhase::kSafe:
        out.controlword = next_controlword(state_[i], DriveTarget::kDisabled, prev, false);
        out.target_torque = 0;
        break;
    }
  }
}

void Cia402RobotPort::fill_state(RobotState& state) const noexcept {
  for (std::size_t a = 0; a < kArms; ++a) {
    ArmMeasurement& m = state.arm[a];
    bool all_fresh = true;
    for (std::size_t j = 0; j < kJointsPerArm; ++j) {
      const std::size_t i = a * kJointsPerArm + j;
      m.q(Eigen::Index(j)) = q_[i];
      m.qd(Eigen::Index(j)) = qd_[i];
      m.tau_measured(Eigen::Index(j)) = tau_[i];
      if (!report_.fresh[i]) all_fresh = false;
    }
    m.tau_external.setZero();
    m.has_tau_measured = true;
    m.has_tau_external = false;
    if (phase_ == PortPhase::kSafe) m.status = ArmStatus::kFault;
    else if (!all_fresh) m.status = ArmStatus::kOffline;
    else if (phase_ == PortPhase::kOperational) m.status = ArmStatus::kCommanding;
    else m.status = ArmStatus::kMonitoring;
  }
  state.time_s = double(cycle_) * config::kControlPeriod_s;
  state.cycle = cycle_;
  state.missed_cycles = missed_;
}

Status Cia402RobotPort::read(RobotState& state) noexcept {
  if (config_.pacer != nullptr) config_.pacer->wait_next_cycle();
  if (!started_) {
    enter_safe(SafeReason::kNone, kDrives);
    fill_state(state);
    return Status::kWrongState;
  }
  if (cycle_open_) {
    // The previous cycle got no valid command: the drives hold the last outputs (sent again).
    ++missed_;
    if (++consecutive_missed_ > config_.max_missed_commands) enter_safe(SafeReason::kMissedCommands, kDrives);
    if (phase_ == PortPhase::kSafe) compute_controlwords();
    if (!ok(link_.send_outputs(image_))) enter_safe(SafeReason::kCarrierError, kDrives);
    ++cycle_;
  }
  report_ = LinkReport{};
  if (!ok(link_.receive_inputs(image_, report_))) {
    report_ = LinkReport{};
    enter_safe(SafeReason::kCarrierError, kDrives);
  }
  supervise();
  compute_controlwords();
  fill_state(state);
  ++phase_cycles_;
  cycle_open_ = true;
  return phase_ == PortPhase::kSafe ? Status::kWrongState : Status::kOk;
}

Status Cia402RobotPort::write(const RobotCommand& command) noexcept {
  if (!cycle_open_) return Status::kWrongState;
  Status result = Status::kOk;
  if (phase_ == PortPhase::kSafe) {
    zero_torque();
    result = Status::kWrongState;
  } else if (!command.tau.allFinite()) {
    return Status::kNonFinite;  // nothing applied; the cycle stays open and counts as missed
  } else if (phase_ != PortPhase::kOperational) {
    zero_torque();  // torque is refused until every drive is operation enabled
    result = Status::kNotReady;
  } else {
    bool clipped = false;
    for (std::size_t i = 0; i < kDrives; ++i) {
      const Status s = torque_permille(config_.scaling[i], command.tau(Eigen::Index(i)), image_.out[i].target_torque);
      if (s == Status::kSaturated) clipped = true;
    }
    if (clipped) {
      ++saturated_;
      result = Status::kSaturated;
    }
  }
  consecutive_missed_ = 0;
  cycle_open_ = false;
  ++cycle_;
  if (!ok(link_.send_outputs(image_))) {
    enter_safe(SafeReason::kCarrierError, kDrives);
    return Status::kWrongState;
  }
  return result;
}

}  // namespace coop::hal::cia402
