// KUKA LWR-4 parameters, the single source of truth (docs/model.md, ../shared/reference/lwr4-model.md).
#include "coop/model/lwr4.hpp"

namespace coop::lwr4 {
namespace {

constexpr Scalar kPi = Scalar(3.14159265358979323846);
constexpr Scalar kDeg = kPi / Scalar(180);

// Standard DH (theta_i, d_i, a_i, alpha_i). Source: Robotics Toolbox for MATLAB `mdl_lwr` / `mdl_lwrs`
// (P. Corke), same geometry as the ROS description CentroEPiaggio/kuka-lwr (joint origins along z).
// d_1 = 0.3105 puts link frame 0 on the mounting surface; d_7 = 0 keeps frame 7 at the wrist centre (as the
// dynamic parameters below are given there) and the 0.078 m wrist-centre-to-flange offset is the fixed
// link7_to_flange transform.
struct DhRow {
  Scalar d, alpha;
};
constexpr DhRow kDh[config::kJointsPerArm] = {
    {kShoulderHeight_m, +kPi / 2}, {0, -kPi / 2}, {kUpperArm_m, -kPi / 2}, {0, +kPi / 2},
    {kForearm_m, +kPi / 2},        {0, -kPi / 2}, {0, 0},
};

// Dynamic parameters. Source: Robotics Toolbox `mdl_lwr`, citing Gaz, Flacco, De Luca, "Identifying the
// dynamic model used by the KUKA LWR: a reverse engineering approach", ICRA 2014. Mass [kg], centre of mass
// r_i [m] in link frame i, principal inertia about the centre of mass in link-frame axes [kg m^2].
// Plausible values, not KUKA's controller model (total 17.5 kg vs. about 16 kg for the real arm).
struct LinkRow {
  Scalar m, rx, ry, rz, ixx, iyy, izz;
};
constexpr LinkRow kLinks[config::kJointsPerArm] = {
    {4.0, 0, -0.03, 0.12, 0.0038166, 0.0038166, 0.0036},
    {4.0, 0.0003, 0.059, 0.042, 0.05, 0.018, 0.044},
    {3.0, 0, 0.03, 0.13, 0.08, 0.075, 0.01},
    {2.7, 0, 0.007, 0.034, 0.03, 0.01, 0.029},
    {1.7, 0.0001, 0.021, 0.076, 0.02, 0.018, 0.005},
    {1.8, 0, 0.0006, 0.0004, 0.005, 0.0036, 0.0047},
    {0.3, 0, 0, 0.02, 0.001, 0.001, 0.001},
};

// Joint limits. Source: ROS description CentroEPiaggio/kuka-lwr (URDF values; KUKA's sheet not consulted).
// Position [deg], velocity [deg/s], torque [Nm].
struct LimitRow {
  Scalar q_deg, qd_deg_s, tau_Nm;
};
constexpr LimitRow kLimits[config::kJointsPerArm] = {
    {170, 110, 176}, {120, 110, 176}, {170, 128, 100}, {120, 128, 100},
    {170, 204, 100}, {120, 184, 38},  {170, 184, 38},
};

// Joint friction. Source: Jubien, Gautier, Janot, "Dynamic identification of the Kuka LWR robot using motor
// torques and joint torque sensors data", IFAC 2014 (via ISIR-SYROCO/kukaKDL). Coulomb [Nm], viscous [Nm s/rad].
constexpr JointFriction kFriction[config::kJointsPerArm] = {
    {11.9, 14.4}, {11.5, 15.3}, {8.98, 6.55}, {8.35, 11.0}, {8.31, 4.29}, {4.72, 2.26}, {6.04, 1.6},
};

}  // namespace

JointFriction friction(std::size_t joint) noexcept { return joint < config::kJointsPerArm ? kFriction[joint] : JointFriction{}; }

JointLimits joint_limits(std::size_t joint) noexcept {
  if (joint >= config::kJointsPerArm) return JointLimits{};
  const LimitRow& l = kLimits[joint];
  return JointLimits{-l.q_deg * kDeg, l.q_deg * kDeg, l.qd_deg_s * kDeg, l.tau_Nm};
}

Vec14 bimanual_torque_limits() noexcept {
  Vec14 tau_max;
  for (Eigen::Index i = 0; i < Eigen::Index(config::kJoints); ++i) tau_max(i) = kLimits[std::size_t(i) % config::kJointsPerArm].tau_Nm;
  return tau_max;
}

Vec7 position_limits() noexcept {
  Vec7 q_max;
  for (Eigen::Index i = 0; i < Eigen::Index(config::kJointsPerArm); ++i) q_max(i) = joint_limits(std::size_t(i)).q_max;
  return q_max;
}

Vec7 velocity_limits() noexcept {
  Vec7 qd_max;
  for (Eigen::Index i = 0; i < Eigen::Index(config::kJointsPerArm); ++i) qd_max(i) = joint_limits(std::size_t(i)).qd_max;
  return qd_max;
}

ArmModel make_arm_model() noexcept {
  ArmModel model;
  for (std::size_t i = 0; i < config::kJointsPerArm; ++i) {
    model.dh[i] = DhJoint{kDh[i].d, 0, kDh[i].alpha, 0};
    const LinkRow& l = kLinks[i];
    model.link[i].mass = l.m;
    model.link[i].com = Vec3(l.rx, l.ry, l.rz);
    model.link[i].inertia_com = Vec3(l.ixx, l.iyy, l.izz).asDiagonal();
    model.limits[i] = joint_limits(i);
    model.friction[i] = friction(i);
  }
  model.link7_to_flange.p = Vec3(0, 0, kFlange_m);
  (void)finalize_arm_model(model);  // the table above is valid (tests/model checks finalized)
  return model;
}

}  // namespace coop::lwr4
