// Bimanual operational-space impedance law (23)-(27) with damped inversion, saturation and fallback.
// docs/control.md explains the structure and every rule used here.
#include "coop/control/impedance.hpp"

#include "coop/math/linalg.hpp"

#include <cmath>
#include <limits>

#include "coop/math/quaternion.hpp"

namespace coop {

namespace {

constexpr int kArmJoints = int(config::kJointsPerArm);  ///< 7
constexpr int kJoints = int(config::kJoints);           ///< 14
constexpr int kTask = int(config::kTaskDim);            ///< 12, eq. (18)

using Mat7x12 = Eigen::Matrix<Scalar, kArmJoints, kTask>;

/// Fixed start vector of the inverse iteration (normalised at use): mixed signs and unequal entries,
/// so no symmetry of the bimanual task makes it orthogonal to a singular direction by construction.
constexpr Scalar kStartVector[kTask] = {0.41, -0.29, 0.33, 0.23, -0.37, 0.31, -0.27, 0.43, 0.19, -0.35, 0.21, 0.25};
/// Inverse-iteration steps per tick: from the fixed start vector alone (no previous tick's direction), and
/// warm-started from the previous tick's direction (docs/control.md, "Damped inversion").
constexpr int kColdInverseIterations = 3;
constexpr int kWarmInverseIterations = 1;
/// Weight of the fixed start vector added to the warm start: no direction stays hidden from the iteration.
constexpr Scalar kWarmStartMix = Scalar(0.1);

bool arm_finite(const ArmKinDyn& a) noexcept {
  return all_finite(a.tcp.R) && all_finite(a.tcp.p) && all_finite(a.J) && all_finite(a.Jdot_qdot) &&
         all_finite(a.H) && all_finite(a.h) && all_finite(a.g);
}

bool reference_finite(const TaskReference& r) noexcept {
  return all_finite(r.p) && all_finite(r.v) && all_finite(r.a) && all_finite(r.q.coeffs()) && all_finite(r.w) &&
         all_finite(r.w_dot);
}

bool gains_finite(const ImpedanceGains& g) noexcept {
  return all_finite(g.K_ap) && all_finite(g.D_ap) && all_finite(g.K_aq) && all_finite(g.D_aq) &&
         all_finite(g.K_rp) && all_finite(g.D_rp) && all_finite(g.K_rq) && all_finite(g.D_rq) && all_finite(g.K_n) &&
         all_finite(g.null_space_torque);
}

/// Clip to the rate limit against the previous command, then to +-tau_max; remember the result.
void limit_and_store(Vec14& tau, const ControlParams& params, ControlData& data, ControlFlags& flags) noexcept {
  if (data.has_tau_prev && params.tau_rate_max > Scalar(0) && params.dt > Scalar(0)) {
    const Scalar step = params.tau_rate_max * params.dt;
    for (int i = 0; i < kJoints; ++i) {
      const Scalar lo = data.tau_prev[i] - step, hi = data.tau_prev[i] + step;
      if (tau[i] < lo) {
        tau[i] = lo;
        flags.rate_limited = true;
      } else if (tau[i] > hi) {
        tau[i] = hi;
        flags.rate_limited = true;
      }
    }
  }
  for (int i = 0; i < kJoints; ++i) {
    const Scalar m = std::fabs(params.tau_max[i]);
    if (!(tau[i] >= -m)) {  // also catches NaN (cannot reach here)
      tau[i] = -m;
      flags.saturated = true;
    } else if (tau[i] > m) {
      tau[i] = m;
      flags.saturated = true;
    }
  }
  data.tau_prev = tau;
  data.has_tau_prev = true;
}

Status limited_status(const ControlFlags& flags) noexcept {
  if (flags.saturated || flags.rate_limited || flags.wrench_limited) return Status::kSaturated;
  if (flags.damped) return Status::kIllConditioned;
  return Status::kOk;
}

/// e_q = 2 log(q_d * conj(q)) and the measured orientation on q_d's hemisphere.
void rotation_errors(const Quat& q_d, const Quat& q, Quat& q_log, Vec3& e_q) noexcept {
  q_log = same_hemisphere(q, q_d);
  e_q = orientation_error(q_d, q);
}

/// The factor <= 1 that brings a force of norm f and a moment of norm m within their bounds.
Scalar wrench_scale(Scalar f, Scalar f_max, Scalar m, Scalar m_max) noexcept {
  Scalar s = Scalar(1);
  if (f > f_max) s = f_max / f;
  if (m > m_max && m_max / m < s) s = m_max / m;
  return s;
}

/// y = M_e x through the last tick's factors.
Vec12 apply_task_inertia(const ControlData& data, const Vec12& x) noexcept {
  if (data.use_eigen) return data.M_e * x;
  return data.jacobi.asDiagonal() * data.llt_A.solve(data.jacobi.asDiagonal() * x);
}

}  // namespace

void reset_control_data(ControlData& data) noexcept {
  data.has_tau_prev = false;
  data.tau_prev.setZero();
  data.g_last.setZero();
  data.factors_valid = false;
  data.has_lambda_min_direction = false;
}

void reset_control_data(ControlData& data, const Vec14& tau_current) noexcept {
  reset_control_data(data);
  if (tau_current.allFinite()) {
    data.tau_prev = tau_current;
    data.has_tau_prev = true;
  }
}

void fallback_torque(const ArmKinDyn& arm_1, const ArmKinDyn& arm_2, const Vec14& qdot, const ControlParams& params,
                     ControlData& data, ControlOutput& out) noexcept {
  Vec14 tau;
  // Gravity and load compensation: the model's g where finite, else the last finite one.
  if (arm_1.g.allFinite()) data.g_last.head<kArmJoints>() = arm_1.g;
  if (arm_2.g.allFinite()) data.g_last.tail<kArmJoints>() = arm_2.g;
  tau = data.g_last;
  // Joint damping where the measured velocity is finite.
  for (int i = 0; i < kJoints; ++i) {
    if (std::isfinite(qdot[i])) tau[i] -= params.fallback_damping[i] * qdot[i];
  }
  out.flags.fallback = true;
  out.tau_friction.setZero();  // the safe state does not compensate friction
  out.D_ap.setZero();  // no impedance
  out.D_aq.setZero();
  out.D_rp.setZero();
  out.D_rq.setZero();
  limit_and_store(tau, params, data, out.flags);
  out.tau = tau;
}

Status control_tick(const ArmKinDyn& arm_1, const ArmKinDyn& arm_2, const Vec14& qdot,
                    const BimanualReference& reference, const ImpedanceGains& gains, const ControlParams& params,
                    ControlData& data, ControlOutput& out) noexcept {
  using namespace task_rows;
  out.flags = ControlFlags{};
  data.factors_valid = false;

  // --- finiteness of every input --------------------------------------------------------------------
  if (!arm_finite(arm_1) || !arm_finite(arm_2) || !all_finite(qdot) || !reference_finite(reference.absolute) ||
      !reference_finite(reference.relative) || !gains_finite(gains)) {
    fallback_torque(arm_1, arm_2, qdot, params, data, out);
    return Status::kNonFinite;
  }
  const Scalar n_qa = reference.absolute.q.norm(), n_qr = reference.relative.q.norm();
  if (!(n_qa > Scalar(1e-6)) || !(n_qr > Scalar(1e-6))) {
    fallback_torque(arm_1, arm_2, qdot, params, data, out);
    return Status::kBadQuaternion;
  }
  const Quat q_ad(reference.absolute.q.coeffs() / n_qa);
  const Quat q_rd(reference.relative.q.coeffs() / n_qr);
  data.g_last.head<kArmJoints>() = arm_1.g;
  data.g_last.tail<kArmJoints>() = arm_2.g;

  // --- task space (11)-(22) ------------------------------------------------------------------------
  const Status ts_status = compute_task_space(arm_1, arm_2, qdot, data.ts, params.q_r_nominal);
  if (ts_status != Status::kOk) {
    fallback_torque(arm_1, arm_2, qdot, params, data, out);
    return ts_status;  // kNonFinite, or kBadQuaternion for a bad q_r_nominal
  }
  const TaskSpaceState& ts = data.ts;

  // --- H_e^-1 through per-arm Cholesky; M_e^-1 = sum_i (L_i^-1 J_e,i^T)^T (L_i^-1 J_e,i^T) --------------
  data.llt_H[0].compute(arm_1.H);
  data.llt_H[1].compute(arm_2.H);
  if (data.llt_H[0].info() != Eigen::Success || data.llt_H[1].info() != Eigen::Success) {
    fallback_torque(arm_1, arm_2, qdot, params, data, out);
    return Status::kSingular;
  }
  for (int i = 0; i < int(config::kArms); ++i) {
    data.W[i] = ts.J_e.middleCols<kArmJoints>(kArmJoints * i).transpose();
    // column by column: Eigen's matrix-RHS triangular solve goes through its blocked (heap-capable) kernel
    for (int c = 0; c < kTask; ++c) data.llt_H[i].matrixL().solveInPlace(data.W[i].col(c));
  }
  // M_e^-1 is symmetric: the lower triangle from column dot products, mirrored (78 of 144 entries)
  for (int c = 0; c < kTask; ++c) {
    for (int r = c; r < kTask; ++r) {
      const Scalar m = data.W[0].col(r).dot(data.W[0].col(c)) + data.W[1].col(r).dot(data.W[1].col(c));
      data.Minv(r, c) = m;
      data.Minv(c, r) = m;
    }
  }

  // --- damped inversion (docs/control.md): Jacobi scaling, Cholesky + inverse iteration, floor ---------
  const Vec12 diag = data.Minv.diagonal();
  const Scalar diag_max = diag.maxCoeff();
  if (!(diag_max > Scalar(0)) || !std::isfinite(diag_max)) {
    fallback_torque(arm_1, arm_2, qdot, params, data, out);
    return Status::kSingular;
  }
  const Scalar diag_min = diag_max * Scalar(1e-12);  // a zero row of J_e: keep the scaling finite
  for (int i = 0; i < kTask; ++i) data.jacobi[i] = Scalar(1) / std::sqrt(diag[i] > diag_min ? diag[i] : diag_min);
  Mat12 A;
  for (int c = 0; c < kTask; ++c) {
    for (int r = c; r < kTask; ++r) {
      const Scalar a = data.jacobi[r] * data.Minv(r, c) * data.jacobi[c];
      A(r, c) = a;
      A(c, r) = a;
    }
  }
  const Scalar floor = params.lambda_floor > Scalar(0) ? params.lambda_floor : Scalar(0);
  bool use_eigen = true;
  data.llt_A.compute(A);
  if (data.llt_A.info() == Eigen::Success) {
    // Inverse iteration, warm-started from the previous tick's direction plus a share of the fixed vector.
    const Vec12 start = Eigen::Map<const Vec12>(kStartVector).normalized();
    Vec12 x = start;
    int iterations = kColdInverseIterations;
    if (data.has_lambda_min_direction) {
      x = data.lambda_min_direction + kWarmStartMix * start;
      iterations = kWarmInverseIterations;
    }
    const Scalar rayleigh = smallest_eigenvalue_estimate<kTask>(data.llt_A, A, x, iterations);  // >= lambda_min
    out.lambda_min_scaled = rayleigh;
    use_eigen = !(rayleigh >= params.trigger_factor * floor) || !std::isfinite(rayleigh);
    data.has_lambda_min_direction = std::isfinite(rayleigh);
    if (data.has_lambda_min_direction) data.lambda_min_direction = x;
  }
  data.use_eigen = use_eigen;
  if (use_eigen) {
    symmetric_eigen_jacobi<kTask>(A, data.eig_lambda, data.eig_V);
    if (!all_finite(data.eig_lambda) || !all_finite(data.eig_V)) {
      fallback_torque(arm_1, arm_2, qdot, params, data, out);
      return Status::kSingular;
    }
    Vec12 inv_lambda;
    const Vec12& lambda = data.eig_lambda;  // unsorted
    int i_min = 0;
    out.lambda_min_scaled = lambda.minCoeff(&i_min);
    data.lambda_min_direction = data.eig_V.col(i_min);  // exact: the next tick's warm start
    data.has_lambda_min_direction = true;
    for (int i = 0; i < kTask; ++i) {
      const bool floored = !(lambda[i] >= floor);
      if (floored) out.flags.damped = true;
      const Scalar l = floored ? floor : lambda[i];
      inv_lambda[i] = l > Scalar(0) ? Scalar(1) / l : Scalar(0);  // floor = 0 and lambda <= 0: drop
    }
    const Mat12& V = data.eig_V;
    const Mat12 V_scaled = V * inv_lambda.asDiagonal();
    const Mat12 A_inv = V_scaled.lazyProduct(V.transpose());  // coefficient-based: no GEMM blocking
    data.M_e = data.jacobi.asDiagonal() * A_inv * data.jacobi.asDiagonal();
  }
  data.factors_valid = true;

  // --- errors and commands (24)-(27) ----------------------------------------------------------------
  const TaskReference& ra = reference.absolute;
  const TaskReference& rr = reference.relative;
  TaskSpaceLog& log = out.task;
  log.p_a = ts.x.p_a;
  log.p_r = ts.x.p_r;
  log.v_a = ts.xdot_e.segment<3>(kAbsPos);
  log.w_a = ts.xdot_e.segment<3>(kAbsRot);
  log.v_r = ts.xdot_e.segment<3>(kRelPos);
  log.w_r = ts.xdot_e.segment<3>(kRelRot);
  log.e_ap = ra.p - log.p_a;
  log.e_av = ra.v - log.v_a;
  rotation_errors(q_ad, ts.x.q_a, log.q_a, log.e_aq);
  log.e_aw = ra.w - log.w_a;
  log.e_rp = rr.p - log.p_r;
  log.e_rv = rr.v - log.v_r;
  rotation_errors(q_rd, ts.x.q_r, log.q_r, log.e_rq);
  log.e_rw = rr.w - log.w_r;

  // --- damping: the gains' D, or in the force mode from the task inertia (ForceModeDamping) ----------------
  Vec12 xdd_d, feedback;  // X_d'' and D e' + K e per block
  xdd_d << ra.a, ra.w_dot, rr.a, rr.w_dot;
  if (params.mode == StiffnessMode::kForce && params.force_damping == ForceModeDamping::kInertia) {
    Mat3 M_b[4];
    (void)task_inertia_blocks(data, M_b);  // factors valid here
    const Scalar z = params.damping_ratio;
    bool damped = true;
    if (gains.D_ap_given) {
      out.D_ap = gains.D_ap;
    } else {
      damped = modal_damping(M_b[0], gains.K_ap, z, out.D_ap);
    }
    damped = damped && modal_damping(M_b[1], gains.K_aq.asDiagonal().toDenseMatrix(), z, out.D_aq) &&
             modal_damping(M_b[2], gains.K_rp.asDiagonal().toDenseMatrix(), z, out.D_rp) &&
             modal_damping(M_b[3], gains.K_rq.asDiagonal().toDenseMatrix(), z, out.D_rq);
    if (!damped || !all_finite(out.D_ap) || !all_finite(out.D_aq) || !all_finite(out.D_rp) || !all_finite(out.D_rq)) {
      fallback_torque(arm_1, arm_2, qdot, params, data, out);  // M_e's blocks are positive definite when M_e is
      return Status::kSingular;
    }
    feedback.segment<3>(kAbsPos).noalias() = out.D_ap * log.e_av + gains.K_ap * log.e_ap;              // (24)
    feedback.segment<3>(kAbsRot).noalias() = out.D_aq * log.e_aw + gains.K_aq.cwiseProduct(log.e_aq);  // (25)
    feedback.segment<3>(kRelPos).noalias() = out.D_rp * log.e_rv + gains.K_rp.cwiseProduct(log.e_rp);  // (26)
    feedback.segment<3>(kRelRot).noalias() = out.D_rq * log.e_rw + gains.K_rq.cwiseProduct(log.e_rq);  // (27)
  } else {  // the gains' D as given: diagonal except D_ap
    out.D_ap = gains.D_ap;
    out.D_aq = gains.D_aq.asDiagonal();
    out.D_rp = gains.D_rp.asDiagonal();
    out.D_rq = gains.D_rq.asDiagonal();
    feedback.segment<3>(kAbsPos).noalias() = gains.D_ap * log.e_av + gains.K_ap * log.e_ap;                       // (24)
    feedback.segment<3>(kAbsRot) = gains.D_aq.cwiseProduct(log.e_aw) + gains.K_aq.cwiseProduct(log.e_aq);  // (25)
    feedback.segment<3>(kRelPos) = gains.D_rp.cwiseProduct(log.e_rv) + gains.K_rp.cwiseProduct(log.e_rp);  // (26)
    feedback.segment<3>(kRelRot) = gains.D_rq.cwiseProduct(log.e_rw) + gains.K_rq.cwiseProduct(log.e_rq);  // (27)
  }

  // --- bounded task wrench (docs/control.md): per task in the force mode, one factor in the acceleration mode
  {
    const bool force_mode = params.mode == StiffnessMode::kForce;
    const Vec12 w = force_mode ? feedback : apply_task_inertia(data, feedback);
    const Scalar s_a = wrench_scale(w.segment<3>(kAbsPos).norm(), params.max_absolute_force_N,
                                    w.segment<3>(kAbsRot).norm(), params.max_absolute_moment_Nm);
    const Scalar s_r = wrench_scale(w.segment<3>(kRelPos).norm(), params.max_relative_force_N,
                                    w.segment<3>(kRelRot).norm(), params.max_relative_moment_Nm);
    out.wrench = w;
    if (s_a < Scalar(1) || s_r < Scalar(1)) {
      out.flags.wrench_limited = true;
      if (force_mode) {
        feedback.head<6>() *= s_a;
        feedback.tail<6>() *= s_r;
        out.wrench = feedback;
      } else {
        const Scalar s = s_a < s_r ? s_a : s_r;
        feedback *= s;
        out.wrench = s * w;
      }
    }
  }

  // --- (23): tau = J_e^T M_e (X_c'' - J_e' theta' - J_e theta_0) + H_e theta_0 + h_e -------------------
  // H_e N theta_0 = H_e theta_0 - J_e^T M_e J_e theta_0 (= N^T H_e theta_0), folded into the one solve.
  Vec14 theta_0 = -gains.K_n.cwiseProduct(qdot);
  if (!gains.null_space_torque.isZero(Scalar(0))) {  // + H_e^-1 tau_0: H_e N theta_0 then holds N^T tau_0
    Vec14 a_0;
    (void)apply_inverse_inertia(data, gains.null_space_torque, a_0);  // factors valid here
    theta_0 += a_0;
  }
  const Vec12 J_theta_0 = ts.J_e * theta_0;
  Vec12 f;
  if (params.mode == StiffnessMode::kForce) {
    f = apply_task_inertia(data, xdd_d - ts.Jdot_qdot_e - J_theta_0) + feedback;
    out.xdd_c = xdd_d + data.Minv * feedback;
  } else {
    out.xdd_c = xdd_d + feedback;
    f = apply_task_inertia(data, out.xdd_c - ts.Jdot_qdot_e - J_theta_0);
  }
  Vec14 tau;
  tau.noalias() = ts.J_e.transpose() * f;
  tau.head<kArmJoints>().noalias() += arm_1.H * theta_0.head<kArmJoints>();
  tau.tail<kArmJoints>().noalias() += arm_2.H * theta_0.tail<kArmJoints>();
  tau.head<kArmJoints>() += arm_1.h;
  tau.tail<kArmJoints>() += arm_2.h;
  out.tau_friction.setZero();
  if (params.friction_compensation > Scalar(0)) {
    for (int i = 0; i < kJoints; ++i) {
      out.tau_friction[i] = params.friction_compensation *
                            (params.friction_coulomb_Nm[i] * std::tanh(qdot[i] / params.friction_smoothing_velocity_radps) +
                             params.friction_viscous_Nms[i] * qdot[i]);
    }
    tau += out.tau_friction;
  }

  // --- finiteness of the output, then limits ----------------------------------------------------------
  if (!all_finite(tau)) {
    fallback_torque(arm_1, arm_2, qdot, params, data, out);
    return Status::kFallback;
  }
  limit_and_store(tau, params, data, out.flags);
  out.tau = tau;
  return limited_status(out.flags);
}

const char* invalid_parameter(const ControlParams& p) noexcept {
  auto positive = [](Scalar v) { return std::isfinite(v) && v > Scalar(0); };
  if (!(p.mode == StiffnessMode::kForce || p.mode == StiffnessMode::kAcceleration)) return "mode";
  if (!(p.force_damping == ForceModeDamping::kInertia || p.force_damping == ForceModeDamping::kGains)) {
    return "force_damping";
  }
  if (!positive(p.damping_ratio)) return "damping_ratio";
  if (!all_finite(p.q_r_nominal.coeffs())) return "q_r_nominal";
  if (!positive(p.lambda_floor) || !(p.lambda_floor < Scalar(1))) return "lambda_floor";
  if (!std::isfinite(p.trigger_factor) || !(p.trigger_factor >= Scalar(1))) return "trigger_factor";
  if (!all_finite(p.tau_max) || !(p.tau_max.array() > Scalar(0)).all()) return "tau_max";
  if (!std::isfinite(p.tau_rate_max) || !(p.tau_rate_max >= Scalar(0))) return "tau_rate_max";
  if (!positive(p.dt)) return "dt";
  if (!all_finite(p.fallback_damping) || !(p.fallback_damping.array() >= Scalar(0)).all()) return "fallback_damping";
  if (!positive(p.max_absolute_force_N)) return "max_absolute_force_N";
  if (!positive(p.max_absolute_moment_Nm)) return "max_absolute_moment_Nm";
  if (!positive(p.max_relative_force_N)) return "max_relative_force_N";
  if (!positive(p.max_relative_moment_Nm)) return "max_relative_moment_Nm";
  if (!std::isfinite(p.friction_compensation) || !(p.friction_compensation >= Scalar(0)) ||
      !(p.friction_compensation <= Scalar(1))) {
    return "friction_compensation";
  }
  if (!positive(p.friction_smoothing_velocity_radps)) return "friction_smoothing_velocity_radps";
  if (!all_finite(p.friction_coulomb_Nm) || !(p.friction_coulomb_Nm.array() >= Scalar(0)).all()) return "friction_coulomb_Nm";
  if (!all_finite(p.friction_viscous_Nms) || !(p.friction_viscous_Nms.array() >= Scalar(0)).all()) return "friction_viscous_Nms";
  return nullptr;
}

Status validate(const ControlParams& p) noexcept {
  return invalid_parameter(p) == nullptr ? Status::kOk : Status::kInvalidArgument;
}

ControlParams params_with_model_limits(const BimanualModel& model, const ControlParams& params) noexcept {
  ControlParams p = params;
  for (std::size_t a = 0; a < config::kArms; ++a) {
    for (std::size_t j = 0; j < config::kJointsPerArm; ++j) {
      const int i = int(config::kJointsPerArm * a + j);
      const Scalar limit = model.arm[a].limits[j].tau_max;
      if (std::isfinite(limit) && limit > Scalar(0) && limit < std::fabs(p.tau_max[i])) p.tau_max[i] = limit;
      p.friction_coulomb_Nm[i] = model.arm[a].friction[j].coulomb_Nm;
      p.friction_viscous_Nms[i] = model.arm[a].friction[j].viscous_Nms;
    }
  }
  return p;
}

Status control_tick(const BimanualModel& model, BimanualData& model_data, const Vec14& q, const Vec14& qdot,
                    const BimanualReference& reference, const ImpedanceGains& gains, const ControlParams& params,
                    ControlData& data, ControlOutput& out) noexcept {
  const ControlParams p = params_with_model_limits(model, params);
  data.model_status = compute_bimanual_tick(model, model_data, q, qdot, data.arms);
  if (data.model_status != Status::kOk) {
    out.flags = ControlFlags{};
    data.factors_valid = false;
    ArmKinDyn unknown;  // gravity unknown: fallback_torque uses the last finite one
    unknown.g.setConstant(std::numeric_limits<Scalar>::quiet_NaN());
    fallback_torque(unknown, unknown, qdot, p, data, out);
    return data.model_status;
  }
  return control_tick(data.arms[0], data.arms[1], qdot, reference, gains, p, data, out);
}

Status task_inertia(const ControlData& data, Mat12& M_e) noexcept {
  if (!data.factors_valid) return Status::kNotReady;
  if (data.use_eigen) {
    M_e = data.M_e;
  } else {
    Mat12 A_inv = Mat12::Identity();
    for (int c = 0; c < kTask; ++c) A_inv.col(c) = data.llt_A.solve(A_inv.col(c));
    M_e = data.jacobi.asDiagonal() * A_inv * data.jacobi.asDiagonal();
  }
  return Status::kOk;
}

Status task_inertia_blocks(const ControlData& data, Mat3 (&blocks)[4]) noexcept {
  if (!data.factors_valid) return Status::kNotReady;
  if (data.use_eigen) {
    for (int b = 0; b < 4; ++b) blocks[b] = data.M_e.block<3, 3>(3 * b, 3 * b);
    return Status::kOk;
  }
  // A = L L^T, so A^-1 = L^-T L^-1 and its diagonal block b is G_b^T G_b with G_b = L^-1's columns of block b;
  // L^-1 is lower triangular: G_b's rows above the block are zero.
  Mat12 L_inv = Mat12::Identity();
  for (int c = 0; c < kTask; ++c) data.llt_A.matrixL().solveInPlace(L_inv.col(c));
  for (int b = 0; b < 4; ++b) {
    const int c0 = 3 * b;
    Mat3 B;
    for (int j = 0; j < 3; ++j) {
      for (int i = j; i < 3; ++i) {
        Scalar sum = Scalar(0);
        for (int k = c0 + j; k < kTask; ++k) sum += L_inv(k, c0 + i) * L_inv(k, c0 + j);
        B(i, j) = sum;
        B(j, i) = sum;
      }
    }
    const Vec3 s = data.jacobi.segment<3>(c0);
    blocks[b] = s.asDiagonal() * B * s.asDiagonal();
  }
  return Status::kOk;
}

Status apply_inverse_inertia(const ControlData& data, const Vec14& x, Vec14& y) noexcept {
  if (!data.factors_valid) return Status::kNotReady;
  y.head<kArmJoints>() = data.llt_H[0].solve(x.head<kArmJoints>());
  y.tail<kArmJoints>() = data.llt_H[1].solve(x.tail<kArmJoints>());
  return Status::kOk;
}

Status dynamically_consistent_inverse(const ControlData& data, Mat14x12& Jbar_e) noexcept {
  Mat12 M_e;
  if (task_inertia(data, M_e) != Status::kOk) return Status::kNotReady;
  const Mat12x14& J_e = data.ts.J_e;
  Mat7x12 Hinv_JT;
  for (int i = 0; i < int(config::kArms); ++i) {
    for (int c = 0; c < kTask; ++c) Hinv_JT.col(c) = data.llt_H[i].solve(J_e.row(c).segment<kArmJoints>(kArmJoints * i).transpose());
    Jbar_e.middleRows<kArmJoints>(kArmJoints * i).noalias() = Hinv_JT.lazyProduct(M_e);
  }
  return Status::kOk;
}

Status null_space_projector(const ControlData& data, Mat14& N) noexcept {
  Mat14x12 Jbar_e;
  if (dynamically_consistent_inverse(data, Jbar_e) != Status::kOk) return Status::kNotReady;
  N = Mat14::Identity();
  N.noalias() -= Jbar_e.lazyProduct(data.ts.J_e);
  return Status::kOk;
}

}  // namespace coop
