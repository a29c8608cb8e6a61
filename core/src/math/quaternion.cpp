#include "coop/math/quaternion.hpp"

#include <cmath>

namespace coop {

Vec3 quat_log(const Quat& q) noexcept {  // eq. (28)
  const Vec3 u(q.x(), q.y(), q.z());
  const Scalar un = u.norm();
  if (un == Scalar(0)) return Vec3::Zero();
  // arccos(v) / |u| computed as atan2(|u|, v) / |u|: well conditioned at v -> +-1 and at v -> 0.
  const Scalar v = q.w();
  const Scalar half_angle = std::atan2(un, v);
  Scalar scale;
  if (v > Scalar(0) && un < Scalar(1e-6)) {
    // atan2(s, v)/s for s -> 0 with v = sqrt(1 - s^2) ~ 1: 1/v (1 - s^2/(3 v^2)); error O(s^4).
    const Scalar s2v = (un * un) / (v * v);
    scale = (Scalar(1) - s2v / Scalar(3)) / v;
  } else {
    scale = half_angle / un;
  }
  return scale * u;
}

Quat quat_exp(const Vec3& r) noexcept {  // eq. (29)
  const Scalar n = r.norm();
  if (n == Scalar(0)) return Quat::Identity();
  Scalar sinc;  // sin(n) / n
  if (n < Scalar(1e-4)) {
    const Scalar n2 = n * n;
    sinc = Scalar(1) - n2 / Scalar(6) + n2 * n2 / Scalar(120);
  } else {
    sinc = std::sin(n) / n;
  }
  return Quat(std::cos(n), sinc * r.x(), sinc * r.y(), sinc * r.z());
}

Vec3 rotation_vector(const Quat& q) noexcept {
  const Quat h = (q.w() < Scalar(0)) ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
  return Scalar(2) * quat_log(h);
}

Vec3 orientation_error(const Quat& q_a, const Quat& q_b) noexcept {
  return rotation_vector(q_a * q_b.conjugate());
}

Mat3 to_rotation_matrix(const Quat& q) noexcept {
  const Scalar w = q.w(), x = q.x(), y = q.y(), z = q.z();
  Mat3 R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),   //
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return R;
}

Quat to_quaternion(const Mat3& R) noexcept {
  // Shepperd: pick the largest of 4w^2 = 1 + tr, 4x^2 = 1 + R00 - R11 - R22, ... to divide by.
  const Scalar tr = R(0, 0) + R(1, 1) + R(2, 2);
  const Scalar c0 = tr, c1 = R(0, 0), c2 = R(1, 1), c3 = R(2, 2);
  Scalar w, x, y, z;
  if (c0 >= c1 && c0 >= c2 && c0 >= c3) {
    const Scalar s = std::sqrt(Scalar(1) + tr) * Scalar(2);  // 4w
    w = Scalar(0.25) * s;
    x = (R(2, 1) - R(1, 2)) / s;
    y = (R(0, 2) - R(2, 0)) / s;
    z = (R(1, 0) - R(0, 1)) / s;
  } else if (c1 >= c2 && c1 >= c3) {
    const Scalar s = std::sqrt(Scalar(1) + R(0, 0) - R(1, 1) - R(2, 2)) * Scalar(2);  // 4x
    w = (R(2, 1) - R(1, 2)) / s;
    x = Scalar(0.25) * s;
    y = (R(0, 1) + R(1, 0)) / s;
    z = (R(0, 2) + R(2, 0)) / s;
  } else if (c2 >= c3) {
    const Scalar s = std::sqrt(Scalar(1) + R(1, 1) - R(0, 0) - R(2, 2)) * Scalar(2);  // 4y
    w = (R(0, 2) - R(2, 0)) / s;
    x = (R(0, 1) + R(1, 0)) / s;
    y = Scalar(0.25) * s;
    z = (R(1, 2) + R(2, 1)) / s;
  } else {
    const Scalar s = std::sqrt(Scalar(1) + R(2, 2) - R(0, 0) - R(1, 1)) * Scalar(2);  // 4z
    w = (R(1, 0) - R(0, 1)) / s;
    x = (R(0, 2) + R(2, 0)) / s;
    y = (R(1, 2) + R(2, 1)) / s;
    z = Scalar(0.25) * s;
  }
  Quat q(w, x, y, z);
  if (q.w() < Scalar(0)) q.coeffs() = -q.coeffs();
  q.normalize();
  return q;
}

}  // namespace coop
