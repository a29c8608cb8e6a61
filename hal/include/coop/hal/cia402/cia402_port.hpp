// The robot port over 14 CiA 402 torque drives, independent of the fieldbus: a ProcessDataLink moves the
// process image (CANopen over SocketCAN: hal/can; EtherCAT-style: hal/ethercat; a production master such as
// SOEM or IgH behind the same interface: docs/fieldbus.md, "Adapter boundary").
//
// Bring-up: after construction (or reenable()) the port resets faulted drives (a rising edge of controlword
// bit 7), then enables the drives one after the other, drive i only once drives 0..i-1 report operation
// enabled in CST mode (10). Until all 14 do, write() applies no torque (kNotReady) and the arms report
// kMonitoring. Then torque is commanded (kCommanding).
// Safe state: any drive in fault / fault reaction / quick stop, a drive leaving operation enabled, a fault
// reported by the link (EMCY, heartbeat, bad-cycle limit), more than max_missed_inputs consecutive cycles
// without a drive's inputs, more than max_missed_commands consecutive cycles without a valid write(), or a
// bring-up that does not finish in time. Then every drive gets quick stop / disable voltage with zero
// target torque, both arms report kFault, read() and write() return kWrongState; reenable() starts over.
// No heap, no exceptions, bounded time per call (plus what the link's receive waits).
#pragma once

#include <cstdint>

#include "coop/hal/cia402/drive.hpp"
#include "coop/hal/cia402/process_image.hpp"
#include "coop/hal/cia402/scaling.hpp"
#include "coop/hal/robot_port.hpp"

namespace coop::hal::cia402 {

/// What the link says about one cycle's inputs.
struct LinkReport {
  bool fresh[kDrives] = {};        ///< drive i's inputs arrived this cycle (else image.in[i] is unchanged)
  bool drive_fault[kDrives] = {};  ///< the link saw a fault of drive i (CANopen EMCY, heartbeat lost/wrong)
  std::uint16_t error_code[kDrives] = {};  ///< EMCY error code (0 = none)
  bool link_failed = false;        ///< the link gave up (EtherCAT bad cycles over the limit, carrier error)
};

/// A monotonic clock for the links' receive deadlines (host: cia402/posix/monotonic_clock.hpp; board: a timer).
class MonotonicClock {
 public:
  [[nodiscard]] virtual std::int64_t now_ns() noexcept = 0;

 protected:
  MonotonicClock() = default;
  ~MonotonicClock() = default;
  MonotonicClock(const MonotonicClock&) = default;
  MonotonicClock& operator=(const MonotonicClock&) = default;
};

/// The fieldbus below the port (the adapter boundary). One receive_inputs() then one send_outputs() per cycle.
class ProcessDataLink {
 public:
  /// Open the cycle: bring this cycle's inputs into image.in and say which are fresh. A lost or late frame is
  /// not an error of the call: it shows as fresh[i] = false. Errors of the carrier itself: a status.
  [[nodiscard]] virtual Status receive_inputs(ProcessImage& image, LinkReport& report) noexcept = 0;
  /// Close the cycle: transmit image.out (CANopen: the RPDOs; EtherCAT: kept for the next exchange).
  [[nodiscard]] virtual Status send_outputs(const ProcessImage& image) noexcept = 0;
  /// Start (or restart after a safe state) the bus: NMT start, slave state OP, counters cleared.
  [[nodiscard]] virtual Status start() noexcept = 0;

