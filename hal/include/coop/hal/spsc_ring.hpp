// A lock-free single-producer / single-consumer ring of N slots of T: how the 1 kHz thread hands log records
// and status to a writer thread without ever blocking, allocating or making a system call.
//
// The producer (the control thread) calls try_push only, the consumer (the writer) try_pop only; each index
// is written by one side and read by the other (release / acquire). When the ring is full, try_push refuses
// the record and counts it (dropped()): the control tick never waits for the writer. N is a power of two;
// the ring holds up to N records. T is copied in and out, so it should be a small trivially copyable record.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace coop::hal {

template <typename T, std::size_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "the capacity must be a power of two");
  static_assert(std::is_trivially_copyable<T>::value, "records are copied with plain assignment");

 public:
  /// Producer: append a copy of `record`; false (and one more dropped record) when the ring is full.
  bool try_push(const T& record) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= N) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & (N - 1)] = record;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer: take the oldest record into `record`; false when the ring is empty.
  bool try_pop(T& record) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    if (tail == head) return false;
    record = slots_[tail & (N - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Records pushed and not yet popped (either side; a snapshot).
  [[nodiscard]] std::size_t size() const noexcept {
    return std::size_t(head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire));
  }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return N; }
  /// Records refused because the ring was full, since construction.
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  // the two indices on their own cache lines: the producer and the consumer do not share a line they write
  alignas(64) std::atomic<std::uint64_t> head_{0};  ///< next slot to write (producer)
  alignas(64) std::atomic<std::uint64_t> tail_{0};  ///< next slot to read (consumer)
  alignas(64) std::atomic<std::uint64_t> dropped_{0};
  T slots_[N];
};

}  // namespace coop::hal
