#include "coop/hal/cia402/process_image.hpp"

namespace coop::hal::cia402 {

void pack(const RxPdo& pdo, std::uint8_t* b) noexcept {
  put_u16(b + 0, pdo.controlword);
  put_u16(b + 2, std::uint16_t(pdo.target_torque));
  b[4] = std::uint8_t(pdo.mode);
}

void unpack(const std::uint8_t* b, RxPdo& pdo) noexcept {
  pdo.controlword = get_u16(b + 0);
  pdo.target_torque = std::int16_t(get_u16(b + 2));
  pdo.mode = std::int8_t(b[4]);
}

void pack(const TxPdo& pdo, std::uint8_t* b) noexcept {
  put_u16(b + 0, pdo.statusword);
  put_u32(b + 2, std::uint32_t(pdo.position));
  put_u16(b + 6, std::uint16_t(pdo.torque));
  put_u32(b + 8, std::uint32_t(pdo.velocity));
  b[12] = std::uint8_t(pdo.mode_display);
}

void unpack(const std::uint8_t* b, TxPdo& pdo) noexcept {
  pdo.statusword = get_u16(b + 0);
  pdo.position = std::int32_t(get_u32(b + 2));
  pdo.torque = std::int16_t(get_u16(b + 6));
  pdo.velocity = std::int32_t(get_u32(b + 8));
  pdo.mode_display = std::int8_t(b[12]);
}

}  // namespace coop::hal::cia402
