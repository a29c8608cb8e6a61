// Real-time pacing of the control loop on a POSIX host (docs/simulation.md, "Timing").
//
//   coop::posix::RealTimeSetup rt = coop::posix::enter_real_time({});   // SCHED_FIFO + mlockall if permitted
//   coop::posix::PeriodicClock clock;
//   (void)clock.start(1'000'000);                                        // 1 ms period
//   loop { clock.wait_next_cycle(); port.read(); law; port.write(); }
//   (hal's robot ports take a hal::CyclePacer: coop/hal/posix/periodic_pacer.hpp wraps this clock)
//   clock.stats() -> cycles, late cycles, worst lateness
//
// Deadlines are absolute (CLOCK_MONOTONIC, clock_nanosleep TIMER_ABSTIME): deadline k = start + k period,
// so lateness never accumulates into drift. A cycle is late when the thread wakes more than
// late_threshold_ns after its deadline; after a cycle later than one whole period the missed deadlines are
// counted as overruns and the schedule is kept (no burst of catch-up cycles is skipped silently: each
// skipped period counts as a late cycle).
#pragma once

#include <cstddef>
#include <cstdint>

namespace coop::posix {

struct RealTimeRequest {
  int fifo_priority = 80;   ///< SCHED_FIFO priority (1..99) of the calling thread; 0: keep the scheduler
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  std::uint32_t prefault_stack_bytes = 256 * 1024;  ///< touch this much stack once so it is resident
  int cpu = -1;             ///< pin the calling thread to this CPU (pthread_setaffinity_np); -1: leave it
};

struct RealTimeSetup {
  bool sched_fifo = false;   ///< SCHED_FIFO was granted
  bool memory_locked = false;
  bool stack_prefaulted = false;  ///< prefault_stack_bytes of stack touched (after the memory was locked)
  bool cpu_pinned = false;   ///< the thread runs on `cpu` only
  int fifo_error = 0;        ///< errno of a refused sched_setscheduler (EPERM without CAP_SYS_NICE / rtprio)
  int mlock_error = 0;       ///< errno of a refused mlockall (EPERM / ENOMEM without memlock limits)
  int cpu_error = 0;         ///< errno of a refused affinity (EINVAL: no such CPU, or not in the allowed set)
  /// Everything that was asked for was granted.
  [[nodiscard]] bool complete(const RealTimeRequest& request) const noexcept {
    return (request.fifo_priority <= 0 || sched_fifo) && (!request.lock_memory || memory_locked) &&
           (request.cpu < 0 || cpu_pinned);
  }
};

/// Ask for real-time scheduling, locked and prefaulted memory and a CPU for the calling thread. Never fails
/// hard: what the system refuses is reported in the result (and the loop runs with what it got); a program
/// that must not run without it checks complete().
RealTimeSetup enter_real_time(const RealTimeRequest& request) noexcept;

/// One line saying what enter_real_time granted and refused, with the reasons ("SCHED_FIFO 80: refused
/// (Operation not permitted); memory locked, 262144 bytes of stack prefaulted; CPU 1: pinned"). Returns the
/// length written (at most size - 1; the text is always terminated when size > 0).
std::size_t describe(const RealTimeRequest& request, const RealTimeSetup& setup, char* text, std::size_t size) noexcept;

struct ClockStats {
  std::uint64_t cycles = 0;          ///< wait_next_cycle() calls since start()
  std::uint64_t late_cycles = 0;     ///< cycles woken later than the threshold (plus skipped periods)
  std::int64_t worst_lateness_ns = 0;  ///< largest wake-up lateness seen [ns]
  std::int64_t last_lateness_ns = 0;
};

/// CLOCK_MONOTONIC now [ns].
[[nodiscard]] std::int64_t monotonic_ns() noexcept;

class PeriodicClock final {
 public:
  /// Start the schedule now: the first deadline is one period from now. false (nothing changed) for a
  /// period <= 0. late_threshold_ns: wake-ups later than this count as late (default: 10% of the period).
  [[nodiscard]] bool start(std::int64_t period_ns, std::int64_t late_threshold_ns = -1) noexcept;
  /// Sleep until the next absolute deadline, then account its lateness.
  void wait_next_cycle() noexcept;
  [[nodiscard]] const ClockStats& stats() const noexcept { return stats_; }
  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }
  /// Monotonic time now [ns].
  [[nodiscard]] static std::int64_t now_ns() noexcept;

 private:
  std::int64_t period_ns_ = 0;
  std::int64_t threshold_ns_ = 0;
  std::int64_t next_deadline_ns_ = 0;
  ClockStats stats_{};
  bool started_ = false;
};

}  // namespace coop::posix
