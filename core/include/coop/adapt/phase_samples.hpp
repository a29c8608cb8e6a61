// Phase-indexed sampling of one cooperative repetition (Algorithm 1, line 11) on the fixed adaptation grid
// x_k = exp(-alpha_x k / (B - 1)), k = 0..B-1 (coop/rbf/rbf.hpp).
//
// Rule (docs/adaptation.md): every grid point gets the value at exactly its phase, interpolated between the two
// ticks whose phases straddle it. With s = ln(1/x) / alpha_x (nominal time, 0 at x = 1, 1 at the end of the
// demonstration) and s_k = k / (B - 1), a tick at s_now after a tick at s_prev fills every k with
// s_prev < s_k <= s_now by linear interpolation in s (positions, nu) and slerp (orientations). So:
//  - several ticks in one bin: only the two around the grid point matter (no averaging bias);
//  - no tick in a bin (the phase advanced by more than a bin): the bin is filled from the ticks around it,
//    on the tick that skips it. Work per tick = grid points crossed, bounded by
//    (B - 1) dt / (nu_min tau_min) + 1 (with B = 1000, dt = 1 ms, nu_min tau_min >= 0.3 s: at most 5);
//  - a tick whose phase did not advance replaces the previous tick.
// The phase only decreases, so a grid point is final once filled.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "coop/config.hpp"
#include "coop/math/types.hpp"
#include "coop/status.hpp"

namespace coop {

/// One sample: what the repetition commanded and what was measured at the same tick.
struct PhaseTick {
  Scalar x = 1.0;                 ///< phase
  Vec3 p_l = Vec3::Zero();        ///< commanded absolute position p_a,l(x) [m], tau_b
  Quat q_l = Quat::Identity();    ///< commanded absolute orientation q_a,l(x)
  Vec3 p_m = Vec3::Zero();        ///< measured absolute position p_a,m [m]
  Quat q_m = Quat::Identity();    ///< measured absolute orientation q_a,m
  Scalar nu = 1.0;                ///< speed scaling used on this tick = nu_{l+1}(x) of (38)
  /// Added to Delta p = p_m - p_l in the covariance update (31) only [m]: zero for the paper's (31); with
  /// ControllerParams::spread_from_impedance_force, K_ap^-1 D_ap (p_m' - p_l'), the damping's share of the
  /// impedance's force expressed as a displacement of its spring.
  Vec3 dp_rate = Vec3::Zero();
};

/// The sample at one grid point.
struct PhaseBinMean {
  Vec3 p_l = Vec3::Zero(), p_m = Vec3::Zero();
  Quat q_l = Quat::Identity(), q_m = Quat::Identity();
  Scalar nu = 1.0;
  Vec3 dp_rate = Vec3::Zero();  ///< PhaseTick::dp_rate
};

class PhaseSampler {
 public:
  static constexpr std::size_t kBins = config::kPhaseBins;

  /// Start a repetition: empties every grid point.
  void reset(Scalar alpha_x) noexcept;

  /// Record one tick. kNonFinite (nothing recorded) for NaN/Inf, a phase outside (0, 1] or a non-unit
  /// quaternion; kOk otherwise.
  [[nodiscard]] Status add(const PhaseTick& tick) noexcept;

  /// Grid points filled so far: [0, filled()).
  [[nodiscard]] std::size_t filled() const noexcept { return filled_; }
  /// Every grid point filled: the phase has passed the end of the grid.
  [[nodiscard]] bool complete() const noexcept { return filled_ == kBins; }
  /// The sample at grid point k (k < filled()).
  [[nodiscard]] const PhaseBinMean& mean(std::size_t k) const noexcept { return grid_[k]; }
  /// Nominal time s of phase x.
  [[nodiscard]] Scalar nominal_time(Scalar x) const noexcept;
  /// Largest number of grid points one tick filled (work per tick).
  [[nodiscard]] std::size_t max_points_per_tick() const noexcept { return max_per_tick_; }

 private:
  std::array<PhaseBinMean, kBins> grid_{};
  PhaseTick prev_{};
  Scalar s_prev_ = 0;
  bool has_prev_ = false;
  std::size_t filled_ = 0;
  std::size_t max_per_tick_ = 0;
  Scalar alpha_x_ = config::kAlphaX;
};

}  // namespace coop
