// CLOCK_MONOTONIC as a cia402::MonotonicClock (host only; header-only so the portable library needs no OS).
#pragma once

#include <time.h>

#include "coop/hal/cia402/cia402_port.hpp"

namespace coop::hal::cia402 {

class PosixMonotonicClock final : public MonotonicClock {
 public:
  std::int64_t now_ns() noexcept override {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return std::int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }
};

}  // namespace coop::hal::cia402
