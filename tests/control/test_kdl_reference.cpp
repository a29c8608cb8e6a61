// coop's full control tick (model overload) against the KDL + dynamic-Eigen reference implementation of the
// same law (tests/control/reference): independent model (KDL solvers), explicit 14x14 inverse, explicit N.
#include <CppUTest/TestHarness.h>

#include <random>

#include "coop/control/impedance.hpp"
#include "coop/math/quaternion.hpp"
#include "reference/kdl_control_reference.hpp"
#include "test_helpers.hpp"

using namespace coop;

TEST_GROUP(KdlReference){};

TEST(KdlReference, TickMatchesTheReferenceImplementation) {
  const BimanualModel model = make_default_bimanual_model();
  reference::KdlControlReference ref_impl(model);
  BimanualData md;
  ControlData data;
  test::Rng rng(41);
  Vec14 q0;
  q0 << model.q_home[0], model.q_home[1];
  ControlParams params;
  params.tau_rate_max = 0;
  params.max_absolute_force_N = params.max_absolute_moment_Nm = INFINITY;  // the reference has no wrench bound
  params.max_relative_force_N = params.max_relative_moment_Nm = INFINITY;
  {  // facing grasps: nominal relative rotation from q_home
    std::array<ArmKinDyn, 2> a;
    CHECK(compute_bimanual_tick(model, md, q0, Vec14::Zero(), a) == Status::kOk);
    TaskCoordinates x;
    CHECK(compute_task_coordinates(a[0].tcp, a[1].tcp, x) == Status::kOk);
    params.q_r_nominal = x.q_r;
  }
  double worst = 0;
  int compared = 0;
  for (int i = 0; i < 100; ++i) {
    Vec14 q = q0, qd;
    for (int j = 0; j < 14; ++j) q[j] += rng.uniform(-0.3, 0.3), qd[j] = rng.uniform(-0.5, 0.5);
    BimanualReference r;
    r.absolute.p = Vec3(0.55, 0, 0.35) + rng.vec3(-0.05, 0.05);
    r.absolute.v = rng.vec3(-0.1, 0.1);
    r.absolute.a = rng.vec3(-0.2, 0.2);
    r.absolute.q = quat_from_rotation_vector(rng.vec3(-0.1, 0.1));
    r.relative.p = Vec3(0, 0, 0.4) + rng.vec3(-0.01, 0.01);
    r.relative.q = quat_from_rotation_vector(rng.vec3(-0.05, 0.05)) * params.q_r_nominal;
    ImpedanceGains g;
    ControlOutput out;
    const Status s = control_tick(model, md, q, qd, r, g, params, data, out);
    if (s != Status::kOk && s != Status::kSaturated) continue;
    if (out.flags.damped) continue;
    const Eigen::VectorXd tau_ref = ref_impl.tick(q, qd, r, g, params);
    worst = std::max(worst, (tau_ref - out.tau).cwiseAbs().maxCoeff() / (1 + tau_ref.cwiseAbs().maxCoeff()));
    ++compared;
  }
  std::printf("\n  coop vs KDL reference: %d states, worst relative torque difference %.2e\n", compared, worst);
  CHECK(compared > 80);
  CHECK_COMPARE(worst, <=, 1e-8);
}
