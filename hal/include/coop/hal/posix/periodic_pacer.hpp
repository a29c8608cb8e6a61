// The POSIX real-time clock of the porting layer (platform/posix PeriodicClock: absolute deadlines,
// clock_nanosleep) as the hal's CyclePacer, for the robot ports' pacing (host only).
#pragma once

#include <cstdint>

#include "coop/hal/robot_port.hpp"
#include "coop/platform/posix/periodic_clock.hpp"

namespace coop::hal {

class PeriodicPacer final : public CyclePacer {
 public:
  /// Start the schedule now (first deadline one period from now); false for a period <= 0.
  [[nodiscard]] bool start(std::int64_t period_ns, std::int64_t late_threshold_ns = -1) noexcept {
    return clock_.start(period_ns, late_threshold_ns);
  }
  void wait_next_cycle() noexcept override { clock_.wait_next_cycle(); }
  [[nodiscard]] const posix::ClockStats& stats() const noexcept { return clock_.stats(); }

 private:
  posix::PeriodicClock clock_;
};

}  // namespace coop::hal
