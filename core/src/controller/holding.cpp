#include <cmath>

#include "steps.hpp"

namespace coop::controller_step {

void initial_gains(const ControllerModel& m, ImpedanceGains& g) noexcept {
  const ControllerParams& p = m.params;
  g = p.gains;
  const Scalar k0 = p.stiffness.k_ao / (p.stiffness.s0 + p.stiffness.eps);
  path_gains(Mat3::Identity(), k0, k0, p.stiffness.k_az, g.K_ap, g.D_ap);
}

void hold_here(const ControllerModel& m, ControllerData& d) noexcept {
  const TaskCoordinates& x = d.measured.task;
  d.reference = BimanualReference{};
  d.reference.absolute.p = x.p_a;
  d.reference.absolute.q = x.q_a;
  d.reference.relative.p = x.p_r;
  d.reference.relative.q = x.q_r;
  initial_gains(m, d.gains);
}

void release_gains(ControllerData& d) noexcept {
  d.applied.K_ap.setZero();
  d.applied.D_ap.setZero();
}

const ImpedanceGains& apply_gains(const ControllerModel& m, ControllerData& d) noexcept {
  const ControllerParams& p = m.params;
  ImpedanceGains& a = d.applied;
  Mat3 K = a.K_ap;
  const Vec3 K_aq = a.K_aq;
  a = d.gains;
  (void)step_stiffness_matrix(K, d.gains.K_ap, nullptr, Scalar(0), p.stiffness.max_rate * p.control.dt);
  if (K != d.gains.K_ap) {  // ramping toward the state's stiffness
    a.K_ap = K;
    if (d.state != ControllerState::kDemonstrating) a.D_ap = Scalar(2) * spd_sqrt(K);  // (37)
  }
  // the rotational stiffness at the orientation factor's rate: factor_rate K_aq,configured per second and axis
  const Vec3 step = p.orientation_stiffness.factor_rate * p.control.dt * p.gains.K_aq.cwiseAbs();
  const Vec3 K_aq_next = K_aq + (d.gains.K_aq - K_aq).cwiseMax(-step).cwiseMin(step);
  if (K_aq_next != d.gains.K_aq) {
    a.K_aq = K_aq_next;
    a.D_aq = Scalar(2) * K_aq_next.cwiseMax(Scalar(0)).cwiseSqrt();  // (37)
  }
  return a;
}

void fault(ControllerData& d, Status why) noexcept {
  d.last_error = why;
  cancel_job(d);
  d.state = ControllerState::kFaulted;
}

void stop_and_hold(const ControllerModel& m, ControllerData& d) noexcept {
  cancel_job(d);
  hold_here(m, d);
  d.state = d.has_skill ? ControllerState::kReady : ControllerState::kIdle;
}

Status step_dmps(const ControllerModel& m, ControllerData& d, Scalar nu) noexcept {
  RunningSkill& r = d.running;
  const Scalar dt = m.params.control.dt;
  Status s = dmp_step(r.absolute, r.absolute_state, dt, SpeedCommand::override_nu(nu), r.absolute_out);
  if (!ok(s)) return s;
  // The relative DMP runs on the same phase: same tau, alpha_x and nu (it is replayed, not adapted). Past the
  // demonstration's phase range, x < exp(-alpha_x) (Adapting), nothing demonstrated is left to replay: the
  // forcing term of the last kernels, fitted to the demonstration's final samples, would carry the reference on
  // (in one measured skill 1.2 mm between the hands within 2 s, the object squeezed by K_rp times that). The
  // relative reference holds where the replay ended, at rest.
  if (r.relative_state.x < std::exp(-r.relative.gains.alpha_x)) {
    DmpOutput& o = r.relative_out;
    o.v.setZero();
    o.a.setZero();
    o.omega.setZero();
    o.omega_dot.setZero();
    return Status::kOk;
  }
  return dmp_step(r.relative, r.relative_state, dt, SpeedCommand::override_nu(nu), r.relative_out);
}

void reference_from_dmps(ControllerData& d) noexcept {
  const DmpOutput& a = d.running.absolute_out;
  const DmpOutput& r = d.running.relative_out;
  d.reference.absolute = TaskReference{a.p, a.v, a.a, a.q, a.omega, a.omega_dot};
  d.reference.relative = TaskReference{r.p, r.v, r.a, r.q, r.omega, r.omega_dot};
}

}  // namespace coop::controller_step
