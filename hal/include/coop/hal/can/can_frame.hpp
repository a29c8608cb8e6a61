// CAN frames and their SocketCAN wire form (linux/can.h), independent of any carrier.
//   struct can_frame   { u32 can_id; u8 len; u8 pad, res0, len8_dlc; u8 data[8]; }   16 bytes (CAN_MTU)
//   struct canfd_frame { u32 can_id; u8 len; u8 flags; u8 res0, res1; u8 data[64]; } 72 bytes (CANFD_MTU)
// can_id carries the flags EFF 0x80000000, RTR 0x40000000, ERR 0x20000000. The wire form is little-endian
// (SocketCAN uses host order; every supported host and the board are little-endian).
// Also: worst-case frame durations for the bus-load budget (docs/fieldbus.md, "Bus-load budget").
// Portable: no heap, no OS.
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/status.hpp"

namespace coop::hal::can {

inline constexpr std::size_t kClassicWireBytes = 16;  ///< CAN_MTU
inline constexpr std::size_t kFdWireBytes = 72;       ///< CANFD_MTU
inline constexpr std::uint32_t kEffFlag = 0x80000000u;
inline constexpr std::uint32_t kRtrFlag = 0x40000000u;
inline constexpr std::uint32_t kErrFlag = 0x20000000u;
inline constexpr std::uint8_t kFdBrs = 0x01;  ///< bit-rate switch
inline constexpr std::uint8_t kFdEsi = 0x02;  ///< error state indicator
inline constexpr std::uint8_t kFdFdf = 0x04;  ///< CANFD_FDF: the frame is CAN FD

struct CanFrame {
  std::uint32_t id = 0;     ///< 11-bit (or 29-bit with extended) identifier, no flag bits
  std::uint8_t len = 0;     ///< data bytes: 0..8 classic; 0..8, 12, 16, 20, 24, 32, 48, 64 FD
  bool extended = false;
  bool rtr = false;         ///< remote request (classic only)
  bool fd = false;          ///< CAN FD frame
  bool brs = false;         ///< FD: data phase at the data bit rate
  std::uint8_t data[64] = {};
};

/// The smallest valid CAN FD length >= n (n <= 64), e.g. 13 -> 16.
[[nodiscard]] std::uint8_t fd_length_for(std::size_t n) noexcept;
[[nodiscard]] bool valid_fd_length(std::size_t n) noexcept;

/// Frame -> wire bytes (16 classic, 72 FD). kInvalidArgument for an id or length the frame type can't carry,
/// kCapacityExceeded if capacity is too small. bytes_written set on success.
[[nodiscard]] Status encode_wire(const CanFrame& frame, std::uint8_t* bytes, std::size_t capacity,
                                 std::size_t& bytes_written) noexcept;
/// Wire bytes -> frame. kBadSize unless size is 16 or 72; kInvalidArgument for error frames, a length over
/// the frame type's maximum (or not an FD length), an 11-bit id over 0x7FF, RTR on FD. frame untouched then.
[[nodiscard]] Status decode_wire(const std::uint8_t* bytes, std::size_t size, CanFrame& frame) noexcept;

/// Worst-case duration of one frame on the bus [s], stuff bits included (classic: Davis et al. 2007;
/// CAN FD: ISO 11898-1:2015 with the fixed stuff bits of the CRC field), interframe space included.
/// data_bps is used for the FD data phase when brs is set.
[[nodiscard]] double frame_time_s(std::size_t len, bool fd, bool brs, bool extended, double nominal_bps,
                                  double data_bps) noexcept;

}  // namespace coop::hal::can
