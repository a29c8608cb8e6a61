// Controller: the application's API (state transitions) and tick(), the dispatcher of the per-state steps.
#include "coop/controller/controller.hpp"

#include <cmath>

#include "steps.hpp"

namespace coop {

using namespace controller_step;

const char* to_string(ControllerState s) noexcept {
  switch (s) {
    case ControllerState::kIdle: return "idle";
    case ControllerState::kDemonstrating: return "demonstrating";
    case ControllerState::kEncoding: return "encoding";
    case ControllerState::kReady: return "ready";
    case ControllerState::kCooperating: return "cooperating";
    case ControllerState::kAdapting: return "adapting";
    case ControllerState::kReturning: return "returning";
    case ControllerState::kFaulted: return "faulted";
  }
  return "unknown";
}

const char* to_string(ArmLink link) noexcept {
  switch (link) {
    case ArmLink::kCommanding: return "commanding";
    case ArmLink::kMonitoring: return "monitoring";
    case ArmLink::kStale: return "stale";
    case ArmLink::kStopped: return "stopped";
  }
  return "unknown";
}

Status validate(const ControllerParams& p) noexcept {
  if (!std::isfinite(p.zeta) || p.zeta < Scalar(0) || p.zeta > Scalar(1)) return Status::kInvalidArgument;
  if (!std::isfinite(p.zeta_sigma) || p.zeta_sigma < Scalar(0) || p.zeta_sigma > Scalar(1)) return Status::kInvalidArgument;
  if (!ok(validate(p.stiffness)) || !ok(validate(p.speed)) || !ok(validate(p.lead_bound))) return Status::kInvalidArgument;
  if (!(p.settled_hold_s >= 0) || !(p.settle_timeout_s > 0) || !std::isfinite(p.settle_timeout_s) ||
      !(p.settled_ramp > 0 && p.settled_ramp <= 1)) {
    return Status::kInvalidArgument;
  }
  if (!(p.demo_absolute_damping >= 0) || !(p.return_duration_s > 0) || !(p.settle_speed > 0)) {
    return Status::kInvalidArgument;
  }
  if (!(p.dmp.alpha_z > 0) || !(p.dmp.beta_z > 0) || !(p.dmp.alpha_x > 0)) return Status::kInvalidArgument;
  if (!ok(validate(p.control))) return Status::kInvalidArgument;
  if (!ok(validate(p.joint_limits))) return Status::kInvalidArgument;
  if (!ok(validate(p.orientation_stiffness))) return Status::kInvalidArgument;
  return Status::kOk;
}

Status Controller::init(const BimanualModel& model, const ControllerParams& params) noexcept {
  const Status v = validate(params);
  if (!ok(v)) return v;
  model_.model = model;
  model_.params = params;
  // The law never commands more than the model's joints take (for the LWR-4 model: the defaults).
  model_.params.control = params_with_model_limits(model, params.control);
  model_.cov_basis = RbfBasis<config::kCovarianceKernels>::make(params.dmp.alpha_x);
  model_.cov_table.build(model_.cov_basis, params.dmp.alpha_x);
  const Status f = model_.cov_fit.prepare(model_.cov_table);
  if (!ok(f)) return f;
  reset_control_data(data_.control);
  reset(data_.cooperation.stiffness, model_.params.stiffness);
  reset(data_.cooperation.speed);
  initial_gains(model_, data_.gains);
  data_.applied = data_.gains;
  release_gains(data_);
  data_.learning.encoder.cancel();
  data_.learning.posted.store(0, std::memory_order_relaxed);  // init runs while no background step does
  data_.learning.idle.store(0, std::memory_order_release);
  data_.learning.running = 0;
  data_.learning.next_id = 0;
  data_.has_skill = false;
  data_.active = 0;
  data_.measured.valid = false;
  data_.measured.arms_commanding = false;  // no tick since init: nothing may start before one
  data_.measured.arm_stopped = false;
  data_.last_error = Status::kOk;
  data_.state = ControllerState::kIdle;
  data_.initialised = true;
  return Status::kOk;
}

// --- the application's API ----------------------------------------------------------------------------

Status Controller::start_demonstration() noexcept {
  if (!data_.initialised || !data_.measured.valid) return Status::kNotReady;
  if (data_.state != ControllerState::kIdle && data_.state != ControllerState::kReady) return Status::kWrongState;
  if (!data_.measured.arms_commanding) return Status::kNotReady;
  if (job_in_flight(data_)) return Status::kBusy;  // a cancelled job may still read the demonstration
  DemonstrationData& demo = data_.demonstration;
  demo.absolute.clear();
  demo.relative.clear();
  demo.tick = 0;
  demo.time_s = 0;
  hold_here(model_, data_);  // the relative reference: keep the grip the demonstration starts with
  data_.state = ControllerState::kDemonstrating;
  return Status::kOk;
}

Status Controller::stop_demonstration() noexcept {
  if (data_.state != ControllerState::kDemonstrating) return Status::kWrongState;
  hold_here(model_, data_);
  post_job(data_, LearningData::Job::kEncodeDemonstration);
  data_.state = ControllerState::kEncoding;
  return Status::kOk;
}

Status Controller::start_repetition() noexcept {
  if (data_.state != ControllerState::kReady) return Status::kWrongState;
  if (!data_.has_skill || !data_.measured.valid || !data_.measured.arms_commanding) return Status::kNotReady;
  if (job_in_flight(data_)) return Status::kBusy;  // a cancelled job may still read the samples
  RunningSkill& r = data_.running;
  const TaskCoordinates& x = data_.measured.task;
  r.absolute = active_skill(data_).absolute;
  r.relative = active_skill(data_).relative;
  Status s = dmp_start_from(r.absolute, x.p_a, x.q_a, r.absolute_state);
  if (ok(s)) s = dmp_start_from(r.relative, x.p_r, x.q_r, r.relative_state);
  if (!ok(s)) return s;
  CooperationData& c = data_.cooperation;
  c.sampler.reset(model_.params.dmp.alpha_x);
  reset(c.speed);
  reset(c.lead);
  c.settling = false;
  c.settling_s = 0;
  c.dp_rate.setZero();
  c.settled_s = 0;
  reset_from(c.stiffness, model_.params.stiffness, data_.applied.K_ap);
  // The path frame and the tangent of (38) start from the DMP's first non-zero velocity: from rest, v(dt) has
  // the direction of z'(0) = alpha_z (beta_z (g_p - p) - 0) + f_p(x) (2).
  {
    Vec3 f_p, f_o;
    dmp_forcing(r.absolute, r.absolute_state.x, f_p, f_o);
    const DmpGains& k = r.absolute.gains;
    (void)seed_path_frame(c.stiffness.frame, k.alpha_z * k.beta_z * (r.absolute.g_p - r.absolute_state.p) + f_p);
  }
  // the rotational stiffness continues from the applied one (Ready may still be ramping it back)
  for (int i = 0; i < 3; ++i) {
    const Scalar k0 = model_.params.gains.K_aq[i];
    c.orientation_factor[i] = k0 > Scalar(0) ? data_.applied.K_aq[i] / k0 : Scalar(1);
  }
  c.p_al_prev = x.p_a;
  c.t_prev = c.stiffness.frame.R_bp.col(2);
  data_.state = ControllerState::kCooperating;
  return Status::kOk;
}

Status Controller::start_return() noexcept {
  if (data_.state != ControllerState::kReady) return Status::kWrongState;
  if (!data_.has_skill || !data_.measured.valid || !data_.measured.arms_commanding) return Status::kNotReady;
  ReturnData& r = data_.ret;
  const Skill& skill = active_skill(data_);
  r.from = data_.reference;
  r.from.absolute.p = data_.measured.task.p_a;
  r.from.absolute.q = data_.measured.task.q_a;
  r.to = BimanualReference{};
  r.to.absolute.p = skill.absolute.p0;
  r.to.absolute.q = skill.absolute.q0;
  r.to.relative.p = skill.relative.p0;
  r.to.relative.q = skill.relative.q0;
  r.time_s = 0;
  data_.state = ControllerState::kReturning;
  return Status::kOk;
}

Status Controller::abort() noexcept {
  switch (data_.state) {
    case ControllerState::kDemonstrating:
    case ControllerState::kCooperating:
    case ControllerState::kReturning:
    case ControllerState::kEncoding:
    case ControllerState::kAdapting:
      stop_and_hold(model_, data_);
      return Status::kOk;
    default:
      return Status::kWrongState;
  }
}

Status Controller::clear_fault() noexcept {
  if (data_.state != ControllerState::kFaulted) return Status::kWrongState;
  if (!data_.measured.valid || data_.measured.arm_stopped) return Status::kNotReady;
  // The law starts from the torque the fallback sent last: clearing a fault never steps the torque.
  if (data_.control.has_tau_prev) {
    const Vec14 tau_last = data_.control.tau_prev;
    reset_control_data(data_.control, tau_last);
  } else {
    reset_control_data(data_.control);
  }
  hold_here(model_, data_);
  data_.state = data_.has_skill ? ControllerState::kReady : ControllerState::kIdle;
  return Status::kOk;
}

Status Controller::reset_to_skill(const Skill& skill) noexcept {
  if (data_.state != ControllerState::kIdle && data_.state != ControllerState::kReady) return Status::kWrongState;
  if (job_in_flight(data_)) return Status::kBusy;  // a cancelled job may still read the skill
  Status s = validate_dmp(skill.absolute);
  if (ok(s)) s = validate_dmp(skill.relative);
  if (ok(s) && (!skill.position_covariance.weights.allFinite() || !skill.orientation_covariance.weights.allFinite())) {
    s = Status::kNonFinite;
  }
  if (!ok(s)) return s;
  active_skill(data_) = skill;
  data_.has_skill = true;
  if (data_.measured.valid) hold_here(model_, data_);
  data_.state = ControllerState::kReady;
  return Status::kOk;
}

// --- the tick -------------------------------------------------------------------------------------------

namespace {

/// The force on the object from outside the robot besides its weight, from the arms' external joint torques:
/// each arm's TCP wrench w_i = (J_i J_i^T + mu^2 I)^-1 J_i tau_ext,i (least squares of J_i^T w_i = tau_ext,i; mu
/// keeps it bounded near a singularity), and F = f_1 + f_2 - m g when the torques include the object's load
/// (the plate's own inertia m a is left in: 0.5 N for 1 kg at 0.5 m/s^2). false when a solve fails.
bool person_force_from_external_torques(const ControllerModel& m, const std::array<ArmKinDyn, config::kArms>& arms,
                                        const Vec14& tau_external, Vec3& f_b) noexcept {
  constexpr Scalar kMu2 = Scalar(1e-6);  // (1 mm)^2: small against J J^T's O(0.1-1 m^2) in the workspace
  Vec3 f = Vec3::Zero();
  for (std::size_t a = 0; a < config::kArms; ++a) {
    const Mat67& J = arms[a].J;
    Mat6 JJt = J * J.transpose();
    JJt.diagonal().array() += kMu2;
    const Eigen::LLT<Mat6> llt(JJt);
    if (llt.info() != Eigen::Success) return false;
    const Vec7 tau = tau_external.segment<config::kJointsPerArm>(Eigen::Index(a * config::kJointsPerArm));
    const Vec6 w = llt.solve(J * tau);
    f += w.head<3>();
  }
  if (m.params.external_torques_include_object) f -= m.model.object.mass * m.model.arm[0].gravity_b;
  if (!f.allFinite()) return false;
  f_b = f;
  return true;
}

/// The model of both arms and the measured task coordinates (11)-(17); the last good measurement stays in
/// `d.measured` when this fails.
Status measure(const ControllerModel& m, ControllerData& d, const ControllerInput& in) noexcept {
  if (!in.q.allFinite() || !in.qd.allFinite()) return Status::kNonFinite;
  std::array<ArmKinDyn, config::kArms> arms;
  Status s = compute_bimanual_tick(m.model, d.model_data, in.q, in.qd, arms);
  // The law computes the Jacobians and velocities itself.
  TaskCoordinates task;
  if (ok(s)) s = compute_task_coordinates(arms[0].tcp, arms[1].tcp, task, m.params.control.q_r_nominal);
  if (!ok(s)) return s;
  d.measured.arms = arms;
  d.measured.task = task;
  d.measured.valid = true;
  // the person's force: only where the lead bound's gate reads it (two 6 x 6 solves)
  const LeadBoundParams& lb = m.params.lead_bound;
  d.measured.has_person_force = false;
  if (in.has_tau_external && in.tau_external.allFinite() && lb.free_lead_m > Scalar(0) &&
      lb.gate == LeadBoundGate::kPersonForce) {
    d.measured.has_person_force = person_force_from_external_torques(m, arms, in.tau_external, d.measured.f_person_b);
  }
  return Status::kOk;
}

bool in_motion(ControllerState s) noexcept {
  return s == ControllerState::kDemonstrating || s == ControllerState::kCooperating ||
         s == ControllerState::kAdapting || s == ControllerState::kReturning;
}

/// What the arms' links say in this tick, recorded also when the measurement is unusable: clear_fault and the
/// start_* calls go by the last tick's links.
void record_arm_links(ControllerData& d, const ControllerInput& in) noexcept {
  bool stopped = false, commanding = true;
  for (const ArmLink link : in.arm) {
    stopped = stopped || link == ArmLink::kStopped;
    commanding = commanding && (link == ArmLink::kCommanding || link == ArmLink::kStale);
  }
  d.measured.arm_stopped = stopped;
  d.measured.arms_commanding = commanding && !stopped;
}

/// The arms' links (docs/robot-port.md): a stopped arm faults; an arm not applying the torque ends a motion.
void apply_arm_links(const ControllerModel& m, ControllerData& d) noexcept {
  if (d.measured.arm_stopped) {
    if (d.state != ControllerState::kFaulted) fault(d, Status::kArmStopped);
  } else if (!d.measured.arms_commanding && in_motion(d.state)) {
    stop_and_hold(m, d);
    d.last_error = Status::kArmNotCommanding;
  }
}

}  // namespace

Status Controller::tick(const ControllerInput& in, ControllerOutput& out) noexcept {
  out.status = Status::kOk;
  if (!data_.initialised) {
    out.tau.setZero();
    out.status = Status::kNotReady;
    return out.status;
  }
  record_arm_links(data_, in);
  const Status measured = measure(model_, data_, in);
  if (!ok(measured)) {  // gravity and joint damping on the last good model, from every state
    if (data_.state != ControllerState::kFaulted) fault(data_, measured);
    release_gains(data_);
    ControlOutput co;
    const Vec14 qd_safe = in.qd.allFinite() ? Vec14(in.qd) : Vec14(Vec14::Zero());
    fallback_torque(data_.measured.arms[0], data_.measured.arms[1], qd_safe, model_.params.control, data_.control, co);
    out.tau = co.tau;
    out.state = data_.state;
    out.status = Status::kFallback;
    out.last_error = data_.last_error;
    return out.status;
  }
  apply_arm_links(model_, data_);

  bool run_law = true;  // the state's reference and gains
  switch (data_.state) {
    case ControllerState::kIdle:
    case ControllerState::kFaulted: run_law = false; break;
    case ControllerState::kReady: break;
    case ControllerState::kDemonstrating: run_law = step_demonstration(model_, data_); break;
    case ControllerState::kEncoding: run_law = step_encoding(model_, data_); break;
    case ControllerState::kCooperating: run_law = step_cooperation(model_, data_); break;
    case ControllerState::kAdapting: run_law = step_adaptation(model_, data_); break;
    case ControllerState::kReturning: run_law = step_return(model_, data_); break;
  }

  // the law (23)-(27), or gravity and load compensation with joint damping
  const ControllerParams& p = model_.params;
  const MeasuredState& ms = data_.measured;
  ControlOutput co;
  if (run_law) {
    // beyond the paper: the null space keeps the joints out of their limit zones (joint_limits.hpp)
    if (!ok(joint_limit_torque(model_.model, in.q, p.joint_limits, data_.gains.null_space_torque)))
      data_.gains.null_space_torque.setZero();
    const ImpedanceGains& gains = apply_gains(model_, data_);
    out.status = control_tick(ms.arms[0], ms.arms[1], in.qd, data_.reference, gains, p.control, data_.control, co);
    if (p.spread_from_impedance_force && data_.state == ControllerState::kCooperating) {
      // the damping's share of the force across the path as a displacement of the spring: K_ap^-1 D_ap Delta p'
      // with Delta p' = p_m' - p_l' = -e_av (K_ap's eigenvalues are >= k_min > 0 while cooperating)
      const Eigen::LLT<Mat3> llt(gains.K_ap);
      const Vec3 r = llt.info() == Eigen::Success ? Vec3(llt.solve(-(co.D_ap * co.task.e_av))) : Vec3::Zero();
      data_.cooperation.dp_rate = r.allFinite() ? r : Vec3::Zero();
    }
    if (out.status == Status::kFallback || out.status == Status::kNonFinite) fault(data_, out.status);
  } else {
    release_gains(data_);
    fallback_torque(ms.arms[0], ms.arms[1], in.qd, p.control, data_.control, co);
  }
  fill_output(co, in, out);
  return out.status;
}

void Controller::fill_output(const ControlOutput& co, const ControllerInput& in, ControllerOutput& out) const noexcept {
  const bool moving = data_.state == ControllerState::kCooperating || data_.state == ControllerState::kAdapting;
  const StiffnessState& k = data_.cooperation.stiffness;
  out.tau = co.tau;
  out.task = co.task;
  out.flags = co.flags;
  out.wrench = co.wrench;
  out.state = data_.state;
  out.repetition = active_skill(data_).repetitions + 1;
  out.x = moving ? data_.running.absolute_out.x : data_.running.absolute_state.x;
  out.nu = data_.running.absolute_out.nu;
  out.v_a = k.v_a;
  out.command_lead_m = data_.cooperation.lead.lead_m;
  out.phase_rate_factor = data_.state == ControllerState::kCooperating ? data_.cooperation.lead.rate_factor : Scalar(1);
  out.person_force_measured = data_.measured.has_person_force;
  out.person_hold_force_N =
      data_.measured.has_person_force ? -data_.cooperation.t_prev.dot(data_.measured.f_person_b) : Scalar(0);
  out.R_bp = k.frame.R_bp;
  out.K_ap = data_.applied.K_ap;
  out.D_ap = co.D_ap;
  out.k_path = (out.R_bp.transpose() * out.K_ap * out.R_bp).diagonal();
  out.K_aq = data_.applied.K_aq;
  out.joint_limit_margin = joint_limit_margin(model_.model, in.q);
  out.reference = data_.reference;
  out.last_error = data_.last_error;
  out.learning_pending = job_in_flight(data_);
}

}  // namespace coop
