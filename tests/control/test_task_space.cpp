// Task space (11)-(22): coordinates against rotation-matrix formulas, J_a, J_r and J_e' theta' against
// finite differences, the decoupling of absolute and relative motion.
#include <CppUTest/TestHarness.h>

#include <cmath>

#include "coop/math/quaternion.hpp"
#include "coop/task_space/bimanual_task_space.hpp"
#include "test_chain.hpp"
#include "test_helpers.hpp"

using namespace coop;

namespace {

double quat_distance(const Quat& a, const Quat& b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

Pose random_pose(test::Rng& rng) {
  Pose p;
  p.R = to_rotation_matrix(rng.quat());
  p.p = rng.vec3(-1, 1);
  return p;
}

struct Bimanual {
  std::array<test::TestChain, 2> chain = test::bimanual_test_chains();
  ArmKinDyn arm(int i, const Vec14& q, const Vec14& qd) const {
    return chain[std::size_t(i)].kin_dyn(q.segment<7>(7 * i), qd.segment<7>(7 * i));
  }
  TaskSpaceState state(const Vec14& q, const Vec14& qd) const {
    TaskSpaceState s;
    CHECK(compute_task_space(arm(0, q, qd), arm(1, q, qd), qd, s) == Status::kOk);
    return s;
  }
};

Vec14 random_q(test::Rng& rng) {
  Vec14 q;
  for (int i = 0; i < 14; ++i) q[i] = rng.uniform(-1.5, 1.5);
  return q;
}

/// Central finite difference of X_e along q + t qd: [p_a'; omega_a; p_r'; omega_r] (rotations as
/// 2 log(q(t+h) conj(q(t-h))) / 2h, the spatial angular velocity of the convention).
Vec12 fd_task_velocity(const Bimanual& b, const Vec14& q, const Vec14& qd, double h) {
  const Vec14 zero = Vec14::Zero();
  const TaskCoordinates xp = b.state(q + h * qd, zero).x;
  const TaskCoordinates xm = b.state(q - h * qd, zero).x;
  Vec12 v;
  v.segment<3>(0) = (xp.p_a - xm.p_a) / (2 * h);
  v.segment<3>(3) = orientation_error(xp.q_a, xm.q_a) / (2 * h);
  v.segment<3>(6) = (xp.p_r - xm.p_r) / (2 * h);
  v.segment<3>(9) = orientation_error(xp.q_r, xm.q_r) / (2 * h);
  return v;
}

}  // namespace

TEST_GROUP(TaskSpace){};

TEST(TaskSpace, CoordinatesMatchRotationMatrixFormulas) {
  test::Rng rng(11);
  for (int i = 0; i < 2000; ++i) {
    const Pose t1 = random_pose(rng), t2 = random_pose(rng);
    TaskCoordinates x;
    CHECK(compute_task_coordinates(t1, t2, x) == Status::kOk);
    // (11), (13)
    COOP_CHECK_NEAR_MAT(0.5 * (t1.p + t2.p), x.p_a, 1e-14);
    COOP_CHECK_NEAR_MAT(t1.R.transpose() * (t2.p - t1.p), x.p_r, 1e-13);
    // (16): quaternion sandwich
    const Quat q1 = to_quaternion(t1.R);
    const Quat d(0, (t2.p - t1.p).x(), (t2.p - t1.p).y(), (t2.p - t1.p).z());
    const Quat pr = q1.conjugate() * d * q1;
    COOP_CHECK_NEAR_MAT(Vec3(pr.x(), pr.y(), pr.z()), x.p_r, 1e-13);
    // (14): R_r = R_1^T R_2, w >= 0
    const Mat3 R_r = t1.R.transpose() * t2.R;
    COOP_CHECK_NEAR_MAT(R_r, to_rotation_matrix(x.q_r), 1e-13);
    CHECK(x.q_r.w() >= 0.0);
    // (12): R_a = R_1 R_k21(theta_21 / 2) from the axis-angle of R_r
    const Eigen::AngleAxisd aa(R_r);
    const Mat3 R_a = t1.R * Eigen::AngleAxisd(0.5 * aa.angle(), aa.axis()).toRotationMatrix();
    if (aa.angle() < M_PI - 1e-6) COOP_CHECK_NEAR_MAT(R_a, to_rotation_matrix(x.q_a), 1e-12);
    // symmetric half rotation: R_a^T R_2 equals R_1^T R_a
    COOP_CHECK_NEAR_MAT(to_rotation_matrix(x.q_a).transpose() * t2.R, t1.R.transpose() * to_rotation_matrix(x.q_a),
                        1e-12);
  }
}

TEST(TaskSpace, NonFiniteInputIsRejected) {
  Pose t1, t2;
  t2.p.x() = NAN;
  TaskCoordinates x;
  x.p_a = Vec3(1, 2, 3);
  CHECK(compute_task_coordinates(t1, t2, x) == Status::kNonFinite);
  CHECK(x.p_a == Vec3(1, 2, 3));
  Bimanual b;
  Vec14 q = Vec14::Constant(0.3), qd = Vec14::Zero();
  const ArmKinDyn a1 = b.arm(0, q, qd), a2 = b.arm(1, q, qd);
  qd[3] = INFINITY;
  TaskSpaceState s;
  CHECK(compute_task_space(a1, a2, qd, s) == Status::kNonFinite);
}

TEST(TaskSpace, TestChainBiasAccelerationMatchesFiniteDifferences) {
  // the test plant's own J' q' (used as input below) against FD of J along q'
  test::Rng rng(12);
  const test::TestChain c = test::TestChain::lwr_like(Pose{});
  for (int i = 0; i < 50; ++i) {
    Vec7 q, qd;
    for (int j = 0; j < 7; ++j) q[j] = rng.uniform(-2, 2), qd[j] = rng.uniform(-1.5, 1.5);
    const double h = 1e-5;
    const Mat67 Jp = c.jacobian(c.forward(q + h * qd)), Jm = c.jacobian(c.forward(q - h * qd));
    COOP_CHECK_NEAR_MAT((Jp - Jm) * qd / (2 * h), c.jdot_qdot(c.forward(q), qd), 1e-8);
    // and J itself vs FD of the TCP position
    const Vec3 v_fd = (c.forward(q + h * qd).tcp.p - c.forward(q - h * qd).tcp.p) / (2 * h);
    COOP_CHECK_NEAR_MAT(v_fd, (c.jacobian(c.forward(q)) * qd).head<3>(), 1e-8);
  }
}

TEST(TaskSpace, JacobiansMatchFiniteDifferences) {
  // J_a (19, exact rotation rows) and J_r (22) against central differences of (11)-(17).
  test::Rng rng(13);
  Bimanual b;
  double worst = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec14 q = random_q(rng);
    Vec14 qd;
    for (int j = 0; j < 14; ++j) qd[j] = rng.uniform(-1, 1);
    const TaskSpaceState s = b.state(q, qd);
    const Vec12 fd = fd_task_velocity(b, q, qd, 1e-5);
    if (s.x.q_r.w() < 0.05) continue;  // q_a (15) is not continuous at theta_21 = pi
    worst = std::max(worst, (fd - s.xdot_e).cwiseAbs().maxCoeff());
  }
  CHECK_COMPARE(worst, <=, 1e-7);
}

