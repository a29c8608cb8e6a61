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

#include <cstdint>

namespace coop::posix {

struct RealTimeRequest {
  int fifo_priority = 80;   ///< SCHED_FIFO priority (1..99) of the calling thread
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  std::uint32_t prefault_stack_bytes = 256 * 1024;  ///< touch this much stack once so it is resident
};

struct RealTimeSetup {
  bool sched_fifo = false;   ///< SCHED_FIFO was granted
  bool memory_locked = false;
  int fifo_error = 0;        ///< errno of a refused sched_setscheduler (EPERM without CAP_SYS_NICE / rtprio)
  int mlock_error = 0;       ///< errno of a refused mlockall (EPERM / ENOMEM without memlock limits)
};

/// Ask for real-time scheduling and locked memory for the calling thread. Never fails hard: what the
/// system refuses is reported in the result and the loop runs with normal scheduling.
RealTimeSetup enter_real_time(const RealTimeRequest& request) noexcept;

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
