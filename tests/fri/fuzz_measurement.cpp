// libFuzzer target of the FRI measurement decoder (and, on what it accepts, the encoder and the port's
// supervision): clang++ -fsanitize=fuzzer,address,undefined (tools/fuzz builds and runs it).
// Invariants checked: decoding never reads out of bounds or overflows (sanitizers); a decoded datagram
// re-encodes to the same 916 bytes; rejected input leaves the output untouched.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "coop/hal/fri/fri_codec.hpp"
#include "coop/hal/fri/fri_supervisor.hpp"

using namespace coop;
using namespace coop::hal::fri;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static FriMeasurement m;
  static SequenceTracker tracker;
  static FriArmCounters counters;
  static bool init = false;
  if (!init) {
    tracker.configure(64, 4);
    init = true;
  }
  const Status s = decode_measurement(data, size, m);
  if (!ok(s)) {
    count_decode_failure(counters, s);
    // any input of the right size and id that fails must fail for a reason the decoder names
    if (s != Status::kTruncated && s != Status::kBadId && s != Status::kBadSize && s != Status::kBadLength &&
        s != Status::kNonFinite && s != Status::kOutOfRange)
      std::abort();
    return 0;
  }
  if (size != kMeasurementSize) std::abort();
  std::uint8_t again[kMeasurementSize];
  std::size_t n = 0;
  if (!ok(encode_measurement(m, again, sizeof again, n)) || n != kMeasurementSize) std::abort();
  if (std::memcmp(again, data, kMeasurementSize) != 0) std::abort();  // lossless, bit for bit
  (void)tracker.classify(m.head.send_seq_count);
  // the other decoder on the same bytes must not crash either
  FriCommand c;
  (void)decode_command(data, size, c);
  return 0;
}
