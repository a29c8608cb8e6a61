// The lock-free single-producer / single-consumer ring (coop/hal/spsc_ring.hpp).
#include <CppUTest/TestHarness.h>

#include <cstdint>
#include <memory>
#include <thread>

#include "coop/hal/spsc_ring.hpp"

using coop::hal::SpscRing;

namespace {
struct Record {
  std::uint64_t tick;
  double value;
};
}  // namespace

TEST_GROUP(SpscRing){};

TEST(SpscRing, FirstInFirstOutAndAFullRingDropsAndCounts) {
  auto ring = std::make_unique<SpscRing<Record, 4>>();
  Record r{};
  CHECK_FALSE(ring->try_pop(r));
  for (std::uint64_t i = 0; i < 4; ++i) CHECK(ring->try_push(Record{i, 0.5 * double(i)}));
  CHECK_EQUAL(4u, ring->size());
  CHECK_FALSE(ring->try_push(Record{99, 0}));  // full: refused, never overwritten
  CHECK_EQUAL(1u, ring->dropped());
  for (std::uint64_t i = 0; i < 4; ++i) {
    CHECK(ring->try_pop(r));
    CHECK_EQUAL(i, r.tick);
    DOUBLES_EQUAL(0.5 * double(i), r.value, 0.0);
  }
  CHECK_FALSE(ring->try_pop(r));
  // wrapping around many times keeps the order
  for (std::uint64_t i = 0; i < 1000; ++i) {
    CHECK(ring->try_push(Record{i, 0}));
    CHECK(ring->try_pop(r));
    CHECK_EQUAL(i, r.tick);
  }
  CHECK_EQUAL(0u, ring->size());
  CHECK_EQUAL(1u, ring->dropped());
}

TEST(SpscRing, TwoThreadsSeeEveryRecordOnceAndInOrder) {
  // The producer never waits: what it cannot push is dropped and counted; the consumer sees the rest in order.
  constexpr std::uint64_t kRecords = 200000;
  auto ring = std::make_unique<SpscRing<Record, 256>>();
  std::uint64_t pushed = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kRecords; ++i) {
      if (ring->try_push(Record{i, double(i)})) ++pushed;
    }
  });
  std::uint64_t popped = 0, last = 0, out_of_order = 0, bad_values = 0;
  bool first = true;
  bool done = false;
  while (!done) {
    Record r{};
    if (ring->try_pop(r)) {
      if (!first && r.tick <= last) ++out_of_order;
      if (r.value != double(r.tick)) ++bad_values;
      first = false;
      last = r.tick;
      ++popped;
      continue;
    }
    if (popped + ring->dropped() == kRecords) done = true;  // everything accounted for
    else std::this_thread::yield();
  }
  producer.join();
  CHECK_EQUAL(0u, out_of_order);
  CHECK_EQUAL(0u, bad_values);
  CHECK_EQUAL(pushed, popped);
  CHECK_EQUAL(kRecords, popped + ring->dropped());
  CHECK(popped >= 256);  // at least a ring's worth went through
}
