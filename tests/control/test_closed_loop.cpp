// Closed loop on the LWR-4 bimanual model as plant: H q'' = tau + tau_ext - h, integrated in the test with
// semi-implicit Euler (4 sub-steps per 1 ms control tick, torque held). The controller runs the full
// tick from (q, q') through the model overload of control_tick.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <Eigen/Eigenvalues>
#include <cstdio>

#include "coop/adapt/stiffness.hpp"
#include "coop/control/impedance.hpp"
#include "coop/control/joint_limits.hpp"
#include "coop/math/linalg.hpp"
#include "coop/math/quaternion.hpp"
#include "coop/model/bimanual_model.hpp"
#include "test_helpers.hpp"

using namespace coop;

namespace {

constexpr double kDt = 0.001;
constexpr int kSubsteps = 4;

/// Critically damped e'' + 2 w e' + w^2 e = 0 from rest: |e|/e0 = (1 + w t) exp(-w t); 2% band at w t = 5.834.
double predicted_settling_2pct(double K) { return 5.8339 / std::sqrt(K); }

struct Sim {
  BimanualModel model = make_default_bimanual_model();  ///< the controller's
  BimanualModel plant_model = model;                    ///< the plant's (the same unless a test changes it)
  BimanualData plant_data, ctrl_data;
  Vec14 q, qd = Vec14::Zero();
  ControlData data;
  ControlOutput out;
  Vec3 F_abs = Vec3::Zero();  ///< external force on the absolute coordinates (F/2 on each TCP)

  Quat q_r_nominal = Quat::Identity();

  /// Facing grasps (theta_21 = pi): the nominal relative rotation is q_r at q_home.
  Sim() {
    q << model.q_home[0], model.q_home[1];
    q_r_nominal = coordinates().q_r;
  }

  TaskCoordinates coordinates() {
    std::array<ArmKinDyn, 2> a;
    CHECK(compute_bimanual_tick(plant_model, plant_data, q, qd, a) == Status::kOk);
    TaskCoordinates x;
    CHECK(compute_task_coordinates(a[0].tcp, a[1].tcp, x, q_r_nominal) == Status::kOk);
    return x;
  }

  Status tick(const BimanualReference& ref, const ImpedanceGains& gains, ControlParams params) {
    params.q_r_nominal = q_r_nominal;
    const Status s = control_tick(model, ctrl_data, q, qd, ref, gains, params, data, out);
    const Vec14 tau = out.tau;
    const double h = kDt / kSubsteps;
    for (int k = 0; k < kSubsteps; ++k) {
      std::array<ArmKinDyn, 2> a;
      CHECK(compute_bimanual_tick(plant_model, plant_data, q, qd, a) == Status::kOk);
      Vec14 rhs = tau;
      rhs.head<7>() += a[0].J.topRows<3>().transpose() * (0.5 * F_abs) - a[0].h;
      rhs.tail<7>() += a[1].J.topRows<3>().transpose() * (0.5 * F_abs) - a[1].h;
      Vec14 qdd;
      qdd.head<7>() = a[0].H.llt().solve(rhs.head<7>());
      qdd.tail<7>() = a[1].H.llt().solve(rhs.tail<7>());
      qd += h * qdd;
      q += h * qd;
    }
    return s;
  }
};

/// Physical (kForce) gains: translations as the paper's N/m, rotations scaled to the wrist inertia
/// (~0.05 kg m^2) so that the explicit damping stays well inside the 1 kHz sampling limit D dt / M < 2.
ImpedanceGains force_mode_gains() {
  ImpedanceGains g;
  g.K_aq = Vec3::Constant(20.0);
  g.D_aq = Vec3::Constant(2.0);
  g.K_rq = Vec3::Constant(50.0);
  g.D_rq = Vec3::Constant(3.0);
  return g;
}

BimanualReference reference_at(const TaskCoordinates& x) {
  BimanualReference r;
  r.absolute.p = x.p_a;
  r.absolute.q = x.q_a;
  r.relative.p = x.p_r;
  r.relative.q = x.q_r;
  return r;
}

/// Time after which |e(t)| stays below 2% of |e(0)|.
struct Settling {
  double e0 = -1, t_settle = 0;
  void add(double t, double e) {
    if (e0 < 0) e0 = e;
    if (e > 0.02 * e0) t_settle = t;
  }
};

}  // namespace

