// The constant model of one 7-joint arm (Pinocchio-style Model; the workspace is ArmData).
//
// Frames (docs/model.md):
//  - tau_b: the common base frame of the bimanual system (paper section III). Every output is in tau_b.
//  - link frame 0: the arm's mounting frame, placed in tau_b by base_b (x_b = R x_0 + p).
//  - link frame i (i = 1..7): standard Denavit-Hartenberg frame after joint i,
//      T_{i-1,i} = Rz(q_i + theta_offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i);
//    joint i turns about z_{i-1} through the origin of frame i-1.
//  - flange: link7_to_flange in frame 7; TCP: flange_to_tcp in the flange frame.
// Link inertias are about the link's centre of mass, in link-frame axes. The payload (the arm's share of
// the carried object) is a rigid body given in the TCP frame; it is merged into link 7 by set_payload().
#pragma once

#include <array>

#include "coop/config.hpp"
#include "coop/math/types.hpp"
#include "coop/status.hpp"

namespace coop {

/// Rigid-body inertia: mass [kg], centre of mass com [m] in the body frame, inertia about the
/// centre of mass in body-frame axes [kg m^2].
struct RigidBodyInertia {
  Scalar mass = 0;
  Vec3 com = Vec3::Zero();
  Mat3 inertia_com = Mat3::Zero();
};

/// One standard DH row; the joint angle is q_i + theta_offset.
struct DhJoint {
  Scalar d = 0;             ///< [m] along z_{i-1}
  Scalar a = 0;             ///< [m] along x_i
  Scalar alpha = 0;         ///< [rad] about x_i
  Scalar theta_offset = 0;  ///< [rad] added to q_i
};

struct JointLimits {
  Scalar q_min = 0;        ///< [rad]
  Scalar q_max = 0;        ///< [rad]
  Scalar qd_max = 0;       ///< [rad/s], symmetric
  Scalar tau_max = 0;      ///< [Nm], symmetric
};

/// Coulomb and viscous friction of one joint as the bare joint has it (identified, no torque loop around it).
struct JointFriction {
  Scalar coulomb_Nm = 0;   ///< F_c [Nm]
  Scalar viscous_Nms = 0;  ///< F_v [Nm s/rad]
};

struct ArmModel {
  static constexpr std::size_t kJoints = config::kJointsPerArm;

  std::array<DhJoint, kJoints> dh{};
  std::array<RigidBodyInertia, kJoints> link{};  ///< nominal link i+1 in link frame i+1 (payload excluded)
  std::array<JointLimits, kJoints> limits{};
  /// Not in the dynamics (compute_arm_tick): the law's model-based friction compensation takes it from here
  /// (ControlParams::friction_compensation) and a simulated plant adds it (scaled) to the arm.
  std::array<JointFriction, kJoints> friction{};
  Pose base_b;           ///< link frame 0 in tau_b
  Pose link7_to_flange;  ///< flange in link frame 7
  Pose flange_to_tcp;    ///< TCP in the flange frame
  Vec3 gravity_b = Vec3(0, 0, Scalar(-9.81));  ///< gravitational acceleration in tau_b [m/s^2]
  RigidBodyInertia payload;  ///< this arm's share of the carried object, in the TCP frame

  // ---- derived by finalize_arm_model() / set_payload(); do not edit by hand ----
  std::array<Scalar, kJoints> cos_alpha{};
  std::array<Scalar, kJoints> sin_alpha{};
  Pose link7_to_tcp;                                   ///< flange * flange_to_tcp
  std::array<RigidBodyInertia, kJoints> link_total{};  ///< as link, with the payload merged into link 7
  bool finalized = false;
};

/// Checks the parameters (finite, masses >= 0, inertias symmetric PSD with the triangle inequality,
/// rotations orthonormal, q_min < q_max, limits > 0, friction >= 0) and computes the derived members.
/// kInvalidArgument / kNonFinite on bad parameters; the model is then left unfinalized.
[[nodiscard]] Status finalize_arm_model(ArmModel& model) noexcept;

/// Sets the payload (rigid body in the TCP frame; mass 0 removes it) and merges it into link 7.
/// Bad input (negative mass, non-PSD inertia, NaN) returns an error and keeps the previous payload.
[[nodiscard]] Status set_payload(ArmModel& model, const RigidBodyInertia& payload_tcp) noexcept;

/// Validity of a single rigid-body inertia (finite, m >= 0, symmetric, PSD, triangle inequality).
[[nodiscard]] Status validate_inertia(const RigidBodyInertia& body) noexcept;

/// Sum of two rigid bodies, both expressed in the same frame (parallel-axis theorem).
[[nodiscard]] RigidBodyInertia combine_inertia(const RigidBodyInertia& a, const RigidBodyInertia& b) noexcept;

/// A body given in frame c, re-expressed in frame p where X_pc = {R, p} places c in p.
[[nodiscard]] RigidBodyInertia transform_inertia(const Pose& X_pc, const RigidBodyInertia& body_c) noexcept;

/// A body scaled by share (mass and inertia times share, same centre of mass).
[[nodiscard]] RigidBodyInertia scale_inertia(const RigidBodyInertia& body, Scalar share) noexcept;

/// Inertia about the centre of mass of a homogeneous box with edge lengths (x, y, z) [m].
[[nodiscard]] Mat3 box_inertia(Scalar mass, const Vec3& size) noexcept;

/// Pose composition X_ac = X_ab X_bc.
[[nodiscard]] inline Pose compose(const Pose& X_ab, const Pose& X_bc) noexcept {
  Pose out;
  out.R = X_ab.R * X_bc.R;
  out.p = X_ab.p + X_ab.R * X_bc.p;
  return out;
}

/// Inverse pose.
[[nodiscard]] inline Pose inverse(const Pose& X) noexcept {
  Pose out;
  out.R = X.R.transpose();
  out.p = -(out.R * X.p);
  return out;
}

}  // namespace coop
