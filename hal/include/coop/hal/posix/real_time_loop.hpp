// The 1 kHz loop of a host program that drives the robots (libfranka's loop that owns read/limit/write, on
// a POSIX real-time thread): one thread reads the port, applies the operator's commands between two cycles,
// ticks the controller and writes; nothing else. It never allocates, locks or makes a system call other than
// the port's own I/O and the clock's sleep: commands come in and answers, tick records go out through
// lock-free single-producer / single-consumer rings (SpscRing), and the controller's learning runs in a second,
// normal-priority thread (Controller::background_step, docs/controller.md "Learning outside the tick").
//
//   RealTimeLoop loop(port, controller);
//   if (!loop.start(config, why)) ...                  // the real-time setup is checked and reported
//   loop.post(LoopCommand::kStartDemonstration);       // from the console thread
//   LoopAnswer a; while (loop.answer(a)) ...           // each command's status, in order
//   TickRecord r; while (loop.record(r)) ...           // the writer thread's log (dropped when it lags)
//   loop.stop();                                       // joins both threads
//
// kClearFault re-enables the port when an arm reads as stopped (RobotPort::reenable(), after that cycle's
// write: the transport's start-up runs again), then clears the controller's fault as soon as no arm reads as
// stopped; its answer comes then (kOk), or after kClearCycles (kNotReady: the arms stayed stopped).
//
// Overruns: a cycle whose work (from the measurement read to the end of write) takes longer than the period,
// or whose wake-up is a whole period late, counts as one.
#pragma once

#include <atomic>
#include <memory>
#include <cstdint>
#include <string>
#include <thread>

#include "coop/controller/controller.hpp"
#include "coop/hal/control_cycle.hpp"
#include "coop/hal/robot_port.hpp"
#include "coop/hal/spsc_ring.hpp"
#include "coop/platform/posix/periodic_clock.hpp"

namespace coop::hal::posix {

/// An operator's command, applied by the loop's thread between two cycles (the Controller's API).
enum class LoopCommand : std::uint8_t {
  kStartDemonstration,
  kStopDemonstration,
  kStartRepetition,
  kStartReturn,
  kAbort,
  kClearFault,
  /// Copy the active skill into the loop's snapshot (skill_snapshot()): the Controller's skill may only be read
  /// on the loop's thread. kNotReady when there is no skill.
  kSnapshotSkill,
  /// End commanding under control: the controller holds (Controller::abort() from a motion), then the port's
  /// request_stop() after every write until the robot confirms (kOk) or kStopCycles passed (kBusy).
  kStopRobot,
};
[[nodiscard]] const char* to_string(LoopCommand command) noexcept;

/// What a command did: the Controller's status (kWrongState with the state that forbade it, ...).
struct LoopAnswer {
  LoopCommand command = LoopCommand::kAbort;
  Status status = Status::kOk;
  ControllerState state_before = ControllerState::kIdle;
  /// The arms' links in the cycle it was applied (a start refused with kNotReady: which arm does not command)
  ArmStatus arm[kArms] = {ArmStatus::kOffline, ArmStatus::kOffline};
  std::uint64_t cycle = 0;  ///< the cycle before which it was applied
};

/// One cycle for the log (plain numbers: copied through the ring).
struct TickRecord {
  std::uint64_t cycle = 0;
  std::int64_t t_ns = 0;          ///< CLOCK_MONOTONIC when the measurement was read
  std::int64_t work_ns = 0;       ///< from the measurement read to the end of write
  /// Paced loops: the wake-up after the deadline. Loops the port paces: how much longer than one period after
  /// the previous cycle's start this cycle started (the robot's measurement came late, or this thread ran late).
  std::int64_t lateness_ns = 0;
  ControllerState state = ControllerState::kIdle;
  Status status = Status::kOk;    ///< the tick's
  Status last_error = Status::kOk;  ///< the controller's last failure that changed its state (why it faulted)
  ArmStatus arm[2] = {ArmStatus::kOffline, ArmStatus::kOffline};  ///< each arm's link as the port read it
  std::uint32_t repetition = 0;
  double x = 1, nu = 1, v_a = 0;
  double k_path[3] = {0, 0, 0};
  double p_desired[3] = {0, 0, 0}, p_measured[3] = {0, 0, 0};
  double e_rp_m = 0, e_rq_rad = 0;  ///< |relative position error|, |relative orientation error|
  double tau[14] = {};
  bool learning_pending = false;
};

struct LoopConfig {
  coop::posix::RealTimeRequest real_time{};
  /// Refuse to start when the system does not grant everything in real_time (a real robot); false: start and
  /// report what was refused (simulation, tests).
  bool require_real_time = true;
  std::int64_t period_ns = 1'000'000;
  /// The loop sleeps to each cycle's deadline itself. False when the port's read() waits for the robot (FRI:
  /// the KRC's measurement paces the loop).
  bool pace = true;
  /// Called once on the loop's thread before its first cycle (naming the thread, a test's bookkeeping).
  void (*on_thread_start)() = nullptr;
};

/// Counters the loop's thread keeps (read them from any thread).
struct LoopStats {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  std::int64_t worst_work_ns = 0;
  std::int64_t worst_lateness_ns = 0;
  std::uint64_t dropped_records = 0;  ///< the writer did not keep up: records the ring refused
  std::uint64_t dropped_answers = 0;
};

class RealTimeLoop {
 public:
  static constexpr std::size_t kRecordRing = 4096;  ///< 4 s of records at 1 kHz
  static constexpr std::size_t kCommandRing = 64;
  /// kClearFault: cycles the controller may wait for the re-enabled port's arms to read as not stopped.
  static constexpr std::uint64_t kClearCycles = 1000;
  /// kStopRobot: cycles the robot may take to confirm the stop (FRI: both KRCs in MONITOR).
  static constexpr std::uint64_t kStopCycles = 2000;

