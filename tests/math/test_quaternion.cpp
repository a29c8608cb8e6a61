// Quaternion log/exp (28)-(29), orientation error, rotation matrix conversions.
#include <CppUTest/TestHarness.h>

#include <cmath>

#include "coop/math/quaternion.hpp"
#include "test_helpers.hpp"

using namespace coop;

namespace {
double quat_distance(const Quat& a, const Quat& b) {  // same rotation up to sign
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}
Quat axis_angle(const Vec3& axis, double angle) { return Quat(Eigen::AngleAxisd(angle, axis.normalized())); }
}  // namespace

TEST_GROUP(Quaternion){};

TEST(Quaternion, LogExpRoundTripOnRandomRotations) {
  test::Rng rng(1);
  double worst_q = 0, worst_r = 0;
  for (int i = 0; i < 10000; ++i) {
    const Quat q = rng.quat();
    const Quat back = quat_exp(quat_log(q));
    worst_q = std::max(worst_q, (back.coeffs() - q.coeffs()).norm());  // exact, sign included
    // log(exp(r)) for |r| < pi (the principal domain of arccos)
    const Vec3 r = rng.vec3(-1.8, 1.8);
    if (r.norm() < M_PI - 1e-6) worst_r = std::max(worst_r, (quat_log(quat_exp(r)) - r).norm());
  }
  CHECK(worst_q <= 1e-12);
  CHECK(worst_r <= 1e-12);
}

TEST(Quaternion, EdgeCases) {
  // identity
  CHECK(quat_log(Quat::Identity()).norm() == 0.0);
  CHECK((quat_exp(Vec3::Zero()).coeffs() - Quat::Identity().coeffs()).norm() == 0.0);
  const Vec3 axis = Vec3(1, -2, 0.5).normalized();
  // angles within 1e-9 of 0 and of pi (rotation angle = 2 * |log|)
  for (double angle : {1e-9, 1e-12, 3e-10, M_PI - 1e-9, M_PI - 1e-12, M_PI}) {
    const Quat q = axis_angle(axis, angle);
    const Vec3 l = quat_log(q);
    CHECK((2.0 * l - angle * axis).norm() <= 1e-12);
    CHECK((quat_exp(l).coeffs() - q.coeffs()).norm() <= 1e-12);
  }
  // q and -q: the same rotation, the same orientation error and rotation vector
  test::Rng rng(2);
  for (int i = 0; i < 1000; ++i) {
    const Quat a = rng.quat(), b = rng.quat();
    const Quat nb(-b.w(), -b.x(), -b.y(), -b.z());
    CHECK((orientation_error(a, b) - orientation_error(a, nb)).norm() <= 1e-12);
    CHECK((rotation_vector(b) - rotation_vector(nb)).norm() <= 1e-12);
    CHECK(rotation_vector(b).norm() <= M_PI + 1e-12);
  }
}

TEST(Quaternion, ErrorIsRotationVectorOfRelativeRotation) {
  test::Rng rng(3);
  for (int i = 0; i < 2000; ++i) {
    const Quat q_b = rng.quat();
    const Vec3 axis = rng.vec3(-1, 1).normalized();
    const double angle = rng.uniform(0.0, M_PI - 1e-6);
    const Quat q_rel = axis_angle(axis, angle);
    const Quat q_a = q_rel * q_b;  // q_a = rotation of q_b by angle about axis (base frame)
    const Vec3 e = orientation_error(q_a, q_b);
    CHECK((e - angle * axis).norm() <= 1e-10);
    // and the error really rotates q_b onto q_a
    CHECK(quat_distance(quat_from_rotation_vector(e) * q_b, q_a) <= 1e-12);
  }
}

TEST(Quaternion, RotationMatrixRoundTrip) {
  test::Rng rng(4);
  double worst = 0;
  for (int i = 0; i < 10000; ++i) {
    const Quat q = rng.quat();
    const Mat3 R = to_rotation_matrix(q);
    COOP_CHECK_NEAR_MAT(Mat3(q.toRotationMatrix()), R, 1e-14);  // independent: Eigen
    CHECK(std::abs(R.determinant() - 1.0) <= 1e-12);
    worst = std::max(worst, quat_distance(to_quaternion(R), q));
  }
  CHECK(worst <= 1e-12);
  // branch selection near 180 degrees about each axis and their diagonals (trace -> -1)
  for (const Vec3& axis : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 0), Vec3(0, 1, 1), Vec3(1, 1, 1)}) {
    for (double angle : {M_PI, M_PI - 1e-8, M_PI - 1e-3}) {
      const Quat q = axis_angle(axis, angle);
      CHECK(quat_distance(to_quaternion(to_rotation_matrix(q)), q) <= 1e-12);
    }
  }
  CHECK(to_quaternion(to_rotation_matrix(rng.quat())).w() >= 0.0);
}

TEST(Quaternion, RotateAndSkew) {
  test::Rng rng(5);
  for (int i = 0; i < 100; ++i) {
    const Quat q = rng.quat();
    const Vec3 x = rng.vec3(-1, 1), y = rng.vec3(-1, 1);
    // (0, R x) = q * (0, x) * conj(q)
    const Quat px(0, x.x(), x.y(), x.z());
    const Quat r = q * px * conj(q);
    COOP_CHECK_NEAR_MAT(Vec3(r.x(), r.y(), r.z()), rotate(q, x), 1e-14);
    COOP_CHECK_NEAR_MAT(to_rotation_matrix(q) * x, rotate(q, x), 1e-14);
    COOP_CHECK_NEAR_MAT(x.cross(y), skew(x) * y, 1e-15);
    COOP_CHECK_NEAR_MAT(Mat3(-skew(x).transpose()), skew(x), 0.0);
    // R S(x) R^T = S(R x), used in (21)
    const Mat3 R = to_rotation_matrix(q);
    COOP_CHECK_NEAR_MAT(Mat3(R * skew(x) * R.transpose()), skew(R * x), 1e-14);
  }
}

TEST(Quaternion, SameHemisphere) {
  const Quat q = axis_angle(Vec3::UnitZ(), 0.3);
  const Quat nq(-q.w(), -q.x(), -q.y(), -q.z());
  CHECK(same_hemisphere(nq, q).coeffs().dot(q.coeffs()) > 0);
  CHECK((same_hemisphere(q, q).coeffs() - q.coeffs()).norm() == 0.0);
}
