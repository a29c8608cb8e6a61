#include "coop/controller/controller.hpp"

#include <cmath>

#include "coop/math/quaternion.hpp"

namespace coop {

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

Status validate(const ControllerParams& p) noexcept {
  if (!std::isfinite(p.zeta) || p.zeta < Scalar(0) || p.zeta > Scalar(1)) return Status::kInvalidArgument;
  if (!ok(validate(p.stiffness)) || !ok(validate(p.speed))) return Status::kInvalidArgument;
  if (!(p.demo_absolute_damping >= 0) || !(p.return_duration_s > 0) || !(p.settle_speed > 0)) {
    return Status::kInvalidArgument;
  }
  if (!(p.dmp.alpha_z > 0) || !(p.dmp.beta_z > 0) || !(p.dmp.alpha_x > 0)) return Status::kInvalidArgument;
  if (!(p.control.dt > 0)) return Status::kInvalidArgument;
  if (!ok(validate(p.joint_limits))) return Status::kInvalidArgument;
  if (!(p.orientation_s0 > 0) || !(p.orientation_eps > 0) || !(p.orientation_max_factor > 0) ||
      !(p.orientation_factor_rate > 0)) {
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

Status Controller::init(const BimanualModel& model, const ControllerParams& params) noexcept {
  const Status v = validate(params);
  if (!ok(v)) return v;
  model_ = model;
  params_ = params;
  // The law never commands more than the model's joints take (for the LWR-4 model: the defaults).
  params_.control = params_with_model_limits(model, params.control);
  cov_basis_ = RbfBasis<config::kCovarianceKernels>::make(params.dmp.alpha_x);
  cov_table_.build(cov_basis_, params.dmp.alpha_x);
  const Status f = cov_fit_.prepare(cov_table_);
  if (!ok(f)) return f;
  reset_control_data(control_data_);
  reset(stiffness_, params_.stiffness);
  reset(speed_);
  initial_gains(gains_);
  encoder_.cancel();
  has_skill_ = false;
  have_measurement_ = false;
  last_error_ = Status::kOk;
  state_ = ControllerState::kIdle;
  initialised_ = true;
  return Status::kOk;
}

void Controller::initial_gains(ImpedanceGains& g) const noexcept {
  g = params_.gains;
  const Scalar k0 = params_.stiffness.k_ao / (params_.stiffness.s0 + params_.stiffness.eps);
  // Holding: the initial stiffness across the path, k_a,z along, in the identity frame: 100 I by default.
  path_gains(Mat3::Identity(), k0, k0, params_.stiffness.k_az, g.K_ap, g.D_ap);
}

// --- the application's API ----------------------------------------------------------------------------

Status Controller::start_demonstration() noexcept {
  if (!initialised_ || !have_measurement_) return Status::kNotReady;
  if (state_ != ControllerState::kIdle && state_ != ControllerState::kReady) return Status::kWrongState;
  demo_abs_.clear();
  demo_rel_.clear();
  demo_tick_ = 0;
  demo_time_ = 0;
  hold_here();  // the relative reference: keep the grip the demonstration starts with
  set_state(ControllerState::kDemonstrating);
  return Status::kOk;
}

Status Controller::stop_demonstration() noexcept {
  if (state_ != ControllerState::kDemonstrating) return Status::kWrongState;
  hold_here();
  encode_stage_ = EncodeStage::kAbsolute;
  encoder_.cancel();
  candidate_ = skill_;
  set_state(ControllerState::kEncoding);
  return Status::kOk;
}

Status Controller::start_repetition() noexcept {
  if (state_ != ControllerState::kReady) return Status::kWrongState;
  if (!has_skill_) return Status::kNotReady;
  running_abs_ = skill_.absolute;
  running_rel_ = skill_.relative;
  Status s = dmp_start_from(running_abs_, x_.p_a, x_.q_a, dmp_abs_);
  if (ok(s)) s = dmp_start_from(running_rel_, x_.p_r, x_.q_r, dmp_rel_);
  if (!ok(s)) return s;
  sampler_.reset(params_.dmp.alpha_x);
  reset(speed_);
  reset(stiffness_, params_.stiffness);
  rotation_factor_.setOnes();
  p_al_prev_ = x_.p_a;
  t_prev_ = stiffness_.frame.R_bp.col(2);
  adapt_failed_ = false;
  set_state(ControllerState::kCooperating);
  return Status::kOk;
}

Status Controller::start_return() noexcept {
  if (state_ != ControllerState::kReady) return Status::kWrongState;
  if (!has_skill_) return Status::kNotReady;
  return_from_ = reference_;
  return_from_.absolute.p = x_.p_a;
  return_from_.absolute.q = x_.q_a;
  return_to_ = BimanualReference{};
  return_to_.absolute.p = skill_.absolute.p0;
  return_to_.absolute.q = skill_.absolute.q0;
  return_to_.relative.p = skill_.relative.p0;
  return_to_.relative.q = skill_.relative.q0;
  return_time_ = 0;
  set_state(ControllerState::kReturning);
  return Status::kOk;
}

Status Controller::abort() noexcept {
  switch (state_) {
    case ControllerState::kDemonstrating:
    case ControllerState::kCooperating:
    case ControllerState::kReturning:
    case ControllerState::kEncoding:
    case ControllerState::kAdapting:
      encoder_.cancel();
      hold_here();
      set_state(has_skill_ ? ControllerState::kReady : ControllerState::kIdle);
      return Status::kOk;
    default:
      return Status::kWrongState;
  }
}

Status Controller::clear_fault() noexcept {
  if (state_ != ControllerState::kFaulted) return Status::kWrongState;
  if (!have_measurement_) return Status::kNotReady;
  reset_control_data(control_data_);
  hold_here();
  set_state(has_skill_ ? ControllerState::kReady : ControllerState::kIdle);
  return Status::kOk;
}

Status Controller::reset_to_skill(const Skill& skill) noexcept {
  if (state_ != ControllerState::kIdle && state_ != ControllerState::kReady) return Status::kWrongState;
  Status s = validate_dmp(skill.absolute);
  if (ok(s)) s = validate_dmp(skill.relative);
  if (ok(s) && (!skill.position_covariance.weights.allFinite() || !skill.orientation_covariance.weights.allFinite())) {
    s = Status::kNonFinite;
  }
  if (!ok(s)) return s;
  skill_ = skill;
  has_skill_ = true;
  if (have_measurement_) hold_here();
  set_state(ControllerState::kReady);
  return Status::kOk;
}

// --- internals ------------------------------------------------------------------------------------------

void Controller::fault(Status why) noexcept {
  last_error_ = why;
  encoder_.cancel();
  set_state(ControllerState::kFaulted);
}

void Controller::hold_here() noexcept {
  reference_ = BimanualReference{};
  reference_.absolute.p = x_.p_a;
  reference_.absolute.q = x_.q_a;
  reference_.relative.p = x_.p_r;
  reference_.relative.q = x_.q_r;
  initial_gains(gains_);
}

Status Controller::step_dmps(Scalar nu) noexcept {
  Status s = dmp_step(running_abs_, dmp_abs_, params_.control.dt, SpeedCommand::override_nu(nu), out_abs_);
  if (!ok(s)) return s;
  // The relative DMP runs on the same phase: same tau, alpha_x and nu (it is replayed, not adapted).
  return dmp_step(running_rel_, dmp_rel_, params_.control.dt, SpeedCommand::override_nu(nu), out_rel_);
}

void Controller::reference_from_dmps() noexcept {
  reference_.absolute = TaskReference{out_abs_.p, out_abs_.v, out_abs_.a, out_abs_.q, out_abs_.omega, out_abs_.omega_dot};
  reference_.relative = TaskReference{out_rel_.p, out_rel_.v, out_rel_.a, out_rel_.q, out_rel_.omega, out_rel_.omega_dot};
}

void Controller::return_reference() noexcept {
  // Minimum-jerk blend s(u) = 10u^3 - 15u^4 + 6u^5 from return_from_ to return_to_ over return_duration_s.
  const Scalar T = params_.return_duration_s;
  const Scalar u = std::fmin(return_time_ / T, Scalar(1));
  const Scalar s = u * u * u * (Scalar(10) + u * (Scalar(-15) + Scalar(6) * u));
  const Scalar ds = (u < 1) ? Scalar(30) * u * u * (u - 1) * (u - 1) / T : Scalar(0);
  const Scalar dds = (u < 1) ? Scalar(60) * u * (Scalar(2) * u * u - Scalar(3) * u + 1) / (T * T) : Scalar(0);
  for (int sub = 0; sub < 2; ++sub) {
    const TaskReference& a = sub == 0 ? return_from_.absolute : return_from_.relative;
    const TaskReference& b = sub == 0 ? return_to_.absolute : return_to_.relative;
    TaskReference& r = sub == 0 ? reference_.absolute : reference_.relative;
    const Vec3 dp = b.p - a.p;
    const Vec3 rv = orientation_error(b.q, a.q);  // rotation taking a.q to b.q (tau_b or frame 1)
    r.p = a.p + s * dp;
    r.v = ds * dp;
    r.a = dds * dp;
    r.q = (quat_from_rotation_vector(s * rv) * a.q).normalized();
    r.w = ds * rv;
    r.w_dot = dds * rv;
  }
}

Status Controller::encode_slice(std::size_t& work) noexcept {
  const std::size_t budget = config::kEncodeSamplesPerSlice;
  const DemoBuffer& demo = (encode_stage_ == EncodeStage::kAbsolute) ? demo_abs_ : demo_rel_;
  if (encoder_.stage() == DmpEncoder::Stage::kIdle) {
    const Status b = encoder_.begin(demo, params_.dmp);
    if (!ok(b)) return b;
  }
  const std::size_t before = encoder_.samples_done();
  const Status s = encoder_.step(budget);
  work += encoder_.samples_done() - before;
  if (s == Status::kBusy) return Status::kBusy;
  if (!ok(s)) return s;
  if (!encoder_.done()) return Status::kBusy;
  if (encode_stage_ == EncodeStage::kAbsolute) {
    const Status i = encoder_.install(candidate_.absolute);
    if (!ok(i)) return i;
    encoder_.cancel();
    encode_stage_ = EncodeStage::kRelative;
    return Status::kBusy;
  }
  const Status i = encoder_.install(candidate_.relative);
  if (!ok(i)) return i;
  encoder_.cancel();
  candidate_.position_covariance.set_constant(params_.stiffness.s0);  // Algorithm 1, line 2
  candidate_.orientation_covariance.set_constant(params_.orientation_s0);
  candidate_.repetitions = 0;
  encode_stage_ = EncodeStage::kDone;
  return Status::kOk;
}

Status Controller::adapt_slice(std::size_t& work) noexcept {
  const std::size_t budget = config::kEncodeSamplesPerSlice;
  switch (adapt_stage_) {
    case AdaptStage::kUpdate: {
      bool done = false;
      const std::size_t before = update_.progress();
      const Status s = update_.step(cov_table_, budget, done);
      work += update_.progress() - before;
      if (!ok(s)) return s;
      if (!done) return Status::kBusy;
      const Status f = update_.finish(cov_fit_, candidate_.position_covariance, candidate_.orientation_covariance);
      if (!ok(f)) return f;
      grid_source_.grid = &update_.trajectory();
      encoder_.cancel();
      const Status b = encoder_.begin(grid_source_, running_abs_.tau, params_.dmp);
      if (!ok(b)) return b;
      adapt_stage_ = AdaptStage::kEncode;
      return Status::kBusy;
    }
    case AdaptStage::kEncode: {
      const std::size_t before = encoder_.samples_done();
      const Status s = encoder_.step(budget);
      work += encoder_.samples_done() - before;
      if (s == Status::kBusy || (ok(s) && !encoder_.done())) return Status::kBusy;
      if (!ok(s)) return s;
      const Status i = encoder_.install(candidate_.absolute);
      if (!ok(i)) return i;
      encoder_.cancel();
      candidate_.repetitions += 1;
      adapt_stage_ = AdaptStage::kSettle;
      return Status::kBusy;
    }
    case AdaptStage::kSettle:
    case AdaptStage::kDone:
      return Status::kOk;
  }
  return Status::kOk;
}

Status Controller::tick(const ControllerInput& in, ControllerOutput& out) noexcept {
  out.work_samples = 0;
  out.status = Status::kOk;
  const Scalar dt = params_.control.dt;
  if (!initialised_) {
    out.tau.setZero();
    out.status = Status::kNotReady;
    return out.status;
  }
  // 1. the model of both arms and the measured task space
  Status s = (in.q.allFinite() && in.qd.allFinite()) ? Status::kOk : Status::kNonFinite;
  std::array<ArmKinDyn, config::kArms> arms;
  if (ok(s)) s = compute_bimanual_tick(model_, model_data_, in.q, in.qd, arms);
  // The measured task coordinates (11)-(17); the law computes the Jacobians and velocities itself.
  TaskCoordinates x_measured;
  if (ok(s)) s = compute_task_coordinates(arms[0].tcp, arms[1].tcp, x_measured, params_.control.q_r_nominal);
  if (!ok(s)) {
    if (state_ != ControllerState::kFaulted) fault(s);
    ControlOutput co;
    const Vec14 qd_safe = in.qd.allFinite() ? Vec14(in.qd) : Vec14(Vec14::Zero());
    fallback_torque(arms_[0], arms_[1], qd_safe, params_.control, control_data_, co);
    out.tau = co.tau;
    out.state = state_;
    out.status = Status::kFallback;
    out.last_error = last_error_;
    return out.status;
  }
  arms_ = arms;
  x_ = x_measured;
  have_measurement_ = true;

  // 2. the state's reference and gains
  bool run_law = true;
  switch (state_) {
    case ControllerState::kIdle:
    case ControllerState::kFaulted:
      run_law = false;
      break;
    case ControllerState::kDemonstrating: {
      // absolute position free (zero stiffness, light damping), relative task keeps the grip. The absolute
      // orientation keeps its holding gains toward the orientation the demonstration started with: with
      // K_aq = 0 it is neutrally stable, and a force on the object (which couples into rotation through M_e)
      // turns it without bound (a simulated person pushing the plate tilted it 30-60 deg in 12 s).
      {
        const Quat q_hold = reference_.absolute.q;  // set by hold_here() in start_demonstration()
        reference_.absolute = TaskReference{};
        reference_.absolute.p = x_.p_a;
        reference_.absolute.q = q_hold;
      }
      gains_.K_ap.setZero();
      gains_.D_ap = Mat3::Identity() * params_.demo_absolute_damping;
      gains_.K_aq = params_.gains.K_aq;
      gains_.D_aq = params_.gains.D_aq;
      if (demo_tick_ % config::kDemoDecimation == 0) {
        const Status a = demo_abs_.push(demo_time_, x_.p_a, x_.q_a);
        const Status r = demo_rel_.push(demo_time_, x_.p_r, x_.q_r);
        if (!ok(a)) last_error_ = a;
        else if (!ok(r)) last_error_ = r;
      }
      ++demo_tick_;
      demo_time_ += dt;
      break;
    }
    case ControllerState::kEncoding: {
      const Status e = encode_slice(out.work_samples);
      if (ok(e)) {
        skill_ = candidate_;  // both DMPs fitted and valid: the next skill
        has_skill_ = true;
        hold_here();
        set_state(ControllerState::kReady);
      } else if (e != Status::kBusy) {
        last_error_ = e;  // the previous skill (if any) stays
        encoder_.cancel();
        set_state(has_skill_ ? ControllerState::kReady : ControllerState::kIdle);
      }
      break;
    }
    case ControllerState::kReady:
      break;
    case ControllerState::kReturning:
      return_time_ += dt;
      return_reference();
      if (return_time_ >= params_.return_duration_s) {
        reference_ = return_to_;
        set_state(ControllerState::kReady);
      }
      break;
    case ControllerState::kCooperating:
    case ControllerState::kAdapting: {
      // (38): nu from the tangential error of the last command, on the learned nu_l(x)
      const Scalar nu_l = dmp_speed_scaling(running_abs_, dmp_abs_.x);
      Scalar nu = nu_l;
      if (state_ == ControllerState::kCooperating && params_.adapt_speed) {
        Status ss = Status::kOk;
        nu = update_speed(speed_, params_.speed, t_prev_, p_al_prev_, x_.p_a, nu_l, dt, ss);
        if (!ok(ss)) nu = nu_l;
      } else if (state_ == ControllerState::kAdapting) {
        nu = speed_.nu;  // the repetition's last nu, held while the motion finishes
      }
      // Algorithm 1 line 7: integrate the SS-DMPs
      Status d = step_dmps(nu);
      if (!ok(d)) {
        fault(d);
        run_law = false;
        break;
      }
      // lines 8-9: path frame, speed, K_ap and D_ap from the learned covariance at this phase
      const Mat3 Sigma = skill_.position_covariance.at(cov_basis_, out_abs_.x);
      if (!ok(update_stiffness(stiffness_, params_.stiffness, out_abs_.v, out_abs_.a, Sigma, dt))) {
        fault(Status::kNonFinite);
        run_law = false;
        break;
      }
      gains_.K_ap = stiffness_.K_ap;
      gains_.D_ap = stiffness_.D_ap;
      if (params_.track_orientation_variance) {
        // The rotational analogue of (34)-(36), diagonal in tau_b, from Sigma_o(x) of the skill.
        const Mat3 Sigma_o = skill_.orientation_covariance.at(cov_basis_, out_abs_.x);
        const Scalar max_step = params_.orientation_factor_rate * dt;
        for (int i = 0; i < 3; ++i) {
          Scalar target = stiffness_.rho * (params_.orientation_s0 + params_.orientation_eps) /
                          (std::fmax(Sigma_o(i, i), Scalar(0)) + params_.orientation_eps);
          target = std::fmin(target, params_.orientation_max_factor);
          rotation_factor_[i] += std::fmax(-max_step, std::fmin(max_step, target - rotation_factor_[i]));
        }
        gains_.K_aq = params_.gains.K_aq.cwiseProduct(rotation_factor_);
        gains_.D_aq = Scalar(2) * gains_.K_aq.cwiseSqrt();  // (37)
      }
      reference_from_dmps();
      p_al_prev_ = out_abs_.p;
      t_prev_ = stiffness_.frame.R_bp.col(2);
      if (state_ == ControllerState::kCooperating) {
        // line 11: sample at phase x
        PhaseTick tick_sample;
        tick_sample.x = out_abs_.x;
        tick_sample.p_l = out_abs_.p;
        tick_sample.q_l = out_abs_.q;
        tick_sample.p_m = x_.p_a;
        tick_sample.q_m = same_hemisphere(x_.q_a, out_abs_.q);
        tick_sample.nu = out_abs_.nu;
        const Status a = sampler_.add(tick_sample);
        if (!ok(a)) last_error_ = a;
        if (sampler_.complete()) {  // x passed x_min: lines 12-13 in slices from the next tick on
          candidate_ = skill_;
          const Status b = update_.begin(sampler_, skill_.position_covariance, skill_.orientation_covariance,
                                         params_.zeta, params_.track_orientation_variance);
          adapt_failed_ = !ok(b);
          if (!ok(b)) last_error_ = b;
          adapt_stage_ = ok(b) ? AdaptStage::kUpdate : AdaptStage::kSettle;
          set_state(ControllerState::kAdapting);
        }
      } else {
        if (!adapt_failed_) {
          const Status a = adapt_slice(out.work_samples);
          if (a != Status::kBusy && !ok(a)) {
            adapt_failed_ = true;  // the previous skill stays active
            last_error_ = a;
            encoder_.cancel();
            adapt_stage_ = AdaptStage::kSettle;
          }
        }
        if (adapt_stage_ == AdaptStage::kSettle && out_abs_.v.norm() < params_.settle_speed) {
          if (!adapt_failed_) skill_ = candidate_;  // line 14: l = l + 1, swapped at the boundary
          adapt_stage_ = AdaptStage::kDone;
          reference_.absolute.v.setZero();
          reference_.absolute.a.setZero();
          reference_.absolute.w.setZero();
          reference_.absolute.w_dot.setZero();
          reference_.relative.v.setZero();
          reference_.relative.a.setZero();
          reference_.relative.w.setZero();
          reference_.relative.w_dot.setZero();
          const Vec3 K_aq = gains_.K_aq, D_aq = gains_.D_aq;
          initial_gains(gains_);
          gains_.K_ap = stiffness_.K_ap;  // keep the gains the motion ended with: no step
          gains_.D_ap = stiffness_.D_ap;
          gains_.K_aq = K_aq;
          gains_.D_aq = D_aq;
          set_state(ControllerState::kReady);
        }
      }
      break;
    }
  }

  // 3. the law (23)-(27), or gravity and load compensation with joint damping
  ControlOutput co;
  if (run_law) {
    // beyond the paper: the null space keeps the joints out of their limit zones (joint_limits.hpp)
    if (!ok(joint_limit_torque(model_, in.q, params_.joint_limits, gains_.null_space_torque)))
      gains_.null_space_torque.setZero();
    const Status c = control_tick(arms_[0], arms_[1], in.qd, reference_, gains_, params_.control, control_data_, co);
    out.status = c;
    if (c == Status::kFallback || c == Status::kNonFinite) {
      fault(c);
    }
  } else {
    fallback_torque(arms_[0], arms_[1], in.qd, params_.control, control_data_, co);
  }
  out.tau = co.tau;
  out.task = co.task;
  out.state = state_;
  out.repetition = skill_.repetitions + 1;
  out.x = (state_ == ControllerState::kCooperating || state_ == ControllerState::kAdapting) ? out_abs_.x : dmp_abs_.x;
  out.nu = out_abs_.nu;
  out.v_a = stiffness_.v_a;
  out.R_bp = stiffness_.frame.R_bp;
  out.K_ap = gains_.K_ap;
  out.k_path = (out.R_bp.transpose() * out.K_ap * out.R_bp).diagonal();
  out.K_aq = gains_.K_aq;
  out.joint_limit_margin = joint_limit_margin(model_, in.q);
  out.reference = reference_;
  out.last_error = last_error_;
  return out.status;
}

}  // namespace coop
