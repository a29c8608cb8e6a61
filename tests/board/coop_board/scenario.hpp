// The coop-board scenario: the whole controller of Algorithm 1 (coop::Controller) against the model-based
// plant (hal/sim ModelPlant, through the simulation robot port) and the scripted co-worker (hal/sim
// CoWorker), in static memory. The same source runs on the board (board_main.cpp: SysTick-driven 1 kHz
// loop, instruction counts per tick) and on the host (host_main.cpp); both print the same trace lines,
// which tests/board/compare_host_board.sh compares (docs/porting.md, "Same results as the host").
//
// Script (a short version of the experiment, so a QEMU run takes about a minute):
//   idle 0.2 s -> kinesthetic demonstration guided by the co-worker (about 4 s) -> encoding (sliced)
//   -> return to the start -> cooperative repetition 1 (co-worker repetition 0) with adaptation
//   -> return -> repetition 2 -> skill saved to and reloaded from the skill store blob.
// One cycle is split so the board can time the controller's tick and its background work apart:
//   sense()      port read, co-worker step, plate force            (the simulated robot and person)
//   background() one unit of Controller::background_step while learning is pending (the firmware's
//                background work: timed on its own)
//   control()    Controller::tick                                  (the firmware's control: what is timed)
//   actuate()    port write = plant step, the script's transitions  (the simulated robot)
// background() before control() in every cycle is the deterministic schedule of coop-sim and the tests
// (hal::BackgroundSchedule::kBeforeEachTick), so host and board compute the same run.
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/controller/controller.hpp"
#include "coop/hal/control_cycle.hpp"
#include "coop/hal/sim/coworker.hpp"
#include "coop/hal/sim/model_plant.hpp"
#include "coop/hal/sim/scene.hpp"
#include "coop/hal/sim/sim_robot_port.hpp"

namespace coop::board {

enum class Phase : std::uint8_t { kIdle, kDemonstrating, kEncoding, kReturning, kSettling, kCooperating, kDwell, kDone, kFailed };
const char* to_string(Phase phase) noexcept;

/// Trace output: one line every kTraceEvery ticks (torques, phase, nu) plus the learned skill at the end.
inline constexpr std::uint32_t kTraceEvery = 500;
/// Cooperative repetitions of the script.
inline constexpr std::uint32_t kRepetitions = 2;
/// Safety bound on the whole run [ticks].
inline constexpr std::uint32_t kMaxTicks = 60000;

class Scenario {
 public:
  Scenario() noexcept;

  /// Build scene, plant, port, controller and co-worker. Not for the tick. Prints errors itself.
  /// probe (board: the stack high-water mark) is called after each step with its name; may be null.
  [[nodiscard]] bool init(void (*probe)(const char* step) = nullptr) noexcept;

  void sense() noexcept;
  /// One background unit; returns the samples it processed (0: nothing pending).
  std::size_t background() noexcept;
  void control() noexcept;
  /// Returns false once the script is done (or failed).
  bool actuate() noexcept;

  [[nodiscard]] const ControllerOutput& output() const noexcept { return cycle_.output(); }
  [[nodiscard]] Phase phase() const noexcept { return phase_; }
  [[nodiscard]] bool failed() const noexcept { return phase_ == Phase::kFailed; }
  [[nodiscard]] std::uint32_t ticks() const noexcept { return tick_; }
  [[nodiscard]] const Controller& controller() const noexcept { return controller_; }

  /// Print the learned skill (and check the skill store round trip). Returns false on a failure.
  [[nodiscard]] bool finish() noexcept;

 private:
  void fail(const char* why) noexcept;
  void enter(Phase p) noexcept;
  void trace() noexcept;
  [[nodiscard]] Vec3 hole_position() const noexcept;

  hal::sim::SceneParams scene_{};
  hal::sim::ModelPlant& plant_;     // the simulated world: static objects of their own (scenario.cpp)
  hal::sim::SimRobotPort* port_ = nullptr;
  hal::sim::CoWorker& coworker_;
  hal::sim::CoWorkerOutput cw_out_{};
  bool coworker_active_ = false;
  Controller controller_{};
  hal::ControlCycle cycle_{};  // the port's state, the controller's input, output and command
  Phase phase_ = Phase::kIdle;
  std::uint32_t tick_ = 0;
  std::uint32_t phase_ticks_ = 0;
  std::uint32_t still_ticks_ = 0;
  std::uint32_t repetition_ = 0;  // cooperative repetitions started
};

/// The scenario object (large: give it static storage). Defined in scenario.cpp.
Scenario& scenario() noexcept;

}  // namespace coop::board