TEST_GROUP(ClosedLoop){};

TEST(ClosedLoop, ErrorsSettleLikeTheSecondOrderPrediction) {
  Sim sim;
  const TaskCoordinates x0 = sim.coordinates();
  BimanualReference ref = reference_at(x0);
  ref.absolute.p += Vec3(0.04, -0.03, 0.02);                                 // 5.4 cm
  ref.absolute.q = quat_from_rotation_vector(Vec3(0.05, 0.03, -0.04)) * x0.q_a;  // ~4 deg
  ref.relative.p += Vec3(0.0, 0.01, 0.0);                                    // 1 cm (frame 1)
  ref.relative.q = quat_from_rotation_vector(Vec3(0.0, 0.0, 0.03)) * x0.q_r;
  const ImpedanceGains gains;  // paper defaults, D = 2 sqrt(K)
  const ControlParams params;  // default limits incl. the 1000 Nm/s rate limit
  Settling s_ap, s_aq, s_rp, s_rq;
  int saturated = 0;
  for (int k = 0; k < 1500; ++k) {
    const Status st = sim.tick(ref, gains, params);
    CHECK(st == Status::kOk || st == Status::kSaturated);
    saturated += (st == Status::kSaturated) ? 1 : 0;
    const double t = k * kDt;
    s_ap.add(t, sim.out.task.e_ap.norm());
    s_aq.add(t, sim.out.task.e_aq.norm());
    s_rp.add(t, sim.out.task.e_rp.norm());
    s_rq.add(t, sim.out.task.e_rq.norm());
  }
  const double T_a = predicted_settling_2pct(100), T_r = predicted_settling_2pct(800);
  std::printf("\n  settling (2%%): abs pos %.3f s, abs rot %.3f s (pred %.3f); rel pos %.3f s, rel rot %.3f s (pred %.3f); "
              "saturated ticks %d\n",
              s_ap.t_settle, s_aq.t_settle, T_a, s_rp.t_settle, s_rq.t_settle, T_r, saturated);
  CHECK(std::fabs(s_ap.t_settle - T_a) <= 0.2 * T_a);
  CHECK(std::fabs(s_aq.t_settle - T_a) <= 0.2 * T_a);
  CHECK(std::fabs(s_rp.t_settle - T_r) <= 0.2 * T_r);
  CHECK(std::fabs(s_rq.t_settle - T_r) <= 0.2 * T_r);
  CHECK(sim.out.task.e_ap.norm() < 1e-4);
  CHECK(sim.out.task.e_rp.norm() < 1e-5);
}

TEST(ClosedLoop, ExternalForceOnAbsoluteCoordinatesForceMode) {
  // kForce (K in N/m): steady-state displacement F / K_ap, relative pose held (< 1 mm at all times).
  Sim sim;
  const TaskCoordinates x0 = sim.coordinates();
  const BimanualReference ref = reference_at(x0);
  const ImpedanceGains gains = force_mode_gains();
  ControlParams params;
  params.mode = StiffnessMode::kForce;
  sim.F_abs = Vec3(5.0, 0.0, -3.0);  // N
  double worst_rel = 0;
  for (int k = 0; k < 20000; ++k) {
    const Status st = sim.tick(ref, gains, params);
    CHECK(st == Status::kOk);
    worst_rel = std::max(worst_rel, sim.out.task.e_rp.norm());
  }
  const Vec3 displacement = -sim.out.task.e_ap;  // p_a - p_ad
  const Vec3 expected = gains.K_ap.inverse() * sim.F_abs;
  std::printf("\n  force mode: displacement (%.5f %.5f %.5f) expected (%.5f %.5f %.5f), worst relative %.2e m\n",
              displacement.x(), displacement.y(), displacement.z(), expected.x(), expected.y(), expected.z(),
              worst_rel);
  CHECK((displacement - expected).norm() <= 0.01 * expected.norm());
  CHECK(worst_rel < 1e-3);
  CHECK(sim.out.task.e_rp.norm() < 1e-5);  // and none at steady state
}

