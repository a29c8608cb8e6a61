// Core math checks on the target: the same properties as tests/math (host, CppUTest), on fewer
// samples, computed by the board's compiler, libm and FPU.
#include <cmath>

#include "check.hpp"
#include "coop/math/linalg.hpp"
#include "coop/math/quaternion.hpp"

namespace coop::selftest {
namespace {

constexpr int kRotations = 500;
constexpr double kPi = 3.141592653589793;

Quat random_quat(Rng& rng) noexcept {
  Quat q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
  q.normalize();
  return q;
}

// q and -q are the same rotation.
double quat_distance(const Quat& a, const Quat& b) noexcept {
  const double plus = (a.coeffs() - b.coeffs()).cwiseAbs().maxCoeff();
  const double minus = (a.coeffs() + b.coeffs()).cwiseAbs().maxCoeff();
  return plus < minus ? plus : minus;
}

Quat axis_angle(const Vec3& axis, double angle) noexcept {
  return quat_from_rotation_vector(axis.normalized() * angle);
}

}  // namespace

void check_quaternions() {
  Rng rng(20160101);
  {
    Group g("quaternion exp(log(q)) = q, random rotations (eq. 28-29)");
    for (int i = 0; i < kRotations; ++i) {
      const Quat q = random_quat(rng);
      g.near((quat_exp(quat_log(q)).coeffs() - q.coeffs()).cwiseAbs().maxCoeff(), 1e-12, "exp(log(q))");
    }
  }
  {
    Group g("quaternion log(exp(r)) = r, |r| < pi");
    for (int i = 0; i < kRotations; ++i) {
      const Vec3 axis(rng.normal(), rng.normal(), rng.normal());
      const Vec3 r = axis.normalized() * rng.uniform(0.0, 3.14);
      g.near((quat_log(quat_exp(r)) - r).cwiseAbs().maxCoeff(), 1e-12, "log(exp(r))");
    }
  }
  {
    Group g("quaternion edge cases: identity, angles near 0 and pi, q and -q");
    const Quat id = Quat::Identity();
    g.check(quat_log(id).norm() == 0.0, "log(identity) = 0");
    g.near((quat_exp(Vec3::Zero()).coeffs() - id.coeffs()).cwiseAbs().maxCoeff(), 0.0, "exp(0) = identity");
    const Vec3 axis = Vec3(1, -2, 3).normalized();
    for (double angle : {1e-9, 1e-12, 1e-5, kPi - 1e-9}) {
      const Quat q = axis_angle(axis, angle);
      g.near((rotation_vector(q) - axis * angle).cwiseAbs().maxCoeff(), 1e-12, "rotation vector near 0 / pi");
      g.near((quat_exp(quat_log(q)).coeffs() - q.coeffs()).cwiseAbs().maxCoeff(), 1e-12, "round trip near 0 / pi");
      g.check(quat_log(q).allFinite(), "finite log");
    }
    // Exactly pi: +axis pi and -axis pi are the same rotation; either is right, nothing else.
    const Vec3 r_pi = rotation_vector(axis_angle(axis, kPi));
    g.near(std::fabs(r_pi.norm() - kPi), 1e-12, "|rotation vector| = pi at pi");
    g.near(std::fabs(std::fabs(r_pi.normalized().dot(axis)) - 1.0), 1e-12, "rotation vector along the axis at pi");
    for (int i = 0; i < kRotations; ++i) {
      const Quat a = random_quat(rng);
      const Quat b = random_quat(rng);
      const Quat minus_a(-a.w(), -a.x(), -a.y(), -a.z());
      g.near((orientation_error(a, b) - orientation_error(minus_a, b)).cwiseAbs().maxCoeff(), 1e-12, "q and -q");
    }
  }
  {
    Group g("orientation error 2 log(q_a conj(q_b)) = rotation vector of the relative rotation");
    for (int i = 0; i < kRotations; ++i) {
      const Quat b = random_quat(rng);
      const Vec3 axis(rng.normal(), rng.normal(), rng.normal());
      const Vec3 r = axis.normalized() * rng.uniform(0.0, 3.1);
      const Quat a = quat_from_rotation_vector(r) * b;  // a = exp(r/2) b
      const Vec3 e = orientation_error(a, b);
      g.near((e - r).cwiseAbs().maxCoeff(), 1e-11, "e = r");
      g.check(e.norm() <= kPi + 1e-12, "|e| <= pi");
    }
  }
  {
    Group g("rotation matrix <-> quaternion round trip");
    for (int i = 0; i < kRotations; ++i) {
      const Quat q = random_quat(rng);
      const Mat3 R = to_rotation_matrix(q);
      g.near((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-14, "R orthonormal");
      g.near(std::fabs(R.determinant() - 1.0), 1e-14, "det R = 1");
      const Quat back = to_quaternion(R);
      g.near(quat_distance(back, q), 1e-14, "to_quaternion(to_rotation_matrix(q)) = +-q");
      g.check(back.w() >= 0.0, "w >= 0");
      const Vec3 x(rng.normal(), rng.normal(), rng.normal());
      g.near((rotate(q, x) - R * x).cwiseAbs().maxCoeff(), 1e-13, "rotate(q, x) = R x");
    }
  }
}

void check_spd_sqrt() {
  Rng rng(37);
  Group g("SPD square root (eq. 37): S S = A, S = S^T");
  for (int i = 0; i < 200; ++i) {
    Mat3 B;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) B(r, c) = rng.normal();
    const Mat3 A = B * B.transpose() + 0.01 * Mat3::Identity();
    const Mat3 S = spd_sqrt(A);
    const double scale = A.cwiseAbs().maxCoeff();
    g.near((S * S - A).cwiseAbs().maxCoeff() / scale, 1e-12, "S S = A (relative)");
    g.near((S - S.transpose()).cwiseAbs().maxCoeff(), 0.0, "symmetric");
  }
  const Mat3 D = Vec3(4.0, 9.0, 1e4).asDiagonal();
  const Mat3 expected = Vec3(2.0, 3.0, 100.0).asDiagonal();
  g.near((spd_sqrt(D) - expected).cwiseAbs().maxCoeff() / 100.0, 1e-14, "diagonal closed form");
}

void check_path_frame() {
  Group g("path frame (eq. 33): orthonormal, right-handed, t = v/|v|, suspension");
  PathFrame frame;
  g.check(!update_path_frame(frame, Vec3::Zero(), Vec3::Zero(), 1e-6, 1e-9), "no motion: suspended");
  g.near((frame.R_bp - Mat3::Identity()).cwiseAbs().maxCoeff(), 0.0, "default frame before motion = identity");

  // Circular motion in the xy plane: b = +z, t = v/|v|.
  for (int k = 0; k < 100; ++k) {
    const double t = 0.0628 * k;
    const Vec3 v(-std::sin(t), std::cos(t), 0.0);
    const Vec3 a(-std::cos(t), -std::sin(t), 0.0);
    g.check(update_path_frame(frame, 0.5 * v, 0.25 * a, 1e-6, 1e-9), "curved motion updates");
    const Mat3& R = frame.R_bp;
    g.near((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-14, "orthonormal");
    g.near(std::fabs(R.determinant() - 1.0), 1e-14, "det = +1");
    g.near((R.col(2) - v).cwiseAbs().maxCoeff(), 1e-14, "tangent = v/|v|");
    g.near((R.col(1) - Vec3::UnitZ()).cwiseAbs().maxCoeff(), 1e-14, "binormal = v x a / |v x a|");
  }
  const Mat3 before = frame.R_bp;
  g.check(!update_path_frame(frame, Vec3(1e-9, 0, 0), Vec3(0, 1, 0), 1e-6, 1e-9), "stop: suspended");
  g.near((frame.R_bp - before).cwiseAbs().maxCoeff(), 0.0, "stop keeps the previous frame");
  const Vec3 t_now = before.col(2);
  g.check(!update_path_frame(frame, 0.3 * t_now, 2.0 * t_now, 1e-6, 1e-9), "straight line: suspended");
  g.near((frame.R_bp - before).cwiseAbs().maxCoeff(), 1e-15, "straight line along t keeps the frame");
  const double nan = std::nan("");
  g.check(!update_path_frame(frame, Vec3(nan, 0, 0), Vec3::Zero(), 1e-6, 1e-9), "NaN input: suspended");
  g.check(frame.R_bp.allFinite(), "never NaN");
}

}  // namespace coop::selftest
