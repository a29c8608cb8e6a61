// Model checks that need no peer library: finite differences, energy identities, payload statics,
// the combined tick against the single algorithms, input validation, the bimanual layout.
#include <CppUTest/TestHarness.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>

#include "coop/math/quaternion.hpp"
#include "model_test_support.hpp"

using namespace coop;

namespace {

Pose fk_tcp(const ArmModel& m, const Vec7& q) {
  ArmData d;
  if (!ok(forward_kinematics(m, d, q))) FAIL("fk failed");
  return d.tcp_b;
}
Mat67 jac(const ArmModel& m, const Vec7& q) {
  ArmData d;
  Mat67 J;
  if (!ok(geometric_jacobian(m, d, q, J))) FAIL("jacobian failed");
  return J;
}
Mat7 mass(const ArmModel& m, const Vec7& q) {
  ArmData d;
  Mat7 H;
  if (!ok(crba(m, d, q, H))) FAIL("crba failed");
  return H;
}
Vec7 nle(const ArmModel& m, const Vec7& q, const Vec7& qd) {
  ArmData d;
  Vec7 h;
  if (!ok(nonlinear_effects(m, d, q, qd, h))) FAIL("nle failed");
  return h;
}
Vec7 grav(const ArmModel& m, const Vec7& q) {
  ArmData d;
  Vec7 g;
  if (!ok(gravity_torques(m, d, q, g))) FAIL("gravity failed");
  return g;
}

}  // namespace

TEST_GROUP(ModelParameters){};

TEST(ModelParameters, Lwr4TableIsFinalizedAndComplete) {
  const ArmModel m = lwr4::make_arm_model();
  CHECK(m.finalized);
  double total = 0;
  for (const auto& l : m.link) total += l.mass;
  DOUBLES_EQUAL(17.5, total, 1e-12);
  DOUBLES_EQUAL(0.3105, m.dh[0].d, 0);
  DOUBLES_EQUAL(0.4, m.dh[2].d, 0);
  DOUBLES_EQUAL(0.39, m.dh[4].d, 0);
  DOUBLES_EQUAL(0.078, m.link7_to_flange.p.z(), 0);
  DOUBLES_EQUAL(170.0 * M_PI / 180.0, m.limits[0].q_max, 1e-15);
  DOUBLES_EQUAL(38.0, m.limits[6].tau_max, 0);
  // Stretched arm: TCP straight above the base at 0.3105 + 0.4 + 0.39 + 0.078 m.
  const Pose tcp = fk_tcp(m, Vec7::Zero());
  COOP_CHECK_NEAR_MAT(Vec3(0, 0, 1.1785), tcp.p, 1e-15);
  COOP_CHECK_NEAR_MAT(Mat3::Identity(), tcp.R, 1e-15);
}

TEST(ModelParameters, EveryLimitVectorComesFromTheOneTable) {
  const ArmModel m = lwr4::make_arm_model();
  const Vec7 q_max = lwr4::position_limits();
  const Vec7 qd_max = lwr4::velocity_limits();
  const Vec14 tau_max = lwr4::bimanual_torque_limits();
  for (std::size_t j = 0; j < 7; ++j) {
    const Eigen::Index i = Eigen::Index(j);
    DOUBLES_EQUAL(m.limits[j].q_max, q_max(i), 0);
    DOUBLES_EQUAL(-m.limits[j].q_min, q_max(i), 0);
    DOUBLES_EQUAL(m.limits[j].qd_max, qd_max(i), 0);
    DOUBLES_EQUAL(m.limits[j].tau_max, tau_max(i), 0);
    DOUBLES_EQUAL(m.limits[j].tau_max, tau_max(i + 7), 0);
  }
  DOUBLES_EQUAL(120.0 * M_PI / 180.0, q_max(1), 1e-15);
  DOUBLES_EQUAL(204.0 * M_PI / 180.0, qd_max(4), 1e-15);
}

