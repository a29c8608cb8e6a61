#include "coop/hal/cia402/drive.hpp"

namespace coop::hal::cia402 {

const char* to_string(DriveState state) noexcept {
  switch (state) {
    case DriveState::kNotReadyToSwitchOn: return "not ready to switch on";
    case DriveState::kSwitchOnDisabled: return "switch on disabled";
    case DriveState::kReadyToSwitchOn: return "ready to switch on";
    case DriveState::kSwitchedOn: return "switched on";
    case DriveState::kOperationEnabled: return "operation enabled";
    case DriveState::kQuickStopActive: return "quick stop active";
    case DriveState::kFaultReactionActive: return "fault reaction active";
    case DriveState::kFault: return "fault";
    case DriveState::kUnknown: break;
  }
  return "unknown";
}

DriveState decode_statusword(std::uint16_t sw) noexcept {
  // The table of CiA 402 (x = don't care): bits 0..3, 5 and 6 decide.
  switch (sw & 0x4Fu) {
    case 0x00u: return DriveState::kNotReadyToSwitchOn;  // x0xx 0000
    case 0x40u: return DriveState::kSwitchOnDisabled;    // x1xx 0000
    case 0x0Fu: return DriveState::kFaultReactionActive; // x0xx 1111
    case 0x08u: return DriveState::kFault;               // x0xx 1000
    default: break;
  }
  switch (sw & 0x6Fu) {
    case 0x21u: return DriveState::kReadyToSwitchOn;     // x01x 0001
    case 0x23u: return DriveState::kSwitchedOn;          // x01x 0011
    case 0x27u: return DriveState::kOperationEnabled;    // x01x 0111
    case 0x07u: return DriveState::kQuickStopActive;     // x00x 0111
    default: break;
  }
  return DriveState::kUnknown;
}

std::uint16_t encode_statusword(DriveState state) noexcept {
  using namespace statusword;
  switch (state) {
    case DriveState::kNotReadyToSwitchOn: return 0x0000u;
    case DriveState::kSwitchOnDisabled: return std::uint16_t(0x0040u | kRemote);
    case DriveState::kReadyToSwitchOn: return std::uint16_t(0x0021u | kVoltageEnabled | kRemote);
    case DriveState::kSwitchedOn: return std::uint16_t(0x0023u | kVoltageEnabled | kRemote);
    case DriveState::kOperationEnabled: return std::uint16_t(0x0027u | kVoltageEnabled | kRemote);
    case DriveState::kQuickStopActive: return std::uint16_t(0x0007u | kVoltageEnabled | kRemote);
    case DriveState::kFaultReactionActive: return std::uint16_t(0x000Fu | kRemote);
    case DriveState::kFault: return std::uint16_t(0x0008u | kRemote);
    case DriveState::kUnknown: break;
  }
  return 0xFFFFu;
}

Command decode_controlword(std::uint16_t cw) noexcept {
  if ((cw & 0x0080u) != 0) return Command::kFaultReset;
  if ((cw & 0x0002u) == 0) return Command::kDisableVoltage;       // 0xxx xx0x
  if ((cw & 0x0006u) == 0x0002u) return Command::kQuickStop;     // 0xxx x01x
  if ((cw & 0x0007u) == 0x0006u) return Command::kShutdown;      // 0xxx x110
  if ((cw & 0x000Fu) == 0x0007u) return Command::kSwitchOn;      // 0xxx 0111
  return Command::kEnableOperation;                               // 0xxx 1111
}

std::uint16_t next_controlword(DriveState observed, DriveTarget target, std::uint16_t previous_controlword,
                               bool allow_fault_reset) noexcept {
  using namespace controlword;
  if (observed == DriveState::kFault) {
    if (!allow_fault_reset) return kDisableVoltage;
    // Rising edge of bit 7: 0 first, then 0x80, then 0 again (cleared afterwards).
    return (previous_controlword & kFaultReset) != 0 ? kDisableVoltage : kFaultReset;
  }
  if (target == DriveTarget::kDisabled) {
    switch (observed) {
      case DriveState::kOperationEnabled:
      case DriveState::kQuickStopActive: return kQuickStop;
      default: return kDisableVoltage;
    }
  }
  switch (observed) {
    case DriveState::kSwitchOnDisabled: return kShutdown;
    case DriveState::kReadyToSwitchOn: return kSwitchOn;
    case DriveState::kSwitchedOn:
    case DriveState::kOperationEnabled: return kEnableOperation;
    case DriveState::kQuickStopActive: return kDisableVoltage;  // back through switch on disabled
    case DriveState::kNotReadyToSwitchOn:
    case DriveState::kFaultReactionActive:
    case DriveState::kFault:
    case DriveState::kUnknown: break;
  }
  return kDisableVoltage;
}

void DriveDevice::power_on() noexcept {
  state_ = DriveState::kNotReadyToSwitchOn;  // transition 0
  last_cw_ = 0;
  timer_ = 0;
  error_code_ = 0;
}

void DriveDevice::raise_fault(std::uint16_t error_code) noexcept {
  error_code_ = error_code;
  if (state_ == DriveState::kFault || state_ == DriveState::kFaultReactionActive) return;
  state_ = DriveState::kFaultReactionActive;  // transition 13
  timer_ = options_.fault_reaction_cycles;
}

int DriveDevice::step() noexcept {
  switch (state_) {
    case DriveState::kNotReadyToSwitchOn:
      state_ = DriveState::kSwitchOnDisabled;
      return 1;
    case DriveState::kFaultReactionActive:
      if (timer_ > 0) --timer_;
      if (timer_ == 0) {
        state_ = DriveState::kFault;
        return 14;
      }
      return 0;
    case DriveState::kQuickStopActive:
      if (timer_ > 0) --timer_;
      if (timer_ == 0) {
        state_ = DriveState::kSwitchOnDisabled;
        return 12;
      }
      return 0;
    default: return 0;
  }
}

int DriveDevice::apply(std::uint16_t cw) noexcept {
  const bool reset_edge = (cw & controlword::kFaultReset) != 0 && (last_cw_ & controlword::kFaultReset) == 0;
  last_cw_ = cw;
  const Command c = decode_controlword(cw);
  switch (state_) {
    case DriveState::kFault:
      if (reset_edge) {
        state_ = DriveState::kSwitchOnDisabled;
        error_code_ = 0;
        return 15;
      }
      return 0;
    case DriveState::kNotReadyToSwitchOn:
    case DriveState::kFaultReactionActive:
    case DriveState::kUnknown: return 0;  // automatic transitions only
    default: break;
  }
  if (c == Command::kFaultReset) return 0;  // bit 7 set: no other command is executed
  switch (state_) {
    case DriveState::kSwitchOnDisabled:
      if (c == Command::kShutdown) { state_ = DriveState::kReadyToSwitchOn; return 2; }
      return 0;
    case DriveState::kReadyToSwitchOn:
      if (c == Command::kSwitchOn) { state_ = DriveState::kSwitchedOn; return 3; }
      if (c == Command::kEnableOperation) { state_ = DriveState::kOperationEnabled; return 34; }  // 3 + 4
      if (c == Command::kDisableVoltage || c == Command::kQuickStop) {
        state_ = DriveState::kSwitchOnDisabled;
        return 7;
      }
      return 0;
    case DriveState::kSwitchedOn:
      if (c == Command::kEnableOperation) { state_ = DriveState::kOperationEnabled; return 4; }
      if (c == Command::kShutdown) { state_ = DriveState::kReadyToSwitchOn; return 6; }
      if (c == Command::kDisableVoltage || c == Command::kQuickStop) {
        state_ = DriveState::kSwitchOnDisabled;
        return 10;
      }
      return 0;
    case DriveState::kOperationEnabled:
      if (c == Command::kSwitchOn) { state_ = DriveState::kSwitchedOn; return 5; }
      if (c == Command::kShutdown) { state_ = DriveState::kReadyToSwitchOn; return 8; }
      if (c == Command::kDisableVoltage) { state_ = DriveState::kSwitchOnDisabled; return 9; }
      if (c == Command::kQuickStop) {
        state_ = DriveState::kQuickStopActive;
        timer_ = options_.quick_stop_cycles;
        return 11;
      }
      return 0;
    case DriveState::kQuickStopActive:
      if (c == Command::kDisableVoltage) { state_ = DriveState::kSwitchOnDisabled; return 12; }
      if (c == Command::kEnableOperation && options_.quick_stop_can_resume) {
        state_ = DriveState::kOperationEnabled;
        return 16;
      }
      return 0;
    default: return 0;
  }
}

}  // namespace coop::hal::cia402
