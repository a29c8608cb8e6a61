// Adapting: the repetition is complete; the finishing DMP keeps moving at the repetition's last nu while the
// background does the updates (30)-(32) and the re-encoding of the absolute DMP (Algorithm 1, lines 12-13).
// The tick swaps the updated skill in when the background has finished and the motion has settled (line 14), so
// the next repetition starts on it whole.
#include <initializer_list>

#include "steps.hpp"

namespace coop::controller_step {

Status start_update(const ControllerModel& m, ControllerData& d) noexcept {
  LearningData& l = d.learning;
  const Skill& skill = active_skill(d);
  candidate_skill(d) = skill;
  l.adapt_stage = LearningData::AdaptStage::kUpdate;
  const Scalar zeta_sigma = m.params.zeta_sigma > Scalar(0) ? m.params.zeta_sigma : m.params.zeta;
  const Status b = l.update.begin(d.cooperation.sampler, skill.position_covariance, skill.orientation_covariance,
                                  m.params.zeta, m.params.track_orientation_variance, zeta_sigma,
                                  m.params.covariance_about_updated_mean);
  if (!ok(b) || !m.params.goal_from_settled_pose) return b;
  return l.update.shift_measured_end(l.measured_end_shift, Scalar(1) - m.params.settled_ramp);
}

Status update_unit(const ControllerModel& m, ControllerData& d, std::size_t max_samples, std::size_t& work) noexcept {
  using Stage = LearningData::AdaptStage;
  LearningData& l = d.learning;
  switch (l.adapt_stage) {
    case Stage::kUpdate: {
      bool done = false;
      const std::size_t before = l.update.progress();
      const Status s = l.update.step(m.cov_table, max_samples, done);
      work += l.update.progress() - before;
      if (!ok(s)) return s;
      if (!done) return Status::kBusy;
      Skill& candidate = candidate_skill(d);
      const Status f = l.update.finish(m.cov_fit, candidate.position_covariance, candidate.orientation_covariance);
      if (!ok(f)) return f;
      l.grid_source.grid = &l.update.trajectory();
      l.encoder.cancel();
      const Status b = l.encoder.begin(l.grid_source, d.running.absolute.tau, m.params.dmp);
      if (!ok(b)) return b;
      l.adapt_stage = Stage::kEncode;
      return Status::kBusy;
    }
    case Stage::kEncode: {
      const std::size_t before = l.encoder.samples_done();
      const Status s = l.encoder.step(max_samples);
      work += l.encoder.samples_done() - before;
      if (s == Status::kBusy || (ok(s) && !l.encoder.done())) return Status::kBusy;
      if (!ok(s)) return s;
      Skill& candidate = candidate_skill(d);
      const Status i = l.encoder.install(candidate.absolute);
      if (!ok(i)) return i;
      l.encoder.cancel();
      candidate.repetitions += 1;
      l.adapt_stage = Stage::kDone;
      return Status::kOk;
    }
    case Stage::kDone:
      return Status::kOk;
  }
  return Status::kOk;
}

namespace {

/// Line 14: the motion has settled; swap the skill in (when the update succeeded) and hold.
void finish_repetition(const ControllerModel& m, ControllerData& d, Status outcome) noexcept {
  if (ok(outcome)) {
    publish_candidate(d);  // l = l + 1, swapped at the boundary
  } else {
    d.last_error = outcome;  // the previous skill stays active
  }
  for (TaskReference* r : {&d.reference.absolute, &d.reference.relative}) {
    r->v.setZero();
    r->a.setZero();
    r->w.setZero();
    r->w_dot.setZero();
  }
  // Ready holds with the initial gains (isotropic positional stiffness by default, the configured rotational
  // one); the applied gains ramp there from where the motion ended (apply_gains).
  initial_gains(m, d.gains);
  d.state = ControllerState::kReady;
}

}  // namespace

bool step_adaptation(const ControllerModel& m, ControllerData& d) noexcept {
  if (!step_motion(m, d, d.cooperation.speed.nu)) return false;  // the repetition's last nu, held
  CooperationData& c = d.cooperation;
  if (c.settling) {  // goal_from_settled_pose: the update waits until the plate has settled
    const Scalar dt = m.params.control.dt;
    c.settling_s += dt;
    const bool slow = d.running.absolute_out.v.norm() < m.params.settle_speed &&
                      d.control.ts.xdot_e.head<3>().norm() < m.params.settle_speed;
    c.settled_s = slow ? c.settled_s + dt : Scalar(0);
    if (c.settled_s >= m.params.settled_hold_s || c.settling_s >= m.params.settle_timeout_s) {
      const Vec3 shift = d.measured.task.p_a - c.sampler.mean(PhaseSampler::kBins - 1).p_m;
      d.learning.measured_end_shift = shift.allFinite() ? shift : Vec3(Vec3::Zero());
      c.settling = false;
      post_job(d, LearningData::Job::kUpdateSkill);
    }
    return true;
  }
  const Status outcome = job_outcome(d);
  if (outcome != Status::kBusy && d.running.absolute_out.v.norm() < m.params.settle_speed) {
    finish_repetition(m, d, outcome);
  }
  return true;
}

}  // namespace coop::controller_step
