// SPD square root (for eq. 37) and the Frenet-Serret path frame of eq. (33) with suspension.
#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <limits>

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

TEST_GROUP(ModalDamping){};

TEST(ModalDamping, EveryModeOfTheGeneralisedProblemGetsTheRatio) {
  // Independent reference: the modes of K phi = w^2 M phi (Eigen's generalised solver, Phi^T M Phi = I). The
  // damping is modal with ratio z exactly when Phi^T D Phi = diag(2 z w_i).
  test::Rng rng(23);
  for (int i = 0; i < 500; ++i) {
    const Mat3 R_m = rng.quat().toRotationMatrix(), R_k = rng.quat().toRotationMatrix();
    // a task inertia of 1..40 kg with its own axes, a stiffness of 50..2000 N/m with others
    const Vec3 m(rng.uniform(1, 40), rng.uniform(1, 40), rng.uniform(1, 40));
    const Vec3 k(rng.uniform(50, 2000), rng.uniform(50, 2000), rng.uniform(50, 2000));
    const Mat3 M = R_m * m.asDiagonal() * R_m.transpose(), K = R_k * k.asDiagonal() * R_k.transpose();
    const double z = rng.uniform(0.3, 2.0);
    Mat3 D;
    CHECK(modal_damping(M, K, z, D));
    const Eigen::GeneralizedSelfAdjointEigenSolver<Mat3> modes(K, M);
    const Mat3& Phi = modes.eigenvectors();
    const Vec3 w = modes.eigenvalues().cwiseSqrt();
    const Mat3 modal = Phi.transpose() * D * Phi;
    const Mat3 expected = (2.0 * z * w).asDiagonal();
    CHECK((modal - expected).norm() <= 1e-9 * expected.norm());
    COOP_CHECK_NEAR_MAT(Mat3(D.transpose()), D, 1e-12 * D.norm());
  }
}

TEST(ModalDamping, ClosedFormsAndRefusals) {
  // a point mass m: D = 2 z sqrt(k m); the unit mass: (37)'s 2 z sqrt(K); K = 0: no damping
  Mat3 D;
  CHECK(modal_damping(Mat3::Identity() * 14.0, Mat3::Identity() * 2000.0, 1.0, D));
  COOP_CHECK_NEAR_MAT(Mat3(Mat3::Identity() * 2.0 * std::sqrt(2000.0 * 14.0)), D, 1e-9);
  const Mat3 K = (Mat3() << 300, 40, -20, 40, 150, 10, -20, 10, 900).finished();
  CHECK(modal_damping(Mat3::Identity(), K, 0.7, D));
  COOP_CHECK_NEAR_MAT(Mat3(1.4 * spd_sqrt(K)), D, 1e-10);
  CHECK(modal_damping(Mat3::Identity() * 3.0, Mat3::Zero(), 1.0, D));
  COOP_CHECK_NEAR_MAT(Mat3::Zero(), D, 0.0);
  // M not positive definite: refused, D unchanged
  const Mat3 before = D = Mat3::Identity() * 7.0;
  CHECK_FALSE(modal_damping(Mat3::Zero(), K, 1.0, D));
  CHECK_FALSE(modal_damping(Vec3(1.0, -1.0, 1.0).asDiagonal(), K, 1.0, D));
  COOP_CHECK_NEAR_MAT(before, D, 0.0);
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

TEST_GROUP(AllFinite){};

TEST(AllFinite, AgreesWithEigenOnFiniteHugeTinyAndNonFiniteEntries) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const double specials[] = {0.0, -0.0, 1.0, -1e308, 1e308, std::numeric_limits<double>::denorm_min(), inf, -inf, nan};
  test::Rng rng(5);
  for (double special : specials) {
    for (int at = 0; at < 12; ++at) {
      Eigen::Matrix<double, 3, 4> m;
      for (int i = 0; i < 12; ++i) m(i) = rng.uniform(-1e300, 1e300);  // a plain sum would overflow
      m(at) = special;
      CHECK_EQUAL(m.allFinite(), all_finite(m));
      CHECK_EQUAL(std::isfinite(special), all_finite(m));
    }
  }
}

TEST_GROUP(SmallestEigenvalue){};