TEST(ModelParameters, BadParametersAreRejectedAndPayloadKept) {
  ArmModel m = lwr4::make_arm_model();
  RigidBodyInertia bad;
  bad.mass = -1;
  CHECK(Status::kInvalidArgument == set_payload(m, bad));
  bad.mass = 1;
  bad.inertia_com = Vec3(1, 0.1, 0.1).asDiagonal();  // violates the triangle inequality
  CHECK(Status::kInvalidArgument == set_payload(m, bad));
  bad.inertia_com = Mat3::Identity();
  bad.com.x() = NAN;
  CHECK(Status::kNonFinite == set_payload(m, bad));
  DOUBLES_EQUAL(0.0, m.payload.mass, 0);
  DOUBLES_EQUAL(0.3, m.link_total[6].mass, 1e-15);

  ArmModel m2 = lwr4::make_arm_model();
  m2.limits[3].q_min = m2.limits[3].q_max;
  CHECK(Status::kInvalidArgument == finalize_arm_model(m2));
  CHECK(!m2.finalized);
  ArmModel m3 = lwr4::make_arm_model();  // the joint friction is part of the model and checked with it
  DOUBLES_EQUAL(lwr4::friction(4).coulomb_Nm, m3.friction[4].coulomb_Nm, 0);
  m3.friction[4].coulomb_Nm = -1;
  CHECK(Status::kInvalidArgument == finalize_arm_model(m3));
  m3.friction[4].coulomb_Nm = 1;
  m3.friction[1].viscous_Nms = NAN;
  CHECK(Status::kNonFinite == finalize_arm_model(m3));
  ArmData d;
  CHECK(Status::kWrongState == forward_kinematics(m2, d, Vec7::Zero()));
}

TEST_GROUP(ModelKinematics){};

TEST(ModelKinematics, JacobianEqualsFiniteDifferenceOfForwardKinematics) {
  const ArmModel m = test::test_arm_model();
  test::Rng rng(31);
  const double step = 1e-6;
  double worst = 0;
  for (int n = 0; n < 1000; ++n) {
    const Vec7 q = test::random_q(rng, m);
    const Mat67 J = jac(m, q);
    Mat67 Jfd;
    for (int i = 0; i < 7; ++i) {
      Vec7 qp = q, qm = q;
      qp[i] += step;
      qm[i] -= step;
      const Pose Tp = fk_tcp(m, qp), Tm = fk_tcp(m, qm);
      Jfd.block<3, 1>(0, i) = (Tp.p - Tm.p) / (2 * step);
      // orientation via the quaternion log: 2 log(q+ conj(q-)) = omega * 2 step
      Jfd.block<3, 1>(3, i) = orientation_error(to_quaternion(Tp.R), to_quaternion(Tm.R)) / (2 * step);
    }
    worst = std::max(worst, (J - Jfd).cwiseAbs().maxCoeff());
  }
  std::printf("\n  Jacobian vs FD of FK: max error %.2e (1000 configurations)\n", worst);
  CHECK(worst <= 1e-7);
}

TEST(ModelKinematics, BiasAccelerationEqualsFiniteDifferenceOfJacobian) {
  const ArmModel m = test::test_arm_model();
  test::Rng rng(32);
  const double step = 1e-6;
  double worst = 0;
  for (int n = 0; n < 1000; ++n) {
    const Vec7 q = test::random_q(rng, m);
    const Vec7 qd = test::random_qd(rng, m);
    ArmData d;
    Vec6 jdqd;
    COOP_CHECK_OK(bias_acceleration(m, d, q, qd, jdqd));
    // d/dt J(q(t)) q' with q(t) = q + t q'
    const Vec6 fd = (jac(m, q + step * qd) - jac(m, q - step * qd)) * qd / (2 * step);
    worst = std::max(worst, (jdqd - fd).cwiseAbs().maxCoeff());
  }
  std::printf("\n  J'q' vs FD of J q': max error %.2e (1000 states)\n", worst);
  CHECK(worst <= 1e-6);
}

TEST_GROUP(ModelDynamics){};

TEST(ModelDynamics, MassMatrixIsSymmetricPositiveDefinite) {
  const ArmModel m = test::test_arm_model();
  test::Rng rng(33);
  double min_eig = 1e9;
  for (int n = 0; n < 1000; ++n) {
    const Mat7 H = mass(m, test::random_q(rng, m));
    CHECK((H - H.transpose()).cwiseAbs().maxCoeff() == 0.0);
    Eigen::LLT<Mat7> llt(H);
    CHECK(llt.info() == Eigen::Success);
    min_eig = std::min(min_eig, Eigen::SelfAdjointEigenSolver<Mat7>(H).eigenvalues().minCoeff());
  }
  CHECK(min_eig > 1e-4);
}

TEST(ModelDynamics, InverseDynamicsEqualsMassMatrixTimesAccelerationPlusBias) {
  const ArmModel m = test::test_arm_model();
  test::Rng rng(34);
  double worst = 0;
  for (int n = 0; n < 1000; ++n) {
    const Vec7 q = test::random_q(rng, m), qd = test::random_qd(rng, m), qdd = test::random_qdd(rng);
    ArmData d;
    Vec7 tau;
    COOP_CHECK_OK(rnea(m, d, q, qd, qdd, tau));
    const Vec7 expected = mass(m, q) * qdd + nle(m, q, qd);
    worst = std::max(worst, test::relative_error(tau, expected));
    // zero velocity: h = g
    COOP_CHECK_NEAR_MAT(grav(m, q), nle(m, q, Vec7::Zero()), 1e-12);
  }
  CHECK(worst <= 1e-12);
}

