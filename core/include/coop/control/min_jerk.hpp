// A minimum-jerk move between two task references: the position blends along the straight line, the
// orientation along the geodesic, with the profile
//   s(u) = 10 u^3 - 15 u^4 + 6 u^5,  u = min(t / T, 1),
// so velocity and acceleration are zero at both ends. The controller's return to the skill's start uses it.
#pragma once

#include "coop/control/impedance.hpp"
#include "coop/math/types.hpp"

namespace coop {

/// s(u) and its first and second time derivatives at time t of a move of duration T (> 0).
struct MinJerkProfile {
  Scalar s = 0;    ///< [0, 1]
  Scalar ds = 0;   ///< ds/dt [1/s]
  Scalar dds = 0;  ///< d^2s/dt^2 [1/s^2]
};

[[nodiscard]] MinJerkProfile min_jerk_profile(Scalar t, Scalar T) noexcept;

/// s(u) alone, u in [0, 1] (the blends of the lead bound and the settled goal use it).
[[nodiscard]] inline Scalar min_jerk(Scalar u) noexcept { return u * u * u * (Scalar(10) + u * (Scalar(-15) + Scalar(6) * u)); }

/// The reference at profile `m` of the move from `from` to `to` (positions and orientations of the
/// references; their velocities are not used). Orientation: q = exp(s rv) q_from with rv the rotation
/// vector taking q_from to q_to.
void min_jerk_blend(const TaskReference& from, const TaskReference& to, const MinJerkProfile& m,
                    TaskReference& out) noexcept;

}  // namespace coop