TEST(ClosedLoop, ExternalForceAccelerationModeMatchesItsPrediction) {
  // The paper's literal law (K in 1/s^2): K e = -M_e^-1 f_e at steady state.
  Sim sim;
  const TaskCoordinates x0 = sim.coordinates();
  const BimanualReference ref = reference_at(x0);
  const ImpedanceGains gains;
  const ControlParams params;
  sim.F_abs = Vec3(0.0, 4.0, 2.0);
  double worst_rel = 0;
  for (int k = 0; k < 3000; ++k) {
    CHECK(sim.tick(ref, gains, params) == Status::kOk);
    worst_rel = std::max(worst_rel, sim.out.task.e_rp.norm());
  }
  // prediction from the factors of the last tick: the external torque J_a^T F is J_e^T [F; 0; 0; 0]
  Vec12 f_e = Vec12::Zero();
  f_e.head<3>() = sim.F_abs;
  const Vec12 acc = sim.data.Minv * f_e;  // J_e H^-1 J_e^T f_e
  const Vec3 expected_abs = gains.K_ap.inverse() * acc.head<3>();
  const Vec3 expected_rel = acc.segment<3>(6).cwiseQuotient(gains.K_rp);
  std::printf("\n  acceleration mode: abs displacement %.5f m (pred %.5f; F/K_ap would be %.5f), rel %.2e m (pred %.2e)\n",
              sim.out.task.e_ap.norm(), expected_abs.norm(), sim.F_abs.norm() / 100, sim.out.task.e_rp.norm(),
              expected_rel.norm());
  CHECK((-sim.out.task.e_ap - expected_abs).norm() <= 0.01 * expected_abs.norm());
  CHECK((-sim.out.task.e_rp - expected_rel).norm() <= 0.02 * expected_rel.norm() + 1e-7);
}

TEST(ClosedLoop, AnisotropicAbsoluteStiffness) {
  // K_ap = R diag(40, 400, 400) R^T (soft along the path tangent R e_x, stiff across), kForce.
  Sim sim;
  const TaskCoordinates x0 = sim.coordinates();
  const BimanualReference ref = reference_at(x0);
  ImpedanceGains gains = force_mode_gains();
  const Mat3 R = Eigen::AngleAxisd(0.6, Vec3(0.2, 0.3, 1).normalized()).toRotationMatrix();
  gains.K_ap = R * Vec3(40, 400, 400).asDiagonal() * R.transpose();
  gains.D_ap = 2 * spd_sqrt(gains.K_ap);
  ControlParams params;
  params.mode = StiffnessMode::kForce;
  sim.F_abs = 4.0 * (R.col(0) + R.col(1)).normalized();  // equal force along soft and stiff axes
  for (int k = 0; k < 20000; ++k) CHECK(sim.tick(ref, gains, params) == Status::kOk);
  const Vec3 d = -sim.out.task.e_ap;
  const double along_soft = d.dot(R.col(0)), along_stiff = d.dot(R.col(1));
  const double f = sim.F_abs.dot(R.col(0));
  std::printf("\n  anisotropic: soft %.5f m (F/K %.5f), stiff %.5f m (F/K %.5f)\n", along_soft, f / 40, along_stiff,
              f / 400);
  CHECK(std::fabs(along_soft - f / 40) <= 0.01 * f / 40);
  CHECK(std::fabs(along_stiff - f / 400) <= 0.02 * f / 400);
  CHECK(std::fabs(d.dot(R.col(2))) <= 0.01 * f / 400);
  CHECK(along_soft / along_stiff > 9.0);
}

