// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF), as zlib computes it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace coop {

/// CRC of `size` bytes, continuing from `crc` (0 to start). crc32("123456789") = 0xCBF43926.
[[nodiscard]] std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0) noexcept;

}  // namespace coop
