// The impedance law (23)-(27) on synthetic arm data: M_e, Jbar_e, N; the task acceleration the law
// produces in the plant H q'' = tau - h; damping near singularities; saturation; non-finite input.
#include <CppUTest/TestHarness.h>

#include <Eigen/Dense>
#include <cmath>

#include "coop/control/impedance.hpp"
#include "coop/math/linalg.hpp"
#include "coop/math/quaternion.hpp"
#include "test_helpers.hpp"

using namespace coop;

namespace {

ArmKinDyn random_arm(test::Rng& rng) {
  ArmKinDyn a;
  a.tcp.R = to_rotation_matrix(rng.quat());
  a.tcp.p = rng.vec3(-0.8, 0.8);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 7; ++c) a.J(r, c) = rng.uniform(-0.8, 0.8);
  for (int r = 0; r < 6; ++r) a.Jdot_qdot[r] = rng.uniform(-0.5, 0.5);
  Mat7 A;
  for (int r = 0; r < 7; ++r)
    for (int c = 0; c < 7; ++c) A(r, c) = rng.uniform(-0.6, 0.6);
  a.H = A * A.transpose() + 0.2 * Mat7::Identity();
  for (int r = 0; r < 7; ++r) a.h[r] = rng.uniform(-10, 10), a.g[r] = rng.uniform(-10, 10);
  return a;
}

TaskReference random_reference(test::Rng& rng) {
  TaskReference r;
  r.p = rng.vec3(-0.5, 0.5);
  r.v = rng.vec3(-0.2, 0.2);
  r.a = rng.vec3(-0.5, 0.5);
  r.q = rng.quat();
  r.w = rng.vec3(-0.3, 0.3);
  r.w_dot = rng.vec3(-0.5, 0.5);
  return r;
}

Vec14 random_qd(test::Rng& rng) {
  Vec14 qd;
  for (int i = 0; i < 14; ++i) qd[i] = rng.uniform(-0.8, 0.8);
  return qd;
}

ControlParams unlimited() {
  ControlParams p;
  p.tau_max = Vec14::Constant(1e9);
  p.tau_rate_max = 0;
  p.max_absolute_force_N = p.max_absolute_moment_Nm = INFINITY;
  p.max_relative_force_N = p.max_relative_moment_Nm = INFINITY;
  return p;
}

Mat14 blockdiag(const Mat7& a, const Mat7& b) {
  Mat14 H = Mat14::Zero();
  H.topLeftCorner<7, 7>() = a;
  H.bottomRightCorner<7, 7>() = b;
  return H;
}

struct Case {
  ArmKinDyn a1, a2;
  Vec14 qd;
  BimanualReference ref;
  ImpedanceGains gains;
};

Case random_case(test::Rng& rng) {
  Case c{random_arm(rng), random_arm(rng), random_qd(rng), {random_reference(rng), random_reference(rng)}, {}};
  Mat3 B;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) B(r, k) = rng.uniform(-1, 1);
  c.gains.K_ap = 50 * Mat3::Identity() + 30 * B * B.transpose();  // full SPD, as the adaptation sets it
  c.gains.D_ap = spd_sqrt(c.gains.K_ap) * 2;
  return c;
}

}  // namespace

TEST_GROUP(Impedance){};

