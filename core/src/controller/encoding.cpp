// Encoding: the demonstration becomes the first skill, two SS-DMPs fitted (Algorithm 1, line 2) by the
// background in units of at most max_samples samples; the tick holds the arms and swaps the skill in when
// the background has finished.
#include "steps.hpp"

namespace coop::controller_step {

void start_encoding(ControllerData& d) noexcept {
  LearningData& l = d.learning;
  candidate_skill(d) = active_skill(d);
  l.encode_stage = LearningData::EncodeStage::kAbsolute;
  l.encoder.cancel();
}

/// One unit: kBusy while work remains, kOk when both DMPs are in the candidate.
Status encode_unit(const ControllerModel& m, ControllerData& d, std::size_t max_samples, std::size_t& work) noexcept {
  using Stage = LearningData::EncodeStage;
  LearningData& l = d.learning;
  const std::size_t budget = max_samples;
  const DemoBuffer& demo = (l.encode_stage == Stage::kAbsolute) ? d.demonstration.absolute : d.demonstration.relative;
  if (l.encoder.stage() == DmpEncoder::Stage::kIdle) {
    const Status b = l.encoder.begin(demo, m.params.dmp);
    if (!ok(b)) return b;
  }
  const std::size_t before = l.encoder.samples_done();
  const Status s = l.encoder.step(budget);
  work += l.encoder.samples_done() - before;
  if (s == Status::kBusy) return Status::kBusy;
  if (!ok(s)) return s;
  if (!l.encoder.done()) return Status::kBusy;
  if (l.encode_stage == Stage::kAbsolute) {
    const Status i = l.encoder.install(candidate_skill(d).absolute);
    if (!ok(i)) return i;
    l.encoder.cancel();
    l.encode_stage = Stage::kRelative;
    return Status::kBusy;
  }
  Skill& candidate = candidate_skill(d);
  const Status i = l.encoder.install(candidate.relative);
  if (!ok(i)) return i;
  l.encoder.cancel();
  candidate.position_covariance.set_constant(m.params.stiffness.s0);  // Algorithm 1, line 2
  candidate.orientation_covariance.set_constant(m.params.orientation_stiffness.s0);
  candidate.repetitions = 0;
  l.encode_stage = Stage::kDone;
  return Status::kOk;
}

bool step_encoding(const ControllerModel& m, ControllerData& d) noexcept {
  const Status e = job_outcome(d);
  if (ok(e)) {
    publish_candidate(d);  // both DMPs fitted and valid: the next skill
    d.has_skill = true;
    hold_here(m, d);
    d.state = ControllerState::kReady;
  } else if (e != Status::kBusy) {
    d.last_error = e;  // the previous skill (if any) stays
    d.state = d.has_skill ? ControllerState::kReady : ControllerState::kIdle;
  }
  return true;
}

}  // namespace coop::controller_step
