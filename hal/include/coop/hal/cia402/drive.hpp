// CiA 402 drive profile (IEC 61800-7-201): the power drive state machine seen from both sides.
//  - master side: decode the statusword (0x6041) into a DriveState and choose the controlword (0x6040)
//    that moves the drive one step toward a target state (next_controlword);
//  - device side: DriveDevice, the state machine a drive runs on the controlwords it receives (used by the
//    simulated drives of tools/cia402-drive-sim and by the tests as the reference).
// No heap, no exceptions, bounded time: usable on the board. Table: docs/fieldbus.md, "CiA 402".
#pragma once

#include <cstdint>

namespace coop::hal::cia402 {

/// The eight states of the CiA 402 power drive state machine, plus kUnknown for a statusword that matches
/// none of the table's patterns.
enum class DriveState : std::uint8_t {
  kNotReadyToSwitchOn = 0,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,
};

/// Short, stable text ("operation enabled", ...). Never null.
const char* to_string(DriveState state) noexcept;

/// Statusword (0x6041) bits.
namespace statusword {
inline constexpr std::uint16_t kReadyToSwitchOn = 1u << 0;
inline constexpr std::uint16_t kSwitchedOn = 1u << 1;
inline constexpr std::uint16_t kOperationEnabled = 1u << 2;
inline constexpr std::uint16_t kFault = 1u << 3;
inline constexpr std::uint16_t kVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kQuickStop = 1u << 5;  ///< 0 = quick stop active (low active)
inline constexpr std::uint16_t kSwitchOnDisabled = 1u << 6;
inline constexpr std::uint16_t kWarning = 1u << 7;
inline constexpr std::uint16_t kRemote = 1u << 9;
inline constexpr std::uint16_t kTargetReached = 1u << 10;
}  // namespace statusword

/// Controlword (0x6040) commands and bits.
namespace controlword {
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kDisableOperation = 0x0007;  ///< same bits as switch on (from operation enabled)
inline constexpr std::uint16_t kEnableOperation = 0x000F;   ///< also "switch on + enable operation"
inline constexpr std::uint16_t kDisableVoltage = 0x0000;    ///< bit 1 = 0
inline constexpr std::uint16_t kQuickStop = 0x0002;         ///< bits 2..1 = 01
inline constexpr std::uint16_t kFaultReset = 0x0080;        ///< acts on the rising edge of bit 7
}  // namespace controlword

/// Modes of operation (0x6060 / display 0x6061).
namespace mode {
inline constexpr std::int8_t kHoming = 6;
inline constexpr std::int8_t kCyclicSyncPosition = 8;
inline constexpr std::int8_t kCyclicSyncVelocity = 9;
inline constexpr std::int8_t kCyclicSyncTorque = 10;  ///< CST: the mode coop uses
}  // namespace mode

/// Decode a statusword with the CiA 402 table (x = don't care; bits 4, 7..15 are ignored).
[[nodiscard]] DriveState decode_statusword(std::uint16_t sw) noexcept;

/// The statusword a drive in `state` reports (the table's pattern; voltage-enabled and remote bits set
/// where a powered drive sets them). kUnknown encodes as 0xFFFF (matches no pattern... of a real drive).
[[nodiscard]] std::uint16_t encode_statusword(DriveState state) noexcept;

/// Device-side meaning of a controlword (bit 7 handled separately as the fault-reset edge).
enum class Command : std::uint8_t {
  kShutdown,
  kSwitchOn,          ///< 0xxx 0111: switch on, or disable operation when operation is enabled
  kEnableOperation,   ///< 0xxx 1111: enable operation, or switch on + enable operation when ready
  kDisableVoltage,
  kQuickStop,
  kFaultReset,        ///< bit 7 set (other bits don't care)
};
[[nodiscard]] Command decode_controlword(std::uint16_t cw) noexcept;

/// Where the master wants a drive to be.
enum class DriveTarget : std::uint8_t {
  kOperationEnabled,  ///< bring up: shutdown, switch on, enable operation
  kDisabled,          ///< the safe state: quick stop when operation is enabled, else disable voltage
};

/// Master side: the controlword that moves a drive reported in `observed` one step toward `target`.
/// previous_controlword: what was sent last cycle (for the fault-reset edge). allow_fault_reset: a drive
/// in Fault is reset (0 then 0x80, a rising edge of bit 7, cleared again afterwards) only when true; else it
/// gets disable voltage and stays in Fault.
[[nodiscard]] std::uint16_t next_controlword(DriveState observed, DriveTarget target,
                                             std::uint16_t previous_controlword,
                                             bool allow_fault_reset) noexcept;

/// Device side: the state machine a CiA 402 drive runs. One apply() per received controlword, one step()
/// per cycle for the automatic transitions (0/1 after power-on, 12 when the quick stop has completed,
/// 14 when the fault reaction has completed).
class DriveDevice {
 public:
  struct Options {
    /// Cycles a quick stop takes before the drive reaches switch on disabled (transition 12).
    std::uint16_t quick_stop_cycles = 2;
    /// Cycles of the fault reaction (transition 14).
    std::uint16_t fault_reaction_cycles = 1;
    /// Quick stop option code 5..8 behaviour: enable operation in quick stop active returns to
    /// operation enabled (transition 16). Off: option code 2 (the drive ends in switch on disabled).
    bool quick_stop_can_resume = false;
  };

  DriveDevice() noexcept = default;
  explicit DriveDevice(const Options& options) noexcept : options_(options) {}

  /// Power on: not ready to switch on (transition 0); the first step() completes the self test (1).
  void power_on() noexcept;
  /// A received controlword; returns the CiA 402 transition number taken (0 = none).
  int apply(std::uint16_t cw) noexcept;
  /// One cycle of time for the automatic transitions; returns the transition number taken (0 = none).
  int step() noexcept;
  /// A fault occurs (transition 13, from any state): fault reaction active, then fault.
  void raise_fault(std::uint16_t error_code) noexcept;
  void set_mode(std::int8_t m) noexcept { mode_ = m; }

  [[nodiscard]] DriveState state() const noexcept { return state_; }
  [[nodiscard]] std::uint16_t statusword() const noexcept { return encode_statusword(state_); }
  [[nodiscard]] std::int8_t mode_display() const noexcept { return mode_; }
  [[nodiscard]] std::uint16_t error_code() const noexcept { return error_code_; }
  /// The drive applies the target torque: operation enabled in cyclic synchronous torque mode.
  [[nodiscard]] bool torque_enabled() const noexcept {
    return state_ == DriveState::kOperationEnabled && mode_ == mode::kCyclicSyncTorque;
  }

 private:
  Options options_{};
  DriveState state_ = DriveState::kNotReadyToSwitchOn;
  std::uint16_t last_cw_ = 0;
  std::uint16_t timer_ = 0;
  std::uint16_t error_code_ = 0;
  std::int8_t mode_ = 0;
};

}  // namespace coop::hal::cia402