TEST(Impedance, TaskInertiaIsSpdAndPseudoInverseIsConsistent) {
  test::Rng rng(21);
  for (int i = 0; i < 200; ++i) {
    Case c = random_case(rng);
    ControlData data;
    ControlOutput out;
    const Status s = control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, unlimited(), data, out);
    CHECK(s == Status::kOk || s == Status::kIllConditioned);
    if (out.flags.damped) continue;  // random J close to singular: checked below
    Mat12 M_e;
    CHECK(task_inertia(data, M_e) == Status::kOk);
    // independent: dense inverses
    const Mat14 H = blockdiag(c.a1.H, c.a2.H);
    const Mat12x14& J = data.ts.J_e;
    const Mat12 M_ref = (J * H.inverse() * J.transpose()).inverse();
    const double scale = M_ref.cwiseAbs().maxCoeff();
    COOP_CHECK_NEAR_MAT(M_ref / scale, M_e / scale, 1e-9);
    COOP_CHECK_NEAR_MAT(M_e, M_e.transpose(), 1e-9 * scale);
    CHECK(Eigen::SelfAdjointEigenSolver<Mat12>(M_e).eigenvalues().minCoeff() > 0);
    Mat14x12 Jbar;
    CHECK(dynamically_consistent_inverse(data, Jbar) == Status::kOk);
    COOP_CHECK_NEAR_MAT(Mat12::Identity(), J * Jbar, 1e-9);
    Mat14 N;
    CHECK(null_space_projector(data, N) == Status::kOk);
    COOP_CHECK_NEAR_MAT(N, N * N, 1e-8);          // projector
    COOP_CHECK_NEAR_MAT(H * N, N.transpose() * H, 1e-8 * H.norm());  // H N = N^T H: (23)'s term is N^T H theta_0
    // a null-space torque N^T tau_0 produces no task acceleration
    Vec14 tau_0;
    for (int k = 0; k < 14; ++k) tau_0[k] = rng.uniform(-20, 20);
    Vec14 qdd;
    CHECK(apply_inverse_inertia(data, N.transpose() * tau_0, qdd) == Status::kOk);
    CHECK((J * qdd).norm() <= 1e-9 * tau_0.norm());
  }
}

TEST(Impedance, PlantFollowsTheCommandedTaskAcceleration) {
  // In the plant H q'' = tau - h the law gives exactly X_e'' = J q'' + J' q' = X_c'' (23): decoupled.
  test::Rng rng(22);
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    Case c = random_case(rng);
    // half of the cases with a null-space torque tau_0 (the joint-limit avoidance's channel)
    if (i % 2 == 1)
      for (int k = 0; k < 14; ++k) c.gains.null_space_torque[k] = rng.uniform(-20, 20);
    ControlData data;
    ControlOutput out;
    if (control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, unlimited(), data, out) != Status::kOk) continue;
    const Mat14 H = blockdiag(c.a1.H, c.a2.H);
    Vec14 h;
    h << c.a1.h, c.a2.h;
    const Vec14 qdd = H.llt().solve(out.tau - h);
    const Vec12 xdd = data.ts.J_e * qdd + data.ts.Jdot_qdot_e;
    COOP_CHECK_NEAR_MAT(out.xdd_c, xdd, 1e-8 * (1 + out.xdd_c.norm()));
    // X_c'' is (24)-(27) with e_q = 2 log(q_d conj(q))
    const TaskSpaceLog& t = out.task;
    COOP_CHECK_NEAR_MAT(c.ref.absolute.a + c.gains.D_ap * (c.ref.absolute.v - t.v_a) +
                            c.gains.K_ap * (c.ref.absolute.p - t.p_a),
                        out.xdd_c.segment<3>(0), 1e-10);
    COOP_CHECK_NEAR_MAT(c.ref.relative.w_dot + c.gains.D_rq.cwiseProduct(c.ref.relative.w - t.w_r) +
                            c.gains.K_rq.cwiseProduct(orientation_error(c.ref.relative.q, data.ts.x.q_r)),
                        out.xdd_c.segment<3>(9), 1e-10);
    // null-space motion: the joint acceleration's null-space part is theta_0 = H^-1 tau_0 - K_n q' projected
    Mat14 N;
    CHECK(null_space_projector(data, N) == Status::kOk);
    const Vec14 theta_0 = H.llt().solve(c.gains.null_space_torque) - c.gains.K_n.cwiseProduct(c.qd);
    Mat14x12 Jbar;
    CHECK(dynamically_consistent_inverse(data, Jbar) == Status::kOk);
    COOP_CHECK_NEAR_MAT(N * theta_0, N * qdd, 1e-8 * (1 + qdd.norm()));
    ++checked;
  }
  CHECK(checked > 100);
}

