// Bimanual task space (11)-(22) and the analytic bias acceleration J_e' theta' (docs/control.md).
#include "coop/task_space/bimanual_task_space.hpp"

#include <cmath>

#include "coop/math/linalg.hpp"
#include "coop/math/quaternion.hpp"

namespace coop {

namespace {

bool pose_finite(const Pose& pose) noexcept { return all_finite(pose.R) && all_finite(pose.p); }

/// MRP-like vector of q (w >= 0): vec(q) / (1 + w) = tan(angle/4) axis.
Vec3 modified_rodrigues(const Quat& q) noexcept {
  return Vec3(q.x(), q.y(), q.z()) / (Scalar(1) + q.w());
}

}  // namespace

Status compute_task_coordinates(const Pose& tcp_1, const Pose& tcp_2, TaskCoordinates& out,
                                const Quat& q_r_nominal) noexcept {
  if (!pose_finite(tcp_1) || !pose_finite(tcp_2) || !all_finite(q_r_nominal.coeffs())) return Status::kNonFinite;
  const Scalar n_nominal = q_r_nominal.norm();
  if (!(n_nominal > Scalar(0.5))) return Status::kBadQuaternion;
  const Quat q_1 = to_quaternion(tcp_1.R);
  const Quat q_2 = to_quaternion(tcp_2.R);
  // (17): q_r = conj(q_1) * q_2, on w >= 0 so that theta_21 = 2 acos(w_r) is in [0, pi].
  Quat q_r = q_1.conjugate() * q_2;
  if (q_r.w() < Scalar(0)) q_r.coeffs() = -q_r.coeffs();
  q_r.normalize();
  // what (15) halves: q_r itself (paper, nominal = identity) or q_r re-aligned to the grasp, w >= 0
  Quat q_al = q_r * Quat(q_r_nominal.coeffs() / n_nominal).conjugate();
  if (q_al.w() < Scalar(0)) q_al.coeffs() = -q_al.coeffs();
  q_al.normalize();
  // (15): q_a = q_1 * q_k21(theta_21 / 2). Half rotation of (w, v), w >= 0: normalise (1 + w, v).
  Quat half(Scalar(1) + q_al.w(), q_al.x(), q_al.y(), q_al.z());
  half.normalize();  // |.|^2 = 2 (1 + w) >= 2: never zero
  out.q_a = q_1 * half;
  out.q_r = q_r;
  out.q_r_aligned = q_al;
  out.p_a = Scalar(0.5) * (tcp_1.p + tcp_2.p);              // (11)
  out.p_r = tcp_1.R.transpose() * (tcp_2.p - tcp_1.p);      // (13) = (16)
  out.u_b = tcp_1.R * modified_rodrigues(q_al);
  return Status::kOk;
}

void compute_extended_jacobian(const ArmKinDyn& arm_1, const ArmKinDyn& arm_2, const TaskCoordinates& x,
                               Mat12x14& J_e) noexcept {
  using namespace task_rows;
  const Mat3& R_1 = arm_1.tcp.R;
  const auto J1p = arm_1.J.topRows<3>();
  const auto J1w = arm_1.J.bottomRows<3>();
  const auto J2p = arm_2.J.topRows<3>();
  const auto J2w = arm_2.J.bottomRows<3>();
  const Mat3 S_u = skew(x.u_b);
  const Mat3 I = Mat3::Identity();
  // (19), exact rotation rows (header): omega_a = 1/2 (I + S(u)) omega_1 + 1/2 (I - S(u)) omega_2.
  J_e.block<3, config::kJointsPerArm>(kAbsPos, 0).noalias() = Scalar(0.5) * J1p;
  J_e.block<3, config::kJointsPerArm>(kAbsPos, config::kJointsPerArm).noalias() = Scalar(0.5) * J2p;
  J_e.block<3, config::kJointsPerArm>(kAbsRot, 0).noalias() = Scalar(0.5) * (I + S_u) * J1w;
  J_e.block<3, config::kJointsPerArm>(kAbsRot, config::kJointsPerArm).noalias() = Scalar(0.5) * (I - S_u) * J2w;
  // (22): R_1^T [-J_1p + S(p_2 - p_1) J_1w, J_2p; -J_1w, J_2w]
  const Mat3 R_1T = R_1.transpose();
  const Mat3 S_d = skew(arm_2.tcp.p - arm_1.tcp.p);
  J_e.block<3, config::kJointsPerArm>(kRelPos, 0).noalias() = R_1T * (S_d * J1w - J1p);
  J_e.block<3, config::kJointsPerArm>(kRelPos, config::kJointsPerArm).noalias() = R_1T * J2p;
  J_e.block<3, config::kJointsPerArm>(kRelRot, 0).noalias() = -R_1T * J1w;
  J_e.block<3, config::kJointsPerArm>(kRelRot, config::kJointsPerArm).noalias() = R_1T * J2w;
}

Status compute_task_space(const ArmKinDyn& arm_1, const ArmKinDyn& arm_2, const Vec14& qdot,
                          TaskSpaceState& out, const Quat& q_r_nominal) noexcept {
  using namespace task_rows;
  if (!all_finite(qdot) || !all_finite(arm_1.J) || !all_finite(arm_2.J) || !all_finite(arm_1.Jdot_qdot) ||
      !all_finite(arm_2.Jdot_qdot)) {
    return Status::kNonFinite;
  }
  TaskCoordinates x;
  const Status s = compute_task_coordinates(arm_1.tcp, arm_2.tcp, x, q_r_nominal);
  if (s != Status::kOk) return s;
  out.x = x;
  compute_extended_jacobian(arm_1, arm_2, x, out.J_e);
  out.xdot_e.noalias() = out.J_e * qdot;

  // Arm TCP twists and bias accelerations a_i = J_i' theta_i' (tau_b).
  const Vec6 t_1 = arm_1.J * qdot.head<config::kJointsPerArm>();
  const Vec6 t_2 = arm_2.J * qdot.tail<config::kJointsPerArm>();
  const Vec3 v_1 = t_1.head<3>(), w_1 = t_1.tail<3>();
  const Vec3 v_2 = t_2.head<3>(), w_2 = t_2.tail<3>();
  const Vec3 a_1p = arm_1.Jdot_qdot.head<3>(), a_1w = arm_1.Jdot_qdot.tail<3>();
  const Vec3 a_2p = arm_2.Jdot_qdot.head<3>(), a_2w = arm_2.Jdot_qdot.tail<3>();
  const Mat3 R_1T = arm_1.tcp.R.transpose();
  const Vec3 d = arm_2.tcp.p - arm_1.tcp.p;
  const Vec3 d_dot = v_2 - v_1;

  // Absolute position: p_a'' = (p_1'' + p_2'') / 2.
  out.Jdot_qdot_e.segment<3>(kAbsPos) = Scalar(0.5) * (a_1p + a_2p);

  // Absolute rotation: omega_a = (w_1 + w_2)/2 - S(u)(w_2 - w_1)/2, so
  // omega_a' = (w_1' + w_2')/2 - S(u)(w_2' - w_1')/2 + S(w_2 - w_1) u'/2,
  // u = R_1 m(q_al), u' = w_1 x u + R_1 m', with q_al' = 1/2 (0, omega_r) * q_al (spatial, frame 1; the
  // constant nominal offset on the right does not change the angular velocity).
  const Vec3 omega_r = R_1T * (w_2 - w_1);
  const Quat& q_r = x.q_r_aligned;
  const Vec3 v_r(q_r.x(), q_r.y(), q_r.z());
  const Scalar w_r = q_r.w();
  const Scalar w_r_dot = Scalar(-0.5) * omega_r.dot(v_r);
  const Vec3 v_r_dot = Scalar(0.5) * (w_r * omega_r + omega_r.cross(v_r));
  const Scalar one_w = Scalar(1) + w_r;
  const Vec3 m_dot = v_r_dot / one_w - v_r * (w_r_dot / (one_w * one_w));
  const Vec3 u_dot = w_1.cross(x.u_b) + arm_1.tcp.R * m_dot;
  out.Jdot_qdot_e.segment<3>(kAbsRot) =
      Scalar(0.5) * (a_1w + a_2w) - Scalar(0.5) * x.u_b.cross(a_2w - a_1w) + Scalar(0.5) * (w_2 - w_1).cross(u_dot);

  // Relative position: p_r = R_1^T d, p_r'' = R_1^T (d'' - w_1' x d - 2 w_1 x d' + w_1 x (w_1 x d)).
  out.Jdot_qdot_e.segment<3>(kRelPos) =
      R_1T * ((a_2p - a_1p) - a_1w.cross(d) - Scalar(2) * w_1.cross(d_dot) + w_1.cross(w_1.cross(d)));

  // Relative rotation: omega_r = R_1^T (w_2 - w_1), omega_r' = R_1^T (w_2' - w_1' - w_1 x w_2).
  out.Jdot_qdot_e.segment<3>(kRelRot) = R_1T * ((a_2w - a_1w) - w_1.cross(w_2));
  return Status::kOk;
}

}  // namespace coop