 protected:
  ProcessDataLink() = default;
  ~ProcessDataLink() = default;
  ProcessDataLink(const ProcessDataLink&) = default;
  ProcessDataLink& operator=(const ProcessDataLink&) = default;
};

enum class PortPhase : std::uint8_t { kResetFaults, kBringUp, kOperational, kSafe };
enum class SafeReason : std::uint8_t {
  kNone = 0,
  kDriveFault,        ///< a statusword showed fault reaction active / fault
  kQuickStop,         ///< a statusword showed quick stop active
  kLeftOperation,     ///< a drive left operation enabled (or CST mode) while commanding
  kLinkFault,         ///< EMCY, heartbeat or the link's own limit
  kLostInputs,        ///< a drive's inputs missing for more than max_missed_inputs cycles
  kMissedCommands,    ///< more than max_missed_commands cycles without a valid write()
  kBringUpTimeout,    ///< bring-up did not finish within bringup_timeout_cycles
  kCarrierError,      ///< the link's receive/send failed
  kStopRequested,     ///< request_stop(): the program ends commanding
};
const char* to_string(PortPhase phase) noexcept;
const char* to_string(SafeReason reason) noexcept;

struct Cia402PortConfig {
  JointScaling scaling[kDrives] = {};  ///< see lwr4_config()
  std::uint32_t max_missed_inputs = 10;     ///< consecutive cycles without a drive's inputs tolerated
  std::uint32_t max_missed_commands = 20;   ///< consecutive cycles without a valid write() tolerated
  std::uint32_t reset_timeout_cycles = 100; ///< cycles for faulted drives to clear at (re-)enable
  std::uint32_t bringup_timeout_cycles = 2000;
  CyclePacer* pacer = nullptr;              ///< paces read(); nullptr: the link's receive paces
};

/// The LWR-4 defaults: lwr4_scaling(j) for every joint.
[[nodiscard]] Cia402PortConfig lwr4_config() noexcept;

class Cia402RobotPort final : public RobotPort {
 public:
  /// The config is checked by start() (kInvalidArgument: the port stays in safe state).
  Cia402RobotPort(ProcessDataLink& link, const Cia402PortConfig& config) noexcept : link_(link), config_(config) {}

  /// Start bring-up: link start, then reset faults and enable the drives in order. Call once before the
  /// first read(), and again (as reenable()) after a safe state, between a write() and the next read().
  [[nodiscard]] Status start() noexcept;
  [[nodiscard]] Status reenable() noexcept override { return start(); }
  /// The safe state on request (SafeReason::kStopRequested: quick stop / disable voltage, zero torque); kOk
  /// once no drive reports operation enabled any more.
  [[nodiscard]] Status request_stop() noexcept override;

  [[nodiscard]] Status read(RobotState& state) noexcept override;
  [[nodiscard]] Status write(const RobotCommand& command) noexcept override;

  [[nodiscard]] PortPhase phase() const noexcept { return phase_; }
  [[nodiscard]] SafeReason safe_reason() const noexcept { return reason_; }
  [[nodiscard]] std::size_t safe_drive() const noexcept { return reason_drive_; }  ///< drive that caused it
  [[nodiscard]] std::uint64_t safe_cycle() const noexcept { return safe_cycle_; }  ///< cycle it was entered
  [[nodiscard]] DriveState drive_state(std::size_t i) const noexcept { return state_[i]; }
  [[nodiscard]] const ProcessImage& image() const noexcept { return image_; }
  [[nodiscard]] const LinkReport& last_report() const noexcept { return report_; }
  [[nodiscard]] std::uint64_t cycle() const noexcept { return cycle_; }
  [[nodiscard]] std::uint32_t missed_commands() const noexcept { return missed_; }
  [[nodiscard]] std::uint32_t saturated_cycles() const noexcept { return saturated_; }

 private:
  void enter_safe(SafeReason reason, std::size_t drive) noexcept;
  void supervise() noexcept;
  void compute_controlwords() noexcept;
  void fill_state(RobotState& state) const noexcept;
  void zero_torque() noexcept;

  ProcessDataLink& link_;
  Cia402PortConfig config_;
  ProcessImage image_{};
  LinkReport report_{};
  DriveState state_[kDrives] = {};
  std::uint32_t missing_[kDrives] = {};
  bool ever_fresh_[kDrives] = {};
  double q_[kDrives] = {};
  double qd_[kDrives] = {};
  double tau_[kDrives] = {};
  PortPhase phase_ = PortPhase::kSafe;
  SafeReason reason_ = SafeReason::kNone;
  std::size_t reason_drive_ = 0;
  std::uint64_t safe_cycle_ = 0;
  std::uint64_t cycle_ = 0;
  std::uint32_t phase_cycles_ = 0;
  std::uint32_t missed_ = 0;
  std::uint32_t consecutive_missed_ = 0;
  std::uint32_t saturated_ = 0;
  bool cycle_open_ = false;
  bool started_ = false;
};

}  // namespace coop::hal::cia402