TEST(Impedance, ForceModeGivesPhysicalStiffness) {
  // kForce: X_e'' = X_d'' + M_e^-1 (D e' + K e); in the static case the task force is K e.
  test::Rng rng(23);
  Case c = random_case(rng);
  ControlParams p = unlimited();
  p.mode = StiffnessMode::kForce;
  ControlData data;
  ControlOutput out;
  CHECK(control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, p, data, out) == Status::kOk);
  const Mat14 H = blockdiag(c.a1.H, c.a2.H);
  Vec14 h;
  h << c.a1.h, c.a2.h;
  const Vec14 qdd = H.llt().solve(out.tau - h);
  COOP_CHECK_NEAR_MAT(out.xdd_c, data.ts.J_e * qdd + data.ts.Jdot_qdot_e, 1e-8 * (1 + out.xdd_c.norm()));
  Mat12 M_e;
  CHECK(task_inertia(data, M_e) == Status::kOk);
  Vec12 xdd_d;
  xdd_d << c.ref.absolute.a, c.ref.absolute.w_dot, c.ref.relative.a, c.ref.relative.w_dot;
  const Vec12 force = M_e * (out.xdd_c - xdd_d);
  COOP_CHECK_NEAR_MAT(out.D_ap * out.task.e_av + c.gains.K_ap * out.task.e_ap, force.head<3>(), 1e-8);
  COOP_CHECK_NEAR_MAT(out.D_rp * out.task.e_rv + c.gains.K_rp.cwiseProduct(out.task.e_rp), force.segment<3>(6), 1e-8);
  // the damping from the inertia: the blocks without forming M_e equal M_e's, and D_b = modal_damping(M_b, K_b)
  Mat3 blocks[4];
  CHECK(ok(task_inertia_blocks(data, blocks)));
  const Mat3 K_b[4] = {c.gains.K_ap, c.gains.K_aq.asDiagonal(), c.gains.K_rp.asDiagonal(), c.gains.K_rq.asDiagonal()};
  const Mat3* D_b[4] = {&out.D_ap, &out.D_aq, &out.D_rp, &out.D_rq};
  for (int b = 0; b < 4; ++b) {
    const Mat3 M_b = M_e.block<3, 3>(3 * b, 3 * b);
    COOP_CHECK_NEAR_MAT(M_b, blocks[b], 1e-10 * M_b.norm());
    Mat3 D;
    CHECK(modal_damping(M_b, K_b[b], 1.0, D));
    COOP_CHECK_NEAR_MAT(D, *D_b[b], 1e-8 * D.norm());
  }
  // the gains' D as given with ForceModeDamping::kGains, and for D_ap when D_ap_given
  p.force_damping = ForceModeDamping::kGains;
  CHECK(control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, p, data, out) == Status::kOk);
  COOP_CHECK_NEAR_MAT(c.gains.D_ap, out.D_ap, 0.0);
  COOP_CHECK_NEAR_MAT(Mat3(c.gains.D_rq.asDiagonal()), out.D_rq, 0.0);
  p.force_damping = ForceModeDamping::kInertia;
  ImpedanceGains given = c.gains;
  given.D_ap_given = true;
  CHECK(control_tick(c.a1, c.a2, c.qd, c.ref, given, p, data, out) == Status::kOk);
  COOP_CHECK_NEAR_MAT(c.gains.D_ap, out.D_ap, 0.0);
}

TEST(Impedance, NearSingularJacobianIsDampedAndBounded) {
  // Arm 1's Jacobian loses rank: rows 0 and 1 become parallel (with eps). Undamped M_e blows up as 1/eps;
  // the floored inversion keeps the torque bounded, finite and continuous, and says kIllConditioned.
  test::Rng rng(24);
  Case c = random_case(rng);
  c.ref.absolute.p = Vec3(0.3, -0.2, 0.1);  // a sizeable error in every direction
  const Mat67 J0 = c.a1.J;
  double tau_prev_norm = -1;
  bool saw_damped = false, saw_plain = false;
  double worst_jump = 0;
  Vec14 tau_last = Vec14::Zero();
  for (int k = 0; k <= 60; ++k) {
    const double eps = std::pow(10.0, -0.1 * k);  // 1 .. 1e-6
    c.a1.J = J0;
    c.a1.J.row(1) = J0.row(0) + eps * (J0.row(1) - J0.row(0));
    // column-wise rank deficiency of the whole 6 x 7: make arm 1's row 1 equal row 0 in the limit
    ControlData data;
    ControlOutput out;
    const Status s = control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, unlimited(), data, out);
    CHECK(out.tau.allFinite());
    if (out.flags.damped) {
      CHECK(s == Status::kIllConditioned);
      saw_damped = true;
    } else {
      CHECK(s == Status::kOk);
      saw_plain = true;
    }
    if (tau_prev_norm >= 0) worst_jump = std::max(worst_jump, (out.tau - tau_last).norm() / (1 + tau_last.norm()));
    tau_prev_norm = out.tau.norm();
    tau_last = out.tau;
  }
  CHECK(saw_damped);
  CHECK(saw_plain);
  CHECK(tau_last.norm() < 1e4);  // bounded at eps = 1e-6 (undamped: ~1e6 scale)
  CHECK_COMPARE(worst_jump, <, 0.5);  // no step at the switch between the cheap and the damped path

  // exactly singular: arm 1's J rank 5
  c.a1.J = J0;
  c.a1.J.row(1) = J0.row(0);
  ControlData data;
  ControlOutput out;
  const Status s = control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, ControlParams{}, data, out);
  CHECK(s == Status::kIllConditioned || s == Status::kSaturated);
  CHECK(out.flags.damped);
  CHECK(out.tau.allFinite());
  CHECK((out.tau.cwiseAbs() - ControlParams{}.tau_max).maxCoeff() <= 0);
  CHECK(out.lambda_min_scaled < ControlParams{}.lambda_floor);
}

