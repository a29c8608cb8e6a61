// Speed-scaled Cartesian DMP (SS-DMP) of the paper, eq. (2)-(10): position p and unit quaternion q driven by
// one phase x, with the temporal scaling nu(x) multiplying tau in every equation, the phase (6) included.
//
//   nu tau z'   = alpha_z (beta_z (g_p - p) - z) + f_p(x)                 (2)
//   nu tau p'   = z                                                      (3)
//   nu tau eta' = alpha_z (beta_z 2 log(g_o * conj(q)) - eta) + f_o(x)   (4)
//   nu tau q'   = 1/2 eta * q                                            (5)
//   nu tau x'   = -alpha_x x                                             (6)
//   f(x) = sum(w_i psi_i(x)) / sum(psi_i(x)) x                           (7), (8), psi_i (9)
//   nu(x) = 1 + sum(v_j psi_j(x)) / sum(psi_j(x))                        (10)
//
// Model/Data split: CartesianDmp is the constant parameter set (a "skill"), DmpState the integration state,
// dmp_step() the free function that advances one control period. Everything is fixed size; dmp_step runs in
// bounded time (N + M + 3 exponentials, one log, one sin/cos) and never allocates. docs/dmp.md has the
// conventions, the integration scheme and the memory figures.
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/config.hpp"
#include "coop/math/quaternion.hpp"
#include "coop/math/types.hpp"
#include "coop/rbf/rbf.hpp"
#include "coop/status.hpp"

namespace coop {

inline constexpr std::size_t kDmpShapeKernels = config::kShapeKernels;  ///< N
inline constexpr std::size_t kDmpSpeedKernels = config::kSpeedKernels;  ///< M

using DmpShapeBasis = RbfBasis<kDmpShapeKernels>;
using DmpSpeedBasis = RbfBasis<kDmpSpeedKernels>;
/// Row i holds the 3 components of w_i of (7) or (8).
using DmpShapeWeights = Eigen::Matrix<Scalar, int(kDmpShapeKernels), 3>;
/// v_j of (10).
using DmpSpeedWeights = Eigen::Matrix<Scalar, int(kDmpSpeedKernels), 1>;

/// Time-invariant gains of (2)-(6). Defaults: the paper's group (docs/dmp.md).
struct DmpGains {
  Scalar alpha_z = config::kAlphaZ;
  Scalar beta_z = config::kBetaZ;  ///< alpha_z / 4: critically damped
  Scalar alpha_x = config::kAlphaX;
};

/// One SS-DMP: the parameters of a learned Cartesian motion (a "skill"). Plain data, trivially copyable.
/// Build it with make_dmp() or an encoder (dmp/encoder.hpp); check it with validate_dmp().
struct CartesianDmp {
  DmpShapeWeights w_p = DmpShapeWeights::Zero();  ///< position shape weights (7), N x 3, [m]
  DmpShapeWeights w_o = DmpShapeWeights::Zero();  ///< orientation shape weights (8), N x 3, [rad]
  DmpSpeedWeights v = DmpSpeedWeights::Zero();    ///< speed weights (10); 0 replays the demonstration timing
  Vec3 p0 = Vec3::Zero();                         ///< start position [m]
  Vec3 g_p = Vec3::Zero();                        ///< goal position [m]
  Quat q0 = Quat::Identity();                     ///< start orientation
  Quat g_o = Quat::Identity();                    ///< goal orientation
  Scalar tau = 1;                                 ///< time constant = demonstration duration [s]
  DmpGains gains;
  DmpShapeBasis shape_basis = DmpShapeBasis::make(config::kAlphaX);  ///< centres/widths for gains.alpha_x
  DmpSpeedBasis speed_basis = DmpSpeedBasis::make(config::kAlphaX);
};

/// Integration state of one DMP (the "Data" of the Model/Data split).
struct DmpState {
  Scalar x = 1;                 ///< phase, 1 at the start, decays toward 0
  Vec3 p = Vec3::Zero();        ///< position [m]
  Vec3 z = Vec3::Zero();        ///< scaled velocity z = nu tau p' [m]
  Quat q = Quat::Identity();    ///< orientation (unit)
  Vec3 eta = Vec3::Zero();      ///< scaled angular velocity eta = nu tau omega [rad]
  Scalar nu_prev = 1;           ///< nu applied on the previous tick (for nu' in the accelerations)
  Scalar t = 0;                 ///< time since the start [s]
  std::uint64_t ticks = 0;      ///< steps taken since the start
};

/// How nu is chosen on one tick.
///  - kLearned:  nu = nu_l(x) of (10).
///  - kScaled:   nu = value * nu_l(x) (the adaptation's exp(lambda e_zp) nu_l(x) of (38): value = exp(lambda e_zp)).
///  - kOverride: nu = value, whatever nu_l(x) is (e.g. after clamping to [nu_min, nu_max]).
struct SpeedCommand {
  enum class Mode : std::uint8_t { kLearned, kScaled, kOverride };
  Mode mode = Mode::kLearned;
  Scalar value = 1;