TEST(ModelDynamics, MassMatrixDerivativeMinusTwoCoriolisIsSkewSymmetric) {
  // C(q, q') with Christoffel symbols: C_ij = 1/2 dh_i/dq'_j (h is quadratic in q', so the central
  // difference is exact up to round-off); H' = dH/dq q' by central differences along q'.
  const ArmModel m = test::test_arm_model();
  test::Rng rng(35);
  double worst = 0, worst_c = 0;
  for (int n = 0; n < 200; ++n) {
    const Vec7 q = test::random_q(rng, m), qd = test::random_qd(rng, m);
    Mat7 C;
    const double e = 1e-3;
    for (int j = 0; j < 7; ++j) {
      Vec7 p = qd, mn = qd;
      p[j] += e;
      mn[j] -= e;
      C.col(j) = (nle(m, q, p) - nle(m, q, mn)) / (4 * e);
    }
    const double hstep = 1e-6;
    const Mat7 Hdot = (mass(m, q + hstep * qd) - mass(m, q - hstep * qd)) / (2 * hstep);
    const Mat7 N = Hdot - 2 * C;
    worst = std::max(worst, (N + N.transpose()).cwiseAbs().maxCoeff() / Hdot.cwiseAbs().maxCoeff());
    worst_c = std::max(worst_c, test::relative_error(C * qd, nle(m, q, qd) - grav(m, q)));
  }
  std::printf("\n  |N + N^T| / |H'| = %.2e, |C q' - (h - g)| rel = %.2e\n", worst, worst_c);
  CHECK(worst <= 1e-6);
  CHECK(worst_c <= 1e-9);
}

TEST(ModelDynamics, PointMassAtTcpChangesGravityByJacobianTransposeOfItsWeight) {
  const ArmModel base = test::test_arm_model();
  ArmModel without = base, with = base;
  CHECK(ok(set_payload(without, RigidBodyInertia{})));
  RigidBodyInertia point;
  point.mass = 1.7;
  COOP_CHECK_OK(set_payload(with, point));
  test::Rng rng(36);
  for (int n = 0; n < 1000; ++n) {
    const Vec7 q = test::random_q(rng, base);
    Vec6 weight = Vec6::Zero();
    weight.head<3>() = -point.mass * base.gravity_b;  // the force holding the mass against gravity
    const Vec7 expected = jac(base, q).transpose() * weight;
    COOP_CHECK_NEAR_MAT(expected, grav(with, q) - grav(without, q), 1e-12);
  }
}

TEST(ModelDynamics, TickEqualsTheSingleAlgorithms) {
  const ArmModel m = test::test_arm_model();
  test::Rng rng(37);
  for (int n = 0; n < 200; ++n) {
    const Vec7 q = test::random_q(rng, m), qd = test::random_qd(rng, m);
    ArmData d;
    ArmKinDyn out;
    COOP_CHECK_OK(compute_arm_tick(m, d, q, qd, out));
    Vec6 jdqd;
    COOP_CHECK_OK(bias_acceleration(m, d, q, qd, jdqd));
    const Pose tcp = fk_tcp(m, q);
    COOP_CHECK_NEAR_MAT(tcp.p, out.tcp.p, 0);
    COOP_CHECK_NEAR_MAT(tcp.R, out.tcp.R, 0);
    COOP_CHECK_NEAR_MAT(jac(m, q), out.J, 0);
    COOP_CHECK_NEAR_MAT(jdqd, out.Jdot_qdot, 1e-12);
    COOP_CHECK_NEAR_MAT(mass(m, q), out.H, 0);
    COOP_CHECK_NEAR_MAT(nle(m, q, qd), out.h, 1e-10);
    COOP_CHECK_NEAR_MAT(grav(m, q), out.g, 0);
  }
}

TEST(ModelDynamics, NonFiniteInputIsRejectedAndOutputKept) {
  const ArmModel m = test::test_arm_model();
  ArmData d;
  ArmKinDyn out;
  out.h.setConstant(42);
  Vec7 q = Vec7::Zero(), qd = Vec7::Zero();
  qd[3] = NAN;
  CHECK(Status::kNonFinite == compute_arm_tick(m, d, q, qd, out));
  qd[3] = 0;
  q[0] = INFINITY;
  CHECK(Status::kNonFinite == compute_arm_tick(m, d, q, qd, out));
  COOP_CHECK_NEAR_MAT(Vec7::Constant(42), out.h, 0);
  Vec7 tau = Vec7::Constant(3);
  CHECK(Status::kNonFinite == rnea(m, d, Vec7::Zero(), Vec7::Zero(), Vec7::Constant(NAN), tau));
  COOP_CHECK_NEAR_MAT(Vec7::Constant(3), tau, 0);
}