TEST(Impedance, DampedInversionFloorsOnlySmallEigenvalues) {
  test::Rng rng(25);
  Case c = random_case(rng);
  ControlParams p = unlimited();
  ControlData d1, d2;
  ControlOutput o1, o2;
  CHECK(control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, p, d1, o1) == Status::kOk);
  // forcing the eigen path (trigger above every eigenvalue) without flooring anything gives the same law
  p.trigger_factor = 1e12;
  CHECK(control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, p, d2, o2) == Status::kOk);
  CHECK(d2.use_eigen);
  CHECK(!o2.flags.damped);
  COOP_CHECK_NEAR_MAT(o1.tau, o2.tau, 1e-8 * (1 + o1.tau.norm()));
  // the inertia's diagonal blocks agree between the two paths (Cholesky columns / explicit M_e)
  Mat3 b1[4], b2[4];
  CHECK(ok(task_inertia_blocks(d1, b1)) && ok(task_inertia_blocks(d2, b2)));
  for (int b = 0; b < 4; ++b) COOP_CHECK_NEAR_MAT(b1[b], b2[b], 1e-8 * b1[b].norm());
  // and so does the force mode's torque with the damping from them
  p.mode = StiffnessMode::kForce;
  CHECK(control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, p, d2, o2) == Status::kOk);
  p.trigger_factor = ControlParams{}.trigger_factor;
  CHECK(control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, p, d1, o1) == Status::kOk);
  CHECK(!d1.use_eigen);
  COOP_CHECK_NEAR_MAT(o1.tau, o2.tau, 1e-8 * (1 + o1.tau.norm()));
}

TEST(Impedance, SaturationClipsPerJoint) {
  test::Rng rng(26);
  Case c = random_case(rng);
  c.gains.K_ap *= 1e4;
  c.ref.absolute.p += Vec3(1, 1, 1);
  ControlParams p;
  p.tau_rate_max = 0;
  p.max_absolute_force_N = p.max_absolute_moment_Nm = INFINITY;  // per-joint clipping alone
  p.max_relative_force_N = p.max_relative_moment_Nm = INFINITY;
  ControlData data;
  ControlOutput out;
  CHECK(control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, p, data, out) == Status::kSaturated);
  CHECK(out.flags.saturated);
  for (int i = 0; i < 14; ++i) CHECK(std::fabs(out.tau[i]) <= p.tau_max[i]);
  int at_limit = 0;
  for (int i = 0; i < 14; ++i) at_limit += (std::fabs(out.tau[i]) == p.tau_max[i]) ? 1 : 0;
  CHECK(at_limit > 0);
}

