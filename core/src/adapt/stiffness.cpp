#include "coop/adapt/stiffness.hpp"

#include <cmath>

namespace coop {

namespace {
bool positive_finite(Scalar v) noexcept { return std::isfinite(v) && v > Scalar(0); }
Scalar step_toward(Scalar current, Scalar target, Scalar max_step) noexcept {
  const Scalar d = target - current;
  if (d > max_step) return current + max_step;
  if (d < -max_step) return current - max_step;
  return target;
}
}  // namespace

Status validate(const StiffnessParams& p) noexcept {
  const bool good = positive_finite(p.k_ao) && positive_finite(p.k_az) && positive_finite(p.eps) &&
                    positive_finite(p.s0) && positive_finite(p.v0) && positive_finite(p.gamma1) &&
                    positive_finite(p.gamma2) && positive_finite(p.gamma3) && positive_finite(p.eps_v) &&
                    positive_finite(p.eps_va) && positive_finite(p.max_rate) && positive_finite(p.k_min);
  return good ? Status::kOk : Status::kInvalidArgument;
}

Scalar speed_switch(const StiffnessParams& p, Scalar v_a) noexcept {  // (36)
  return p.gamma1 * (Scalar(1) + std::tanh((v_a - p.v0) / p.gamma3)) + p.gamma2;
}

void across_path_gains(const StiffnessParams& p, const Mat3& R_bp, const Mat3& Sigma_ap, Scalar rho, Scalar& k_n,
                       Scalar& k_b) noexcept {
  // (35): Sigma in path coordinates; only its n-n and b-b entries are used by (34).
  const Scalar s_nn = R_bp.col(0).dot(Sigma_ap * R_bp.col(0));
  const Scalar s_bb = R_bp.col(1).dot(Sigma_ap * R_bp.col(1));
  // (34); a covariance is never negative, round-off below 0 is clamped.
  k_n = p.k_ao * rho / ((s_nn > Scalar(0) ? s_nn : Scalar(0)) + p.eps);
  k_b = p.k_ao * rho / ((s_bb > Scalar(0) ? s_bb : Scalar(0)) + p.eps);
  if (k_n < p.k_min) k_n = p.k_min;
  if (k_b < p.k_min) k_b = p.k_min;
}

void path_gains(const Mat3& R_bp, Scalar k_n, Scalar k_b, Scalar k_z, Mat3& K_ap, Mat3& D_ap) noexcept {
  const Vec3 k(k_n, k_b, k_z);
  K_ap = R_bp * k.asDiagonal() * R_bp.transpose();                              // (34)
  D_ap = R_bp * (Scalar(2) * k.cwiseSqrt()).asDiagonal() * R_bp.transpose();     // (37), exact in the path frame
}

void reset(StiffnessState& s, const StiffnessParams& p) noexcept {
  s = StiffnessState{};
  s.k_n = s.k_b = p.k_ao / (p.s0 + p.eps);
  path_gains(s.frame.R_bp, s.k_n, s.k_b, p.k_az, s.K_ap, s.D_ap);
}

Status update_stiffness(StiffnessState& s, const StiffnessParams& p, const Vec3& v, const Vec3& a,
                        const Mat3& Sigma_ap, Scalar dt) noexcept {
  if (!v.allFinite() || !a.allFinite() || !Sigma_ap.allFinite() || !std::isfinite(dt) || dt <= Scalar(0)) {
    return Status::kNonFinite;
  }
  (void)update_path_frame(s.frame, v, a, p.eps_v, p.eps_va);  // (33), suspended when slow or straight
  s.v_a = v.norm();
  s.rho = speed_switch(p, s.v_a);
  Scalar k_n_target, k_b_target;
  across_path_gains(p, s.frame.R_bp, Sigma_ap, s.rho, k_n_target, k_b_target);
  const Scalar max_step = p.max_rate * dt;
  s.k_n = step_toward(s.k_n, k_n_target, max_step);
  s.k_b = step_toward(s.k_b, k_b_target, max_step);
  path_gains(s.frame.R_bp, s.k_n, s.k_b, p.k_az, s.K_ap, s.D_ap);
  return Status::kOk;
}

Status validate(const OrientationStiffnessParams& p) noexcept {
  const bool good = positive_finite(p.s0) && positive_finite(p.eps) && positive_finite(p.max_factor) &&
                    positive_finite(p.factor_rate);
  return good ? Status::kOk : Status::kInvalidArgument;
}

void update_orientation_factor(Vec3& factor, const OrientationStiffnessParams& p, const Mat3& Sigma_o, Scalar rho,
                               Scalar dt) noexcept {
  const Scalar max_step = p.factor_rate * dt;
  for (int i = 0; i < 3; ++i) {
    Scalar target = rho * (p.s0 + p.eps) / (std::fmax(Sigma_o(i, i), Scalar(0)) + p.eps);
    target = std::fmin(target, p.max_factor);
    factor[i] += std::fmax(-max_step, std::fmin(max_step, target - factor[i]));
  }
}

}  // namespace coop
