// The bimanual operational-space impedance law of the paper's section III, (23)-(27), for both arms
// (14 joints), with the robustness a real robot needs: damped inversion of the task-space inertia near
// singularities, per-joint torque saturation, torque-rate limiting, a finiteness check and a safe
// fallback. docs/control.md documents every rule; docs/equations.md maps equations to functions.
//
//   rho_c = J_e^T M_e (X_c'' - J_e' theta') + H_e N theta_0 + h_e                              (23)
//   M_e = (J_e H_e^-1 J_e^T)^-1, H_e = blockdiag(H_1, H_2), Jbar_e = H_e^-1 J_e^T M_e, N = I - Jbar_e J_e
//   theta_0 = -K_n theta' + H_e^-1 tau_0   (the paper's theta_0 is any joint acceleration; tau_0 is a joint
//                                          torque of which only N^T tau_0 acts: the joint-limit avoidance)
//   X_c'' = X_d'' + D e' + K e per block (24)-(27), e_p = p_d - p, e_w = w_d - w,
//   e_q = 2 log(q_d * conj(q)) = orientation_error(q_d, q)  (docs/math.md)
//
// H_e N = H_e - J_e^T M_e J_e = N^T H_e, so the paper's H_e N theta_0 IS the dynamically consistent
// null-space torque N^T (H_e theta_0): it produces no task acceleration (J_e H_e^-1 N^T = 0).
//
// Structure used: H_e^-1 only through the two 7x7 Cholesky factors of H_1, H_2 (no 14x14 inverse),
// M_e only through a 12x12 Cholesky factor of M_e^-1 (or, when damped, its eigen-decomposition), and
// the whole torque as J_e^T M_e (X_c'' - J_e' theta' - J_e theta_0) + H_e theta_0 + h_e: one solve.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <array>
#include <cstdint>

#include "coop/config.hpp"
#include "coop/math/types.hpp"
#include "coop/model/arm_state.hpp"
#include "coop/model/bimanual_model.hpp"
#include "coop/model/lwr4.hpp"
#include "coop/status.hpp"
#include "coop/task_space/bimanual_task_space.hpp"

