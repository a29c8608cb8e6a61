#include "coop/control/min_jerk.hpp"

#include <cmath>

#include "coop/math/quaternion.hpp"

namespace coop {

MinJerkProfile min_jerk_profile(Scalar t, Scalar T) noexcept {
  const Scalar u = std::fmin(t / T, Scalar(1));
  MinJerkProfile m;
  m.s = min_jerk(u);
  m.ds = (u < 1) ? Scalar(30) * u * u * (u - 1) * (u - 1) / T : Scalar(0);
  m.dds = (u < 1) ? Scalar(60) * u * (Scalar(2) * u * u - Scalar(3) * u + 1) / (T * T) : Scalar(0);
  return m;
}

void min_jerk_blend(const TaskReference& from, const TaskReference& to, const MinJerkProfile& m,
                    TaskReference& out) noexcept {
  const Vec3 dp = to.p - from.p;
  const Vec3 rv = orientation_error(to.q, from.q);  // rotation taking from.q to to.q
  out.p = from.p + m.s * dp;
  out.v = m.ds * dp;
  out.a = m.dds * dp;
  out.q = (quat_from_rotation_vector(m.s * rv) * from.q).normalized();
  out.w = m.ds * rv;
  out.w_dot = m.dds * rv;
}

}  // namespace coop
