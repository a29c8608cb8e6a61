// The controller's parameters: the law, the adaptation (33)-(38), the SS-DMPs and the learning factor of
// Algorithm 1, and what the paper leaves to the implementation (demonstration damping, return, settling).
#pragma once

#include "coop/adapt/lead_bound.hpp"
#include "coop/adapt/speed.hpp"
#include "coop/adapt/stiffness.hpp"
#include "coop/control/impedance.hpp"
#include "coop/control/joint_limits.hpp"
#include "coop/dmp/cartesian_dmp.hpp"
#include "coop/status.hpp"

namespace coop {

struct ControllerParams {
  ImpedanceGains gains;            ///< initial gains; K_ap, D_ap are set by the adaptation every tick
  ControlParams control;           ///< law, damping floor, saturation, rate limit
  /// Beyond the paper (on by default): the null space pushes the joints out of a 20 deg zone before their
  /// limits with 100 Nm/rad (joint_limits.hpp; docs/control.md "Joint limits"); gain 0 turns it off.
  JointLimitAvoidance joint_limits{Scalar(0.35), Scalar(100)};
  StiffnessParams stiffness;       ///< (33)-(37)
  SpeedParams speed;               ///< (38)
  /// Beyond the paper (off by default: free_lead_m = 0, the paper's (38) alone): the command waits for a person
  /// who holds back (coop/adapt/lead_bound.hpp, docs/adaptation.md "A command that waits for the person").
  LeadBoundParams lead_bound;
  /// The external joint torques of ControllerInput include the carried object's load (the simulators' plants;
  /// a KRC whose tool data leave the object out). false: the port reports them without it (a KRC with the
  /// object in its load data), and its weight is not subtracted from the person's force.
  bool external_torques_include_object = true;
  DmpGains dmp;                    ///< alpha_z, beta_z, alpha_x
  Scalar zeta = 0.4;               ///< learning factor of (30)-(32), paper: 0.4
  /// Beyond the paper (docs/adaptation.md "A covariance that forgets a task change"): the forgetting factor of
  /// the covariance update (31), in [0, 1]; 0: zeta, the paper's (31). A larger one forgets the systematic
  /// Delta p of a task change sooner (and the variability sooner too).
  Scalar zeta_sigma = 0;
  /// Beyond the paper (off: the paper's (31)): the covariance about the updated mean, Delta p' = p_m - p_l+1 =
  /// (1 - zeta) Delta p in (31), so the part of a shift the mean (30) has already taken is not counted as spread.
  bool covariance_about_updated_mean = false;
  /// Beyond the paper (off: the paper's (31)): the spread of (31) is the impedance's force across the path over
  /// its stiffness, K_ap^-1 (K_ap Delta p + D_ap Delta p') = Delta p + K_ap^-1 D_ap Delta p': what the person
  /// pushed, not only how far the damped plate gave way (docs/adaptation.md "The spread from the impedance's
  /// force"). The mean (30) stays the paper's.
  bool spread_from_impedance_force = false;
  /// Beyond the paper (off by default): track the orientation variance Sigma_o (3x3, tangent space, tau_b)
  /// across repetitions like (31) and adapt the rotational stiffness the same way as (34)-(36)
  /// (update_orientation_factor, coop/adapt/stiffness.hpp).
  bool track_orientation_variance = false;
  OrientationStiffnessParams orientation_stiffness;
  bool adapt_speed = true;         ///< (38) on
  /// During the demonstration the absolute task is free (zero stiffness, this damping [1/s or Ns/m]) while
  /// the relative task keeps the grip at its K_rp, K_rq.
  Scalar demo_absolute_damping = 5.0;
  Scalar return_duration_s = 3.0;  ///< duration of the minimum-jerk move back to the skill's start
  Scalar settle_speed = 0.005;     ///< [m/s]: Adapting ends only when the finishing DMP moves slower
  /// A reading of Algorithm 1 (on by default; false: the sample at x_min is the goal's, literally): the goal sample of the update is the
  /// plate's pose where it settled after the person's placement (docs/adaptation.md "The goal from where the
  /// plate settled"). Adapting first waits until the finishing DMP and the measured plate have both moved slower
  /// than settle_speed for settled_hold_s (at most settle_timeout_s), then shifts the measured end of the path
  /// onto that pose over the last settled_ramp of nominal time and starts the update.
  bool goal_from_settled_pose = true;
  Scalar settled_hold_s = 0.2;
  Scalar settle_timeout_s = 3.0;
  Scalar settled_ramp = 0.1;
};

/// kInvalidArgument when any part is out of its documented range.
[[nodiscard]] Status validate(const ControllerParams& params) noexcept;

}  // namespace coop