TEST(Impedance, RateLimitBoundsTheTorqueStep) {
  test::Rng rng(27);
  Case c = random_case(rng);
  ControlParams p;
  p.tau_max = Vec14::Constant(1e6);
  p.max_absolute_force_N = p.max_absolute_moment_Nm = INFINITY;  // the rate limit alone
  p.max_relative_force_N = p.max_relative_moment_Nm = INFINITY;
  ControlData data;
  ControlOutput out;
  const Status s0 = control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, p, data, out);  // first tick: free
  CHECK(s0 == Status::kOk);
  CHECK(!out.flags.rate_limited);
  const Vec14 tau0 = out.tau;
  c.ref.absolute.p += Vec3(0.5, 0, 0);  // step of the reference
  CHECK(control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, p, data, out) == Status::kSaturated);
  CHECK(out.flags.rate_limited);
  CHECK((out.tau - tau0).cwiseAbs().maxCoeff() <= p.tau_rate_max * p.dt + 1e-12);
}

TEST(Impedance, NonFiniteInputsGiveTheSafeFallback) {
  test::Rng rng(28);
  ControlParams p;
  p.tau_rate_max = 0;
  for (int which = 0; which < 8; ++which) {
    Case c = random_case(rng);
    ControlData data;
    ControlOutput out;
    // one good tick first: the fallback must not depend on it except for the stored gravity
    const Status s_good = control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, p, data, out);
    CHECK(s_good == Status::kOk || s_good == Status::kIllConditioned || s_good == Status::kSaturated);
    CHECK(!out.flags.fallback);
    Vec14 g;
    g << c.a1.g, c.a2.g;
    Vec14 qd = c.qd;
    switch (which) {
      case 0: qd[3] = NAN; break;
      case 1: c.a1.H(2, 2) = INFINITY; break;
      case 2: c.a2.J(4, 1) = NAN; break;
      case 3: c.ref.absolute.q.w() = NAN; break;
      case 4: c.gains.K_ap(0, 1) = NAN; break;
      case 5: c.a2.g[0] = NAN; break;  // gravity itself: the last finite one is used
      case 6: c.a1.tcp.p.x() = -INFINITY; break;
      case 7: c.ref.relative.w_dot.y() = NAN; break;
    }
    const Status s = control_tick(c.a1, c.a2, qd, c.ref, c.gains, p, data, out);
    CHECK(s == Status::kNonFinite);
    CHECK(out.flags.fallback);
    CHECK(out.tau.allFinite());
    Vec14 expected = g;
    for (int i = 0; i < 14; ++i)
      if (std::isfinite(qd[i])) expected[i] -= p.fallback_damping[i] * qd[i];
    for (int i = 0; i < 14; ++i) expected[i] = std::max(-p.tau_max[i], std::min(p.tau_max[i], expected[i]));
    COOP_CHECK_NEAR_MAT(expected, out.tau, 1e-12);
  }
}

TEST(Impedance, NonPositiveDefiniteInertiaGivesFallback) {
  test::Rng rng(29);
  Case c = random_case(rng);
  c.a2.H(3, 3) = -5;
  ControlData data;
  ControlOutput out;
  CHECK(control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, ControlParams{}, data, out) == Status::kSingular);
  CHECK(out.flags.fallback);
  CHECK(out.tau.allFinite());
  Mat12 M;
  CHECK(task_inertia(data, M) == Status::kNotReady);
  // zero reference quaternion
  c = random_case(rng);
  c.ref.absolute.q = Quat(0, 0, 0, 0);
  CHECK(control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, ControlParams{}, data, out) == Status::kBadQuaternion);
  CHECK(out.flags.fallback);
}

