// The cyclic process data of 14 CiA 402 torque drives (cyclic synchronous torque, mode 10) and its
// little-endian wire layout, shared by the CANopen PDOs and the EtherCAT process image.
//   RxPDO (master -> drive, 5 bytes):  controlword 0x6040 u16, target torque 0x6071 i16, mode 0x6060 i8
//   TxPDO (drive -> master, 13 bytes): statusword 0x6041 u16, position actual 0x6064 i32,
//                                      torque actual 0x6077 i16, velocity actual 0x606C i32,
//                                      mode display 0x6061 i8
// The TxPDO is ordered so that its first 8 bytes are classic CAN's TPDO1 and the last 5 TPDO2.
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/hal/robot_port.hpp"

namespace coop::hal::cia402 {

inline constexpr std::size_t kDrives = kJoints;  ///< 14: drive i drives joint i (arm 1: 0..6, arm 2: 7..13)
inline constexpr std::size_t kRxPdoBytes = 5;
inline constexpr std::size_t kTxPdoBytes = 13;

struct RxPdo {
  std::uint16_t controlword = 0;
  std::int16_t target_torque = 0;  ///< per-mille of rated torque (0x6076)
  std::int8_t mode = 0;            ///< modes of operation
};

struct TxPdo {
  std::uint16_t statusword = 0;
  std::int32_t position = 0;       ///< encoder increments
  std::int16_t torque = 0;         ///< per-mille of rated torque
  std::int32_t velocity = 0;       ///< increments per second
  std::int8_t mode_display = 0;
};

/// The process image of all drives: outputs (RxPDOs) and inputs (TxPDOs).
struct ProcessImage {
  RxPdo out[kDrives];
  TxPdo in[kDrives];
};

void pack(const RxPdo& pdo, std::uint8_t* bytes) noexcept;    ///< writes kRxPdoBytes
void unpack(const std::uint8_t* bytes, RxPdo& pdo) noexcept;  ///< reads kRxPdoBytes
void pack(const TxPdo& pdo, std::uint8_t* bytes) noexcept;    ///< writes kTxPdoBytes
void unpack(const std::uint8_t* bytes, TxPdo& pdo) noexcept;  ///< reads kTxPdoBytes

// Little-endian helpers (no alignment assumptions).
inline void put_u16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = std::uint8_t(v & 0xFFu);
  p[1] = std::uint8_t(v >> 8);
}
inline void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = std::uint8_t((v >> (8 * i)) & 0xFFu);
}
[[nodiscard]] inline std::uint16_t get_u16(const std::uint8_t* p) noexcept {
  return std::uint16_t(unsigned(p[0]) | (unsigned(p[1]) << 8));
}
[[nodiscard]] inline std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) |
         (std::uint32_t(p[3]) << 24);
}

}  // namespace coop::hal::cia402
