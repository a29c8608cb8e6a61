// The MuJoCo plant (docs/simulation.md, "The MuJoCo plant").
#include "coop/hal/sim/mujoco_plant.hpp"

#include <mujoco/mujoco.h>

#include <cstring>

#include "coop/math/quaternion.hpp"
#include "coop/model/lwr4.hpp"

namespace coop::hal::sim {
namespace {

Pose site_pose(const mjModel*, const mjData* d, int site) {
  Pose X;
  for (int r = 0; r < 3; ++r) {
    X.p(r) = d->site_xpos[3 * site + r];
    for (int c = 0; c < 3; ++c) X.R(r, c) = d->site_xmat[9 * site + 3 * r + c];
  }
  return X;
}

}  // namespace

MujocoPlant::MujocoPlant() = default;

MujocoPlant::~MujocoPlant() {
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
}

Status MujocoPlant::create(const SceneParams& scene, const MujocoSceneOptions& options) {
  if (scene.mujoco_substeps < 1 || scene.mujoco_substeps > 100) return Status::kInvalidArgument;
  if (!(scene.weld_timeconst_s > 0.0)) return Status::kInvalidArgument;
  scene_ = scene;
  options_ = options;
  mjcf_ = make_scene_mjcf(scene, options);

  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* kName = "coop_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), kName, int(mjcf_.size())) != 0) {
    error_ = "cannot create the in-memory MJCF file";
    return Status::kCapacityExceeded;
  }
  const int index = mj_findFileVFS(vfs.get(), kName);
  std::memcpy(vfs->filedata[index], mjcf_.data(), mjcf_.size());
  char message[1000] = {0};
  mjModel* m = mj_loadXML(kName, vfs.get(), message, sizeof message);
  mj_deleteVFS(vfs.get());
  if (m == nullptr) {
    error_ = std::string("MuJoCo could not compile the scene: ") + message;
    return Status::kInvalidArgument;
  }
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
  m_ = m;
  d_ = mj_makeData(m_);
  for (std::size_t a = 0; a < kArms; ++a) {
    const std::string pre = "arm" + std::to_string(a + 1) + "_";
    for (std::size_t i = 0; i < kJointsPerArm; ++i) {
      const int j = mj_name2id(m_, mjOBJ_JOINT, (pre + "j" + std::to_string(i + 1)).c_str());
      if (j < 0) {
        error_ = "joint " + pre + "j" + std::to_string(i + 1) + " missing in the generated scene";
        return Status::kInvalidArgument;
      }
      const int dof = m_->jnt_dofadr[j];
      qpos_adr_[a * kJointsPerArm + i] = m_->jnt_qposadr[j];
      dof_adr_[a * kJointsPerArm + i] = dof;
      // The plant's joint extras (docs/simulation.md): scaled LWR-4 friction and armature.
      const JointExtras& e = scene.extras;
      const lwr4::JointFriction fr = lwr4::friction(i);
      m_->dof_damping[dof] = (options.with_extras && e.viscous) ? e.friction_scale * fr.viscous_Nms : 0.0;
      m_->dof_frictionloss[dof] = (options.with_extras && e.coulomb) ? e.friction_scale * fr.coulomb_Nm : 0.0;
      m_->dof_armature[dof] =
          (options.with_extras && e.use_armature) ? e.armature(Eigen::Index(i)) : 0.0;
    }
    tcp_site_[a] = mj_name2id(m_, mjOBJ_SITE, (pre + "tcp").c_str());
    if (tcp_site_[a] < 0) {
      error_ = "site " + pre + "tcp missing in the generated scene";
      return Status::kInvalidArgument;
    }
  }
  // dof_armature changes the inertia: recompute the derived constants (mj_setConst, as the compiler does).
  mj_setConst(m_, d_);
  plate_body_ = -1;
  if (options.with_plate) {
    plate_body_ = mj_name2id(m_, mjOBJ_BODY, "plate");
    const int free = mj_name2id(m_, mjOBJ_JOINT, "plate_free");
    plate_qpos_ = m_->jnt_qposadr[free];
    plate_dof_ = m_->jnt_dofadr[free];
  }
  error_.clear();
  return reset(Vec14::Zero());
}

Pose MujocoPlant::tcp_b(std::size_t arm) const noexcept { return site_pose(m_, d_, tcp_site_[arm]); }

Status MujocoPlant::reset(const Vec14& q) noexcept {
  if (m_ == nullptr) return Status::kNotReady;
  if (!q.allFinite()) return Status::kNonFinite;
  mj_resetData(m_, d_);
  for (std::size_t j = 0; j < kJoints; ++j) d_->qpos[qpos_adr_[j]] = q(Eigen::Index(j));
  if (plate_body_ >= 0) {
    mj_kinematics(m_, d_);
    const Pose plate = plate_from_tcp1(scene_, site_pose(m_, d_, tcp_site_[0]));
    const Quat qp = to_quaternion(plate.R);
    for (int r = 0; r < 3; ++r) d_->qpos[plate_qpos_ + r] = plate.p(r);
    d_->qpos[plate_qpos_ + 3] = qp.w();
    d_->qpos[plate_qpos_ + 4] = qp.x();
    d_->qpos[plate_qpos_ + 5] = qp.y();
    d_->qpos[plate_qpos_ + 6] = qp.z();
  }
  force_ = PlateForce{};
  state_ = PlantState{};
  bad_qacc_warnings_ = 0;
  apply_inputs(Vec14::Zero());
  mj_forward(m_, d_);
  publish();
  return Status::kOk;
}

Status MujocoPlant::set_plate_force(const PlateForce& force) noexcept {
  if (!force.force_b.allFinite() || !force.point_plate.allFinite()) return Status::kNonFinite;
  force_ = force;
  return Status::kOk;
}