TEST(TaskSpace, PaperAbsoluteJacobianIsTheZeroRelativeRotationCase) {
  // (19) as printed: omega_a = (omega_1 + omega_2)/2. Exact when R_r = I, only first-order otherwise.
  test::Rng rng(14);
  Bimanual b;
  const Vec14 q = random_q(rng);
  Vec14 qd;
  for (int j = 0; j < 14; ++j) qd[j] = rng.uniform(-1, 1);
  const TaskSpaceState s = b.state(q, qd);
  const ArmKinDyn a1 = b.arm(0, q, qd), a2 = b.arm(1, q, qd);
  const Vec3 w_paper = 0.5 * (a1.J * qd.head<7>() + a2.J * qd.tail<7>()).tail<3>();
  const Vec12 fd = fd_task_velocity(b, q, qd, 1e-5);
  const double exact_err = (fd.segment<3>(3) - s.xdot_e.segment<3>(3)).norm();
  const double paper_err = (fd.segment<3>(3) - w_paper).norm();
  CHECK(exact_err <= 1e-7);
  CHECK(paper_err > 1e3 * exact_err);  // the printed (19) is not the derivative of (15) here
  // identity relative rotation: the exact form reduces to (19)
  TaskCoordinates x;
  Pose t1;
  t1.R = to_rotation_matrix(rng.quat());
  Pose t2 = t1;
  t2.p = Vec3(0.1, 0.2, 0.3);
  CHECK(compute_task_coordinates(t1, t2, x) == Status::kOk);
  CHECK(x.u_b.norm() <= 1e-15);
}

