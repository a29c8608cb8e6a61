// The model-based plant (docs/simulation.md, "The model plant"). No heap, bounded time.
#include "coop/hal/sim/model_plant.hpp"

#include <cmath>

#include <Eigen/Cholesky>

#include "coop/math/quaternion.hpp"
#include "coop/model/algorithms.hpp"
#include "coop/model/lwr4.hpp"

namespace coop::hal::sim {
namespace {

bool positive(double x) noexcept { return std::isfinite(x) && x > 0.0; }

}  // namespace

Status ModelPlant::configure(const SceneParams& scene) noexcept {
  if (!positive(scene.coupling_stiffness_Npm) || !positive(scene.coupling_stiffness_Nmprad) ||
      !std::isfinite(scene.coupling_damping_Nspm) || scene.coupling_damping_Nspm < 0.0 ||
      !std::isfinite(scene.coupling_damping_Nmsprad) || scene.coupling_damping_Nmsprad < 0.0 ||
      scene.model_substeps < 1 || scene.model_substeps > 64 || !(scene.extras.friction_scale >= 0.0) ||
      !positive(scene.extras.coulomb_velocity_radps) || !scene.extras.armature.allFinite() ||
      !(scene.extras.stop_stiffness_Nmprad >= 0.0) || !std::isfinite(scene.extras.stop_stiffness_Nmprad) ||
      !(scene.extras.stop_damping_Nmsprad >= 0.0) || !std::isfinite(scene.extras.stop_damping_Nmsprad)) {
    return Status::kInvalidArgument;
  }
  ArmModel arms[kArms] = {scene.model.arm[0], scene.model.arm[1]};
  for (std::size_t a = 0; a < kArms; ++a) {
    if (!arms[a].finalized) return Status::kWrongState;
    const Status s = set_payload(arms[a], RigidBodyInertia{});
    if (!ok(s)) return s;
  }
  const RigidBodyInertia plate = plate_inertia(scene.plate);
  if (!ok(validate_inertia(plate)) || !(plate.mass > 0.0)) return Status::kInvalidArgument;
  scene_ = scene;
  for (std::size_t a = 0; a < kArms; ++a) {
    arm_[a] = arms[a];
    grasp_in_plate_[a] = inverse(scene.model.object_in_tcp[a]);
  }
  plate_ = plate;
  configured_ = true;
  return reset(Vec14::Zero());
}

Status ModelPlant::reset(const Vec14& q) noexcept {
  if (!configured_) return Status::kNotReady;
  if (!q.allFinite()) return Status::kNonFinite;
  q_ = q;
  qd_.setZero();
  // The plate where arm 1 holds it.
  const Status s = forward_kinematics(arm_[0], data_[0], q.head<config::kJointsPerArm>());
  if (!ok(s)) return s;
  const Pose plate_b = plate_from_tcp1(scene_, data_[0].tcp_b);
  R_plate_ = plate_b.R;
  p_com_ = plate_b.p + plate_b.R * plate_.com;
  v_com_.setZero();
  omega_.setZero();
  force_ = PlateForce{};
  state_ = PlantState{};
  last_friction_.setZero();
  last_external_.setZero();
  last_qdd_.setZero();
  Vec3 a_com, omega_dot;
  Vec14 qdd;
  const Status e = evaluate(Vec14::Zero(), qdd, a_com, omega_dot);  // fills tcp_, external torques
  publish();
  return e;
}

Status ModelPlant::set_plate_force(const PlateForce& force) noexcept {
  if (!force.force_b.allFinite() || !force.point_plate.allFinite()) return Status::kNonFinite;
  force_ = force;
  return Status::kOk;
}

Status ModelPlant::evaluate(const Vec14& tau_motor, Vec14& qdd, Vec3& a_com, Vec3& omega_dot) noexcept {
  const JointExtras& x = scene_.extras;
  const Vec3 gravity = scene_.model.arm[0].gravity_b;
  const Pose plate_b{R_plate_, p_com_ - R_plate_ * plate_.com};
  Vec3 plate_force = plate_.mass * gravity + force_.force_b;
  // Moments about the plate's centre of mass.
  Vec3 plate_torque = (R_plate_ * (force_.point_plate - plate_.com)).cross(force_.force_b);

  for (std::size_t a = 0; a < kArms; ++a) {
    const Eigen::Index o = Eigen::Index(a * kJointsPerArm);
    const Vec7 q = q_.segment<config::kJointsPerArm>(o);
    const Vec7 qd = qd_.segment<config::kJointsPerArm>(o);
    ArmKinDyn kd;
    const Status s = compute_arm_tick(arm_[a], data_[a], q, qd, kd);
    if (!ok(s)) return s;
    tcp_[a] = kd.tcp;
    // 6-D spring-damper between the TCP and its grasp on the plate (tau_b, at the grasp point).
    const Pose target = compose(plate_b, grasp_in_plate_[a]);
    const Vec6 twist_tcp = kd.J * qd;
    const Vec3 r_target = target.p - p_com_;
    const Vec3 v_target = v_com_ + omega_.cross(r_target);
    const Vec3 e_p = target.p - kd.tcp.p;
    const Vec3 e_r = rotation_vector(to_quaternion(target.R * kd.tcp.R.transpose()));
    const Vec3 f = scene_.coupling_stiffness_Npm * e_p + scene_.coupling_damping_Nspm * (v_target - twist_tcp.head<3>());
    const Vec3 m = scene_.coupling_stiffness_Nmprad * e_r +
                   scene_.coupling_damping_Nmsprad * (omega_ - twist_tcp.tail<3>());
    Vec6 wrench;
    wrench << f, m;
    const Vec7 tau_ext = kd.J.transpose() * wrench;
    plate_force -= f;
    plate_torque += -m + r_target.cross(-f);

    Vec7 tau_fric = Vec7::Zero();
    for (Eigen::Index j = 0; j < Eigen::Index(config::kJointsPerArm); ++j) {
      const lwr4::JointFriction fr = lwr4::friction(std::size_t(j));
      if (x.viscous) tau_fric(j) -= x.friction_scale * fr.viscous_Nms * qd(j);
      if (x.coulomb) tau_fric(j) -= x.friction_scale * fr.coulomb_Nm * std::tanh(qd(j) / x.coulomb_velocity_radps);
    }
    Vec7 tau_stop = Vec7::Zero();  // the joint stops (JointExtras::joint_stops)
    if (x.joint_stops) {
      for (Eigen::Index j = 0; j < Eigen::Index(config::kJointsPerArm); ++j) {
        const JointLimits& l = scene_.model.arm[a].limits[std::size_t(j)];
        const double above = q(j) - l.q_max, below = l.q_min - q(j);
        if (above > 0.0) tau_stop(j) = std::fmin(0.0, -x.stop_stiffness_Nmprad * above - x.stop_damping_Nmsprad * qd(j));
        if (below > 0.0) tau_stop(j) = std::fmax(0.0, x.stop_stiffness_Nmprad * below - x.stop_damping_Nmsprad * qd(j));
      }
    }
    Mat7 H = kd.H;
    if (x.use_armature) H.diagonal() += x.armature;
    const Vec7 rhs = tau_motor.segment<config::kJointsPerArm>(o) + tau_fric + tau_ext + tau_stop - kd.h;
    const Eigen::LLT<Mat7> llt(H);
    if (llt.info() != Eigen::Success) return Status::kSingular;
    qdd.segment<config::kJointsPerArm>(o) = llt.solve(rhs);
    last_friction_.segment<config::kJointsPerArm>(o) = tau_fric;
    last_external_.segment<config::kJointsPerArm>(o) = tau_ext;
  }
  a_com = plate_force / plate_.mass;
  const Mat3 I_b = R_plate_ * plate_.inertia_com * R_plate_.transpose();
  omega_dot = I_b.ldlt().solve(plate_torque - omega_.cross(I_b * omega_));
  return Status::kOk;
}

Status ModelPlant::accelerations(const Vec14& tau_motor, Vec14& qdd) noexcept {
  if (!configured_) return Status::kNotReady;
  if (!tau_motor.allFinite()) return Status::kNonFinite;
  Vec3 a_com, omega_dot;
  return evaluate(tau_motor, qdd, a_com, omega_dot);
}

Status ModelPlant::substep(const Vec14& tau_motor, double dt) noexcept {
  Vec14 qdd;
  Vec3 a_com, omega_dot;
  const Status s = evaluate(tau_motor, qdd, a_com, omega_dot);
  if (!ok(s)) return s;
  // Semi-implicit (symplectic) Euler.
  qd_ += dt * qdd;
  q_ += dt * qd_;
  v_com_ += dt * a_com;
  p_com_ += dt * v_com_;
  omega_ += dt * omega_dot;
  Quat q_plate = quat_from_rotation_vector(dt * omega_) * to_quaternion(R_plate_);
  q_plate.normalize();
  R_plate_ = to_rotation_matrix(q_plate);
  last_qdd_ = qdd;
  return Status::kOk;
}

Status ModelPlant::step(const Vec14& tau_motor) noexcept {
  if (!configured_) return Status::kNotReady;
  if (!tau_motor.allFinite()) return Status::kNonFinite;
  const double dt = config::kControlPeriod_s / double(scene_.model_substeps);
  for (int i = 0; i < scene_.model_substeps; ++i) {
    const Status s = substep(tau_motor, dt);
    if (!ok(s)) return s;
  }
  if (!q_.allFinite() || !qd_.allFinite() || !p_com_.allFinite() || !R_plate_.allFinite()) return Status::kNonFinite;
  ++state_.steps;
  state_.time_s = double(state_.steps) * config::kControlPeriod_s;
  state_.tau_motor = tau_motor;
  publish();
  return Status::kOk;
}

void ModelPlant::publish() noexcept {
  state_.q = q_;
  state_.qd = qd_;
  state_.qdd = last_qdd_;
  state_.tau_friction = last_friction_;
  state_.tau_external = last_external_;
  state_.plate_b.R = R_plate_;
  state_.plate_b.p = p_com_ - R_plate_ * plate_.com;
  state_.plate_omega_b = omega_;
  state_.plate_v_b = v_com_ + omega_.cross(state_.plate_b.p - p_com_);
  for (std::size_t a = 0; a < kArms; ++a) {
    const Eigen::Index o = Eigen::Index(a * kJointsPerArm);
    if (ok(forward_kinematics(arm_[a], data_[a], q_.segment<config::kJointsPerArm>(o)))) tcp_[a] = data_[a].tcp_b;
    // The flange: TCP * inverse(flange_to_tcp).
    state_.flange_b[a] = compose(tcp_[a], inverse(scene_.model.arm[a].flange_to_tcp));
  }
}

}  // namespace coop::hal::sim
