// The two plants against the core's model and each other, the plate's welds, and determinism
// (tolerances documented in docs/simulation.md).
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "coop/hal/sim/coworker.hpp"
#include "coop/hal/sim/model_plant.hpp"
#include "coop/hal/sim/mujoco_plant.hpp"
#include "coop/hal/sim/scene.hpp"
#include "coop/hal/sim/sim_robot_port.hpp"
#include "coop/model/algorithms.hpp"
#include "test_helpers.hpp"

using namespace coop;
using namespace coop::hal;
using namespace coop::hal::sim;

namespace {

Vec14 home(const SceneParams& s) {
  Vec14 q;
  q << s.model.q_home[0], s.model.q_home[1];
  return q;
}

/// The controller's model with the exact plate (as if the plate had been identified).
BimanualModel model_with_exact_plate(const SceneParams& s) {
  BimanualModel m = s.model;
  CHECK(ok(set_carried_object(m, plate_inertia(s.plate), s.model.object_in_tcp[0], s.model.object_in_tcp[1], 0.5)));
  return m;
}

Vec14 gravity(const BimanualModel& m, const Vec14& q) {
  static ArmData data;
  Vec14 g;
  for (std::size_t a = 0; a < 2; ++a) {
    Vec7 ga;
    CHECK(ok(gravity_torques(m.arm[a], data, q.segment<7>(Eigen::Index(7 * a)), ga)));
    g.segment<7>(Eigen::Index(7 * a)) = ga;
  }
  return g;
}

Pose tcp_of(const BimanualModel& m, std::size_t a, const Vec14& q) {
  static ArmData data;
  CHECK(ok(forward_kinematics(m.arm[a], data, q.segment<7>(Eigen::Index(7 * a)))));
  return data.tcp_b;
}

/// Relative pose of flange 1 in flange 2: position [m] and rotation vector [rad].
void relative_flanges(const PlantState& s, Vec3& p, Mat3& R) {
  const Pose X = compose(inverse(s.flange_b[1]), s.flange_b[0]);
  p = X.p;
  R = X.R;
}

SceneParams no_extras(SceneParams s) {
  s.extras.coulomb = false;
  s.extras.viscous = false;
  s.extras.use_armature = false;
  return s;
}

}  // namespace

TEST_GROUP(Plants){};

TEST(Plants, MujocoAccelerationsEqualTheCoreModelsForwardDynamics) {
  const SceneParams scene = default_scene();
  MujocoPlant plant;
  MujocoSceneOptions opt;
  opt.with_plate = false;
  opt.with_extras = false;
  CHECK_TEXT(ok(plant.create(scene, opt)), plant.error().c_str());
  ArmModel arms[2] = {scene.model.arm[0], scene.model.arm[1]};
  for (auto& a : arms) CHECK(ok(set_payload(a, RigidBodyInertia{})));
  test::Rng rng(7);
  mjData* d = plant.data();
  const mjModel* m = plant.model();
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    Vec14 q, qd, tau;
    for (int j = 0; j < 14; ++j) {
      const JointLimits& l = scene.model.arm[std::size_t(j / 7)].limits[std::size_t(j % 7)];
      q(j) = rng.uniform(0.8 * l.q_min, 0.8 * l.q_max);
      qd(j) = rng.uniform(-1.0, 1.0);
      tau(j) = trial % 2 == 0 ? 0.0 : rng.uniform(-20.0, 20.0);  // zero torque: gravity and bias alone
    }
    CHECK(ok(plant.reset(q)));
    for (int j = 0; j < 14; ++j) d->qvel[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, (std::string("arm") + char('1' + j / 7) + "_j" + char('1' + j % 7)).c_str())]] = qd(j);
    Vec14 qdd_mj;
    CHECK(ok(plant.accelerations(tau, qdd_mj)));
    for (std::size_t a = 0; a < 2; ++a) {
      ArmData data;
      ArmKinDyn kd;
      const Eigen::Index o = Eigen::Index(7 * a);
      CHECK(ok(compute_arm_tick(arms[a], data, q.segment<7>(o), qd.segment<7>(o), kd)));
      const Vec7 qdd_core = kd.H.llt().solve(tau.segment<7>(o) - kd.h);
      worst = std::max(worst, (qdd_core - qdd_mj.segment<7>(o)).cwiseAbs().maxCoeff());
    }
  }
  std::printf("\n  MuJoCo vs H^-1 (tau - h): max |qdd error| = %.3g rad/s^2\n", worst);
  CHECK(worst <= 1e-6);
}

