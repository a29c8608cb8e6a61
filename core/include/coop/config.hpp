// coop compile-time configuration: every capacity and rate of the core lives here.
// Nothing in core/ sizes a buffer from anywhere else.
#pragma once

#include <cstddef>
#include <cstdint>

namespace coop {

/// The scalar type of every computation in the core (SI units throughout).
using Scalar = double;

namespace config {

// --- robot -------------------------------------------------------------------------------------
inline constexpr std::size_t kArms = 2;            ///< bimanual system: arm 1 and arm 2
inline constexpr std::size_t kJointsPerArm = 7;    ///< KUKA LWR-4
inline constexpr std::size_t kJoints = kArms * kJointsPerArm;  ///< 14
inline constexpr std::size_t kTaskDim = 12;        ///< absolute (6) + relative (6) task space, eq. (18)

// --- timing ------------------------------------------------------------------------------------
inline constexpr Scalar kControlPeriod_s = 0.001;  ///< 1 kHz torque loop
inline constexpr std::size_t kControlRate_Hz = 1000;

// --- DMP (paper section II; defaults of the paper's group, docs/dmp.md) ---------------------------
inline constexpr std::size_t kShapeKernels = 25;   ///< N in (7)-(9)
inline constexpr std::size_t kSpeedKernels = 15;   ///< M in (10)
inline constexpr Scalar kAlphaZ = 48.0;            ///< alpha_z
inline constexpr Scalar kBetaZ = kAlphaZ / 4.0;    ///< beta_z = alpha_z / 4: critically damped
inline constexpr Scalar kAlphaX = 2.0;             ///< alpha_x of the phase (6)

// --- demonstration buffer ---------------------------------------------------------------------
/// A kinesthetic demonstration is recorded at 100 Hz (every 10th control tick): human guiding has no
/// content above ~5-10 Hz, so 100 Hz over-samples it >= 10x, and the encoder's 3-point differences then
/// err by (omega h)^2 / 6 < 3e-3 relative at 2 Hz (docs/dmp.md). A DemoBuffer stores a sample in 36 bytes
/// (double time, float position and quaternion): 3000 samples = 30 s = 108 kB per pose trajectory, so the
/// absolute and the relative demonstration together take 216 kB and the whole controller fits the board's
/// 512 KiB static-RAM budget (60 s at 125 Hz would take 540 kB and not fit). 30 s is the longest
/// demonstration the controller must record. Longer or faster data (e.g. a 1 kHz log) is encoded straight
/// from a DemoSource, without the buffer.
inline constexpr std::size_t kDemoDecimation = 10;
inline constexpr Scalar kDemoSampleRate_Hz = Scalar(kControlRate_Hz) / Scalar(kDemoDecimation);
inline constexpr std::size_t kDemoCapacity = 3000;  ///< samples = 30 s at 100 Hz

// --- adaptation (paper section IV) --------------------------------------------------------------
/// Phase bins of the adaptation grid x_k = exp(-alpha_x k / (B - 1)), k = 0..B-1: uniform in
/// nominal time (nu = 1), covering x in [exp(-alpha_x), 1]. 500 bins resolve the 25 kernels (half-width
/// ~ 1/25 of the phase range) with ~20 points per kernel; it halves the phase sampler, the grid
/// trajectory and the covariance table against 1000 bins, so static RAM stays <= 512 KiB on the board.
inline constexpr std::size_t kPhaseBins = 500;
/// Kernels of the RBF encoding of the 6 unique covariance coefficients (eq. 31).
inline constexpr std::size_t kCovarianceKernels = kShapeKernels;
/// Work of one background unit of the learning (Controller::background_step): at most this many phase
/// samples or grid points. 20 cost at most 165k instructions on the Cortex-M7 (docs/porting.md); the
/// deterministic schedule of the simulation runs one unit per period, so a re-encoding takes ~51 periods.
inline constexpr std::size_t kEncodeSamplesPerSlice = 20;

// --- skill store -------------------------------------------------------------------------------
inline constexpr std::size_t kSkillBlobCapacity = 16384;  ///< bytes

}  // namespace config
}  // namespace coop
