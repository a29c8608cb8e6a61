// Speed adaptation, eq. (38), applied within the repetition (paper section IV.C):
//   e_zp = t . (p_a,l - p_a,m)   (the tangential tracking error, [0 0 1] R_p^T e_ap with R_bp = [n b t])
//   nu(x) = exp(lambda e_zp,f) nu_l(x)
// e_zp is low-pass filtered (first order, time constant tau_e), nu is bounded to [nu_min, nu_max] and its rate
// of change is limited to max_rate per second. The value used on the tick is the value stored as nu_{l+1} at
// that phase, so holding back (e_zp > 0) slows the command at once and pulling ahead speeds it up.
#pragma once

#include "coop/math/types.hpp"
#include "coop/status.hpp"

namespace coop {

struct SpeedParams {
  Scalar lambda = 15.0;     ///< lambda [1/m]: a 2 cm lag multiplies nu by exp(0.3) = 1.35
  Scalar tau_e = 0.05;      ///< [s]: time constant of the e_zp filter
  Scalar nu_min = 0.3;      ///< lower bound: at most 3.3x faster than the demonstration
  Scalar nu_max = 4.0;      ///< upper bound: at most 4x slower
  Scalar max_rate = 3.0;    ///< [1/s]: |d nu / dt| limit
};

[[nodiscard]] Status validate(const SpeedParams& params) noexcept;

struct SpeedState {
  Scalar e_zp_filtered = 0.0;  ///< [m]
  Scalar nu = 1.0;             ///< the nu used on the last tick
  bool started = false;
};

void reset(SpeedState& state) noexcept;

/// One tick of (38): tangent t (unit, tau_b), commanded p_a,l and measured p_a,m, the learned nu_l(x).
/// Returns the nu to integrate the SS-DMP with on this tick (also state.nu). Non-finite input keeps the last
/// nu and returns kNonFinite through `status`.
[[nodiscard]] Scalar update_speed(SpeedState& state, const SpeedParams& params, const Vec3& t, const Vec3& p_al,
                                  const Vec3& p_am, Scalar nu_l, Scalar dt, Status& status) noexcept;

}  // namespace coop