void MujocoPlant::apply_inputs(const Vec14& tau_motor) noexcept {
  for (std::size_t j = 0; j < kJoints; ++j) d_->qfrc_applied[dof_adr_[j]] = tau_motor(Eigen::Index(j));
  if (plate_body_ >= 0) {
    // xfrc_applied acts at the body's centre of mass (xipos), world frame.
    Mat3 R;
    Vec3 p, com;
    for (int r = 0; r < 3; ++r) {
      p(r) = d_->xpos[3 * plate_body_ + r];
      com(r) = d_->xipos[3 * plate_body_ + r];
      for (int c = 0; c < 3; ++c) R(r, c) = d_->xmat[9 * plate_body_ + 3 * r + c];
    }
    const Vec3 point = p + R * force_.point_plate;
    const Vec3 torque = (point - com).cross(force_.force_b);
    for (int r = 0; r < 3; ++r) {
      d_->xfrc_applied[6 * plate_body_ + r] = force_.force_b(r);
      d_->xfrc_applied[6 * plate_body_ + 3 + r] = torque(r);
    }
  }
}

Status MujocoPlant::accelerations(const Vec14& tau_motor, Vec14& qdd) noexcept {
  if (m_ == nullptr) return Status::kNotReady;
  if (!tau_motor.allFinite()) return Status::kNonFinite;
  apply_inputs(tau_motor);
  mj_forward(m_, d_);
  for (std::size_t j = 0; j < kJoints; ++j) qdd(Eigen::Index(j)) = d_->qacc[dof_adr_[j]];
  return Status::kOk;
}

Status MujocoPlant::step(const Vec14& tau_motor) noexcept {
  if (m_ == nullptr) return Status::kNotReady;
  if (!tau_motor.allFinite()) return Status::kNonFinite;
  for (int i = 0; i < scene_.mujoco_substeps; ++i) {
    mj_step1(m_, d_);          // kinematics of the current state
    apply_inputs(tau_motor);   // the point of the person's force follows the plate
    mj_step2(m_, d_);          // forces, constraints, Euler integration
  }
  mj_kinematics(m_, d_);       // poses of the new state for publish()
  ++state_.steps;
  state_.time_s = double(state_.steps) * config::kControlPeriod_s;
  state_.tau_motor = tau_motor;
  publish();
  if (d_->warning[mjWARN_BADQACC].number != bad_qacc_warnings_) {
    bad_qacc_warnings_ = d_->warning[mjWARN_BADQACC].number;
    return Status::kNonFinite;  // MuJoCo found NaN/Inf accelerations and reset the data
  }
  if (!state_.q.allFinite() || !state_.qd.allFinite()) return Status::kNonFinite;
  return Status::kOk;
}

void MujocoPlant::publish() noexcept {
  for (std::size_t j = 0; j < kJoints; ++j) {
    const Eigen::Index k = Eigen::Index(j);
    const int dof = dof_adr_[j];
    state_.q(k) = d_->qpos[qpos_adr_[j]];
    state_.qd(k) = d_->qvel[dof];
    state_.qdd(k) = d_->qacc[dof];
    state_.tau_friction(k) = -m_->dof_damping[dof] * d_->qvel[dof];
    state_.tau_external(k) = 0.0;
  }
  // Split the constraint forces: joint friction loss belongs to the arm, everything else (welds,
  // contacts, joint limits excluded) is external.
  for (int row = 0; row < d_->nefc; ++row) {
    const int type = d_->efc_type[row];
    if (type == mjCNSTR_FRICTION_DOF) {
      const int dof = d_->efc_id[row];
      for (std::size_t j = 0; j < kJoints; ++j) {
        if (dof_adr_[j] == dof) state_.tau_friction(Eigen::Index(j)) += d_->efc_force[row];
      }
    } else if (type == mjCNSTR_EQUALITY || type >= mjCNSTR_CONTACT_FRICTIONLESS) {
      const mjtNum* J = d_->efc_J + std::size_t(row) * std::size_t(m_->nv);
      for (std::size_t j = 0; j < kJoints; ++j) {
        state_.tau_external(Eigen::Index(j)) += J[dof_adr_[j]] * d_->efc_force[row];
      }
    }
  }
  for (std::size_t a = 0; a < kArms; ++a) {
    state_.flange_b[a] = compose(site_pose(m_, d_, tcp_site_[a]), inverse(scene_.model.arm[a].flange_to_tcp));
  }
  if (plate_body_ >= 0) {
    for (int r = 0; r < 3; ++r) {
      state_.plate_b.p(r) = d_->xpos[3 * plate_body_ + r];
      for (int c = 0; c < 3; ++c) state_.plate_b.R(r, c) = d_->xmat[9 * plate_body_ + 3 * r + c];
    }
    // Free joint: linear velocity of the body origin in world axes, angular velocity in body axes.
    const Vec3 v(d_->qvel[plate_dof_], d_->qvel[plate_dof_ + 1], d_->qvel[plate_dof_ + 2]);
    const Vec3 w_local(d_->qvel[plate_dof_ + 3], d_->qvel[plate_dof_ + 4], d_->qvel[plate_dof_ + 5]);
    state_.plate_v_b = v;
    state_.plate_omega_b = state_.plate_b.R * w_local;
  } else {
    // No plate: report where it would be (held by arm 1).
    state_.plate_b = plate_from_tcp1(scene_, site_pose(m_, d_, tcp_site_[0]));
    state_.plate_v_b.setZero();
    state_.plate_omega_b.setZero();
  }
}

}  // namespace coop::hal::sim
