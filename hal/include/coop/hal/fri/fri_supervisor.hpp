// Supervision of one FRI connection (docs/fri.md, "Supervision"): the 16-bit sequence counter with
// wrap-around (lost, duplicate, reordered, resynchronised), and the counters of every event, readable
// each tick. No heap, no OS, bounded time.
#pragma once

#include <cstdint>

#include "coop/status.hpp"

namespace coop::hal::fri {

/// Everything that happened on one arm's connection since the port was configured.
struct FriArmCounters {
  // datagrams
  std::uint64_t received = 0;        ///< datagrams taken from the socket
  std::uint64_t accepted = 0;        ///< valid, in order, plausible: used as a measurement
  std::uint64_t invalid = 0;         ///< rejected by the decoder (sum of the next six)
  std::uint64_t truncated = 0;       ///< kTruncated
  std::uint64_t bad_id = 0;          ///< kBadId
  std::uint64_t bad_size = 0;        ///< kBadSize (longer than the format)
  std::uint64_t bad_length = 0;      ///< kBadLength (packetSize field)
  std::uint64_t non_finite = 0;      ///< kNonFinite
  std::uint64_t out_of_range = 0;    ///< kOutOfRange (state, quality)
  std::uint64_t implausible = 0;     ///< valid but a joint moved faster than possible (corruption)
  std::uint64_t lost = 0;            ///< sequence numbers never seen (gaps)
  std::uint64_t duplicate = 0;       ///< a sequence number seen again
  std::uint64_t reordered = 0;       ///< older than one already accepted (arrived out of order)
  std::uint64_t late = 0;            ///< valid and in order but superseded by a newer one before it could be answered
  std::uint64_t resyncs = 0;         ///< the counter jumped and the tracker followed it
  // cycles
  std::uint64_t timeouts = 0;        ///< cycles without a fresh measurement
  std::uint64_t low_quality = 0;     ///< cycles with quality below the commanding minimum
  std::uint64_t not_commanding = 0;  ///< commanding cycles in which the KRC was not in COMMAND
  std::uint64_t krc_missed = 0;      ///< answers the KRC reports as missed (its missCounter increments)
  std::uint64_t bad_cycles = 0;      ///< cycles counted bad (timeout, low quality or not commanding)
  std::uint32_t consecutive_bad = 0; ///< current run of bad cycles
  std::uint32_t max_consecutive_bad = 0;  ///< longest run since commanding last began
  // answers
  std::uint64_t commands_sent = 0;
  std::uint64_t send_errors = 0;
};

/// What the sequence tracker made of one datagram's sendSeqCount.
enum class SequenceVerdict : std::uint8_t {
  kFirst = 0,    ///< first datagram (or first after a reset/resync): accepted, no history
  kNext,         ///< accepted; lost() tells how many were skipped
  kDuplicate,    ///< seen before: drop
  kReordered,    ///< older than the newest accepted: drop
  kJump,         ///< further ahead than max_jump: drop (corrupted counter?) unless it persists
};

/// The 16-bit sendSeqCount of one connection, wrapping 65535 -> 0 (fri_codec.hpp sequence_delta).
class SequenceTracker {
 public:
  /// max_jump: largest accepted step (1 = nothing lost); resync_after: consecutive kJump/kReordered
  /// datagrams that are in order among themselves after which the tracker follows them (a restarted KRC).
  void configure(std::uint16_t max_jump, std::uint8_t resync_after) noexcept {
    max_jump_ = max_jump == 0 ? 1 : max_jump;
    resync_after_ = resync_after == 0 ? 1 : resync_after;
    reset();
  }
  void reset() noexcept {
    have_ = false;
    out_of_line_ = 0;
  }
  /// Classify seq, and on kFirst/kNext take it as the newest.
  SequenceVerdict classify(std::uint16_t seq) noexcept;
  /// Undo nothing: commit a verdict kFirst/kNext only when the datagram is also plausible. classify()
  /// has already committed; `peek` classifies without committing.
  [[nodiscard]] SequenceVerdict peek(std::uint16_t seq) const noexcept;
  [[nodiscard]] std::uint16_t last() const noexcept { return last_; }
  [[nodiscard]] bool has_last() const noexcept { return have_; }
  /// Sequence steps of the last kNext (1 = consecutive); 0 after kFirst.
  [[nodiscard]] std::uint16_t last_step() const noexcept { return step_; }

 private:
  std::uint16_t last_ = 0;
  std::uint16_t step_ = 0;
  std::uint16_t max_jump_ = 64;
  std::uint8_t resync_after_ = 4;
  std::uint8_t out_of_line_ = 0;     // consecutive dropped (jump/reordered), in order among themselves
  std::uint16_t out_of_line_last_ = 0;
  bool have_ = false;
};

/// Count a decoder failure in its counter (and in `invalid`).
void count_decode_failure(FriArmCounters& counters, Status status) noexcept;

}  // namespace coop::hal::fri
