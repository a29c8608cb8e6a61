// SPD square root (for eq. 37) and the Frenet-Serret path frame of eq. (33) with suspension.
#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "coop/math/linalg.hpp"
#include "test_helpers.hpp"

using namespace coop;

TEST_GROUP(SpdSqrt){};

TEST(SpdSqrt, SquaresBackAndIsSymmetric) {
  test::Rng rng(11);
  for (int i = 0; i < 2000; ++i) {
    const Mat3 R = rng.quat().toRotationMatrix();
    // eigenvalues spanning the stiffness range the controller uses (1 .. 1e5 N/m), some repeated
    Vec3 d(std::pow(10.0, rng.uniform(0, 5)), std::pow(10.0, rng.uniform(0, 5)), std::pow(10.0, rng.uniform(0, 5)));
    if (i % 7 == 0) d(1) = d(0);
    const Mat3 A = R * d.asDiagonal() * R.transpose();
    const Mat3 S = spd_sqrt(A);
    CHECK(((S * S - A).norm() / A.norm()) <= 1e-12);
    COOP_CHECK_NEAR_MAT(Mat3(S.transpose()), S, 0.0);
    // principal root: positive definite, eigenvalues sqrt(d)
    const Mat3 expected = R * d.cwiseSqrt().asDiagonal() * R.transpose();
    CHECK(((S - expected).norm() / expected.norm()) <= 1e-12);
  }
  COOP_CHECK_NEAR_MAT(Mat3(Mat3::Identity() * 10.0), spd_sqrt(Mat3::Identity() * 100.0), 1e-13);
  COOP_CHECK_NEAR_MAT(Mat3::Zero(), spd_sqrt(Mat3::Zero()), 0.0);
}

TEST_GROUP(PathFrame){};

namespace {
void check_orthonormal_right_handed(const Mat3& R) {
  COOP_CHECK_NEAR_MAT(Mat3::Identity(), Mat3(R.transpose() * R), 1e-12);
  CHECK(std::abs(R.determinant() - 1.0) <= 1e-12);
}
}  // namespace

TEST(PathFrame, OrthonormalRightHandedTangentAlongVelocity) {
  test::Rng rng(12);
  PathFrame f;
  for (int i = 0; i < 5000; ++i) {
    const Vec3 v = rng.vec3(-1, 1), a = rng.vec3(-5, 5);
    if (v.norm() < 1e-3 || v.cross(a).norm() < 1e-3) continue;
    CHECK(update_path_frame(f, v, a, 1e-4, 1e-6));
    check_orthonormal_right_handed(f.R_bp);
    COOP_CHECK_NEAR_MAT(Vec3(v.normalized()), Vec3(f.R_bp.col(2)), 1e-14);
    COOP_CHECK_NEAR_MAT(Vec3(v.cross(a).normalized()), Vec3(f.R_bp.col(1)), 1e-14);
    // the normal points toward the acceleration's part orthogonal to v (centre of curvature)
    CHECK(f.R_bp.col(0).dot(a) > 0.0);
  }
}

TEST(PathFrame, CircleGivesInwardNormal) {
  // p = r (cos wt, sin wt, 0): t tangential, b = +z, n = toward the centre
  PathFrame f;
  const double r = 0.3, w = 2.0, t = 0.7;
  const Vec3 v(-r * w * std::sin(w * t), r * w * std::cos(w * t), 0);
  const Vec3 a(-r * w * w * std::cos(w * t), -r * w * w * std::sin(w * t), 0);
  CHECK(update_path_frame(f, v, a, 1e-4, 1e-6));
  COOP_CHECK_NEAR_MAT(Vec3::UnitZ(), Vec3(f.R_bp.col(1)), 1e-14);
  COOP_CHECK_NEAR_MAT(Vec3(-std::cos(w * t), -std::sin(w * t), 0), Vec3(f.R_bp.col(0)), 1e-14);
}