TEST_GROUP(BimanualModel){};

TEST(BimanualModel, PlateIsSplitBetweenTheArms) {
  BimanualModel b = make_default_bimanual_model();
  CHECK(b.arm[0].finalized && b.arm[1].finalized);
  DOUBLES_EQUAL(1.0, b.arm[0].payload.mass, 1e-15);
  DOUBLES_EQUAL(1.0, b.arm[1].payload.mass, 1e-15);
  COOP_CHECK_NEAR_MAT(Vec3(0, 0, 0.2), b.arm[0].payload.com, 1e-15);
  COOP_CHECK_OK(set_object_share(b, 0.25));
  DOUBLES_EQUAL(0.5, b.arm[0].payload.mass, 1e-15);
  DOUBLES_EQUAL(1.5, b.arm[1].payload.mass, 1e-15);
  CHECK(Status::kInvalidArgument == set_object_share(b, 1.5));
  DOUBLES_EQUAL(0.5, b.arm[0].payload.mass, 1e-15);
  // The payload reaches h: holding still, the torque difference is J^T of the carried weight share.
  BimanualModel empty = b;
  COOP_CHECK_OK(set_carried_object(empty, RigidBodyInertia{}, b.object_in_tcp[0], b.object_in_tcp[1], 0.5));
  for (std::size_t a = 0; a < 2; ++a) {
    ArmData d;
    ArmKinDyn full, bare;
    COOP_CHECK_OK(compute_arm_tick(b.arm[a], d, b.q_home[a], Vec7::Zero(), full));
    COOP_CHECK_OK(compute_arm_tick(empty.arm[a], d, b.q_home[a], Vec7::Zero(), bare));
    // the share sits at the plate centre: lever arm from the TCP
    const Vec3 c_b = full.tcp.p + full.tcp.R * b.arm[a].payload.com;
    Vec6 w = Vec6::Zero();
    w.head<3>() = -b.arm[a].payload.mass * b.arm[a].gravity_b;
    w.tail<3>() = (c_b - full.tcp.p).cross(w.head<3>().eval());
    COOP_CHECK_NEAR_MAT(full.J.transpose() * w, full.h - bare.h, 1e-12);
    CHECK((full.H - bare.H).cwiseAbs().maxCoeff() > 1e-3);
  }
}

TEST(BimanualModel, HomeConfigurationHoldsThePlateWithinTheLimits) {
  const BimanualModel b = make_default_bimanual_model();
  BimanualData d;
  Vec14 q, qd = Vec14::Zero();
  q << b.q_home[0], b.q_home[1];
  std::array<ArmKinDyn, 2> out;
  COOP_CHECK_OK(compute_bimanual_tick(b, d, q, qd, out));
  COOP_CHECK_NEAR_MAT(Vec3(0.55, 0.2, 0.35), out[0].tcp.p, 1e-6);
  COOP_CHECK_NEAR_MAT(Vec3(0.55, -0.2, 0.35), out[1].tcp.p, 1e-6);
  // Both grasps place the same plate frame: TCP_1 * X_1o = TCP_2 * X_2o.
  const Pose o1 = compose(out[0].tcp, b.object_in_tcp[0]);
  const Pose o2 = compose(out[1].tcp, b.object_in_tcp[1]);
  COOP_CHECK_NEAR_MAT(o1.p, o2.p, 1e-6);
  COOP_CHECK_NEAR_MAT(o1.R, o2.R, 1e-6);
  COOP_CHECK_NEAR_MAT(Vec3(0.55, 0, 0.35), o1.p, 1e-6);
  COOP_CHECK_NEAR_MAT(Mat3::Identity(), o1.R, 1e-6);
  // Both TCP frames have the same orientation at the grasp: the relative rotation q_r is the identity, far
  // from the half turn where the absolute orientation (15) is discontinuous.
  COOP_CHECK_NEAR_MAT(out[0].tcp.R, out[1].tcp.R, 1e-6);
  for (std::size_t a = 0; a < 2; ++a) {
    for (std::size_t i = 0; i < 7; ++i) {
      const double margin = 15 * M_PI / 180;  // comfortable: 15 deg inside the hard limits
      CHECK(b.q_home[a][Eigen::Index(i)] > b.arm[a].limits[i].q_min + margin);
      CHECK(b.q_home[a][Eigen::Index(i)] < b.arm[a].limits[i].q_max - margin);
    }
    // well away from singularities
    const Mat6 JJt = out[a].J * out[a].J.transpose();
    const double sigma_min = std::sqrt(Eigen::SelfAdjointEigenSolver<Mat6>(JJt).eigenvalues().minCoeff());
    CHECK(sigma_min > 0.05);
  }
}
