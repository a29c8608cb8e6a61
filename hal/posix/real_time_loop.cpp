// The 1 kHz loop of a host program (real_time_loop.hpp).
#include "coop/hal/posix/real_time_loop.hpp"

#include <chrono>

namespace coop::hal::posix {

const char* to_string(LoopCommand command) noexcept {
  switch (command) {
    case LoopCommand::kStartDemonstration: return "start demonstration";
    case LoopCommand::kStopDemonstration: return "stop demonstration";
    case LoopCommand::kStartRepetition: return "start repetition";
    case LoopCommand::kStartReturn: return "return";
    case LoopCommand::kAbort: return "abort";
    case LoopCommand::kClearFault: return "clear fault";
    case LoopCommand::kSnapshotSkill: return "snapshot skill";
    case LoopCommand::kStopRobot: return "stop robot";
  }
  return "unknown command";
}

bool RealTimeLoop::start(const LoopConfig& config, std::string& why) {
  if (running()) {
    why = "the loop is already running";
    return false;
  }
  config_ = config;
  stop_.store(false, std::memory_order_release);
  setup_state_.store(0, std::memory_order_release);
  try {
    loop_thread_ = std::thread([this] { run_loop(); });
  } catch (const std::exception& e) {
    why = std::string("cannot start the loop's thread: ") + e.what();
    return false;
  }
  // the real-time setup is made on the loop's thread (scheduling and affinity are per thread): wait for it
  while (setup_state_.load(std::memory_order_acquire) == 0) std::this_thread::sleep_for(std::chrono::microseconds(100));
  if (setup_state_.load(std::memory_order_acquire) == 2) {
    loop_thread_.join();
    char text[256];
    (void)coop::posix::describe(config_.real_time, setup_, text, sizeof text);
    why = std::string("the real-time setup is incomplete: ") + text;
    return false;
  }
  try {
    learning_thread_ = std::thread([this] { run_learning(); });
  } catch (const std::exception& e) {
    stop_.store(true, std::memory_order_release);
    loop_thread_.join();
    why = std::string("cannot start the learning thread: ") + e.what();
    return false;
  }
  running_.store(true, std::memory_order_release);
  return true;
}

void RealTimeLoop::stop() noexcept {
  stop_.store(true, std::memory_order_release);
  if (loop_thread_.joinable()) loop_thread_.join();
  if (learning_thread_.joinable()) learning_thread_.join();
  running_.store(false, std::memory_order_release);
}

LoopStats RealTimeLoop::stats() const noexcept {
  LoopStats s;
  s.cycles = cycles_.load(std::memory_order_relaxed);
  s.overruns = overruns_.load(std::memory_order_relaxed);
  s.worst_work_ns = worst_work_ns_.load(std::memory_order_relaxed);
  s.worst_lateness_ns = worst_lateness_ns_.load(std::memory_order_relaxed);
  s.dropped_records = records_.dropped();
  s.dropped_answers = dropped_answers_.load(std::memory_order_relaxed);
  return s;
}

void RealTimeLoop::push_answer(const LoopAnswer& a) noexcept {
  if (!answers_.try_push(a)) dropped_answers_.fetch_add(1, std::memory_order_relaxed);  // the loop never waits
}

void RealTimeLoop::advance_clear(std::uint64_t cycle) noexcept {
  if (!clear_pending_ || reenable_after_write_) return;
  const Status s = controller_.clear_fault();
  if (s == Status::kNotReady && cycle < clear_deadline_) return;  // the port's arms still read as stopped
  clear_answer_.status = s;
  clear_pending_ = false;
  push_answer(clear_answer_);
}

void RealTimeLoop::apply_commands(std::uint64_t cycle) noexcept {
  advance_clear(cycle);
  LoopCommand c;
  while (commands_.try_pop(c)) {
    LoopAnswer a;
    a.command = c;
    a.cycle = cycle;
    a.state_before = controller_.state();
    for (std::size_t i = 0; i < kArms; ++i) a.arm[i] = cycle_.state().arm[i].status;
    switch (c) {
      case LoopCommand::kStartDemonstration: a.status = controller_.start_demonstration(); break;
      case LoopCommand::kStopDemonstration: a.status = controller_.stop_demonstration(); break;
      case LoopCommand::kStartRepetition: a.status = controller_.start_repetition(); break;
      case LoopCommand::kStartReturn: a.status = controller_.start_return(); break;
      case LoopCommand::kAbort: a.status = controller_.abort(); break;
      case LoopCommand::kClearFault: {
        if (clear_pending_) {
          a.status = Status::kBusy;
          break;
        }
        if (controller_.state() != ControllerState::kFaulted) {
          a.status = Status::kWrongState;
          break;
        }
        bool stopped = false;
        for (const ArmStatus link : a.arm) stopped = stopped || link == ArmStatus::kFault;
        reenable_after_write_ = stopped;
        clear_pending_ = true;
        clear_deadline_ = cycle + kClearCycles;
        clear_answer_ = a;
        advance_clear(cycle);  // nothing to re-enable: the controller may clear at once
        continue;              // answered by advance_clear
      }
      case LoopCommand::kStopRobot:
        if (stop_pending_) {
          a.status = Status::kBusy;
          break;
        }
        (void)controller_.abort();  // kWrongState when not in a motion: it holds already
        stop_pending_ = true;
        stop_deadline_ = cycle + kStopCycles;
        stop_answer_ = a;
        continue;  // answered after a write, when the robot confirmed
      case LoopCommand::kSnapshotSkill:
        a.status = controller_.has_skill() ? Status::kOk : Status::kNotReady;
        if (ok(a.status)) *snapshot_ = controller_.skill();  // a copy into storage made before the loop ran
        break;
    }
    push_answer(a);
  }
}

void RealTimeLoop::run_loop() noexcept {
  setup_ = coop::posix::enter_real_time(config_.real_time);
  const bool refused = config_.require_real_time && !setup_.complete(config_.real_time);
  setup_state_.store(refused ? 2 : 1, std::memory_order_release);
  if (refused) return;
  if (config_.on_thread_start != nullptr) config_.on_thread_start();
  coop::posix::PeriodicClock clock;
  if (config_.pace) (void)clock.start(config_.period_ns);
  std::uint64_t cycle = 0;
  std::int64_t previous_t0 = 0;
  while (!stop_.load(std::memory_order_acquire)) {
    std::int64_t lateness = 0;
    if (config_.pace) {
      clock.wait_next_cycle();
      lateness = clock.stats().last_lateness_ns;
    }
    (void)cycle_.read(port_);  // with a port that paces the loop, this waits for the robot's measurement
    const std::int64_t t0 = coop::posix::monotonic_ns();
    if (!config_.pace && cycle > 0 && t0 - previous_t0 > config_.period_ns) lateness = t0 - previous_t0 - config_.period_ns;
    previous_t0 = t0;
    apply_commands(cycle);
    (void)cycle_.control(controller_);
    (void)cycle_.write(port_);
    if (reenable_after_write_) {  // between this write and the next read, as RobotPort::reenable() asks
      (void)port_.reenable();     // refused (not in its fault state): the controller's clear then decides
      reenable_after_write_ = false;
    }
    if (stop_pending_) {  // between this write and the next read
      const Status stopped = port_.request_stop();
      if (ok(stopped) || cycle >= stop_deadline_) {
        stop_answer_.status = stopped;
        stop_pending_ = false;
        push_answer(stop_answer_);
      }
    }
    const std::int64_t work = coop::posix::monotonic_ns() - t0;

    const ControllerOutput& o = cycle_.output();
    TickRecord r;
    r.cycle = cycle;
    r.t_ns = t0;
    r.work_ns = work;
    r.lateness_ns = lateness;
    r.state = o.state;
    r.status = o.status;
    r.last_error = o.last_error;
    for (std::size_t a = 0; a < 2; ++a) r.arm[a] = cycle_.state().arm[a].status;
    r.repetition = o.repetition;
    r.x = o.x;
    r.nu = o.nu;
    r.v_a = o.v_a;
    for (int i = 0; i < 3; ++i) {
      r.k_path[i] = o.k_path[i];
      r.p_desired[i] = o.reference.absolute.p[i];
      r.p_measured[i] = o.task.p_a[i];
    }
    r.e_rp_m = o.task.e_rp.norm();
    r.e_rq_rad = o.task.e_rq.norm();
    for (int i = 0; i < 14; ++i) r.tau[i] = o.tau[i];
    r.learning_pending = o.learning_pending;
    (void)records_.try_push(r);  // a full ring counts the record as dropped: the loop never waits

    if (work > config_.period_ns || lateness > config_.period_ns) overruns_.fetch_add(1, std::memory_order_relaxed);
    if (work > worst_work_ns_.load(std::memory_order_relaxed)) worst_work_ns_.store(work, std::memory_order_relaxed);
    if (lateness > worst_lateness_ns_.load(std::memory_order_relaxed)) {
      worst_lateness_ns_.store(lateness, std::memory_order_relaxed);
    }
    cycles_.store(++cycle, std::memory_order_relaxed);
  }
}

void RealTimeLoop::run_learning() noexcept {
  while (!stop_.load(std::memory_order_acquire)) {
    if (controller_.learning_pending()) {
      std::size_t work = 0;
      (void)controller_.background_step(config::kEncodeSamplesPerSlice, work);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
}

}  // namespace coop::hal::posix
