#include "coop/dmp/cartesian_dmp.hpp"

#include <cmath>

namespace coop {
namespace {

bool finite(Scalar s) noexcept { return std::isfinite(s); }

bool gains_ok(const DmpGains& g) noexcept {
  return finite(g.alpha_z) && finite(g.beta_z) && finite(g.alpha_x) && g.alpha_z > 0 && g.beta_z > 0 && g.alpha_x > 0;
}

template <std::size_t K>
bool basis_matches(const RbfBasis<K>& b, Scalar alpha_x) noexcept {
  const RbfBasis<K> ref = RbfBasis<K>::make(alpha_x);
  return b.centres == ref.centres && b.widths == ref.widths;
}

}  // namespace

Status make_dmp(const DmpGains& gains, Scalar tau, CartesianDmp& out) noexcept {
  if (!finite(gains.alpha_z) || !finite(gains.beta_z) || !finite(gains.alpha_x) || !finite(tau)) {
    return Status::kNonFinite;
  }
  if (!gains_ok(gains) || !(tau > 0)) return Status::kInvalidArgument;
  CartesianDmp d;
  d.gains = gains;
  d.tau = tau;
  d.shape_basis = DmpShapeBasis::make(gains.alpha_x);
  d.speed_basis = DmpSpeedBasis::make(gains.alpha_x);
  out = d;
  return Status::kOk;
}

Status validate_dmp(const CartesianDmp& d) noexcept {
  if (!d.w_p.allFinite() || !d.w_o.allFinite() || !d.v.allFinite() || !d.p0.allFinite() || !d.g_p.allFinite() ||
      !all_finite(d.q0) || !all_finite(d.g_o) || !finite(d.tau) || !finite(d.gains.alpha_z) ||
      !finite(d.gains.beta_z) || !finite(d.gains.alpha_x)) {
    return Status::kNonFinite;
  }
  if (!gains_ok(d.gains) || !(d.tau > 0)) return Status::kInvalidArgument;
  if (std::abs(d.q0.norm() - Scalar(1)) > Scalar(1e-9) || std::abs(d.g_o.norm() - Scalar(1)) > Scalar(1e-9)) {
    return Status::kBadQuaternion;
  }
  if (!(Scalar(1) + d.v.minCoeff() > Scalar(0))) return Status::kInvalidArgument;  // nu_l > 0 everywhere
  if (!basis_matches(d.shape_basis, d.gains.alpha_x) || !basis_matches(d.speed_basis, d.gains.alpha_x)) {
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

Scalar dmp_speed_scaling(const CartesianDmp& dmp, Scalar x) noexcept {  // (10)
  return Scalar(1) + dmp.speed_basis.evaluate(dmp.v, x);
}

void dmp_forcing(const CartesianDmp& dmp, Scalar x, Vec3& f_p, Vec3& f_o) noexcept {  // (7), (8)
  DmpShapeBasis::Vector phi;
  dmp.shape_basis.normalised(x, phi);
  f_p.noalias() = dmp.w_p.transpose() * phi * x;
  f_o.noalias() = dmp.w_o.transpose() * phi * x;
}

void dmp_start(const CartesianDmp& dmp, DmpState& state) noexcept {
  DmpState s;
  s.p = dmp.p0;
  s.q = dmp.q0;
  state = s;
}

Status dmp_start_from(const CartesianDmp& dmp, const Vec3& p, const Quat& q, DmpState& state) noexcept {
  if (!p.allFinite() || !all_finite(q)) return Status::kNonFinite;
  if (std::abs(q.norm() - Scalar(1)) > Scalar(1e-3)) return Status::kBadQuaternion;
  DmpState s;
  s.p = p;
  s.q = same_hemisphere(q.normalized(), dmp.q0);
  state = s;
  return Status::kOk;
}

Status dmp_step(const CartesianDmp& dmp, DmpState& state, Scalar dt, const SpeedCommand& speed,
                DmpOutput& out) noexcept {
  if (!finite(dt) || !finite(speed.value)) return Status::kNonFinite;
  if (!(dt > 0)) return Status::kInvalidArgument;

  const Scalar x = state.x;
  DmpShapeBasis::Vector phi;
  dmp.shape_basis.normalised(x, phi);
  const Scalar nu_l = dmp_speed_scaling(dmp, x);  // (10)
  Scalar nu = nu_l;
  if (speed.mode == SpeedCommand::Mode::kScaled) nu = speed.value * nu_l;
  if (speed.mode == SpeedCommand::Mode::kOverride) nu = speed.value;
  if (!finite(nu)) return Status::kNonFinite;
  if (!(nu > 0)) return Status::kInvalidArgument;

  const DmpGains& k = dmp.gains;
  const Scalar nu_tau = nu * dmp.tau;
  const Vec3 f_p = dmp.w_p.transpose() * phi * x;  // (7)
  const Vec3 f_o = dmp.w_o.transpose() * phi * x;  // (8)
  const Vec3 z_dot = (k.alpha_z * (k.beta_z * (dmp.g_p - state.p) - state.z) + f_p) / nu_tau;  // (2)
  const Vec3 e_o = orientation_error(dmp.g_o, state.q);  // 2 log(g_o * conj(q)), shortest
  const Vec3 eta_dot = (k.alpha_z * (k.beta_z * e_o - state.eta) + f_o) / nu_tau;  // (4)
  // nu' by a backward difference of the applied nu (covers all three speed modes alike).
  const Scalar nu_dot = (state.ticks == 0) ? Scalar(0) : (nu - state.nu_prev) / dt;

  // Output at the current instant: p' = z / (nu tau), p'' = z' / (nu tau) - z nu' / (nu^2 tau).
  out.p = state.p;
  out.v = state.z / nu_tau;
  out.a = z_dot / nu_tau - state.z * (nu_dot / (nu * nu_tau));
  out.q = state.q;
  out.omega = state.eta / nu_tau;  // (5): q' = 1/2 omega * q
  out.omega_dot = eta_dot / nu_tau - state.eta * (nu_dot / (nu * nu_tau));
  out.x = x;
  out.nu = nu;
  out.nu_learned = nu_l;
  out.t = state.t;

  // Advance by dt: semi-implicit Euler for (2)-(5), on-sphere orientation update, exact phase (6) for
  // nu held over the tick.
  state.z += dt * z_dot;
  state.p += (dt / nu_tau) * state.z;  // (3)
  state.eta += dt * eta_dot;
  Quat q_next = quat_exp(state.eta * (dt / (Scalar(2) * nu_tau))) * state.q;  // (5)
  q_next.normalize();  // removes round-off drift only (the update is on the sphere)
  state.q = q_next;
  state.x = x * std::exp(-k.alpha_x * dt / nu_tau);  // (6)
  state.nu_prev = nu;
  state.t += dt;
  ++state.ticks;
  return Status::kOk;
}

Scalar dmp_predicted_duration(const CartesianDmp& dmp, Scalar x_end, std::size_t intervals) noexcept {
  // t = int_{x_end}^{1} nu(x) tau / (alpha_x x) dx = tau / alpha_x int_{ln x_end}^{0} nu(e^u) du.
  if (!(x_end > 0) || x_end >= Scalar(1)) return Scalar(0);
  if (intervals < 2) intervals = 2;
  if (intervals % 2 != 0) ++intervals;
  const Scalar u0 = std::log(x_end);
  const Scalar h = -u0 / Scalar(intervals);
  Scalar sum = 0;
  for (std::size_t i = 0; i <= intervals; ++i) {
    const Scalar u = u0 + h * Scalar(i);
    const Scalar w = (i == 0 || i == intervals) ? Scalar(1) : ((i % 2 == 1) ? Scalar(4) : Scalar(2));
    sum += w * dmp_speed_scaling(dmp, std::exp(u));
  }
  return dmp.tau / dmp.gains.alpha_x * sum * h / Scalar(3);
}

}  // namespace coop
