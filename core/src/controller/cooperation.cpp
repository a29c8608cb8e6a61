// Cooperating: the skill runs with the person; speed (38) and stiffness (33)-(37) adapt every tick, and the
// tick's pose is sampled at its phase (Algorithm 1, lines 5-11). Below x_min the repetition is complete and
// the updates of lines 12-13 begin (Adapting, adaptation.cpp).
#include <limits>

#include "coop/math/quaternion.hpp"
#include "steps.hpp"

namespace coop::controller_step {

bool step_motion(const ControllerModel& m, ControllerData& d, Scalar nu) noexcept {
  const ControllerParams& p = m.params;
  const Scalar dt = p.control.dt;
  CooperationData& c = d.cooperation;
  // the phase speed relative to the learned one at this phase, read by the relative speed switch only
  const Scalar speed_ratio = p.stiffness.speed_form == SpeedSwitchForm::kRelative
                                 ? dmp_speed_scaling(d.running.absolute, d.running.absolute_state.x) / nu
                                 : Scalar(1);
  // Algorithm 1 line 7: integrate the SS-DMPs
  const Status s = step_dmps(m, d, nu);
  if (!ok(s)) {
    fault(d, s);
    return false;
  }
  const DmpOutput& a = d.running.absolute_out;
  // lines 8-9: path frame, speed, K_ap and D_ap from the learned covariance at this phase
  const Mat3 Sigma = active_skill(d).position_covariance.at(m.cov_basis, a.x);
  if (!ok(update_stiffness(c.stiffness, p.stiffness, a.v, a.a, Sigma, dt, speed_ratio))) {
    fault(d, Status::kNonFinite);
    return false;
  }
  d.gains.K_ap = c.stiffness.K_ap;
  d.gains.D_ap = c.stiffness.D_ap;
  d.gains.D_ap_given = false;
  if (p.track_orientation_variance) {
    const Mat3 Sigma_o = active_skill(d).orientation_covariance.at(m.cov_basis, a.x);
    update_orientation_factor(c.orientation_factor, p.orientation_stiffness, Sigma_o, c.stiffness.rho, dt);
    d.gains.K_aq = p.gains.K_aq.cwiseProduct(c.orientation_factor);
    d.gains.D_aq = Scalar(2) * d.gains.K_aq.cwiseSqrt();  // (37)
  }
  reference_from_dmps(d);
  c.p_al_prev = a.p;
  c.t_prev = c.stiffness.frame.R_bp.col(2);
  return true;
}

bool step_cooperation(const ControllerModel& m, ControllerData& d) noexcept {
  const ControllerParams& p = m.params;
  CooperationData& c = d.cooperation;
  // (38): nu from the tangential error of the last command, on the learned nu_l(x)
  const Scalar nu_l = dmp_speed_scaling(d.running.absolute, d.running.absolute_state.x);
  Scalar nu = nu_l;
  if (p.adapt_speed) {
    Status s = Status::kOk;
    nu = update_speed(c.speed, p.speed, c.t_prev, c.p_al_prev, d.measured.task.p_a, nu_l, p.control.dt, s);
    if (!ok(s)) nu = nu_l;
  }
  // the command waits for a person who holds back (beyond the paper; off: g = 1)
  Status lead_status = Status::kOk;
  // the person's force against the command's direction of motion (NaN: not measured; the gate then stays shut)
  const Scalar hold_force_N = d.measured.has_person_force ? -c.t_prev.dot(d.measured.f_person_b)
                                                          : std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar g = update_lead_bound(c.lead, p.lead_bound, c.sampler, c.p_al_prev, d.measured.task.p_a, hold_force_N,
                                     lead_status);
  if (!step_motion(m, d, nu / g)) return false;
  // line 11: sample at phase x
  const DmpOutput& a = d.running.absolute_out;
  PhaseTick sample;
  sample.x = a.x;
  sample.p_l = a.p;
  sample.q_l = a.q;
  sample.p_m = d.measured.task.p_a;
  sample.q_m = same_hemisphere(d.measured.task.q_a, a.q);
  sample.nu = nu;  // (38)'s value: the wait of the lead bound is not learned
  sample.dp_rate = c.dp_rate;  // zero unless spread_from_impedance_force
  const Status added = c.sampler.add(sample);
  if (!ok(added)) d.last_error = added;
  if (c.sampler.complete()) {  // x passed x_min: lines 12-13 by the background from now on
    if (p.goal_from_settled_pose) {
      c.settling = true;  // Adapting posts the update once the plate has settled (adaptation.cpp)
    } else {
      post_job(d, LearningData::Job::kUpdateSkill);
    }
    d.state = ControllerState::kAdapting;
  }
  return true;
}

}  // namespace coop::controller_step
