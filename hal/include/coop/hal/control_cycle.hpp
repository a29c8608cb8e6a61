// The 1 ms cycle of coop's control loop, in one place (libfranka's loop that owns read/limit/write, on
// ros2_control's read()/write()): read the port, turn the robot state into the controller's input with each
// arm's status, tick the controller, write its torque. The policy for an arm's status is the controller's
// (Controller::tick, docs/robot-port.md "What the controller does with an arm's status"); this class maps
// hal::ArmStatus onto it and counts what a log wants to know.
//
//   hal::ControlCycle cycle;
//   while (running) {
//     (void)cycle.read(port);            // opens cycle k
//     ... what must happen before the torque is known (a simulated person, a log) ...
//     (void)cycle.control(controller);   // the controller's tick, bounded time
//     (void)cycle.write(port);           // closes cycle k
//   }
//
// or cycle.run(port, controller) for the three in a row. No heap, no exceptions, bounded time.
//
// The controller's learning runs outside its tick (Controller::background_step). Where it runs is the
// cycle's schedule: BackgroundSchedule::kElsewhere (a real-time loop: a lower-priority thread or the board's
// main loop calls background_step) or kBeforeEachTick (simulation and tests: one unit of at most
// config::kEncodeSamplesPerSlice samples in every cycle, between read and the tick, so a run is
// reproducible bit for bit whatever the machine does).
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/controller/controller.hpp"
#include "coop/hal/robot_port.hpp"
#include "coop/status.hpp"

namespace coop::hal {

/// kOffline -> kStale, kMonitoring -> kMonitoring, kCommanding -> kCommanding, kFault -> kStopped.
[[nodiscard]] ArmLink to_arm_link(ArmStatus status) noexcept;

/// The controller's input from the port's state: the joints of arm 1 then arm 2, and each arm's link.
void to_controller_input(const RobotState& state, ControllerInput& in) noexcept;

/// What the cycles have seen since the ControlCycle was made (or reset()).
struct CycleCounters {
  std::uint64_t cycles = 0;            ///< cycles opened by read()
  std::uint64_t read_refused = 0;      ///< read() returned an error (the port is in fault; arms kFault)
  std::uint64_t stale_arm_cycles = 0;  ///< cycles with at least one arm's measurement stale (kOffline)
  std::uint64_t saturated = 0;         ///< write() clipped the torque to the joints' limits (kSaturated)
  std::uint64_t write_refused = 0;     ///< write() refused the torque (anything but kOk, kSaturated, kNotReady)
  std::uint64_t not_applied = 0;       ///< write() returned kNotReady (the transport's start-up)
  std::uint64_t controller_faulted = 0;  ///< ticks that ended in ControllerState::kFaulted
  std::uint64_t background_units = 0;    ///< background units run by control() (kBeforeEachTick)
};

enum class BackgroundSchedule : std::uint8_t {
  kElsewhere,       ///< control() only ticks; the learning runs in another context
  kBeforeEachTick,  ///< control() runs one background unit, then the tick (deterministic simulation)
};

class ControlCycle {
 public:
  explicit ControlCycle(BackgroundSchedule schedule = BackgroundSchedule::kElsewhere) noexcept : schedule_(schedule) {}

  /// Opens the cycle: port.read() and the controller's input from the state. Returns read()'s status;
  /// on an error the state still carries the arms' statuses (kFault), so control() runs the policy.
  [[nodiscard]] Status read(RobotPort& port) noexcept;
  /// The controller's tick on this cycle's input (after one background unit with kBeforeEachTick). Returns the
  /// tick's status.
  [[nodiscard]] Status control(Controller& controller) noexcept;
  /// Closes the cycle with the tick's torque. Returns write()'s status (kSaturated is counted, not fatal).
  [[nodiscard]] Status write(RobotPort& port) noexcept;
  /// read(), control(), write(); returns the first error of read() or write() (kSaturated counts as kOk).
  [[nodiscard]] Status run(RobotPort& port, Controller& controller) noexcept;

  [[nodiscard]] const RobotState& state() const noexcept { return state_; }
  [[nodiscard]] const ControllerInput& input() const noexcept { return input_; }
  [[nodiscard]] const ControllerOutput& output() const noexcept { return output_; }
  [[nodiscard]] const RobotCommand& command() const noexcept { return command_; }
  [[nodiscard]] const CycleCounters& counters() const noexcept { return counters_; }
  /// Samples or grid points the background unit of this cycle processed (kBeforeEachTick).
  [[nodiscard]] std::size_t background_work() const noexcept { return background_work_; }
  [[nodiscard]] BackgroundSchedule schedule() const noexcept { return schedule_; }
  void reset_counters() noexcept { counters_ = CycleCounters{}; }

 private:
  BackgroundSchedule schedule_;
  std::size_t background_work_ = 0;
  RobotState state_{};
  ControllerInput input_{};
  ControllerOutput output_{};
  RobotCommand command_{};
  CycleCounters counters_{};
};

}  // namespace coop::hal