TEST(Plants, GravityCompensationHoldsTheArmsWithin1mmFor2s) {
  const SceneParams scene = no_extras(default_scene());
  const BimanualModel ctrl = model_with_exact_plate(scene);
  const Vec14 q0 = home(scene);
  MujocoPlant mj;
  CHECK_TEXT(ok(mj.create(scene)), mj.error().c_str());
  ModelPlant mp;
  CHECK(ok(mp.configure(scene)));
  Plant* plants[2] = {&mj, &mp};
  for (Plant* p : plants) {
    CHECK(ok(p->reset(q0)));
    double worst = 0.0;
    for (int k = 0; k < 2000; ++k) {
      CHECK(ok(p->step(gravity(ctrl, p->state().q))));
      for (std::size_t a = 0; a < 2; ++a) {
        worst = std::max(worst, (tcp_of(ctrl, a, p->state().q).p - tcp_of(ctrl, a, q0).p).norm());
      }
    }
    std::printf("\n  %s plant, gravity compensation with the plate: TCP drift over 2 s = %.3g m\n", p->name(), worst);
    CHECK(worst <= 1e-3);
  }
}

TEST(Plants, TheTwoPlantsAgreeOnOneSecondOfTheSameTorques) {
  // Coulomb friction is modelled differently (MuJoCo: frictionloss constraint; model plant: tanh), so it
  // is off here; viscous friction and armature are on in both.
  SceneParams scene = default_scene();
  scene.extras.coulomb = false;
  const BimanualModel ctrl = model_with_exact_plate(scene);
  const Vec14 q0 = home(scene);
  MujocoPlant mj;
  CHECK_TEXT(ok(mj.create(scene)), mj.error().c_str());
  ModelPlant mp;
  CHECK(ok(mp.configure(scene)));
  CHECK(ok(mj.reset(q0)));
  CHECK(ok(mp.reset(q0)));
  // The torque trajectory: recorded from a closed loop (gravity + joint PD around a moving target) on the
  // model plant, then played open loop on both plants.
  std::vector<Vec14> torques;
  {
    ModelPlant rec;
    CHECK(ok(rec.configure(scene)));
    CHECK(ok(rec.reset(q0)));
    for (int k = 0; k < 1000; ++k) {
      const double t = 0.001 * k;
      Vec14 target = q0;
      for (int j = 0; j < 14; ++j) target(j) += 0.05 * std::sin(2.0 * 3.14159265358979 * 0.8 * t) * (j % 2 ? 1.0 : -1.0);
      const Vec14& q = rec.state().q;
      const Vec14 tau = gravity(ctrl, q) + 100.0 * (target - q) - 4.0 * rec.state().qd;
      torques.push_back(tau);
      CHECK(ok(rec.step(tau)));
    }
  }
  double worst_q = 0.0, worst_tcp = 0.0, worst_plate = 0.0, travel = 0.0;
  for (const Vec14& tau : torques) {
    CHECK(ok(mj.step(tau)));
    CHECK(ok(mp.step(tau)));
    worst_q = std::max(worst_q, (mj.state().q - mp.state().q).cwiseAbs().maxCoeff());
    for (std::size_t a = 0; a < 2; ++a) {
      worst_tcp = std::max(worst_tcp, (mj.state().flange_b[a].p - mp.state().flange_b[a].p).norm());
    }
    worst_plate = std::max(worst_plate, (mj.state().plate_b.p - mp.state().plate_b.p).norm());
    travel = std::max(travel, (mj.state().plate_b.p - (compose(tcp_of(ctrl, 0, q0), scene.model.object_in_tcp[0])).p).norm());
  }
  std::printf("\n  plants agree over 1 s: max |dq| = %.3g rad, flange %.3g m, plate %.3g m (plate moved %.3g m)\n",
              worst_q, worst_tcp, worst_plate, travel);
  CHECK(travel >= 0.01);          // the torques do move the arms and the plate
  CHECK(worst_q <= 2e-3);         // documented tolerances: docs/simulation.md
  CHECK(worst_tcp <= 1e-3);
  CHECK(worst_plate <= 1e-3);
}