TEST(TaskSpace, BiasAccelerationMatchesFiniteDifferences) {
  // J_e' theta' = d/dt (J_e(theta + t theta') theta') at t = 0, central differences.
  test::Rng rng(15);
  Bimanual b;
  double worst = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec14 q = random_q(rng);
    Vec14 qd;
    for (int j = 0; j < 14; ++j) qd[j] = rng.uniform(-1.5, 1.5);
    const TaskSpaceState s = b.state(q, qd);
    if (s.x.q_r.w() < 0.05) continue;
    const double h = 1e-5;
    const Vec12 fd = (b.state(q + h * qd, qd).J_e * qd - b.state(q - h * qd, qd).J_e * qd) / (2 * h);
    worst = std::max(worst, (fd - s.Jdot_qdot_e).cwiseAbs().maxCoeff());
  }
  CHECK_COMPARE(worst, <=, 1e-7);
}

TEST(TaskSpace, RigidMotionOfBothArmsLeavesRelativeCoordinatesFixed) {
  // Both TCPs moving as one rigid body (the carried object): relative pose fixed, absolute pose moves.
  test::Rng rng(16);
  Bimanual b;
  for (int i = 0; i < 50; ++i) {
    const Vec14 q = random_q(rng);
    const Vec14 zero = Vec14::Zero();
    const ArmKinDyn a1 = b.arm(0, q, zero), a2 = b.arm(1, q, zero);
    const Vec3 v1 = rng.vec3(-0.3, 0.3), w1 = rng.vec3(-0.5, 0.5);
    Vec6 t1, t2;
    t1 << v1, w1;
    t2 << v1 + w1.cross(a2.tcp.p - a1.tcp.p), w1;
    Vec14 qd;
    qd.head<7>() = a1.J.completeOrthogonalDecomposition().solve(t1);
    qd.tail<7>() = a2.J.completeOrthogonalDecomposition().solve(t2);
    if (qd.norm() > 10.0) continue;  // near-singular random posture: skip
    qd /= qd.norm();  // unit joint speed: second-order terms of the step below are O(h^2)
    const TaskSpaceState s = b.state(q, qd);
    CHECK(s.xdot_e.segment<6>(6).norm() <= 1e-10);
    CHECK(s.xdot_e.segment<3>(0).norm() > 1e-3);  // the absolute pose moves
    // finite step of size h: relative coordinates change only at second order
    const double h = 1e-4;
    const TaskCoordinates x0 = s.x, x1 = b.state(q + h * qd, zero).x;
    CHECK((x1.p_r - x0.p_r).norm() <= 1e-6);
    CHECK(quat_distance(x1.q_r, x0.q_r) <= 1e-6);
    CHECK((x1.p_a - x0.p_a).norm() >= 0.5 * h * s.xdot_e.segment<3>(0).norm());
  }
}

TEST(TaskSpace, PureRelativeMotionLeavesAbsolutePositionFixed) {
  test::Rng rng(17);
  Bimanual b;
  for (int i = 0; i < 50; ++i) {
    const Vec14 q = random_q(rng);
    const Vec14 zero = Vec14::Zero();
    const ArmKinDyn a1 = b.arm(0, q, zero), a2 = b.arm(1, q, zero);
    // opposite TCP velocities: p_a' = 0
    Vec6 t1, t2;
    t1 << rng.vec3(-0.3, 0.3), rng.vec3(-0.5, 0.5);
    t2 = -t1;
    Vec14 qd;
    qd.head<7>() = a1.J.completeOrthogonalDecomposition().solve(t1);
    qd.tail<7>() = a2.J.completeOrthogonalDecomposition().solve(t2);
    qd /= qd.norm();
    const TaskSpaceState s = b.state(q, qd);
    CHECK(s.xdot_e.segment<3>(0).norm() <= 1e-10);
    CHECK(s.xdot_e.segment<6>(6).norm() > 1e-3);  // the relative pose moves
    const double h = 1e-4;
    CHECK((b.state(q + h * qd, zero).x.p_a - s.x.p_a).norm() <= 1e-6);
    // a relative-only task velocity through J_e's pseudo-inverse leaves the whole absolute pose fixed
    Vec12 xdot = Vec12::Zero();
    xdot.segment<6>(6) << rng.vec3(-0.2, 0.2), rng.vec3(-0.4, 0.4);
    Vec14 qd2 = s.J_e.completeOrthogonalDecomposition().solve(xdot);
    const double scale = 1.0 / qd2.norm();
    qd2 *= scale;
    xdot *= scale;
    const TaskCoordinates x1 = b.state(q + h * qd2, zero).x;
    CHECK((x1.p_a - s.x.p_a).norm() <= 1e-6);
    CHECK(quat_distance(x1.q_a, s.x.q_a) <= 1e-6);
    CHECK((x1.p_r - s.x.p_r).norm() >= 0.5 * h * xdot.segment<3>(6).norm());
  }
}

