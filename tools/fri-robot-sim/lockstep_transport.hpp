// A lock-step, in-memory FriTransport to the emulated KRC on simulated time (tests, benchmarks): the
// KRC ticks whenever the remote waits past the next cycle boundary, and answers reach it at once. The
// same port code runs as over UDP, deterministically and independent of the machine's load.
#pragma once

#include <cstring>

#include "coop/hal/fri/fri_robot_port.hpp"
#include "krc_emulator.hpp"

namespace coop::fri_sim {

class LockstepTransport final : public hal::fri::FriTransport {
 public:
  explicit LockstepTransport(KrcEmulator& krc) noexcept
      : krc_(krc), period_ns_(std::uint64_t(krc.config().cycle_s * 1e9 + 0.5)) {}

  Status receive(std::size_t arm, std::uint8_t* buffer, std::size_t capacity, std::size_t& size) noexcept override {
    Inbox& in = inbox_[arm];
    if (in.count == 0) return Status::kNotReady;
    const Datagram& d = in.items[in.head];
    size = d.size;
    std::memcpy(buffer, d.bytes, d.size < capacity ? d.size : capacity);
    in.head = (in.head + 1) % kCapacity;
    --in.count;
    return Status::kOk;
  }
  Status send(std::size_t arm, const std::uint8_t* data, std::size_t size) noexcept override {
    krc_.on_command(arm, data, size, double(time_ns_) * 1e-9);
    return Status::kOk;
  }
  void wait_until(std::uint64_t deadline_ns) noexcept override {
    if (next_tick_ns_ <= deadline_ns) {
      if (next_tick_ns_ > time_ns_) time_ns_ = next_tick_ns_;
      last_tick_status_ = krc_.tick(double(time_ns_) * 1e-9);
      next_tick_ns_ += period_ns_;
      pump();
    } else if (deadline_ns > time_ns_) {
      time_ns_ = deadline_ns;
    }
  }
  std::uint64_t now_ns() noexcept override { return time_ns_; }

  [[nodiscard]] Status last_tick_status() const noexcept { return last_tick_status_; }
  /// Let the remote fall behind: the KRC ticks `cycles` times without the remote answering.
  void stall(int cycles) noexcept {
    for (int i = 0; i < cycles; ++i) wait_until(next_tick_ns_);
  }

 private:
  static constexpr std::size_t kCapacity = 64;
  struct Datagram {
    std::uint8_t bytes[hal::fri::kMeasurementSize];
    std::size_t size;
  };
  struct Inbox {
    Datagram items[kCapacity];
    std::size_t head = 0, count = 0;
  };
  void pump() noexcept {
    std::size_t arm = 0, size = 0;
    std::uint8_t buffer[hal::fri::kMeasurementSize];
    while (krc_.pop(arm, buffer, sizeof buffer, size)) {
      Inbox& in = inbox_[arm];
      if (in.count == kCapacity) continue;  // socket buffer full: dropped
      Datagram& d = in.items[(in.head + in.count) % kCapacity];
      std::memcpy(d.bytes, buffer, size);
      d.size = size;
      ++in.count;
    }
  }

  KrcEmulator& krc_;
  std::uint64_t period_ns_;
  std::uint64_t time_ns_ = 0;
  std::uint64_t next_tick_ns_ = 0;
  Inbox inbox_[2];
  Status last_tick_status_ = Status::kOk;
};

}  // namespace coop::fri_sim