TEST(Plants, WeldsKeepTheFlangesRelativePoseWithin1mmUnderA50NPush) {
  const SceneParams scene = default_scene();
  const BimanualModel ctrl = model_with_exact_plate(scene);
  const Vec14 q0 = home(scene);
  MujocoPlant mj;
  CHECK_TEXT(ok(mj.create(scene)), mj.error().c_str());
  ModelPlant mp;
  CHECK(ok(mp.configure(scene)));
  Plant* plants[2] = {&mj, &mp};
  const Vec3 pushes[6] = {Vec3(50, 0, 0), Vec3(-50, 0, 0), Vec3(0, 50, 0), Vec3(0, -50, 0), Vec3(0, 0, 50), Vec3(0, 0, -50)};
  for (Plant* p : plants) {
    CHECK(ok(p->reset(q0)));
    Vec3 p_ref;
    Mat3 R_ref;
    relative_flanges(p->state(), p_ref, R_ref);
    double worst_p = 0.0, worst_r = 0.0;
    for (const Vec3& f : pushes) {
      PlateForce push;
      push.force_b = f;
      push.point_plate = scene.plate.grip_point_plate;
      CHECK(ok(p->set_plate_force(push)));
      for (int k = 0; k < 400; ++k) {
        const Vec14& q = p->state().q;
        const Vec14 tau = gravity(ctrl, q) + 100.0 * (q0 - q) - 4.0 * p->state().qd;
        CHECK(ok(p->step(tau)));
        Vec3 pr;
        Mat3 Rr;
        relative_flanges(p->state(), pr, Rr);
        worst_p = std::max(worst_p, (pr - p_ref).norm());
        worst_r = std::max(worst_r, rotation_vector(to_quaternion(R_ref.transpose() * Rr)).norm());
      }
    }
    std::printf("\n  %s plant, 50 N pushes: flange relative pose error %.3g m, %.3g rad\n", p->name(), worst_p, worst_r);
    // MuJoCo's welds: 1 mm (docs/simulation.md). The model plant's springs (2e5 N/m, 1e4 Nm/rad): 2 mm.
    const bool is_mujoco = std::strcmp(p->name(), "mujoco") == 0;
    CHECK(worst_p <= (is_mujoco ? 1e-3 : 2e-3));
    CHECK(worst_r <= (is_mujoco ? 1e-3 : 5e-3));
  }
}

namespace {

/// One second of the co-worker guiding the plate against a gravity + joint-PD controller through the
/// simulation port; every double of the run goes into the log.
std::vector<double> logged_run(Plant& plant, const SceneParams& scene) {
  const BimanualModel ctrl = model_with_exact_plate(scene);
  const Vec14 q0 = home(scene);
  CHECK(ok(plant.reset(q0)));
  SimRobotPort port(plant, SimPortConfig{});
  CoWorker cw;
  const Vec3 hole0 = plant.state().plate_b.R * scene.plate.hole_center_plate + plant.state().plate_b.p;
  CoWorkerConfig cfg = default_coworker(scene, hole0);
  cfg.seed = 11;
  CHECK(ok(cw.configure(cfg)));
  CHECK(ok(cw.start_repetition(2, plant.state().plate_b.R)));
  std::vector<double> log;
  RobotState s;
  RobotCommand c;
  CoWorkerOutput out;
  for (int k = 0; k < 1000; ++k) {
    CHECK(ok(port.read(s)));
    const PlantState& ps = plant.state();
    CHECK(ok(cw.step(0.001, ps.plate_b, ps.plate_v_b, ps.plate_omega_b, out)));
    CHECK(ok(plant.set_plate_force(PlateForce{out.force_b, out.point_plate})));
    Vec14 q, qd;
    q << s.arm[0].q, s.arm[1].q;
    qd << s.arm[0].qd, s.arm[1].qd;
    c.tau = gravity(ctrl, q) + 50.0 * (q0 - q) - 10.0 * qd;
    const Status w = port.write(c);
    CHECK(ok(w) || w == Status::kSaturated);
    log.push_back(s.time_s);
    for (int j = 0; j < 14; ++j) log.push_back(q(j)), log.push_back(qd(j)), log.push_back(c.tau(j));
    for (int r = 0; r < 3; ++r) log.push_back(out.force_b(r)), log.push_back(ps.plate_b.p(r));
  }
  return log;
}

}  // namespace