namespace coop {

using Mat14x12 = Eigen::Matrix<Scalar, 14, 12>;

/// How K and D of (24)-(27) enter the law.
enum class StiffnessMode : std::uint8_t {
  /// The paper's (23)-(24) literally: X_c'' = X_d'' + D e' + K e, multiplied by M_e. The closed loop is
  /// e'' + D e' + K e = 0 per axis (unit mass, decoupled): K [1/s^2], D [1/s]; D = 2 sqrt(K) is
  /// critically damped as (37) says. An external task force F displaces by K^-1 M_e^-1 F.
  kAcceleration = 0,
  /// Physical stiffness and damping: the law becomes J_e^T (M_e (X_d'' - J_e' theta') + D e' + K e),
  /// i.e. X_c'' = X_d'' + M_e^-1 (D e' + K e). K [N/m, Nm/rad], D [Ns/m, Nms/rad]. An external force F
  /// displaces by K^-1 F exactly; the transient follows M_e e'' + D e' + K e = -F.
  kForce = 1,
};

/// Where the damping of (24)-(27) comes from in the force mode (the acceleration mode always uses the gains' D,
/// (37) literally: unit task inertia per axis).
enum class ForceModeDamping : std::uint8_t {
  /// From the task inertia (default): per 3 x 3 diagonal block M_b of M_e (absolute position, absolute
  /// orientation, relative position, relative orientation) D_b = L (2 zeta (L^-1 K_b L^-T)^1/2) L^T with
  /// M_b = L L^T and zeta = ControlParams::damping_ratio: (37)'s critical damping for the mass the block moves
  /// (modal_damping, coop/math/linalg.hpp). The gains' D fields are not used (except D_ap_given).
  kInertia = 0,
  /// The gains' D as given: (37)'s D = 2 sqrt(K) is then critically damped only for a unit mass.
  kGains = 1,
};

/// Gains of (24)-(27) and of the null-space motion theta_0 = -K_n theta' + H_e^-1 tau_0. Units per StiffnessMode.
/// K_ap, D_ap are full symmetric 3x3 (the adaptation's R_p diag R_p^T); the others are diagonals.
struct ImpedanceGains {
  Mat3 K_ap = Mat3::Identity() * Scalar(100);        ///< paper: 100 I "N/m" (initial)
  Mat3 D_ap = Mat3::Identity() * Scalar(20);         ///< 2 sqrt(K_ap)
  Vec3 K_aq = Vec3::Constant(Scalar(100));           ///< not in the paper: like K_ap
  Vec3 D_aq = Vec3::Constant(Scalar(20));            ///< 2 sqrt(K_aq)
  Vec3 K_rp = Vec3::Constant(Scalar(800));           ///< paper: 800 I "N/m"
  Vec3 D_rp = Vec3::Constant(Scalar(56.568542494923804));  ///< 2 sqrt(800)
  Vec3 K_rq = Vec3::Constant(Scalar(800));           ///< not in the paper: stiff like K_rp
  Vec3 D_rq = Vec3::Constant(Scalar(56.568542494923804));  ///< 2 sqrt(800)
  Vec14 K_n = Vec14::Constant(Scalar(10));           ///< null-space damping [1/s]: theta_0 = -K_n theta'
  /// tau_0: a joint torque [Nm] of which the law applies the null-space part N^T tau_0 (no task force):
  /// zero in the paper's law; the Controller sets it every tick from joint_limit_torque() (joint_limits.hpp).
  Vec14 null_space_torque = Vec14::Zero();
  /// D_ap is used as given in every mode and damping form: the demonstration's free absolute position (K_ap = 0,
  /// where a damping from the inertia would be zero) damps the person's guiding with demo_absolute_damping.
  bool D_ap_given = false;
};

/// Desired motion of one task subspace (absolute: tau_b; relative: frame 1, like p_r and omega_r).
struct TaskReference {
  Vec3 p = Vec3::Zero();       ///< p_d [m]
  Vec3 v = Vec3::Zero();       ///< p_d' [m/s]
  Vec3 a = Vec3::Zero();       ///< p_d'' [m/s^2]
  Quat q = Quat::Identity();   ///< q_d (unit)
  Vec3 w = Vec3::Zero();       ///< omega_d [rad/s]
  Vec3 w_dot = Vec3::Zero();   ///< omega_d' [rad/s^2]
};

struct BimanualReference {
  TaskReference absolute;  ///< p_ad, q_ad ... in tau_b
  TaskReference relative;  ///< p_rd, q_rd ... in the TCP frame of arm 1
};

/// Fixed parameters of the law and its safety layer (docs/control.md "Robustness").
struct ControlParams {
  StiffnessMode mode = StiffnessMode::kAcceleration;
  /// The force mode's damping (ForceModeDamping) and its modal damping ratio: 1 is (37)'s critical damping.
  ForceModeDamping force_damping = ForceModeDamping::kInertia;
  Scalar damping_ratio = Scalar(1);
  /// Nominal relative rotation of the grasp for the absolute orientation (bimanual_task_space.hpp):
  /// identity = the paper's (15); set it to q_r at the grasp when the TCPs face each other (theta_21 ~ pi).
  Quat q_r_nominal = Quat::Identity();
  /// Damped inversion: M_e^-1 is Jacobi-scaled to unit diagonal, A = D^-1/2 M_e^-1 D^-1/2; its eigenvalues
  /// are floored at lambda_floor (M_e = D^-1/2 V diag(1 / max(lambda_i, lambda_floor)) V^T D^-1/2).
  /// A's eigenvalues lie in (0, 12]; the floor caps the scaled condition number at 12 / lambda_floor.
  Scalar lambda_floor = Scalar(1e-4);
  /// The cheap path (Cholesky) is kept while the estimated smallest eigenvalue of A is above
  /// trigger_factor * lambda_floor; below it the eigen-decomposition with the floor is used.
  Scalar trigger_factor = Scalar(10);
  /// Per-joint torque limits [Nm], arm 1 then arm 2: the LWR-4 model's by default; the model's own limits
  /// always apply as well (params_with_model_limits).
  Vec14 tau_max = lwr4::bimanual_torque_limits();
  /// Torque-rate limit against the previous command [Nm/s]; 0 disables. safety.md: libfranka 1000 Nm/s.
  Scalar tau_rate_max = Scalar(1000);
  Scalar dt = config::kControlPeriod_s;  ///< tick period [s] for the rate limit
  /// Joint damping of the safe fallback [Nm s/rad]: tau = g - fallback_damping .* theta'.
  Vec14 fallback_damping = Vec14::Constant(Scalar(5));
  /// Bounds of the impedance's task wrench (24)-(27) before the joint mapping (docs/control.md "Bounded task
  /// wrench"): the absolute task's force and moment, the relative task's (the squeeze between the hands). A
  /// task whose wrench exceeds a bound is scaled uniformly (its direction kept) in the force mode; in the
  /// acceleration mode the wrench is M_e times the feedback and the whole feedback is scaled by the smaller
  /// factor. Per-joint clipping (tau_max) stays the last resort.
  Scalar max_absolute_force_N = Scalar(60);
  Scalar max_absolute_moment_Nm = Scalar(10);
  Scalar max_relative_force_N = Scalar(40);
  Scalar max_relative_moment_Nm = Scalar(10);
  /// Beyond the paper: model-based joint friction compensation (docs/control.md "Friction compensation"),
  ///   tau += friction_compensation (F_c tanh(theta' / friction_smoothing_velocity_radps) + F_v theta')
  /// per joint, with F_c, F_v the model's ArmModel::friction (friction_coulomb_Nm, friction_viscous_Nms). It is
  /// the fraction of the bare joint's friction that the robot leaves to this controller: 0 (off) for an arm
  /// whose own joint-torque loop removes it (the LWR-4 under FRI), 1 for drives in cyclic torque mode without
  /// one. In [0, 1]: compensating more than the identified friction would feed energy into the arm. The safe
  /// fallback never compensates.
  Scalar friction_compensation = Scalar(0);
  Scalar friction_smoothing_velocity_radps = Scalar(0.02);  ///< the smooth sign's velocity scale [rad/s]
  /// F_c [Nm] and F_v [Nm s/rad] per joint, arm 1 then arm 2: params_with_model_limits sets them from the model.
  Vec14 friction_coulomb_Nm = Vec14::Zero();
  Vec14 friction_viscous_Nms = Vec14::Zero();
};

/// Every bound and rate positive and finite (the rate limit may be 0: off), trigger_factor >= 1, the floor
/// in (0, 1), the damping ratio positive and finite: else kInvalidArgument.
[[nodiscard]] Status validate(const ControlParams& params) noexcept;
/// The name of the first field of `params` out of its range (as validate checks them), or nullptr when all are
/// valid: for the messages of the programs that load parameters.
[[nodiscard]] const char* invalid_parameter(const ControlParams& params) noexcept;

/// Task-space state and errors of one tick, for logging and for the adaptation.
struct TaskSpaceLog {
  Vec3 p_a = Vec3::Zero();
  Quat q_a = Quat::Identity();  ///< on the hemisphere of q_ad
  Vec3 p_r = Vec3::Zero();
  Quat q_r = Quat::Identity();  ///< on the hemisphere of q_rd
  Vec3 v_a = Vec3::Zero(), w_a = Vec3::Zero(), v_r = Vec3::Zero(), w_r = Vec3::Zero();
  Vec3 e_ap = Vec3::Zero(), e_av = Vec3::Zero(), e_aq = Vec3::Zero(), e_aw = Vec3::Zero();
  Vec3 e_rp = Vec3::Zero(), e_rv = Vec3::Zero(), e_rq = Vec3::Zero(), e_rw = Vec3::Zero();
};

/// What happened in a tick (several can be true; the returned Status is the most severe).
struct ControlFlags {
  bool fallback = false;       ///< the safe fallback torque was commanded
  bool damped = false;         ///< M_e was computed with the eigenvalue floor
  bool saturated = false;      ///< at least one joint torque was clipped to tau_max
  bool rate_limited = false;   ///< at least one joint torque was clipped by the rate limit
  bool wrench_limited = false; ///< the task wrench was scaled to its bounds (ControlParams::max_*)
};

struct ControlOutput {
  Vec14 tau = Vec14::Zero();   ///< commanded joint torques [Nm], arm 1 then arm 2; always finite
  TaskSpaceLog task;
  Vec12 xdd_c = Vec12::Zero(); ///< X_c'' of (24)-(27) (kForce: X_d'' + M_e^-1 (D e' + K e))
  Scalar lambda_min_scaled = Scalar(0);  ///< smallest eigenvalue of the scaled M_e^-1 (estimate on the cheap path)
  Vec12 wrench = Vec12::Zero(); ///< the impedance's task wrench after its bounds: [F_a m_a F_r m_r] [N, Nm]
  Vec14 tau_friction = Vec14::Zero();  ///< the friction compensation in tau (before the limits) [Nm]
  /// The damping the tick applied per task block (the gains' D, or from the task inertia: ForceModeDamping).
  Mat3 D_ap = Mat3::Zero(), D_aq = Mat3::Zero(), D_rp = Mat3::Zero(), D_rq = Mat3::Zero();
  ControlFlags flags;
};

/// Preallocated workspace of the law (Pinocchio-style Data): factors of the last tick and the memory of
/// the safety layer (previous torque, last finite gravity torque). Reset with reset_control_data.
struct ControlData {
  TaskSpaceState ts;
  Eigen::LLT<Mat7> llt_H[2];           ///< H_1 = L_1 L_1^T, H_2 = L_2 L_2^T
  Eigen::Matrix<Scalar, 7, 12> W[2];   ///< L_i^-1 J_e,i^T  (so M_e^-1 = W_1^T W_1 + W_2^T W_2)
  Mat12 Minv = Mat12::Identity();      ///< M_e^-1 = J_e H_e^-1 J_e^T
  Vec12 jacobi = Vec12::Ones();        ///< D^-1/2 of the Jacobi scaling
  Eigen::LLT<Mat12> llt_A;             ///< cheap path: A = L L^T
  Vec12 eig_lambda = Vec12::Ones();    ///< damped path: eigenvalues of A (unsorted), fixed-sweep Jacobi
  Mat12 eig_V = Mat12::Identity();     ///< damped path: eigenvectors of A
  Mat12 M_e = Mat12::Identity();       ///< explicit M_e: damped path only (see task_inertia)
  bool use_eigen = false;              ///< which path the last tick took
  Vec12 lambda_min_direction = Vec12::Zero();  ///< unit estimate of A's smallest-eigenvalue direction
  bool has_lambda_min_direction = false;       ///< it belongs to a previous tick (warm start)
  bool factors_valid = false;          ///< the factors above belong to the last tick
  Vec14 tau_prev = Vec14::Zero();
  bool has_tau_prev = false;
  Vec14 g_last = Vec14::Zero();        ///< last finite gravity torque (fallback when g is not finite)
  std::array<ArmKinDyn, 2> arms{};     ///< the model's outputs of the last tick (model overload only)
  Status model_status = Status::kOk;   ///< what the model returned in the last tick (model overload only)
};

/// Forget the previous command (the first tick after this is not rate-limited) and the stored gravity.
void reset_control_data(ControlData& data) noexcept;
/// Start the rate limit from a known torque (e.g. the measured one when switching the law on).
void reset_control_data(ControlData& data, const Vec14& tau_current) noexcept;

/// One full control tick from both arms' model outputs (ArmKinDyn in tau_b) and the measured joint
/// velocities theta' = [theta_1'; theta_2'].
/// Returns (most severe first):
///  - kNonFinite: an input (model output, theta', reference, gains) is not finite -> fallback torque;
///  - kBadQuaternion: q_ad or q_rd has (near) zero norm -> fallback (non-unit ones are normalised);
///  - kSingular: H_1 or H_2 not positive definite, or the damped decomposition failed -> fallback;
///  - kFallback: the law produced a non-finite torque -> fallback;
///  - kSaturated: a torque was clipped (limit or rate);
///  - kIllConditioned: M_e was damped (near a singularity), torques valid;
///  - kOk.
/// out.tau is finite and within +-tau_max in every case.
[[nodiscard]] Status control_tick(const ArmKinDyn& arm_1, const ArmKinDyn& arm_2, const Vec14& qdot,
                                  const BimanualReference& reference, const ImpedanceGains& gains,
                                  const ControlParams& params, ControlData& data, ControlOutput& out) noexcept;

/// The full tick from measured joint positions and velocities: the model (compute_bimanual_tick: TCP poses,
/// J, J' q', H, h with the carried object, g) then the law above. Torque limits: the smaller of
/// params.tau_max and the model's JointLimits::tau_max per joint. A model error (non-finite q or q') gives
/// the fallback torque (last finite gravity, joint damping where q' is finite) and the model's status.
/// The model's outputs stay in data.arms for logging.
[[nodiscard]] Status control_tick(const BimanualModel& model, BimanualData& model_data, const Vec14& q,
                                  const Vec14& qdot, const BimanualReference& reference, const ImpedanceGains& gains,
                                  const ControlParams& params, ControlData& data, ControlOutput& out) noexcept;

/// params with tau_max set from the model's joint limits and the friction compensation's F_c, F_v from the
/// model's joint friction (arm 1 then arm 2).
[[nodiscard]] ControlParams params_with_model_limits(const BimanualModel& model, const ControlParams& params) noexcept;

/// The safe fallback torque alone: g (or the last finite g) - fallback_damping .* theta' (0 where theta' is
/// not finite), saturated to tau_max and rate-limited like the law. Updates data.tau_prev.
void fallback_torque(const ArmKinDyn& arm_1, const ArmKinDyn& arm_2, const Vec14& qdot, const ControlParams& params,
                     ControlData& data, ControlOutput& out) noexcept;

// --- inspection of the last tick's factors (tests, logging; not needed on the tick) ---------------

/// M_e of the last tick (damped when flags.damped). Returns kNotReady when no tick has factored yet.
[[nodiscard]] Status task_inertia(const ControlData& data, Mat12& M_e) noexcept;
/// The four 3 x 3 diagonal blocks of M_e (absolute position, absolute orientation, relative position, relative
/// orientation), without forming M_e: on the tick in the force mode's ForceModeDamping::kInertia.
[[nodiscard]] Status task_inertia_blocks(const ControlData& data, Mat3 (&blocks)[4]) noexcept;
/// Jbar_e = H_e^-1 J_e^T M_e (14 x 12), dynamically consistent pseudo-inverse of J_e.
[[nodiscard]] Status dynamically_consistent_inverse(const ControlData& data, Mat14x12& Jbar_e) noexcept;
/// N = I - Jbar_e J_e (14 x 14).
[[nodiscard]] Status null_space_projector(const ControlData& data, Mat14& N) noexcept;
/// H_e^-1 x through the per-arm Cholesky factors.
[[nodiscard]] Status apply_inverse_inertia(const ControlData& data, const Vec14& x, Vec14& y) noexcept;

}  // namespace coop
