#include "coop/adapt/repetition_update.hpp"

#include <cmath>

#include "coop/control/min_jerk.hpp"
#include "coop/math/quaternion.hpp"

namespace coop {

Status RepetitionUpdate::begin(const PhaseSampler& sampler, const CovarianceModel& position_covariance,
                               const CovarianceModel& orientation_covariance, Scalar zeta,
                               bool track_orientation_variance) noexcept {
  return begin(sampler, position_covariance, orientation_covariance, zeta, track_orientation_variance, zeta, false);
}

Status RepetitionUpdate::begin(const PhaseSampler& sampler, const CovarianceModel& position_covariance,
                               const CovarianceModel& orientation_covariance, Scalar zeta,
                               bool track_orientation_variance, Scalar zeta_sigma, bool about_updated_mean) noexcept {
  if (!std::isfinite(zeta) || zeta < Scalar(0) || zeta > Scalar(1)) return Status::kInvalidArgument;
  if (!std::isfinite(zeta_sigma) || zeta_sigma < Scalar(0) || zeta_sigma > Scalar(1)) return Status::kInvalidArgument;
  if (!sampler.complete()) return Status::kNotReady;
  if (!position_covariance.weights.allFinite() || !orientation_covariance.weights.allFinite()) {
    return Status::kNonFinite;
  }
  sampler_ = &sampler;
  cov_p_ = position_covariance;
  cov_o_ = orientation_covariance;
  zeta_ = zeta;
  zeta_sigma_ = zeta_sigma;
  spread_scale_ = about_updated_mean ? Scalar(1) - zeta : Scalar(1);
  track_o_ = track_orientation_variance;
  next_bin_ = 0;
  max_dp_ = 0;
  end_shift_.setZero();
  end_shift_from_s_ = 1;
  rhs_p_.setZero();
  rhs_o_.setZero();
  active_ = true;
  return Status::kOk;
}

Status RepetitionUpdate::shift_measured_end(const Vec3& delta_p_m, Scalar s_from) noexcept {
  if (!active_ || next_bin_ != 0) return Status::kWrongState;
  if (!delta_p_m.allFinite() || !std::isfinite(s_from) || !(s_from >= Scalar(0)) || !(s_from < Scalar(1))) {
    return Status::kInvalidArgument;
  }
  end_shift_ = delta_p_m;
  end_shift_from_s_ = s_from;
  return Status::kOk;
}

Status RepetitionUpdate::step(const PhaseTable& table, std::size_t max_bins, bool& done) noexcept {
  done = false;
  if (!active_) return Status::kWrongState;
  const std::size_t end = (next_bin_ + max_bins < GridTrajectory::kBins) ? next_bin_ + max_bins : GridTrajectory::kBins;
  for (std::size_t k = next_bin_; k < end; ++k) {
    PhaseBinMean m = sampler_->mean(k);
    const Scalar s_k = Scalar(k) / Scalar(GridTrajectory::kBins - 1);
    if (s_k > end_shift_from_s_) {  // the settled pose at the path's end (shift_measured_end)
      m.p_m += min_jerk((s_k - end_shift_from_s_) / (Scalar(1) - end_shift_from_s_)) * end_shift_;
    }
    const Vec3 dp = m.p_m - m.p_l;                                             // Delta p, before the update
    next_.p[k] = m.p_l + zeta_ * dp;                                           // (30)
    const Vec3 spread = spread_scale_ * (dp + m.dp_rate);                      // Delta p, or p_m - p_l+1
    const Mat3 Sigma = (Scalar(1) - zeta_sigma_) * cov_p_.at_grid(table, k) + zeta_sigma_ * spread * spread.transpose();  // (31)
    const Vec3 omega = orientation_error(m.q_m, m.q_l);                        // (32): 2 log(q_m * conj(q_l))
    next_.q[k] = (quat_from_rotation_vector(zeta_ * omega) * m.q_l).normalized();  // exp(zeta omega / 2) * q_l
    if (k > 0) next_.q[k] = same_hemisphere(next_.q[k], next_.q[k - 1]);
    next_.nu[k] = m.nu;                                                        // (38), sampled on the tick
    CovarianceCoeffs c;
    Status s = covariance_to_coeffs(Sigma, c);
    if (!ok(s)) {
      active_ = false;
      return s;
    }
    CovarianceFit::add(table, k, c.transpose(), rhs_p_);
    if (track_o_) {
      const Mat3 Sigma_o = (Scalar(1) - zeta_) * cov_o_.at_grid(table, k) + zeta_ * omega * omega.transpose();
      s = covariance_to_coeffs(Sigma_o, c);
      if (!ok(s)) {
        active_ = false;
        return s;
      }
      CovarianceFit::add(table, k, c.transpose(), rhs_o_);
    }
    if (!next_.p[k].allFinite() || !next_.q[k].coeffs().allFinite() || !std::isfinite(next_.nu[k])) {
      active_ = false;
      return Status::kNonFinite;
    }
    const Scalar dpn = dp.norm();
    if (dpn > max_dp_) max_dp_ = dpn;
  }
  next_bin_ = end;
  done = (next_bin_ == GridTrajectory::kBins);
  return Status::kOk;
}

Status RepetitionUpdate::finish(const CovarianceFit& fit, CovarianceModel& position_covariance,
                                CovarianceModel& orientation_covariance) noexcept {
  if (!active_ || next_bin_ != GridTrajectory::kBins) return Status::kWrongState;
  CovarianceFit::Weights w_p, w_o;
  Status s = fit.solve(rhs_p_, w_p);
  if (!ok(s)) return s;
  if (track_o_) {
    s = fit.solve(rhs_o_, w_o);
    if (!ok(s)) return s;
  } else {
    w_o = cov_o_.weights;
  }
  position_covariance.weights = w_p;
  orientation_covariance.weights = w_o;
  active_ = false;
  return Status::kOk;
}

}  // namespace coop
