// A learned skill and its byte blob: everything needed to resume cooperation.
//
// Blob layout, little-endian, version 1 (docs/adaptation.md):
//   offset 0   u8[4]  magic "COOP"
//          4   u16    version (1)
//          6   u16    N shape kernels, u16 M speed kernels, u16 covariance kernels
//         12   u32    payload size in bytes (everything from offset 20 up to the CRC)
//         16   u32    repetitions learned (l - 1)
//         20   f64[]  absolute DMP, relative DMP (each: alpha_z, beta_z, alpha_x, tau, p0[3], g_p[3],
//                     q0[4] (w,x,y,z), g_o[4], w_p[N][3], w_o[N][3], v[M]), position covariance weights
//                     [K][6], orientation covariance weights [K][6]
//   end - 4    u32    CRC-32 of every byte before it
// Doubles are written as their IEEE-754 bit patterns byte by byte, never by casting a struct over the buffer.
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/adapt/covariance.hpp"
#include "coop/config.hpp"
#include "coop/dmp/cartesian_dmp.hpp"
#include "coop/status.hpp"

namespace coop {

struct Skill {
  CartesianDmp absolute;                 ///< p_a, q_a and the learned speed profile nu (10)
  CartesianDmp relative;                 ///< p_r, q_r: replayed, not adapted (paper section IV.A)
  CovarianceModel position_covariance;   ///< Sigma_ap(x) of (31)
  CovarianceModel orientation_covariance;///< optional orientation variance (beyond the paper)
  std::uint32_t repetitions = 0;         ///< cooperative repetitions learned into this skill
};

inline constexpr std::uint16_t kSkillBlobVersion = 1;

/// Exact size of a version-1 blob for this build's kernel counts.
[[nodiscard]] constexpr std::size_t skill_blob_size() noexcept {
  constexpr std::size_t per_dmp = 4 + 3 + 3 + 4 + 4 + kDmpShapeKernels * 6 + kDmpSpeedKernels;
  constexpr std::size_t doubles = 2 * per_dmp + 2 * config::kCovarianceKernels * 6;
  return 20 + doubles * 8 + 4;
}
static_assert(skill_blob_size() <= config::kSkillBlobCapacity, "skill blob does not fit its buffer");

/// Serialise into out (capacity bytes). kCapacityExceeded when it does not fit, kNonFinite for a skill
/// with NaN/Inf. `written` is the blob size on success.
[[nodiscard]] Status save_skill(const Skill& skill, std::uint8_t* out, std::size_t capacity,
                                std::size_t& written) noexcept;

/// Parse a blob into `skill`. On any error (kBadMagic, kBadVersion, kBadSize, kBadCrc, kNonFinite,
/// kInvalidArgument for kernel counts or DMP parameters this build cannot use) `skill` is left unchanged.
[[nodiscard]] Status load_skill(const std::uint8_t* blob, std::size_t size, Skill& skill) noexcept;

}  // namespace coop
