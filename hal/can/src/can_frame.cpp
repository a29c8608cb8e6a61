#include "coop/hal/can/can_frame.hpp"

#include <cstring>

namespace coop::hal::can {

namespace {
constexpr std::uint8_t kFdLengths[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};

void put32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = std::uint8_t((v >> (8 * i)) & 0xFFu);
}
std::uint32_t get32(const std::uint8_t* p) noexcept {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}
}  // namespace

bool valid_fd_length(std::size_t n) noexcept {
  for (std::uint8_t l : kFdLengths)
    if (l == n) return true;
  return false;
}

std::uint8_t fd_length_for(std::size_t n) noexcept {
  for (std::uint8_t l : kFdLengths)
    if (l >= n) return l;
  return 64;
}

Status encode_wire(const CanFrame& f, std::uint8_t* bytes, std::size_t capacity, std::size_t& written) noexcept {
  if (f.extended ? f.id > 0x1FFFFFFFu : f.id > 0x7FFu) return Status::kInvalidArgument;
  if (f.fd ? (!valid_fd_length(f.len) || f.rtr) : f.len > 8) return Status::kInvalidArgument;
  const std::size_t n = f.fd ? kFdWireBytes : kClassicWireBytes;
  if (capacity < n) return Status::kCapacityExceeded;
  std::memset(bytes, 0, n);
  put32(bytes, f.id | (f.extended ? kEffFlag : 0u) | (f.rtr ? kRtrFlag : 0u));
  bytes[4] = f.len;
  if (f.fd) bytes[5] = std::uint8_t(kFdFdf | (f.brs ? kFdBrs : 0u));
  std::memcpy(bytes + 8, f.data, f.len);
  written = n;
  return Status::kOk;
}

Status decode_wire(const std::uint8_t* bytes, std::size_t size, CanFrame& frame) noexcept {
  if (size != kClassicWireBytes && size != kFdWireBytes) return Status::kBadSize;
  const bool fd = size == kFdWireBytes;
  const std::uint32_t raw = get32(bytes);
  if ((raw & kErrFlag) != 0) return Status::kInvalidArgument;
  const bool extended = (raw & kEffFlag) != 0;
  const bool rtr = (raw & kRtrFlag) != 0;
  const std::uint32_t id = raw & (extended ? 0x1FFFFFFFu : 0x1FFFFFFFu);
  if (!extended && id > 0x7FFu) return Status::kInvalidArgument;
  const std::uint8_t len = bytes[4];
  if (fd ? (!valid_fd_length(len) || rtr) : len > 8) return Status::kInvalidArgument;
  frame.id = id;
  frame.extended = extended;
  frame.rtr = rtr;
  frame.fd = fd;
  frame.brs = fd && (bytes[5] & kFdBrs) != 0;
  frame.len = len;
  std::memset(frame.data, 0, sizeof frame.data);
  std::memcpy(frame.data, bytes + 8, len);
  return Status::kOk;
}

double frame_time_s(std::size_t len, bool fd, bool brs, bool extended, double nominal_bps, double data_bps) noexcept {
  const double n = double(len);
  if (!fd) {
    // SOF..CRC (34 or 54 bits + data) may be stuffed every 4 bits in the worst case; 13 bits of
    // delimiters, ACK, EOF and the 3-bit interframe space are not stuffed.
    const double g = extended ? 54.0 : 34.0;
    const double stuffed = g + 8.0 * n;
    const double bits = stuffed + 13.0 + double(int((stuffed - 1.0) / 4.0));
    return bits / nominal_bps;
  }
  // Arbitration phase at the nominal rate: SOF, id (11 or 29 + SRR/IDE), RRS, IDE, FDF, res, BRS (stuffed),
  // plus CRC delimiter, ACK, ACK delimiter, EOF 7, IFS 3.
  const double arb = extended ? 36.0 : 17.0;
  const double nominal_bits = arb + double(int((arb - 1.0) / 4.0)) + 13.0;
  // Data phase: ESI, DLC 4, data, stuff count 4, CRC 17 (<= 16 bytes) or 21, fixed stuff bits every 4 bits
  // of stuff count + CRC, dynamic stuffing of ESI..data in the worst case.
  const double crc = len <= 16 ? 17.0 : 21.0;
  const double fixed = len <= 16 ? 6.0 : 7.0;
  const double dyn = 5.0 + 8.0 * n;
  const double data_bits = dyn + double(int((dyn - 1.0) / 4.0)) + 4.0 + crc + fixed;
  return nominal_bits / nominal_bps + data_bits / (brs ? data_bps : nominal_bps);
}

}  // namespace coop::hal::can
