// The robot port: the one small interface between coop's 1 kHz control loop and a robot (simulated,
// KUKA FRI, CiA 402 drives over a fieldbus). ros2_control's read()/write() cycle with libfranka's
// explicitness; no heap, no exceptions, fixed-size data. The full contract is docs/robot-port.md.
//
//   RobotState state;  RobotCommand command;
//   while (running) {
//     if (!ok(port.read(state))) { ...safe reaction... }   // opens cycle k: the measurement of cycle k
//     command.tau = law(state);                             // the controller, bounded time
//     (void)port.write(command);                            // closes cycle k: applied until cycle k+1
//   }
#pragma once

#include <cstdint>

#include "coop/config.hpp"
#include "coop/math/types.hpp"
#include "coop/status.hpp"

namespace coop::hal {

inline constexpr std::size_t kArms = config::kArms;                ///< 2
inline constexpr std::size_t kJointsPerArm = config::kJointsPerArm;  ///< 7
inline constexpr std::size_t kJoints = config::kJoints;            ///< 14: arm 1 joints 0..6, arm 2 7..13

/// What an arm's transport reports about the arm (one per arm, every cycle).
enum class ArmStatus : std::uint8_t {
  kOffline = 0,  ///< no measurement from this arm in this cycle (values are the last good ones)
  kMonitoring,   ///< measured, but commands are not applied (start-up, FRI monitor mode, drives not enabled)
  kCommanding,   ///< measured, and the last written torque is applied
  kFault,        ///< the arm stopped (brakes, drive fault, lost link): needs an explicit re-enable
};

/// Short, stable text for an arm status. Never null.
const char* to_string(ArmStatus status) noexcept;

/// The measured state of one arm in one cycle. Joint order 1..7; SI units.
struct ArmMeasurement {
  Vec7 q = Vec7::Zero();             ///< joint positions [rad]
  Vec7 qd = Vec7::Zero();            ///< joint velocities [rad/s]
  Vec7 tau_measured = Vec7::Zero();  ///< joint torques measured at the joints [Nm] (valid if has_tau_measured)
  /// Torques on the joints from outside the arm (the carried object, the person, contacts) [Nm],
  /// as estimated or known by the transport (valid if has_tau_external). Sign: torque acting on the arm.
  Vec7 tau_external = Vec7::Zero();
  bool has_tau_measured = false;
  bool has_tau_external = false;
  ArmStatus status = ArmStatus::kOffline;
};

/// The measured state of both arms in one cycle.
struct RobotState {
  ArmMeasurement arm[kArms];
  double time_s = 0.0;       ///< time stamp of the measurement on the port's clock [s] (sim: simulated time)
  std::uint64_t cycle = 0;   ///< index of the cycle this measurement opens (0, 1, 2, ...)
  std::uint32_t missed_cycles = 0;  ///< cycles so far in which no valid command arrived in time (total)
  /// Both arms measured and applying commands.
  [[nodiscard]] bool commanding() const noexcept {
    return arm[0].status == ArmStatus::kCommanding && arm[1].status == ArmStatus::kCommanding;
  }
};

/// The command of one cycle: joint torques of both arms [Nm], arm 1 joints 0..6, arm 2 joints 7..13.
/// The torque is the controller's full torque (the arm's gravity included); transports whose robot
/// compensates gravity itself (FRI) subtract their own model's gravity before sending.
struct RobotCommand {
  Vec14 tau = Vec14::Zero();
};

/// The robot-port interface. Every transport implements exactly these two calls.
///
/// Cycle contract (docs/robot-port.md):
///  - One read() then one write() per control period (config::kControlPeriod_s). read() opens cycle k and
///    returns its measurement; write() closes cycle k. The command is applied from then until the next
///    write() (zero-order hold).
///  - read() may block until the cycle's measurement is there (real transports, paced simulation) or
///    return at once (simulated time).
///  - A cycle without a valid write() before the next read() is a missed cycle: it is counted in
///    RobotState::missed_cycles, and the transport holds the last valid command. More than the transport's
///    documented limit of consecutive missed cycles puts the arms into ArmStatus::kFault.
///  - write() checks every value: a non-finite torque is rejected (kNonFinite, the cycle counts as missed,
///    nothing of it is applied); a torque beyond the joint's limit is clipped to it and kSaturated returned.
///  - write() without a preceding read() in the same cycle returns kWrongState and applies nothing.
///  - Neither call allocates, throws or blocks for longer than one control period.
class RobotPort {
 public:
  /// Open the next cycle: fill `state` with its measurement. kOk, or kWrongState when the port is in
  /// fault (state still filled with the last values and the arm statuses).
  [[nodiscard]] virtual Status read(RobotState& state) noexcept = 0;
  /// Close the current cycle with `command` (see the contract above).
  [[nodiscard]] virtual Status write(const RobotCommand& command) noexcept = 0;
  /// Leave ArmStatus::kFault: the transport's start-up runs again (FRI: monitor, quality, command; CiA 402:
  /// fault reset, then enable in order; the simulation: zero torque held). Call between a write() and the
  /// next read(). kOk when the start-up began again; kWrongState in an open cycle or when the transport is
  /// not in a state it restarts from (FRI: not in its safe state).
  [[nodiscard]] virtual Status reenable() noexcept = 0;
  /// End commanding under control; call it after each write() until it returns kOk (kBusy: the robot has not
  /// stopped yet). FRI: the start request is cleared in the KRL data (the KRL program calls friStop) and an
  /// arm still in COMMAND keeps getting the controller's torque; then the KRCs hold the arms (kMonitoring).
  /// CiA 402: quick stop, then disable voltage, zero torque (kFault). The simulation: the brakes (kFault).
  /// reenable() starts over.
  [[nodiscard]] virtual Status request_stop() noexcept = 0;

 protected:
  RobotPort() = default;
  ~RobotPort() = default;  // not owned through the interface; no virtual destructor needed
  RobotPort(const RobotPort&) = default;
  RobotPort& operator=(const RobotPort&) = default;
};

/// Something that paces cycles (e.g. hal::PeriodicPacer, coop/hal/posix/periodic_pacer.hpp): wait_next_cycle() returns at the
/// start of the next control period. A port given one calls it at the start of read().
class CyclePacer {
 public:
  virtual void wait_next_cycle() noexcept = 0;

 protected:
  CyclePacer() = default;
  ~CyclePacer() = default;
  CyclePacer(const CyclePacer&) = default;
  CyclePacer& operator=(const CyclePacer&) = default;
};

}  // namespace coop::hal
