#include "coop/hal/fri/fri_supervisor.hpp"

#include "coop/hal/fri/fri_codec.hpp"

namespace coop::hal::fri {

SequenceVerdict SequenceTracker::peek(std::uint16_t seq) const noexcept {
  if (!have_) return SequenceVerdict::kFirst;
  const int d = sequence_delta(last_, seq);
  if (d == 0) return SequenceVerdict::kDuplicate;
  if (d < 0) return SequenceVerdict::kReordered;
  if (d > int(max_jump_)) return SequenceVerdict::kJump;
  return SequenceVerdict::kNext;
}

SequenceVerdict SequenceTracker::classify(std::uint16_t seq) noexcept {
  SequenceVerdict v = peek(seq);
  if (v == SequenceVerdict::kJump || v == SequenceVerdict::kReordered) {
    // A run of datagrams that disagree with the history but agree among themselves (each the successor
    // of the previous): the sender restarted or the history was corrupt. Follow them after resync_after.
    if (out_of_line_ > 0 && sequence_delta(out_of_line_last_, seq) == 1) {
      ++out_of_line_;
    } else {
      out_of_line_ = 1;
    }
    out_of_line_last_ = seq;
    if (out_of_line_ >= resync_after_) {
      out_of_line_ = 0;
      have_ = false;
      v = SequenceVerdict::kFirst;  // caller counts a resync
    } else {
      return v;
    }
  } else if (v != SequenceVerdict::kDuplicate) {
    out_of_line_ = 0;
  }
  if (v == SequenceVerdict::kDuplicate) return v;
  step_ = have_ ? std::uint16_t(sequence_delta(last_, seq)) : std::uint16_t(0);
  last_ = seq;
  have_ = true;
  return v;
}

void count_decode_failure(FriArmCounters& c, Status status) noexcept {
  ++c.invalid;
  switch (status) {
    case Status::kTruncated: ++c.truncated; break;
    case Status::kBadId: ++c.bad_id; break;
    case Status::kBadSize: ++c.bad_size; break;
    case Status::kBadLength: ++c.bad_length; break;
    case Status::kNonFinite: ++c.non_finite; break;
    case Status::kOutOfRange: ++c.out_of_range; break;
    default: break;
  }
}

}  // namespace coop::hal::fri
