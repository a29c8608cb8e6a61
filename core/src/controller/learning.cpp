// The learning handoff between the tick and the background (controller_data.hpp, LearningData), and
// Controller::background_step, the background's entry point.
#include "steps.hpp"

namespace coop {

using namespace controller_step;

namespace controller_step {

void post_job(ControllerData& d, LearningData::Job job) noexcept {
  LearningData& l = d.learning;
  l.next_id = (l.next_id + 1) & 0x3FFFFFFFu;  // 30 bits of id, 2 of kind
  if (l.next_id == 0) l.next_id = 1;           // id 0 is the state after init
  l.posted.store(LearningData::word(l.next_id, job), std::memory_order_release);
}

void cancel_job(ControllerData& d) noexcept {
  if (job_in_flight(d)) post_job(d, LearningData::Job::kNone);
}

bool job_in_flight(const ControllerData& d) noexcept {
  const std::uint32_t posted = d.learning.posted.load(std::memory_order_relaxed);  // the tick is its only writer
  return d.learning.idle.load(std::memory_order_acquire) != posted;
}

Status job_outcome(const ControllerData& d) noexcept {
  const LearningData& l = d.learning;
  const std::uint32_t posted = l.posted.load(std::memory_order_relaxed);
  if (l.idle.load(std::memory_order_acquire) != posted) return Status::kBusy;
  if (LearningData::kind(posted) == LearningData::Job::kNone) return Status::kNotReady;  // a cancel: no result
  return l.result;
}

}  // namespace controller_step

namespace {

void finish_job(LearningData& l, std::uint32_t word, Status result) noexcept {
  l.result = result;
  l.idle.store(word, std::memory_order_release);
}

}  // namespace

Status Controller::background_step(std::size_t max_samples, std::size_t& work) noexcept {
  work = 0;
  if (!data_.initialised || max_samples == 0) return Status::kOk;
  LearningData& l = data_.learning;
  const std::uint32_t posted = l.posted.load(std::memory_order_acquire);
  const LearningData::Job job = LearningData::kind(posted);
  if (posted != l.running) {  // another job or a cancel: whatever was in progress is dropped
    l.running = posted;
    l.encoder.cancel();
    Status started = Status::kOk;
    switch (job) {
      case LearningData::Job::kNone:
        l.idle.store(posted, std::memory_order_release);
        return Status::kOk;
      case LearningData::Job::kEncodeDemonstration:
        start_encoding(data_);
        break;
      case LearningData::Job::kUpdateSkill:
        started = start_update(model_, data_);
        break;
    }
    if (!ok(started)) {
      finish_job(l, posted, started);
      return Status::kOk;
    }
  } else if (l.idle.load(std::memory_order_relaxed) == posted) {
    return Status::kOk;  // nothing left of the posted job
  }
  const Status unit = job == LearningData::Job::kEncodeDemonstration ? encode_unit(model_, data_, max_samples, work)
                                                                     : update_unit(model_, data_, max_samples, work);
  if (unit == Status::kBusy) return Status::kBusy;
  finish_job(l, posted, unit);
  return Status::kOk;
}

bool Controller::learning_pending() const noexcept { return job_in_flight(data_); }

}  // namespace coop
