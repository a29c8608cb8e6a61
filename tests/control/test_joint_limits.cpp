// Joint-limit avoidance (core/include/coop/control/joint_limits.hpp): the torque's closed form, its
// validation, and that the law applies exactly its null-space part N^T tau_0.
#include <CppUTest/TestHarness.h>

#include <array>
#include <cmath>

#include "coop/control/impedance.hpp"
#include "coop/control/joint_limits.hpp"
#include "coop/math/linalg.hpp"
#include "coop/model/bimanual_model.hpp"
#include "test_helpers.hpp"

using namespace coop;

TEST_GROUP(JointLimits){};

TEST(JointLimits, TorqueIsZeroOutsideTheZonesAndASpringInside) {
  const BimanualModel model = make_default_bimanual_model();
  JointLimitAvoidance p;
  p.zone_rad = 0.3;
  p.gain = 50.0;
  Vec14 q = Vec14::Zero(), tau;
  CHECK(joint_limit_torque(model, q, p, tau) == Status::kOk);
  CHECK(tau.isZero(0.0));
  const JointLimits& l3 = model.arm[0].limits[3];  // A3 (joint 4), +-120 deg
  const JointLimits& l12 = model.arm[1].limits[5];  // arm 2, A5 (joint 6)
  q(3) = l3.q_max - 0.1;       // 0.2 into the upper zone: pushed down
  q(12) = l12.q_min + 0.05;    // 0.25 into the lower zone: pushed up
  q(0) = model.arm[0].limits[0].q_max - 0.3;  // exactly at the zone's border: nothing
  q(7) = model.arm[1].limits[0].q_max + 0.1;  // beyond the limit: the spring keeps growing
  CHECK(joint_limit_torque(model, q, p, tau) == Status::kOk);
  DOUBLES_EQUAL(-50.0 * 0.2, tau(3), 1e-12);
  DOUBLES_EQUAL(50.0 * 0.25, tau(12), 1e-12);
  DOUBLES_EQUAL(0.0, tau(0), 1e-12);
  DOUBLES_EQUAL(-50.0 * 0.4, tau(7), 1e-12);
  for (int i : {1, 2, 4, 5, 6, 8, 9, 10, 11, 13}) DOUBLES_EQUAL(0.0, tau(i), 0.0);
  // the margin: the smallest distance to a limit, negative beyond
  DOUBLES_EQUAL(-0.1, joint_limit_margin(model, q), 1e-12);
  q(7) = 0.0;
  DOUBLES_EQUAL(0.05, joint_limit_margin(model, q), 1e-12);
  // gain 0: off
  p.gain = 0.0;
  CHECK(joint_limit_torque(model, q, p, tau) == Status::kOk);
  CHECK(tau.isZero(0.0));
}

TEST(JointLimits, BadInputIsRefusedWithAZeroTorque) {
  const BimanualModel model = make_default_bimanual_model();
  Vec14 q = Vec14::Zero(), tau = Vec14::Constant(3.0);
  JointLimitAvoidance p;
  p.gain = 10.0;
  p.zone_rad = 0.0;
  CHECK(joint_limit_torque(model, q, p, tau) == Status::kInvalidArgument);
  CHECK(tau.isZero(0.0));
  p.zone_rad = 0.3;
  p.gain = -1.0;
  CHECK(validate(p) == Status::kInvalidArgument);
  p.gain = INFINITY;
  CHECK(validate(p) == Status::kInvalidArgument);
  p.gain = 10.0;
  CHECK(validate(p) == Status::kOk);
  q(4) = NAN;
  tau.setConstant(3.0);
  CHECK(joint_limit_torque(model, q, p, tau) == Status::kNonFinite);
  CHECK(tau.isZero(0.0));
  CHECK(std::isnan(joint_limit_margin(model, q)));
}

TEST(JointLimits, TheLawAppliesExactlyTheNullSpacePartOfTheTorque) {
  test::Rng rng(31);
  const BimanualModel model = make_default_bimanual_model();
  BimanualData md;
  int checked = 0;
  for (int i = 0; i < 50; ++i) {
    Vec14 q, qd;
    for (int k = 0; k < 14; ++k) {
      q(k) = (i == 0 ? 0.0 : rng.uniform(-1.5, 1.5)) + (k < 7 ? model.q_home[0](k % 7) : model.q_home[1](k % 7)) * 0.5;
      qd(k) = rng.uniform(-0.5, 0.5);
    }
    std::array<ArmKinDyn, 2> arms;
    CHECK(compute_bimanual_tick(model, md, q, qd, arms) == Status::kOk);
    ImpedanceGains g;
    ControlParams params;
    params.tau_rate_max = 0;  // no rate limit between the two ticks, no saturation: the law alone
    params.tau_max.setConstant(1e9);
    params.max_absolute_force_N = params.max_absolute_moment_Nm = INFINITY;
    params.max_relative_force_N = params.max_relative_moment_Nm = INFINITY;
    BimanualReference ref;
    ControlData d0, d1;
    ControlOutput o0, o1;
    const Status s0 = control_tick(arms[0], arms[1], qd, ref, g, params, d0, o0);
    for (int k = 0; k < 14; ++k) g.null_space_torque(k) = rng.uniform(-30, 30);
    const Status s1 = control_tick(arms[0], arms[1], qd, ref, g, params, d1, o1);
    if (s0 != Status::kOk || s1 != Status::kOk) continue;  // a damped (near-singular) case
    ++checked;
    Mat14 N;
    CHECK(null_space_projector(d1, N) == Status::kOk);
    const Vec14 delta = o1.tau - o0.tau;
    COOP_CHECK_NEAR_MAT(N.transpose() * g.null_space_torque, delta, 1e-8 * (1 + delta.norm()));
    // and it produces no task acceleration: J_e H_e^-1 delta = 0
    Vec14 qdd;
    CHECK(apply_inverse_inertia(d1, delta, qdd) == Status::kOk);
    CHECK((d1.ts.J_e * qdd).norm() <= 1e-9 * (1 + g.null_space_torque.norm()));
  }
  CHECK(checked >= 40);
}