  [[nodiscard]] static constexpr SpeedCommand learned() noexcept { return {Mode::kLearned, 1}; }
  [[nodiscard]] static constexpr SpeedCommand scaled(Scalar multiplier) noexcept { return {Mode::kScaled, multiplier}; }
  [[nodiscard]] static constexpr SpeedCommand override_nu(Scalar nu) noexcept { return {Mode::kOverride, nu}; }
};

/// The command of one tick: the DMP's state at the start of the tick and its time derivatives there
/// (all at the same instant, so v and a are consistent for the path frame (33)).
struct DmpOutput {
  Vec3 p = Vec3::Zero();          ///< position [m]
  Vec3 v = Vec3::Zero();          ///< velocity p' = z / (nu tau) [m/s]
  Vec3 a = Vec3::Zero();          ///< acceleration p'' [m/s^2]
  Quat q = Quat::Identity();      ///< orientation
  Vec3 omega = Vec3::Zero();      ///< angular velocity (base frame) eta / (nu tau) [rad/s]
  Vec3 omega_dot = Vec3::Zero();  ///< angular acceleration [rad/s^2]
  Scalar x = 1;                   ///< phase
  Scalar nu = 1;                  ///< nu applied on this tick
  Scalar nu_learned = 1;          ///< nu_l(x) of (10) at this phase (for the adaptation's (38))
  Scalar t = 0;                   ///< time since the start [s]
};

/// A DMP with zero weights (straight critically damped motion to the goal), gains and tau as given,
/// p0 = g_p = 0, q0 = g_o = identity. kInvalidArgument for a non-positive gain or tau, kNonFinite for NaN/Inf.
[[nodiscard]] Status make_dmp(const DmpGains& gains, Scalar tau, CartesianDmp& out) noexcept;

/// Full check of a parameter set before it may become active: finite everything, tau and gains > 0,
/// beta_z > 0, unit quaternions (|q| - 1 within 1e-9), bases matching alpha_x, and
/// 1 + min_j v_j > 0 so that nu_l(x) > 0 for every x (nu_l is a convex combination of 1 + v_j).
[[nodiscard]] Status validate_dmp(const CartesianDmp& dmp) noexcept;

/// nu_l(x) of (10).
[[nodiscard]] Scalar dmp_speed_scaling(const CartesianDmp& dmp, Scalar x) noexcept;

/// Forcing terms f_p(x) (7) and f_o(x) (8).
void dmp_forcing(const CartesianDmp& dmp, Scalar x, Vec3& f_p, Vec3& f_o) noexcept;

/// Put the state at the start of the skill: x = 1, p = p0, q = q0, z = eta = 0.
void dmp_start(const CartesianDmp& dmp, DmpState& state) noexcept;

/// Start at x = 1 from another pose (at rest). q is put on q0's hemisphere. kNonFinite / kBadQuaternion
/// (norm off by more than 1e-3) leave the state untouched.
[[nodiscard]] Status dmp_start_from(const CartesianDmp& dmp, const Vec3& p, const Quat& q, DmpState& state) noexcept;

/// One control period: writes the command for the current instant into `out`, then advances the state by dt
/// (exact phase decay, semi-implicit Euler for (2)-(3), on-sphere update q <- exp(dt eta / (2 nu tau)) * q for
/// (4)-(5)). kNonFinite for NaN/Inf in dt or the command, kInvalidArgument for dt <= 0 or nu <= 0; on error
/// neither state nor out changes. Bounded time, no heap.
[[nodiscard]] Status dmp_step(const CartesianDmp& dmp, DmpState& state, Scalar dt, const SpeedCommand& speed,
                              DmpOutput& out) noexcept;

/// dmp_step with nu = nu_l(x) and dt = the control period.
[[nodiscard]] inline Status dmp_step(const CartesianDmp& dmp, DmpState& state, DmpOutput& out) noexcept {
  return dmp_step(dmp, state, config::kControlPeriod_s, SpeedCommand::learned(), out);
}

/// Nominal time to go from phase 1 down to x_end with nu = nu_l(x): integral of nu_l(x) tau / (alpha_x x) dx
/// (from (6)), by Simpson's rule in u = ln x with `intervals` (even) intervals. Not for the tick.
[[nodiscard]] Scalar dmp_predicted_duration(const CartesianDmp& dmp, Scalar x_end, std::size_t intervals = 2000) noexcept;

}  // namespace coop
