#include "coop/platform/posix/periodic_clock.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

namespace coop::posix {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

timespec to_timespec(std::int64_t ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(ns % kNsPerS);
  return ts;
}

void prefault_stack(std::uint32_t bytes) noexcept {
  if (bytes == 0) return;
  constexpr std::uint32_t kChunk = 4096;
  volatile unsigned char page[kChunk];
  for (std::uint32_t i = 0; i < kChunk; i += 64) page[i] = 0;
  if (bytes > kChunk) prefault_stack(bytes - kChunk);
  page[0] = page[kChunk - 64];  // keeps the frame (no tail call)
}

}  // namespace

RealTimeSetup enter_real_time(const RealTimeRequest& request) noexcept {
  RealTimeSetup setup;
  if (request.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      setup.memory_locked = true;
      prefault_stack(request.prefault_stack_bytes);
      setup.stack_prefaulted = request.prefault_stack_bytes > 0;
    } else {
      setup.mlock_error = errno;
    }
  }
  if (request.cpu >= 0) {
    if (request.cpu >= CPU_SETSIZE) {
      setup.cpu_error = EINVAL;
    } else {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(request.cpu, &set);
      const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
      if (rc == 0) {
        setup.cpu_pinned = true;
      } else {
        setup.cpu_error = rc;
      }
    }
  }
  if (request.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = request.fifo_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (rc == 0) {
      setup.sched_fifo = true;
    } else {
      setup.fifo_error = rc;
    }
  }
  return setup;
}

std::size_t describe(const RealTimeRequest& request, const RealTimeSetup& setup, char* text, std::size_t size) noexcept {
  if (text == nullptr || size == 0) return 0;
  char fifo[96], memory[128], cpu[96];
  if (request.fifo_priority <= 0) {
    std::snprintf(fifo, sizeof fifo, "scheduler: not asked");
  } else if (setup.sched_fifo) {
    std::snprintf(fifo, sizeof fifo, "SCHED_FIFO %d: granted", request.fifo_priority);
  } else {
    std::snprintf(fifo, sizeof fifo, "SCHED_FIFO %d: refused (%s)", request.fifo_priority, std::strerror(setup.fifo_error));
  }
  if (!request.lock_memory) {
    std::snprintf(memory, sizeof memory, "memory lock: not asked");
  } else if (setup.memory_locked) {
    std::snprintf(memory, sizeof memory, "memory locked, %u bytes of stack prefaulted",
                  setup.stack_prefaulted ? unsigned(request.prefault_stack_bytes) : 0u);
  } else {
    std::snprintf(memory, sizeof memory, "memory lock: refused (%s)", std::strerror(setup.mlock_error));
  }
  if (request.cpu < 0) {
    std::snprintf(cpu, sizeof cpu, "CPU: not pinned");
  } else if (setup.cpu_pinned) {
    std::snprintf(cpu, sizeof cpu, "CPU %d: pinned", request.cpu);
  } else {
    std::snprintf(cpu, sizeof cpu, "CPU %d: refused (%s)", request.cpu, std::strerror(setup.cpu_error));
  }
  const int n = std::snprintf(text, size, "%s; %s; %s", fifo, memory, cpu);
  if (n < 0) {
    text[0] = '\0';
    return 0;
  }
  return std::size_t(n) < size ? std::size_t(n) : size - 1;
}

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t(ts.tv_sec) * kNsPerS + std::int64_t(ts.tv_nsec);
}

std::int64_t PeriodicClock::now_ns() noexcept { return monotonic_ns(); }

bool PeriodicClock::start(std::int64_t period_ns, std::int64_t late_threshold_ns) noexcept {
  if (period_ns <= 0) return false;
  period_ns_ = period_ns;
  threshold_ns_ = late_threshold_ns >= 0 ? late_threshold_ns : period_ns / 10;
  next_deadline_ns_ = now_ns() + period_ns;
  stats_ = ClockStats{};
  started_ = true;
  return true;
}

void PeriodicClock::wait_next_cycle() noexcept {
  if (!started_) return;
  const timespec deadline = to_timespec(next_deadline_ns_);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
  }
  const std::int64_t woke = now_ns();
  const std::int64_t lateness = woke - next_deadline_ns_;
  ++stats_.cycles;
  stats_.last_lateness_ns = lateness;
  if (lateness > stats_.worst_lateness_ns) stats_.worst_lateness_ns = lateness;
  if (lateness > threshold_ns_) ++stats_.late_cycles;
  next_deadline_ns_ += period_ns_;
  // Woken more than a whole period late: those deadlines have passed; count them and keep the grid.
  while (woke - next_deadline_ns_ > threshold_ns_) {
    ++stats_.late_cycles;
    next_deadline_ns_ += period_ns_;
  }
}

}  // namespace coop::posix
