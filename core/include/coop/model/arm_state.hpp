// What one control tick needs from one arm's model (eq. 19-23), all in the common base frame tau_b.
// Produced by the model's combined tick call; consumed by the task-space and control modules.
#pragma once

#include "coop/math/types.hpp"

namespace coop {

struct ArmKinDyn {
  Pose tcp;                          ///< TCP pose in tau_b: R_i^b, p_i^b
  Mat67 J = Mat67::Zero();           ///< geometric Jacobian in tau_b, rows: linear (3) then angular (3)
  Vec6 Jdot_qdot = Vec6::Zero();     ///< bias acceleration J' q' in tau_b (same row order)
  Mat7 H = Mat7::Identity();         ///< joint-space inertia incl. the arm's payload share [kg m^2]
  Vec7 h = Vec7::Zero();             ///< Coriolis, centrifugal and gravity torques incl. payload [Nm]
  Vec7 g = Vec7::Zero();             ///< gravity torques alone incl. payload [Nm]
};

}  // namespace coop
