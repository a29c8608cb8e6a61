// Kinematics and dynamics of one arm as free functions of (ArmModel, ArmData), all in tau_b.
// Every function is bounded in time (fixed loops over the 7 joints, no data-dependent iteration), never
// allocates, and checks its inputs: non-finite q, q', q'' -> kNonFinite, an unfinalized model ->
// kWrongState; outputs are written only on kOk. Joint positions outside the limits are computed as given.
//
// Algorithms (Featherstone, "Rigid Body Dynamics Algorithms", 2008; world-frame variant as in Pinocchio):
//  forward kinematics   standard DH recursion T_{i-1,i} = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)
//  geometric Jacobian   J_i = [z_{i-1} x (p_tcp - p_{i-1}); z_{i-1}]                (linear rows first)
//  bias acceleration    J' q' from the velocity/acceleration recursion with q'' = 0:
//                       a_i = a_{i-1} + v_{i-1} x S_i q'_i, TCP classical acceleration from a_7
//  CRBA                 H_ji = S_j^T I^c_i S_i, I^c_i composite inertia of links i..7 (Featherstone 6.2)
//  RNEA                 tau = sum over subtree of (I_k a_k + v_k x* I_k v_k), a_0 = -g (Featherstone 5.3)
//  gravity              g_i = z_{i-1} . ((m c)^c_i - m^c_i p_{i-1}) x (-gravity)  (from the composite inertias)
// The payload (ArmModel::payload, merged into link 7) is part of H, h, g and tau.
#pragma once

#include "coop/model/arm_data.hpp"
#include "coop/model/arm_model.hpp"
#include "coop/model/arm_state.hpp"
#include "coop/status.hpp"

namespace coop {

/// Link frames 0..7 and the TCP in tau_b: data.frame_b, data.tcp_b (and the internal axes).
[[nodiscard]] Status forward_kinematics(const ArmModel& model, ArmData& data, const Vec7& q) noexcept;

/// Geometric Jacobian of the TCP in tau_b, rows (v; omega): [p' ; omega] = J q' (eq. 18-19's J_i).
[[nodiscard]] Status geometric_jacobian(const ArmModel& model, ArmData& data, const Vec7& q, Mat67& J) noexcept;

/// Bias acceleration J'(q, q') q' of the TCP in tau_b (classical linear acceleration of the TCP point,
/// then angular), by the velocity/acceleration recursion.
[[nodiscard]] Status bias_acceleration(const ArmModel& model, ArmData& data, const Vec7& q, const Vec7& qd,
                                       Vec6& Jdot_qdot) noexcept;

/// Joint-space inertia H(q) by the composite rigid body algorithm (symmetric, both triangles filled).
[[nodiscard]] Status crba(const ArmModel& model, ArmData& data, const Vec7& q, Mat7& H) noexcept;

/// Inverse dynamics tau = H(q) q'' + h(q, q') by the recursive Newton-Euler algorithm.
[[nodiscard]] Status rnea(const ArmModel& model, ArmData& data, const Vec7& q, const Vec7& qd, const Vec7& qdd,
                          Vec7& tau) noexcept;

/// h(q, q') = C(q, q') q' + g(q): Coriolis, centrifugal and gravity torques (RNEA with q'' = 0).
[[nodiscard]] Status nonlinear_effects(const ArmModel& model, ArmData& data, const Vec7& q, const Vec7& qd,
                                       Vec7& h) noexcept;

/// Gravity torques g(q) alone.
[[nodiscard]] Status gravity_torques(const ArmModel& model, ArmData& data, const Vec7& q, Vec7& g) noexcept;

/// Everything one control tick needs from one arm, with shared intermediates: TCP pose, J, J' q', H, h, g
/// (eq. 19-23 inputs). One kinematic pass, one inertia pass, one velocity/force recursion.
[[nodiscard]] Status compute_arm_tick(const ArmModel& model, ArmData& data, const Vec7& q, const Vec7& qd,
                                      ArmKinDyn& out) noexcept;

}  // namespace coop
