// CLOCK_MONOTONIC of the porting layer (platform/posix) as the fieldbus links' MonotonicClock (host only).
#pragma once

#include "coop/hal/cia402/cia402_port.hpp"
#include "coop/platform/posix/periodic_clock.hpp"

namespace coop::hal::cia402 {

class PosixMonotonicClock final : public MonotonicClock {
 public:
  std::int64_t now_ns() noexcept override { return posix::monotonic_ns(); }
};

}  // namespace coop::hal::cia402