TEST(PathFrame, SuspensionKeepsFrameForStopsAndStraightLines) {
  PathFrame f;
  const Vec3 v(0.2, 0.1, 0.0), a(0.0, 1.0, 0.3);
  CHECK(update_path_frame(f, v, a, 1e-4, 1e-6));
  const Mat3 before = f.R_bp;
  // a stop: v = 0, v tiny, NaN: nothing changes, no NaN
  CHECK_FALSE(update_path_frame(f, Vec3::Zero(), a, 1e-4, 1e-6));
  COOP_CHECK_NEAR_MAT(before, f.R_bp, 0.0);
  CHECK_FALSE(update_path_frame(f, Vec3(1e-6, 0, 0), a, 1e-4, 1e-6));
  COOP_CHECK_NEAR_MAT(before, f.R_bp, 0.0);
  CHECK_FALSE(update_path_frame(f, Vec3(NAN, 0, 0), a, 1e-4, 1e-6));
  COOP_CHECK_NEAR_MAT(before, f.R_bp, 0.0);
  CHECK(f.last_suspended);
  // straight line along the same tangent (a parallel to v, or zero): exactly the previous frame
  CHECK_FALSE(update_path_frame(f, v, 3.0 * v, 1e-4, 1e-6));
  COOP_CHECK_NEAR_MAT(before, f.R_bp, 1e-15);
  CHECK_FALSE(update_path_frame(f, 2.0 * v, Vec3::Zero(), 1e-4, 1e-6));
  COOP_CHECK_NEAR_MAT(before, f.R_bp, 1e-15);
  // straight line in a new direction: t follows v, frame stays orthonormal
  const Vec3 v2(0.0, 0.3, 0.1);
  CHECK_FALSE(update_path_frame(f, v2, Vec3::Zero(), 1e-4, 1e-6));
  check_orthonormal_right_handed(f.R_bp);
  COOP_CHECK_NEAR_MAT(Vec3(v2.normalized()), Vec3(f.R_bp.col(2)), 1e-14);
  CHECK(f.R_bp.allFinite());
}

TEST(PathFrame, DefaultsBeforeFirstFrame) {
  PathFrame f;
  CHECK_FALSE(update_path_frame(f, Vec3::Zero(), Vec3::Zero(), 1e-4, 1e-6));
  COOP_CHECK_NEAR_MAT(Mat3::Identity(), f.R_bp, 0.0);
  CHECK_FALSE(f.has_frame);
  const Vec3 v(0.0, 0.0, -0.5);  // straight start, frame from the tangent alone
  CHECK_FALSE(update_path_frame(f, v, Vec3::Zero(), 1e-4, 1e-6));
  CHECK(f.has_frame);
  check_orthonormal_right_handed(f.R_bp);
  COOP_CHECK_NEAR_MAT(Vec3(0, 0, -1), Vec3(f.R_bp.col(2)), 1e-15);
}

TEST_GROUP(JacobiEigen){};

TEST(JacobiEigen, MatchesEigensSolverOnRandomSymmetricMatrices) {
  test::Rng rng(13);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix<double, 12, 12> B;
    for (int r = 0; r < 12; ++r)
      for (int c = 0; c < 12; ++c) B(r, c) = rng.uniform(-1, 1);
    Eigen::Matrix<double, 12, 12> A = B * B.transpose();
    if (trial % 3 == 0) A.diagonal()(5) += 1e6;  // badly scaled
    if (trial % 5 == 0) A = A - A.col(0) * A.col(0).transpose() / A(0, 0);  // singular
    Eigen::Matrix<double, 12, 1> lambda;
    Eigen::Matrix<double, 12, 12> V;
    symmetric_eigen_jacobi<12>(A, lambda, V);
    const double scale = A.norm();
    CHECK((V * lambda.asDiagonal() * V.transpose() - A).norm() <= 1e-12 * scale);
    CHECK((V.transpose() * V - Eigen::Matrix<double, 12, 12>::Identity()).norm() <= 1e-12);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> es(A);  // independent reference
    Eigen::Matrix<double, 12, 1> sorted = lambda;
    std::sort(sorted.data(), sorted.data() + 12);
    CHECK((sorted - es.eigenvalues()).norm() <= 1e-12 * scale);
  }
}