// The bounded task wrench: an absolute error far beyond what the bound allows (1 m at 50-80 N/m and a
// relative error of 0.5 m at 800 N/m). In the force mode each task's wrench is scaled onto its bound with its
// direction kept, the other task untouched when within its own; in the acceleration mode M_e times the
// feedback is bounded by one common factor. The torque is then the law's for the scaled wrench, and an error
// within the bounds changes nothing.
TEST(Impedance, TaskWrenchIsScaledOntoItsBoundsWithItsDirectionKept) {
  test::Rng rng(29);
  for (StiffnessMode mode : {StiffnessMode::kForce, StiffnessMode::kAcceleration}) {
    for (int trial = 0; trial < 50; ++trial) {
      Case c = random_case(rng);
      c.ref.absolute.p = c.ref.absolute.p.normalized();  // errors of about a metre
      ControlParams bounded = unlimited(), free = unlimited();
      bounded.mode = free.mode = mode;
      bounded.max_absolute_force_N = 60;
      bounded.max_absolute_moment_Nm = 10;
      bounded.max_relative_force_N = 40;
      bounded.max_relative_moment_Nm = 10;
      ControlData d_bounded, d_free;
      ControlOutput o_bounded, o_free;
      const Status s = control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, bounded, d_bounded, o_bounded);
      const Status s_free = control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, free, d_free, o_free);
      if (o_free.flags.damped) continue;  // near-singular random Jacobians: not this test's subject
      CHECK(ok(s_free));
      CHECK(s == Status::kSaturated);
      CHECK(o_bounded.flags.wrench_limited);
      CHECK(!o_free.flags.wrench_limited);
      const Vec12& w = o_bounded.wrench;
      const Vec12& w_free = o_free.wrench;
      CHECK(w.segment<3>(0).norm() <= 60 * (1 + 1e-12));
      CHECK(w.segment<3>(3).norm() <= 10 * (1 + 1e-12));
      CHECK(w.segment<3>(6).norm() <= 40 * (1 + 1e-12));
      CHECK(w.segment<3>(9).norm() <= 10 * (1 + 1e-12));
      // the direction of each task's wrench is kept (uniform scaling)
      for (int block = 0; block < 2; ++block) {
        const Vec6 a = w.segment<6>(6 * block), b = w_free.segment<6>(6 * block);
        if (b.norm() > 0) DOUBLES_EQUAL(1.0, a.dot(b) / (a.norm() * b.norm()), 1e-9);
      }
      if (mode == StiffnessMode::kAcceleration) {  // one factor for the whole wrench
        const double scale = w.norm() / w_free.norm();
        COOP_CHECK_NEAR_MAT(Vec12(scale * w_free), w, 1e-9 * w_free.norm());
      }
      // the torque is the law's with that wrench: tau_bounded - tau_free = J_e^T (w - w_free)
      COOP_CHECK_NEAR_MAT(Vec14(d_free.ts.J_e.transpose() * (w - w_free)), Vec14(o_bounded.tau - o_free.tau),
                          1e-8 * (1 + o_free.tau.norm()));
    }
  }
  // within the bounds: bit for bit the unbounded law
  Case c = random_case(rng);
  c.ref.absolute = TaskReference{};
  c.ref.relative = TaskReference{};
  ControlData d0, d1;
  ControlOutput o0, o1;
  ControlParams p = unlimited();
  p.max_absolute_force_N = p.max_relative_force_N = 1e6;
  p.max_absolute_moment_Nm = p.max_relative_moment_Nm = 1e6;
  (void)control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, unlimited(), d0, o0);
  (void)control_tick(c.a1, c.a2, c.qd, c.ref, c.gains, p, d1, o1);
  CHECK(!o1.flags.wrench_limited);
  CHECK(o0.tau == o1.tau);
}

TEST(Impedance, BadWrenchBoundsRatesAndDampingRatiosAreRefusedByName) {
  CHECK(ok(validate(ControlParams{})));
  CHECK(invalid_parameter(ControlParams{}) == nullptr);
  const char* const names[] = {"max_absolute_force_N", "max_absolute_moment_Nm", "max_relative_force_N",
                               "max_relative_moment_Nm", "dt", "lambda_floor", "tau_rate_max", "damping_ratio"};
  for (int which = 0; which < 8; ++which) {
    for (double bad : {0.0, -1.0, double(NAN), double(INFINITY)}) {
      ControlParams p;
      switch (which) {
        case 0: p.max_absolute_force_N = bad; break;
        case 1: p.max_absolute_moment_Nm = bad; break;
        case 2: p.max_relative_force_N = bad; break;
        case 3: p.max_relative_moment_Nm = bad; break;
        case 4: p.dt = bad; break;
        case 5: p.lambda_floor = bad; break;
        case 6: p.tau_rate_max = (bad == 0.0) ? -5.0 : bad; break;  // 0 turns the rate limit off
        default: p.damping_ratio = bad; break;
      }
      CHECK(validate(p) == Status::kInvalidArgument);
      STRCMP_EQUAL(names[which], invalid_parameter(p));
    }
  }
  ControlParams p;
  p.force_damping = static_cast<ForceModeDamping>(7);
  STRCMP_EQUAL("force_damping", invalid_parameter(p));
}