namespace {

using Mat12d = Eigen::Matrix<double, 12, 12>;
using Vec12d = Eigen::Matrix<double, 12, 1>;

/// Orthogonal Cayley transform (I - S)^-1 (I + S) of a random skew matrix with entries of size `angle`.
Mat12d small_rotation(test::Rng& rng, double angle) {
  Mat12d S = Mat12d::Zero();
  for (int r = 0; r < 12; ++r)
    for (int c = r + 1; c < 12; ++c) {
      S(r, c) = angle * rng.uniform(-1, 1);
      S(c, r) = -S(r, c);
    }
  return (Mat12d::Identity() - S).inverse() * (Mat12d::Identity() + S);
}

}  // namespace

// The warm-started estimate as the law runs it (impedance.cpp): one inverse iteration per tick from the
// previous direction plus 0.1 of the fixed start vector. A smooth path of scaled task-space matrices: the
// eigenvectors turn, the smallest eigenvalue falls through the floor (1e-4) to 1e-6 and rises again, and it
// crosses the second smallest (2e-3) on the way down and up. At every tick the estimate is an upper bound,
// and whenever the exact lambda_min is below the floor the estimate is below the trigger (10 x floor), so
// the damped path is never missed; below 1e-3 it is within a factor 1.5.
TEST(SmallestEigenvalue, WarmStartedInverseIterationNeverMissesTheFloorOnASmoothPath) {
  test::Rng rng(21);
  Mat12d V = small_rotation(rng, 1.0);  // a random orientation of the eigenvectors
  const Mat12d turn = small_rotation(rng, 2e-3);
  const Vec12d start = (Vec12d() << 0.41, -0.29, 0.33, 0.23, -0.37, 0.31, -0.27, 0.43, 0.19, -0.35, 0.21, 0.25)
                           .finished()
                           .normalized();
  const double floor = 1e-4, trigger = 10 * floor;
  Vec12d x = start;
  bool warm = false;
  int damped_ticks = 0, crossings = 0;
  double previous_gap = 0;
  for (int k = 0; k < 4000; ++k) {
    const double s = k < 2000 ? k / 2000.0 : (4000 - k) / 2000.0;   // 0 -> 1 -> 0
    const double lambda_1 = 0.5 * std::pow(1e-6 / 0.5, s);           // 0.5 -> 1e-6 -> 0.5
    Vec12d lambda;
    lambda << lambda_1, 2e-3, 0.02, 0.05, 0.1, 0.3, 0.6, 1.0, 1.5, 2.0, 3.0, 4.0;
    V = turn * V;
    const Mat12d A = V * lambda.asDiagonal() * V.transpose();
    const double exact = lambda.minCoeff();
    const double gap = lambda_1 - 2e-3;
    if (k > 0 && (gap > 0) != (previous_gap > 0)) ++crossings;
    previous_gap = gap;

    const Eigen::LLT<Mat12d> llt(A);
    CHECK(llt.info() == Eigen::Success);
    Vec12d x_k = warm ? Vec12d(x + 0.1 * start) : start;
    const double estimate = smallest_eigenvalue_estimate<12>(llt, A, x_k, warm ? 1 : 3);
    CHECK(std::isfinite(estimate));
    CHECK(estimate >= exact * (1 - 1e-9));
    if (exact < floor) {
      CHECK(estimate < trigger);
      ++damped_ticks;
    }
    if (exact < trigger) CHECK(estimate <= 1.5 * exact);
    x = x_k;
    warm = true;
  }
  CHECK_EQUAL(2, crossings);
  CHECK(damped_ticks > 1000);
}

TEST(SmallestEigenvalue, ExactOnTheEigenvectorAndNaNForAZeroStart) {
  Vec12d lambda;
  lambda << 3e-5, 2e-3, 0.02, 0.05, 0.1, 0.3, 0.6, 1.0, 1.5, 2.0, 3.0, 4.0;
  test::Rng rng(3);
  const Mat12d V = small_rotation(rng, 1.0);
  const Mat12d A = V * lambda.asDiagonal() * V.transpose();
  const Eigen::LLT<Mat12d> llt(A);
  Vec12d x = V.col(0) * 7.0;  // any scale
  DOUBLES_EQUAL(3e-5, smallest_eigenvalue_estimate<12>(llt, A, x, 1), 1e-15);
  DOUBLES_EQUAL(1.0, x.norm(), 1e-14);
  Vec12d zero = Vec12d::Zero();
  CHECK(std::isnan(smallest_eigenvalue_estimate<12>(llt, A, zero, 1)));
}
