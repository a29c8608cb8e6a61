// Stiffness in the path operational space, eq. (33)-(37).
#include <CppUTest/TestHarness.h>

#include <cmath>

#include "coop/adapt/stiffness.hpp"
#include "coop/math/linalg.hpp"
#include "test_helpers.hpp"

using namespace coop;

TEST_GROUP(Stiffness){};

TEST(Stiffness, DefaultsGiveThePapersInitialStiffness) {
  const StiffnessParams p;
  CHECK(ok(validate(p)));
  StiffnessState s;
  reset(s, p);
  COOP_CHECK_NEAR_MAT(Mat3(Mat3::Identity() * 100.0), s.K_ap, 1e-9);  // 100 I N/m (section V)
  // rho at full speed is 1, so s_0 I gives 100 N/m across the path while moving
  DOUBLES_EQUAL(1.0, speed_switch(p, 1.0), 1e-12);
  DOUBLES_EQUAL(p.gamma2, speed_switch(p, 0.0), 1e-4);
  DOUBLES_EQUAL(p.gamma1 + p.gamma2, speed_switch(p, p.v0), 1e-15);
}

TEST(Stiffness, TangentGetsKazWhateverTheFrame) {
  test::Rng rng(31);
  const StiffnessParams p;
  StiffnessState s;
  reset(s, p);
  for (int i = 0; i < 3000; ++i) {
    const Vec3 v = rng.vec3(-0.5, 0.5), a = rng.vec3(-3, 3);
    const Mat3 R = rng.quat().toRotationMatrix();
    const Vec3 d(std::pow(10.0, rng.uniform(-8, -2)), std::pow(10.0, rng.uniform(-8, -2)), std::pow(10.0, rng.uniform(-8, -2)));
    const Mat3 Sigma = R * d.asDiagonal() * R.transpose();
    CHECK(ok(update_stiffness(s, p, v, a, Sigma, 0.001)));
    const Vec3 t = s.frame.R_bp.col(2);
    if (v.norm() >= p.eps_v) COOP_CHECK_NEAR_MAT(Vec3(v.normalized()), t, 1e-12);
    DOUBLES_EQUAL(p.k_az, t.dot(s.K_ap * t), 1e-9);
    // t is an eigenvector: no coupling between along-path error and across-path force
    COOP_CHECK_NEAR_MAT(Vec3(p.k_az * t), Vec3(s.K_ap * t), 1e-9);
    // D = 2 sqrt(K) (37), symmetric positive definite
    COOP_CHECK_NEAR_MAT(Mat3(4.0 * s.K_ap), Mat3(s.D_ap * s.D_ap), 1e-8 * s.K_ap.norm());
    COOP_CHECK_NEAR_MAT(Mat3(2.0 * spd_sqrt(s.K_ap)), s.D_ap, 1e-8 * s.D_ap.norm());
  }
}

TEST(Stiffness, AcrossPathFollowsVarianceInThePathFrame) {
  const StiffnessParams p;
  // path along base x, bending toward +y: n = +y, b = +z, t = +x
  const Vec3 v(0.3, 0, 0), a(0, 1.0, 0);
  const Mat3 R_bp = (Mat3() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();
  // variance small along y (the normal), large along z (the binormal), huge along the path (ignored)
  const Mat3 Sigma = Vec3(1e-1, 1e-6, 1e-3).asDiagonal();
  Scalar k_n, k_b;
  const Scalar rho = speed_switch(p, v.norm());
  across_path_gains(p, R_bp, Sigma, rho, k_n, k_b);
  DOUBLES_EQUAL(p.k_ao * rho / (1e-6 + p.eps), k_n, 1e-9);
  DOUBLES_EQUAL(p.k_ao * rho / (1e-3 + p.eps), k_b, 1e-9);
  // and the tick builds exactly that once the rate limit has been waited out
  StiffnessState s;
  reset(s, p);
  for (int i = 0; i < 2000; ++i) CHECK(ok(update_stiffness(s, p, v, a, Sigma, 0.001)));
  COOP_CHECK_NEAR_MAT(R_bp, s.frame.R_bp, 1e-12);
  DOUBLES_EQUAL(k_n, Vec3::UnitY().dot(s.K_ap * Vec3::UnitY()), 1e-6);
  DOUBLES_EQUAL(k_b, Vec3::UnitZ().dot(s.K_ap * Vec3::UnitZ()), 1e-6);
  DOUBLES_EQUAL(p.k_az, Vec3::UnitX().dot(s.K_ap * Vec3::UnitX()), 1e-9);
}

TEST(Stiffness, BoundsAndSlowMotion) {
  const StiffnessParams p;
  const Mat3 R_bp = Mat3::Identity();
  Scalar k_n, k_b;
  // zero variance at full speed: the upper bound k_a,o rho_max / eps
  across_path_gains(p, R_bp, Mat3::Zero(), speed_switch(p, 10.0), k_n, k_b);
  DOUBLES_EQUAL(p.k_ao * (2 * p.gamma1 + p.gamma2) / p.eps, k_n, 1e-6);
  DOUBLES_EQUAL(2000.0, k_n, 1e-6);
  // below v_0 it drops toward gamma_2 / rho_max of that
  across_path_gains(p, R_bp, Mat3::Zero(), speed_switch(p, 0.0), k_n, k_b);
  CHECK(k_n < 0.21 * 2000.0);
  CHECK(k_n > 0.19 * 2000.0);
}

TEST(Stiffness, RateLimitedNeverSteps) {
  const StiffnessParams p;
  StiffnessState s;
  reset(s, p);
  const Vec3 v(0.3, 0, 0), a(0, 1.0, 0);
  double worst = 0;
  Mat3 last = s.K_ap;
  // the variance collapses at once: the across-path gains may rise by max_rate * dt per tick only
  for (int i = 0; i < 1000; ++i) {
    CHECK(ok(update_stiffness(s, p, v, a, Mat3::Zero(), 0.001)));
    if (i > 0) worst = std::max(worst, (s.K_ap - last).cwiseAbs().maxCoeff());
    last = s.K_ap;
  }
  CHECK(worst <= p.max_rate * 0.001 + 1e-9);
  // non-finite input keeps the gains
  const Mat3 before = s.K_ap;
  CHECK(update_stiffness(s, p, Vec3(NAN, 0, 0), a, Mat3::Zero(), 0.001) == Status::kNonFinite);
  COOP_CHECK_NEAR_MAT(before, s.K_ap, 0.0);
}

TEST(Stiffness, RestingAndStraightSegmentsKeepFrameNoNaN) {
  const StiffnessParams p;
  StiffnessState s;
  reset(s, p);
  CHECK(ok(update_stiffness(s, p, Vec3(0.2, 0.1, 0), Vec3(0, 1, 0.2), Mat3::Identity() * 1e-4, 0.001)));
  const Mat3 frame = s.frame.R_bp;
  for (int i = 0; i < 100; ++i) {
    CHECK(ok(update_stiffness(s, p, Vec3::Zero(), Vec3::Zero(), Mat3::Identity() * 1e-4, 0.001)));  // rest
    CHECK(s.K_ap.allFinite() && s.D_ap.allFinite());
  }
  COOP_CHECK_NEAR_MAT(frame, s.frame.R_bp, 0.0);
  for (int i = 0; i < 100; ++i) {
    CHECK(ok(update_stiffness(s, p, Vec3(0.2, 0.1, 0), Vec3(0.4, 0.2, 0), Mat3::Identity() * 1e-4, 0.001)));
  }
  COOP_CHECK_NEAR_MAT(frame, s.frame.R_bp, 1e-12);  // straight along the same tangent
}
