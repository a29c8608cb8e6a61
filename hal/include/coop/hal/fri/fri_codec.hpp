// FRI datagram codec: explicit little-endian encoding and decoding, field by field, 32-bit IEEE-754
// floats (docs/fri.md). Never casts a struct over a buffer; independent of the host's byte order and
// padding. No heap, bounded time, usable on the board.
//
// Decoding validates, in this order, and returns the first failure (the output is untouched then):
//   size < 8 (no header)                  kTruncated
//   datagramId not the expected one       kBadId
//   size < the format's size              kTruncated
//   size > the format's size              kBadSize
//   packetSize field != the format's size kBadLength
//   any float NaN or Inf                  kNonFinite
//   state / quality outside the enum (measurement), unknown cmdFlags bits (command)   kOutOfRange
// Encoding refuses a non-finite float (kNonFinite), an out-of-range enum (kOutOfRange) or a buffer
// smaller than the datagram (kCapacityExceeded); it writes packetSize and datagramId itself.
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/hal/fri/fri_protocol.hpp"
#include "coop/status.hpp"

namespace coop::hal::fri {

[[nodiscard]] Status encode_measurement(const FriMeasurement& msr, std::uint8_t* buffer, std::size_t capacity,
                                        std::size_t& written) noexcept;
[[nodiscard]] Status decode_measurement(const std::uint8_t* data, std::size_t size, FriMeasurement& msr) noexcept;

[[nodiscard]] Status encode_command(const FriCommand& cmd, std::uint8_t* buffer, std::size_t capacity,
                                    std::size_t& written) noexcept;
[[nodiscard]] Status decode_command(const std::uint8_t* data, std::size_t size, FriCommand& cmd) noexcept;

/// The sequence counters of a datagram of either kind without decoding the rest (size >= 8), e.g. to
/// log what was rejected. kTruncated when shorter.
[[nodiscard]] Status peek_header(const std::uint8_t* data, std::size_t size, FriHeader& head) noexcept;

/// Sequence distance b - a on the 16-bit wrapping counter, in [-32768, 32767] (b newer if > 0).
[[nodiscard]] constexpr int sequence_delta(std::uint16_t a, std::uint16_t b) noexcept {
  const int d = int(std::uint16_t(b - a));
  return d >= 32768 ? d - 65536 : d;
}

/// Text for a state / quality. Never null.
const char* to_string(FriState state) noexcept;
const char* to_string(FriQuality quality) noexcept;

}  // namespace coop::hal::fri