  RealTimeLoop(RobotPort& port, Controller& controller) noexcept : port_(port), controller_(controller) {}
  ~RealTimeLoop() { stop(); }
  RealTimeLoop(const RealTimeLoop&) = delete;
  RealTimeLoop& operator=(const RealTimeLoop&) = delete;

  /// Start the loop's thread and the learning thread. false (nothing running) with the reason in `why` when a
  /// thread cannot start or, with require_real_time, when the real-time setup is incomplete (setup() says
  /// what was refused).
  [[nodiscard]] bool start(const LoopConfig& config, std::string& why);
  /// Ask both threads to end after the current cycle and join them. Idempotent.
  void stop() noexcept;
  [[nodiscard]] bool running() const noexcept { return running_.load(std::memory_order_acquire); }

  /// From one producer thread (the console): false when the command ring is full.
  [[nodiscard]] bool post(LoopCommand command) noexcept { return commands_.try_push(command); }
  /// From one consumer thread: the next answer, in the order of the commands.
  [[nodiscard]] bool answer(LoopAnswer& out) noexcept { return answers_.try_pop(out); }
  /// From one consumer thread (the writer): the next tick record.
  [[nodiscard]] bool record(TickRecord& out) noexcept { return records_.try_pop(out); }

  [[nodiscard]] LoopStats stats() const noexcept;
  /// What the real-time setup of the loop's thread got (valid once start() returned).
  [[nodiscard]] const coop::posix::RealTimeSetup& setup() const noexcept { return setup_; }
  /// The skill the last kSnapshotSkill copied; read it after its answer arrived (the answer ring orders it).
  [[nodiscard]] const Skill& skill_snapshot() const noexcept { return *snapshot_; }

 private:
  void run_loop() noexcept;
  void run_learning() noexcept;
  void apply_commands(std::uint64_t cycle) noexcept;
  void advance_clear(std::uint64_t cycle) noexcept;
  void push_answer(const LoopAnswer& a) noexcept;

  RobotPort& port_;
  Controller& controller_;
  std::unique_ptr<Skill> snapshot_ = std::make_unique<Skill>();  ///< allocated once, before the loop runs
  ControlCycle cycle_{BackgroundSchedule::kElsewhere};
  LoopConfig config_{};
  coop::posix::RealTimeSetup setup_{};
  std::thread loop_thread_, learning_thread_;
  std::atomic<bool> running_{false}, stop_{false};
  std::atomic<int> setup_state_{0};  ///< 0 pending, 1 granted (or not required), 2 refused
  SpscRing<LoopCommand, kCommandRing> commands_;
  SpscRing<LoopAnswer, kCommandRing> answers_;
  SpscRing<TickRecord, kRecordRing> records_;
  // kClearFault in two steps: the port re-enabled after the cycle's write, then the controller's fault cleared
  // once no arm reads as stopped (answered then, or after kClearCycles)
  bool reenable_after_write_ = false;
  bool clear_pending_ = false;
  std::uint64_t clear_deadline_ = 0;
  LoopAnswer clear_answer_{};
  bool stop_pending_ = false;  ///< kStopRobot: request_stop() after each write until confirmed
  std::uint64_t stop_deadline_ = 0;
  LoopAnswer stop_answer_{};
  std::atomic<std::uint64_t> cycles_{0}, overruns_{0}, dropped_answers_{0};
  std::atomic<std::int64_t> worst_work_ns_{0}, worst_lateness_ns_{0};
};

}  // namespace coop::hal::posix
