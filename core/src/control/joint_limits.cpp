// Joint-limit avoidance in the null space (joint_limits.hpp).
#include "coop/control/joint_limits.hpp"

#include <cmath>
#include <limits>

namespace coop {

Status validate(const JointLimitAvoidance& p) noexcept {
  if (!(p.zone_rad > Scalar(0) && p.zone_rad <= Scalar(1)) || !(p.gain >= Scalar(0)) || !std::isfinite(p.gain))
    return Status::kInvalidArgument;
  return Status::kOk;
}

Status joint_limit_torque(const BimanualModel& model, const Vec14& q, const JointLimitAvoidance& p,
                          Vec14& tau_0) noexcept {
  tau_0.setZero();
  if (!ok(validate(p))) return Status::kInvalidArgument;
  if (!q.allFinite()) return Status::kNonFinite;
  if (p.gain == Scalar(0)) return Status::kOk;
  for (std::size_t arm = 0; arm < 2; ++arm) {
    for (std::size_t j = 0; j < config::kJointsPerArm; ++j) {
      const Eigen::Index i = Eigen::Index(7 * arm + j);
      const JointLimits& l = model.arm[arm].limits[j];
      const Scalar low = l.q_min + p.zone_rad - q(i);   // > 0: inside the lower zone
      const Scalar high = q(i) - (l.q_max - p.zone_rad);  // > 0: inside the upper zone
      tau_0(i) = p.gain * ((low > Scalar(0) ? low : Scalar(0)) - (high > Scalar(0) ? high : Scalar(0)));
    }
  }
  return Status::kOk;
}

Scalar joint_limit_margin(const BimanualModel& model, const Vec14& q) noexcept {
  if (!q.allFinite()) return std::numeric_limits<Scalar>::quiet_NaN();
  Scalar margin = std::numeric_limits<Scalar>::infinity();
  for (std::size_t arm = 0; arm < 2; ++arm) {
    for (std::size_t j = 0; j < config::kJointsPerArm; ++j) {
      const Eigen::Index i = Eigen::Index(7 * arm + j);
      const JointLimits& l = model.arm[arm].limits[j];
      const Scalar m = std::fmin(q(i) - l.q_min, l.q_max - q(i));
      if (m < margin) margin = m;
    }
  }
  return margin;
}

}  // namespace coop