TEST(Plants, TwoIdenticalRunsGiveBitIdenticalLogs) {
  const SceneParams scene = default_scene();
  {
    MujocoPlant a, b;
    CHECK(ok(a.create(scene)));
    CHECK(ok(b.create(scene)));
    const std::vector<double> la = logged_run(a, scene);
    const std::vector<double> lb = logged_run(b, scene);
    CHECK_EQUAL(la.size(), lb.size());
    CHECK(std::memcmp(la.data(), lb.data(), la.size() * sizeof(double)) == 0);
    // The same plant object, reset, repeats itself too.
    const std::vector<double> la2 = logged_run(a, scene);
    CHECK(std::memcmp(la.data(), la2.data(), la.size() * sizeof(double)) == 0);
  }
  {
    static ModelPlant a, b;
    CHECK(ok(a.configure(scene)));
    CHECK(ok(b.configure(scene)));
    const std::vector<double> la = logged_run(a, scene);
    const std::vector<double> lb = logged_run(b, scene);
    CHECK(std::memcmp(la.data(), lb.data(), la.size() * sizeof(double)) == 0);
  }
}

TEST(Plants, PlateHangsFromTheWeldsAtTheGrasps) {
  const SceneParams scene = default_scene();
  MujocoPlant mj;
  CHECK_TEXT(ok(mj.create(scene)), mj.error().c_str());
  CHECK(ok(mj.reset(home(scene))));
  // After reset the plate is exactly where both grasps put it (the layout is consistent).
  for (std::size_t a = 0; a < 2; ++a) {
    const Pose plate_from_arm = compose(mj.tcp_b(a), scene.model.object_in_tcp[a]);
    COOP_CHECK_NEAR_MAT(plate_from_arm.p, mj.state().plate_b.p, 1e-6);
    COOP_CHECK_NEAR_MAT(plate_from_arm.R, mj.state().plate_b.R, 1e-6);
  }
  // The plate's exact mass is the box minus the hole.
  const RigidBodyInertia plate = plate_inertia(scene.plate);
  const int body = mj_name2id(mj.model(), mjOBJ_BODY, "plate");
  DOUBLES_EQUAL(plate.mass, mj.model()->body_mass[body], 1e-12);
  CHECK(plate.mass < 2.0 && plate.mass > 1.95);
}

TEST(Plants, BothPlantsStopAJointAtItsLimit) {
  // Gravity compensation plus 6 Nm on arm 1's A5 (joint 6, limit 120 deg) drive it into its stop: the model
  // plant's one-sided spring-damper (JointExtras::joint_stops) and MuJoCo's range constraint both hold it
  // there. Without the stop the model plant's joint runs far past the limit.
  SceneParams scene = default_scene();
  const BimanualModel ctrl = model_with_exact_plate(scene);
  const double q_max = scene.model.arm[0].limits[5].q_max;
  MujocoPlant mj;
  CHECK_TEXT(ok(mj.create(scene)), mj.error().c_str());
  ModelPlant mp;
  CHECK(ok(mp.configure(scene)));
  SceneParams no_stops = scene;
  no_stops.extras.joint_stops = false;
  ModelPlant mp_free;
  CHECK(ok(mp_free.configure(no_stops)));
  Plant* plants[3] = {&mj, &mp, &mp_free};
  double q_end[3] = {0, 0, 0}, qd_end[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    Plant* p = plants[i];
    CHECK(ok(p->reset(home(scene))));
    for (int k = 0; k < 2500; ++k) {
      Vec14 tau = gravity(ctrl, p->state().q);
      tau(5) += 6.0;
      CHECK(ok(p->step(tau)));
    }
    q_end[i] = p->state().q(5);
    qd_end[i] = p->state().qd(5);
  }
  std::printf("\n  A5 pushed into its stop (limit %.4f rad): MuJoCo %.4f, model plant %.4f, model plant without "
              "stops %.4f rad\n",
              q_max, q_end[0], q_end[1], q_end[2]);
  CHECK(q_end[0] > q_max - 0.02 && q_end[0] < q_max + 0.05);  // MuJoCo's soft constraint
  CHECK(q_end[1] > q_max - 0.001 && q_end[1] < q_max + 0.01);  // 6 Nm / 2000 Nm/rad = 3 mrad
  CHECK(std::fabs(qd_end[0]) < 0.05);
  CHECK(std::fabs(qd_end[1]) < 0.05);
  CHECK(q_end[2] > q_max + 0.1);  // the stop is what holds it
}