namespace {

struct ReleaseResponse {
  double overshoot = 0;     ///< largest excursion past the reference, opposite to the initial offset, / |e0|
  double settle_s = 0;      ///< |e| stays below 2 % of |e0| after this time
  double min_ratio = 1e9;   ///< smallest modal damping ratio of the absolute position block over the run
};

/// The plate held 2 cm off its reference across the path, then released to the stiffest learned impedance
/// (K_ap = 2000 N/m, the across-path cap k_a,o / eps) in the force mode.
ReleaseResponse release_from_an_offset(ForceModeDamping damping) {
  Sim sim;
  const TaskCoordinates x0 = sim.coordinates();
  BimanualReference ref = reference_at(x0);
  const Vec3 e0 = Vec3(0.0, 0.02, 0.0);
  ref.absolute.p += e0;
  ImpedanceGains gains = force_mode_gains();
  gains.K_ap = 2000.0 * Mat3::Identity();
  gains.D_ap = 2.0 * spd_sqrt(gains.K_ap);  // (37) with a unit mass: what kGains applies
  ControlParams params;
  params.mode = StiffnessMode::kForce;
  params.force_damping = damping;
  ReleaseResponse r;
  Settling settle;
  for (int k = 0; k < 3000; ++k) {
    const Status st = sim.tick(ref, gains, params);
    CHECK(st == Status::kOk || st == Status::kSaturated);
    const Vec3& e = sim.out.task.e_ap;
    r.overshoot = std::max(r.overshoot, -e.dot(e0) / e0.squaredNorm());
    settle.add(k * kDt, e.norm());
    Mat12 M_e;
    CHECK(ok(task_inertia(sim.data, M_e)));
    const Eigen::GeneralizedSelfAdjointEigenSolver<Mat3> modes(gains.K_ap, M_e.block<3, 3>(0, 0));
    const Mat3& Phi = modes.eigenvectors();
    const Mat3 modal = Phi.transpose() * sim.out.D_ap * Phi;
    for (int i = 0; i < 3; ++i) r.min_ratio = std::min(r.min_ratio, modal(i, i) / (2.0 * std::sqrt(modes.eigenvalues()(i))));
  }
  r.settle_s = settle.t_settle;
  return r;
}

}  // namespace

// The force mode's damping from the task inertia (ForceModeDamping::kInertia): D = L (2 (L^-1 K L^-T)^1/2) L^T
// per block of M_e. (37)'s D = 2 sqrt(K) is critical only for a unit mass: for the ~14 kg the absolute task moves it
// gives a damping ratio of ~0.27 and a released plate overshoots by ~40 %.
TEST(ClosedLoop, TheForceModesDampingFromTheTaskInertiaReleasesAnOffsetWithoutOvershoot) {
  const ReleaseResponse inertia = release_from_an_offset(ForceModeDamping::kInertia);
  const ReleaseResponse given = release_from_an_offset(ForceModeDamping::kGains);
  std::printf("\n  release from 2 cm at 2000 N/m: damping from the inertia: overshoot %.1f %%, 2%% settling %.3f s, "
              "ratio >= %.3f; (37) with unit mass: overshoot %.1f %%, settling %.3f s, ratio >= %.3f\n",
              100 * inertia.overshoot, inertia.settle_s, inertia.min_ratio, 100 * given.overshoot, given.settle_s,
              given.min_ratio);
  CHECK(inertia.min_ratio >= 0.999);
  CHECK(inertia.overshoot <= 0.02);    // critical: no mode overshoots (the 2 % allow the other tasks' coupling)
  CHECK(inertia.settle_s <= 1.0);
  CHECK(given.min_ratio < 0.4);        // the unit-mass reading is under-damped here ...
  CHECK(given.overshoot > 0.2);        // ... and it shows
}

TEST(ClosedLoop, NonFiniteMeasurementGivesSafeTorque) {
  Sim sim;
  const BimanualReference ref = reference_at(sim.coordinates());
  const ImpedanceGains gains;
  const ControlParams params;
  for (int k = 0; k < 10; ++k) CHECK(sim.tick(ref, gains, params) == Status::kOk);
  const Vec14 tau_good = sim.out.tau;
  Vec14 q_bad = sim.q;
  q_bad[2] = NAN;
  ControlParams p = params;
  p.q_r_nominal = sim.q_r_nominal;
  const Status s = control_tick(sim.model, sim.ctrl_data, q_bad, sim.qd, ref, gains, p, sim.data, sim.out);
  CHECK(s == Status::kNonFinite);
  CHECK(sim.out.flags.fallback);
  CHECK(sim.out.tau.allFinite());
  // at rest on the reference the law is gravity compensation: the fallback keeps it (last finite g)
  CHECK((sim.out.tau - tau_good).norm() < 1.0);
}