TEST(TaskSpace, FacingGraspsNeedTheNominalRelativeRotation) {
  // TCPs facing each other: R_r = R_x(pi +- delta). (15) with the paper's identity nominal flips q_a by
  // ~pi between +delta and -delta; with q_r_nominal = R_x(pi) it moves by ~delta/2 only.
  Pose t1;
  t1.R = Eigen::AngleAxisd(0.4, Vec3(0.3, 1, 0.2).normalized()).toRotationMatrix();
  Pose t2a = t1, t2b = t1;
  const double delta = 1e-3;
  t2a.R = t1.R * Eigen::AngleAxisd(M_PI + delta, Vec3::UnitX()).toRotationMatrix();
  t2b.R = t1.R * Eigen::AngleAxisd(M_PI - delta, Vec3::UnitX()).toRotationMatrix();
  TaskCoordinates xa, xb;
  CHECK(compute_task_coordinates(t1, t2a, xa) == Status::kOk);
  CHECK(compute_task_coordinates(t1, t2b, xb) == Status::kOk);
  CHECK(orientation_error(xa.q_a, xb.q_a).norm() > 3.0);
  const Quat nominal(Eigen::AngleAxisd(M_PI, Vec3::UnitX()));
  CHECK(compute_task_coordinates(t1, t2a, xa, nominal) == Status::kOk);
  CHECK(compute_task_coordinates(t1, t2b, xb, nominal) == Status::kOk);
  CHECK(orientation_error(xa.q_a, xb.q_a).norm() <= delta * 1.01);
  // the absolute frame is halfway between R_1 and R_2 C^T
  const Mat3 R_a = to_rotation_matrix(xa.q_a);
  COOP_CHECK_NEAR_MAT(R_a.transpose() * t2a.R * to_rotation_matrix(nominal).transpose(), t1.R.transpose() * R_a, 1e-12);
  // relative coordinates do not depend on the nominal rotation
  TaskCoordinates x_plain;
  CHECK(compute_task_coordinates(t1, t2a, x_plain) == Status::kOk);
  CHECK(quat_distance(x_plain.q_r, xa.q_r) <= 1e-15);
  CHECK(compute_task_coordinates(t1, t2a, xa, Quat(0, 0, 0, 0)) == Status::kBadQuaternion);
}

TEST(TaskSpace, JacobianAndBiasWithNominalRelativeRotationMatchFiniteDifferences) {
  test::Rng rng(18);
  Bimanual b;
  double worst_v = 0, worst_a = 0;
  for (int i = 0; i < 200; ++i) {
    const Vec14 q = random_q(rng);
    const Quat nominal = rng.quat();
    Vec14 qd;
    for (int j = 0; j < 14; ++j) qd[j] = rng.uniform(-1, 1);
    auto state = [&](const Vec14& qq, const Vec14& qqd) {
      TaskSpaceState s;
      CHECK(compute_task_space(b.arm(0, qq, qqd), b.arm(1, qq, qqd), qqd, s, nominal) == Status::kOk);
      return s;
    };
    const TaskSpaceState s = state(q, qd);
    if (s.x.q_r_aligned.w() < 0.05) continue;
    const double h = 1e-5;
    const TaskCoordinates xp = state(q + h * qd, Vec14::Zero()).x, xm = state(q - h * qd, Vec14::Zero()).x;
    worst_v = std::max(worst_v, (orientation_error(xp.q_a, xm.q_a) / (2 * h) - s.xdot_e.segment<3>(3)).cwiseAbs().maxCoeff());
    const Vec12 fd = (state(q + h * qd, qd).J_e * qd - state(q - h * qd, qd).J_e * qd) / (2 * h);
    worst_a = std::max(worst_a, (fd - s.Jdot_qdot_e).cwiseAbs().maxCoeff());
  }
  CHECK_COMPARE(worst_v, <=, 1e-7);
  CHECK_COMPARE(worst_a, <=, 1e-7);
}
