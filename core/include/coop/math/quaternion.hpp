// Quaternion and rotation utilities of the paper: products (15)-(17), log (28), exp (29),
// the orientation error 2 log(q_a * conj(q_b)), skew matrices S(x) of (20)-(22).
//
// Conventions (docs/math.md):
//  - Hamilton product, q = (w, x, y, z) = (v, u); a vector is rotated as (0, R x) = q * (0, x) * conj(q).
//  - log(q) = arccos(v) u / |u| (28) returns HALF the rotation vector; exp(r) (29) is its inverse, so the
//    rotation vector of q is 2 log(q) and exp(theta k / 2) rotates by theta about the unit axis k.
//  - quat_log is exactly (28) (no hemisphere choice); orientation_error picks the shortest rotation:
//    q and -q give the same error.
#pragma once

#include "coop/math/types.hpp"

namespace coop {

/// Conjugate (= inverse for unit quaternions).
[[nodiscard]] inline Quat conj(const Quat& q) noexcept { return q.conjugate(); }

/// Quaternion product a * b (Hamilton).
[[nodiscard]] inline Quat qmul(const Quat& a, const Quat& b) noexcept { return a * b; }

/// Rotate a vector: (0, y) = q * (0, x) * conj(q).
[[nodiscard]] inline Vec3 rotate(const Quat& q, const Vec3& x) noexcept { return q * x; }

/// Eq. (28): log(v, u) = arccos(v) u/|u|, 0 for u = 0. Accurate near the identity (uses atan2 and a
/// series) and near angle pi. Defined for unit q; w < 0 returns |log| > pi/2 (no hemisphere flip).
[[nodiscard]] Vec3 quat_log(const Quat& q) noexcept;

/// Eq. (29): exp(r) = (cos|r|, sin|r| r/|r|), (1, 0) for r = 0. Series near r = 0.
[[nodiscard]] Quat quat_exp(const Vec3& r) noexcept;

/// Orientation error e = 2 log(q_a * conj(q_b)) (eq. 4, 25, 32): the rotation vector (axis * angle,
/// in the frame where q_a and q_b are expressed) that takes q_b to q_a, |e| <= pi. q_a * conj(q_b)
/// is put on the w >= 0 hemisphere first, so q and -q give the same error.
[[nodiscard]] Vec3 orientation_error(const Quat& q_a, const Quat& q_b) noexcept;

/// Quaternion of a rotation vector: exp(r / 2), the inverse of 2 log.
[[nodiscard]] inline Quat quat_from_rotation_vector(const Vec3& r) noexcept { return quat_exp(r * Scalar(0.5)); }

/// Rotation vector (axis * angle) of q, on the shortest hemisphere: |result| <= pi.
[[nodiscard]] Vec3 rotation_vector(const Quat& q) noexcept;

/// Skew-symmetric matrix S(x) with S(x) y = x cross y.
[[nodiscard]] inline Mat3 skew(const Vec3& x) noexcept {
  Mat3 S;
  S << 0, -x.z(), x.y(),  //
      x.z(), 0, -x.x(),   //
      -x.y(), x.x(), 0;
  return S;
}

/// Rotation matrix of a unit quaternion.
[[nodiscard]] Mat3 to_rotation_matrix(const Quat& q) noexcept;

/// Unit quaternion of a rotation matrix (Shepperd's branch selection: the largest of
/// w^2, x^2, y^2, z^2 is computed first, so no small-number division). Result has w >= 0.
[[nodiscard]] Quat to_quaternion(const Mat3& R) noexcept;

/// Put q on the same hemisphere as reference (q -> -q where q . reference < 0).
[[nodiscard]] inline Quat same_hemisphere(const Quat& q, const Quat& reference) noexcept {
  return (q.coeffs().dot(reference.coeffs()) < Scalar(0)) ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

/// True when every component is finite.
[[nodiscard]] inline bool all_finite(const Quat& q) noexcept { return q.coeffs().allFinite(); }

}  // namespace coop