TEST(ClosedLoop, JointLimitTorqueMovesTheJointsOutOfTheZonesWithoutDisturbingTheTask) {
  // The task held at its initial pose; a wide zone (0.8 rad) puts several joints of q_home into it. With
  // the avoidance the null space (the elbows' swivel) lowers the zone potential U = k/2 sum depth^2 while
  // the task stays where it is; without it nothing moves.
  JointLimitAvoidance p;
  p.zone_rad = 0.8;
  p.gain = 100.0;
  auto potential = [&](const BimanualModel& m, const Vec14& q) {
    Vec14 tau;
    CHECK(joint_limit_torque(m, q, p, tau) == Status::kOk);
    return 0.5 * tau.squaredNorm() / p.gain;
  };
  double U_end[2] = {0, 0}, U0 = 0, dq[2] = {0, 0}, max_e_ap = 0, max_e_rp = 0;
  for (int on = 0; on < 2; ++on) {
    Sim sim;
    const Vec14 q0 = sim.q;
    const BimanualReference ref = reference_at(sim.coordinates());
    U0 = potential(sim.model, sim.q);
    ImpedanceGains gains;
    const ControlParams params;
    for (int k = 0; k < 3000; ++k) {
      if (on) CHECK(joint_limit_torque(sim.model, sim.q, p, gains.null_space_torque) == Status::kOk);
      const Status st = sim.tick(ref, gains, params);
      CHECK(st == Status::kOk || st == Status::kSaturated);
      if (on) {
        max_e_ap = std::max(max_e_ap, sim.out.task.e_ap.norm());
        max_e_rp = std::max(max_e_rp, sim.out.task.e_rp.norm());
      }
    }
    U_end[on] = potential(sim.model, sim.q);
    dq[on] = (sim.q - q0).norm();
  }
  std::printf("\n  zone potential %.3f J -> %.3f J with the avoidance (%.3f J without); |dq| %.3f rad; max task "
              "errors abs %.2e m, rel %.2e m\n",
              U0, U_end[1], U_end[0], dq[1], max_e_ap, max_e_rp);
  CHECK(U0 > 0.5);                      // the zones are entered at q_home
  CHECK(U_end[1] < 0.85 * U0);          // the null space relieved them (one swivel per arm: not to zero)
  DOUBLES_EQUAL(U0, U_end[0], 1e-6 * U0);  // without the torque the arms stay
  CHECK(dq[1] > 0.05);
  CHECK(max_e_ap < 2e-3);               // the self-motion does not disturb the task (2 mm)
  CHECK(max_e_rp < 2e-4);
}

// The floor of the across-path stiffness is a decision (docs/adaptation.md, k_min): where the learning has left
// the robot at its floor, K_ap = k_min I, a payload-model error of 0.1 kg (the plant carries 0.1 kg more than
// the controller's model) sinks the plate by 0.1 kg g / k_min = 19.6 mm, and it comes to rest there, within the
// documented 20 mm. (The damping here is critical for the plate's ~30 kg; the force mode, physical units.)
TEST(ClosedLoop, APayloadModelErrorOfATenthOfAKilogramSagsAtMostTwoCentimetresAtTheStiffnessFloor) {
  Sim sim;
  RigidBodyInertia heavier = sim.model.object;
  heavier.mass += 0.1;
  CHECK(ok(set_carried_object(sim.plant_model, heavier, sim.model.object_in_tcp[0], sim.model.object_in_tcp[1],
                              sim.model.share_arm1)));
  const TaskCoordinates x0 = sim.coordinates();
  const BimanualReference ref = reference_at(x0);
  ControlParams params;
  params.mode = StiffnessMode::kForce;
  ImpedanceGains gains = force_mode_gains();
  const double k_min = StiffnessParams{}.k_min;
  gains.K_ap = k_min * Mat3::Identity();
  gains.D_ap = 2.0 * std::sqrt(k_min * 30.0) * Mat3::Identity();
  for (int i = 0; i < 10000; ++i) CHECK(ok(sim.tick(ref, gains, params)) || sim.out.flags.rate_limited);
  const TaskCoordinates x = sim.coordinates();
  const double g = -sim.model.arm[0].gravity_b.z();
  const double predicted = 0.1 * g / k_min;
  const double sag = x0.p_a.z() - x.p_a.z();
  DOUBLES_EQUAL(predicted, sag, 0.05 * predicted);
  CHECK(sag <= 0.020);
  CHECK(std::hypot(x.p_a.x() - x0.p_a.x(), x.p_a.y() - x0.p_a.y()) < 0.1 * sag);  // it sinks straight down
  CHECK(sim.out.task.v_a.norm() < 1e-4);  // at rest
}
