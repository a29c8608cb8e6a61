// Joint-limit avoidance in the null space (beyond the paper; docs/control.md "Joint limits"). The paper's
// theta_0 in (23) is any joint acceleration; its null-space part moves the arms without disturbing the
// absolute and relative task. With 14 joints and 12 task coordinates that is one self-motion per arm (the
// elbow's swivel), which also changes how far the wrists must flex. This pushes each joint out of a zone
// before its limit with a joint-space spring, the gradient of a quadratic potential of the depth in the zone:
//
//   tau_0,j = k_l * ( max(0, q_min,j + d - q_j) - max(0, q_j - (q_max,j - d)) )      [Nm]
//
// (zero outside the zones, continuous at their borders). The law applies only N^T tau_0
// (ImpedanceGains::null_space_torque): a torque, not an acceleration, because the self-motion that can
// relieve a light wrist joint is the heavy elbow's swivel; K_n's damping bounds its speed. The task has
// priority: a joint the task itself drives into its limit is not held back (docs/control.md).
#pragma once

#include "coop/math/types.hpp"
#include "coop/model/bimanual_model.hpp"
#include "coop/status.hpp"

namespace coop {

struct JointLimitAvoidance {
  Scalar zone_rad = Scalar(0.35);  ///< d: width of the zone before each limit [rad] (20 deg)
  Scalar gain = Scalar(0);         ///< k_l [Nm/rad]; 0: off
};

/// kInvalidArgument unless 0 < zone_rad <= 1 and gain >= 0 (finite).
[[nodiscard]] Status validate(const JointLimitAvoidance& params) noexcept;

/// The joint-limit torque tau_0 (above) for the joint positions q of both arms (model.arm[a].limits).
/// kNonFinite for a non-finite q (tau_0 zero); kInvalidArgument for bad params (tau_0 zero).
[[nodiscard]] Status joint_limit_torque(const BimanualModel& model, const Vec14& q,
                                        const JointLimitAvoidance& params, Vec14& tau_0) noexcept;

/// The smallest distance of any joint to its nearer limit [rad] (negative: beyond it). NaN for a non-finite q.
[[nodiscard]] Scalar joint_limit_margin(const BimanualModel& model, const Vec14& q) noexcept;

}  // namespace coop