TEST(Impedance, FrictionCompensationAddsTheModelsSmoothFrictionAndIsOffByDefault) {
  // The model's friction goes into the parameters (arm 1 then arm 2, the identified LWR-4 table).
  const BimanualModel model = make_default_bimanual_model();
  const ControlParams from_model = params_with_model_limits(model, unlimited());
  for (int i = 0; i < 14; ++i) {
    const lwr4::JointFriction f = lwr4::friction(std::size_t(i % 7));
    DOUBLES_EQUAL(f.coulomb_Nm, from_model.friction_coulomb_Nm[i], 0);
    DOUBLES_EQUAL(f.viscous_Nms, from_model.friction_viscous_Nms[i], 0);
    CHECK(f.coulomb_Nm > 1 && f.viscous_Nms > 1);
  }
  DOUBLES_EQUAL(0.0, ControlParams{}.friction_compensation, 0);  // off unless asked for

  test::Rng rng(41);
  const Case c = random_case(rng);
  Vec14 qd = c.qd;
  qd[2] = 0.0;     // at rest: no Coulomb term (the smooth sign is 0)
  qd[9] = 1e-3;    // inside the smoothing zone
  ControlParams p = unlimited();  // the model's torque limits would clip: the sum is checked here
  p.friction_coulomb_Nm = from_model.friction_coulomb_Nm;
  p.friction_viscous_Nms = from_model.friction_viscous_Nms;
  ControlData d0, d1;
  ControlOutput off, on;
  const Status s_off = control_tick(c.a1, c.a2, qd, c.ref, c.gains, p, d0, off);
  CHECK(s_off == Status::kOk || s_off == Status::kIllConditioned);
  CHECK(off.tau_friction.isZero(0));
  p.friction_compensation = 0.6;
  p.friction_smoothing_velocity_radps = 0.05;
  const Status s_on = control_tick(c.a1, c.a2, qd, c.ref, c.gains, p, d1, on);
  CHECK(s_on == s_off);
  for (int i = 0; i < 14; ++i) {
    const double expected = 0.6 * (p.friction_coulomb_Nm[i] * std::tanh(qd[i] / 0.05) + p.friction_viscous_Nms[i] * qd[i]);
    DOUBLES_EQUAL(expected, on.tau_friction[i], 1e-12);
    DOUBLES_EQUAL(off.tau[i] + expected, on.tau[i], 1e-9);
    CHECK(on.tau_friction[i] * qd[i] >= 0);  // it pushes along the motion, as friction brakes it
    // never more than the identified friction at this speed: the arm keeps at least its own passivity
    CHECK(std::fabs(on.tau_friction[i]) <= p.friction_coulomb_Nm[i] + p.friction_viscous_Nms[i] * std::fabs(qd[i]));
  }
  DOUBLES_EQUAL(0.0, on.tau_friction[2], 0);
  CHECK(std::fabs(on.tau_friction[9]) < 0.03 * p.friction_coulomb_Nm[9]);

  // The safe fallback does not compensate.
  Vec14 qd_bad = qd;
  qd_bad[4] = NAN;
  CHECK(control_tick(c.a1, c.a2, qd_bad, c.ref, c.gains, p, d1, on) == Status::kNonFinite);
  CHECK(on.flags.fallback);
  CHECK(on.tau_friction.isZero(0));
}

TEST(Impedance, FrictionCompensationOutsideItsRangeIsRefusedByName) {
  for (double bad : {-0.1, 1.01, double(NAN), double(INFINITY)}) {
    ControlParams p;
    p.friction_compensation = bad;
    STRCMP_EQUAL("friction_compensation", invalid_parameter(p));
  }
  for (double bad : {0.0, -1.0, double(NAN)}) {
    ControlParams p;
    p.friction_smoothing_velocity_radps = bad;
    STRCMP_EQUAL("friction_smoothing_velocity_radps", invalid_parameter(p));
  }
  ControlParams p;
  p.friction_coulomb_Nm[3] = -1;
  STRCMP_EQUAL("friction_coulomb_Nm", invalid_parameter(p));
  p = ControlParams{};
  p.friction_viscous_Nms[12] = NAN;
  STRCMP_EQUAL("friction_viscous_Nms", invalid_parameter(p));
}
