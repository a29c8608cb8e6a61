// Bimanual cooperative task space of the paper's section III: absolute and relative coordinates
// (11)-(17), their Jacobians (19)-(22), the extended coordinates X_e and Jacobian J_e (12 x 14) and the
// bias acceleration J_e' theta' of the extended task, computed analytically from both arms' own bias
// accelerations J_i' theta_i' (docs/control.md derives every term).
//
// Frames and row order (docs/control.md, "Task space"):
//  - tau_b: the common base frame; arm i's TCP pose is (R_i, p_i) = (R_i^b, p_i^b).
//  - absolute: p_a (11) and q_a (15) in tau_b, omega_a the angular velocity of R_a in tau_b.
//  - relative: p_r = R_1^T (p_2 - p_1) (13)/(16), q_r = conj(q_1) * q_2 (14)/(17) (put on w >= 0),
//    both in the TCP frame of arm 1; omega_r = R_1^T (omega_2 - omega_1) (21), also in frame 1, so
//    R_r' = S(omega_r) R_r.
//  - X_e' = [p_a'; omega_a; p_r'; omega_r] = J_e theta' with theta = [theta_1; theta_2] (18).
//
// Absolute orientation and (19): the paper's J_a = [J_1/2, J_2/2] gives omega_a = (omega_1 + omega_2)/2,
// which is the angular velocity of q_a (15) only when the relative rotation is the identity or turns
// about its own axis. This module uses the exact Jacobian of (15):
//    omega_a = 1/2 (I + S(u)) omega_1 + 1/2 (I - S(u)) omega_2,   u = R_1 vec(q_r) / (1 + w_r),
// u = tan(theta_21 / 4) k_21 in tau_b (modified Rodrigues parameters of q_r). u = 0 is exactly (19).
//
// Facing grasps (beyond the paper): (15) takes half of the relative rotation, which is undefined at
// theta_21 = pi -- exactly the case of two TCPs facing each other across an object (the default bimanual
// layout: z_tcp1 = -y_b, z_tcp2 = +y_b). Every function takes a constant nominal relative rotation c
// (q_r_nominal, default identity = the paper): the absolute orientation is then taken between R_1 and the
// re-aligned R_2 C^T, q_a = q_1 * sqrt(q_r * conj(c)), well defined while the relative rotation stays
// within 180 degrees of c. The relative coordinates (13)-(14) are unchanged, and so is omega_a (the offset
// is constant); u uses q_r * conj(c). Set c = q_r at the grasp (e.g. at the model's q_home).
//
// Everything here is fixed-size, allocation-free and runs in bounded time.
#pragma once

#include "coop/math/types.hpp"
#include "coop/model/arm_state.hpp"
#include "coop/status.hpp"

namespace coop {

/// Rows of the extended task vector X_e' (and of J_e, J_e' theta'): offsets of the 3-blocks.
namespace task_rows {
inline constexpr int kAbsPos = 0;  ///< p_a' in tau_b
inline constexpr int kAbsRot = 3;  ///< omega_a in tau_b
inline constexpr int kRelPos = 6;  ///< p_r' in frame 1
inline constexpr int kRelRot = 9;  ///< omega_r in frame 1
}  // namespace task_rows

/// Extended task coordinates X_e = [p_a, q_a, p_r, q_r] (11)-(17).
struct TaskCoordinates {
  Vec3 p_a = Vec3::Zero();     ///< (11) absolute position in tau_b [m]
  Quat q_a = Quat::Identity(); ///< (15) absolute orientation in tau_b
  Vec3 p_r = Vec3::Zero();     ///< (13)/(16) relative position, in frame 1 [m]
  Quat q_r = Quat::Identity(); ///< (14)/(17) relative orientation q_1^-1 q_2, w >= 0
  Quat q_r_aligned = Quat::Identity();  ///< q_r * conj(q_r_nominal), w >= 0: what (15) halves
  Vec3 u_b = Vec3::Zero();     ///< tan(theta/4) k of q_r_aligned, rotated to tau_b (see header)
};

/// Everything the control law needs from the task space in one tick.
struct TaskSpaceState {
  TaskCoordinates x;                  ///< X_e
  Mat12x14 J_e = Mat12x14::Zero();    ///< [J_a; J_r] (19), (22) (exact absolute rotation rows)
  Vec12 xdot_e = Vec12::Zero();       ///< J_e theta' = [p_a'; omega_a; p_r'; omega_r]
  Vec12 Jdot_qdot_e = Vec12::Zero();  ///< J_e' theta' (bias acceleration of X_e')
};

/// (11)-(17): absolute and relative coordinates from both TCP poses in tau_b. The rotation matrices
/// are converted with Shepperd's method; q_r is put on the w >= 0 hemisphere (theta_21 in [0, pi]),
/// q_a = q_1 * sqrt(q_r * conj(q_r_nominal)). Non-orthonormal input is not checked here (the model produces rotations).
/// Note: q_a (15) is discontinuous where the aligned relative rotation crosses pi (the half rotation
/// flips): pass the grasp's relative rotation as q_r_nominal (header, docs/control.md).
[[nodiscard]] Status compute_task_coordinates(const Pose& tcp_1, const Pose& tcp_2, TaskCoordinates& out,
                                              const Quat& q_r_nominal = Quat::Identity()) noexcept;

/// The absolute Jacobian J_a (6 x 14, exact form of (19), see header) and the relative Jacobian J_r (22)
/// written into J_e = [J_a; J_r] from both arms' geometric Jacobians (rows linear, angular; tau_b).
void compute_extended_jacobian(const ArmKinDyn& arm_1, const ArmKinDyn& arm_2, const TaskCoordinates& x,
                               Mat12x14& J_e) noexcept;

/// The full task space of one tick: X_e, J_e, X_e' = J_e theta' and J_e' theta' (analytic, from
/// arm_i.Jdot_qdot and the arms' TCP twists). theta' = [theta_1'; theta_2'].
/// Returns kNonFinite (and leaves out untouched) when an input is not finite, kBadQuaternion when
/// q_r_nominal is far from unit norm (< 0.5; otherwise it is normalised), kOk otherwise.
[[nodiscard]] Status compute_task_space(const ArmKinDyn& arm_1, const ArmKinDyn& arm_2, const Vec14& qdot,
                                        TaskSpaceState& out, const Quat& q_r_nominal = Quat::Identity()) noexcept;

}  // namespace coop
