// A repetition that does not end normally is never learned (docs/controller.md "Learning integrity"): an
// abort, a fault (non-finite measurement, a stopped arm: the transport's safe state) or an arm that stops
// applying the torque, in Cooperating or in Adapting (with the background's update in progress, or finished
// and waiting for the motion to settle), leaves the active skill bit for bit as it was: the update (30)-(32),
// the covariance and the re-encoded speed profile of the interrupted repetition are discarded. After
// clear_fault (or at once after an abort) the next repetition learns normally.
#include <CppUTest/TestHarness.h>

#include <cstring>
#include <memory>

#include "coop/adapt/skill_store.hpp"
#include "coop/controller/controller.hpp"
#include "controller_rig.hpp"

using namespace coop;

namespace {

using Rig = test::ControllerRig;
using test::guide;

struct Blob {
  std::uint8_t bytes[config::kSkillBlobCapacity];
  std::size_t size = 0;
};

void blob_of(const Skill& s, Blob& b) { CHECK(ok(save_skill(s, b.bytes, sizeof b.bytes, b.size))); }

bool same(const Blob& a, const Blob& b) { return a.size == b.size && std::memcmp(a.bytes, b.bytes, a.size) == 0; }

/// A 1.5 s demonstration 12 cm to the side, encoded once per run.
const Skill& shared_skill() {
  static Skill skill;
  static bool made = false;
  if (made) return skill;
  std::unique_ptr<Rig> r(new Rig);
  CHECK(ok(r->controller.init(r->plant.model, ControllerParams{})));
  (void)r->tick();
  r->start = r->plant.x.p_a;
  CHECK(ok(r->controller.start_demonstration()));
  for (int i = 0; i < 1500; ++i) {
    const double s = double(i) / 1499.0, u = s * s * s * (10 - 15 * s + 6 * s * s);
    (void)r->tick(guide(*r, r->start + Vec3(0.02 * u, -0.12 * u, 0.03 * u)));
  }
  for (int i = 0; i < 200; ++i) (void)r->tick(guide(*r, r->start + Vec3(0.02, -0.12, 0.03)));
  CHECK(ok(r->controller.stop_demonstration()));
  for (int i = 0; i < 20000 && r->controller.state() == ControllerState::kEncoding; ++i) (void)r->tick();
  CHECK(r->controller.state() == ControllerState::kReady);
  skill = r->controller.skill();
  made = true;
  return skill;
}

std::unique_ptr<Rig> rig_with_skill() {
  std::unique_ptr<Rig> r(new Rig);
  CHECK(ok(r->controller.init(r->plant.model, ControllerParams{})));
  (void)r->tick();
  r->start = r->plant.x.p_a;
  CHECK(ok(r->controller.reset_to_skill(shared_skill())));
  for (int i = 0; i < 50; ++i) (void)r->tick();
  CHECK(r->controller.state() == ControllerState::kReady);
  return r;
}

/// The person during a repetition: pulls the plate 3 cm off the learned path (a deviation the update would
/// learn), so that a learned repetition visibly changes the skill.
Vec3 offset_person(const Rig& r) {
  const Vec3 target = r.out.reference.absolute.p + Vec3(0.0, 0.0, 0.03);
  return guide(r, target);
}

/// Back to the skill's start and settled.
void go_back(Rig& r) {
  CHECK(ok(r.controller.start_return()));
  for (int i = 0; i < 20000 && r.controller.state() == ControllerState::kReturning; ++i) (void)r.tick();
  for (int i = 0; i < 300; ++i) (void)r.tick();
  CHECK(r.controller.state() == ControllerState::kReady);
}

/// A whole repetition with the offset person; it must learn: one more repetition, a changed skill.
void learns_normally(Rig& r) {
  std::unique_ptr<Blob> before(new Blob), after(new Blob);
  blob_of(r.controller.skill(), *before);
  const std::uint32_t n = r.controller.skill().repetitions;
  CHECK(ok(r.controller.start_repetition()));
  for (int i = 0; i < 60000 && r.controller.state() != ControllerState::kReady; ++i) {
    (void)r.tick(offset_person(r));
    CHECK(r.controller.state() != ControllerState::kFaulted);
  }
  CHECK(r.controller.state() == ControllerState::kReady);
  CHECK_EQUAL(n + 1, r.controller.skill().repetitions);
  blob_of(r.controller.skill(), *after);
  CHECK_FALSE(same(*before, *after));
}

/// Where in the repetition the interruption comes.
enum class When {
  kCooperating,        ///< half way through the phase
  kAdaptingSettling,   ///< Adapting, waiting for the plate to settle (goal_from_settled_pose): nothing posted yet
  kAdaptingUpdating,   ///< Adapting, the background's update job in progress
  kAdaptingFinished,   ///< Adapting, the background done, the tick not yet swapped the skill in
};

/// What interrupts it.
enum class How { kAbort, kNonFiniteMeasurement, kArmStopped, kArmMonitoring };

/// Run a repetition with the offset person up to `when`, interrupt it by `how`, and check that nothing of it
/// was learned; then bring the controller back (clear_fault where it faulted) and learn a repetition.
void interrupted_repetition_is_not_learned(When when, How how) {
  auto r = rig_with_skill();
  Controller& c = r->controller;
  std::unique_ptr<Blob> before(new Blob), after(new Blob);
  blob_of(c.skill(), *before);
  const std::uint32_t n = c.skill().repetitions;
  CHECK(ok(c.start_repetition()));
  if (when == When::kCooperating) {
    for (int i = 0; i < 60000 && c.state() == ControllerState::kCooperating && r->out.x > 0.3; ++i)
      (void)r->tick(offset_person(*r));
    CHECK(c.state() == ControllerState::kCooperating);
  } else {
    // no background while Cooperating is over: the job stays posted
    for (int i = 0; i < 60000 && c.state() == ControllerState::kCooperating; ++i) (void)r->tick(offset_person(*r));
    CHECK(c.state() == ControllerState::kAdapting);
    CHECK_FALSE(c.learning_pending());  // the update waits until the plate has settled
    if (when != When::kAdaptingSettling) {
      for (int i = 0; i < 4000 && !c.learning_pending(); ++i) (void)r->tick(offset_person(*r));
      CHECK(c.learning_pending());
      CHECK(c.state() == ControllerState::kAdapting);
    }
    std::size_t work = 0;
    if (when == When::kAdaptingSettling) {
      (void)r->tick(offset_person(*r));
      CHECK_FALSE(c.learning_pending());
    } else if (when == When::kAdaptingUpdating) {
      CHECK(c.background_step(8, work) == Status::kBusy);  // one small unit: the update has started
      CHECK(c.learning_pending());
    } else {
      Status s = Status::kBusy;
      for (int i = 0; i < 100000 && s == Status::kBusy; ++i) s = c.background_step(config::kEncodeSamplesPerSlice, work);
      CHECK(ok(s));
      CHECK_FALSE(c.learning_pending());  // the candidate is complete; the next settled tick would publish it
    }
    CHECK(c.state() == ControllerState::kAdapting);
  }
  ControllerInput in;
  in.q = r->plant.q;
  in.qd = r->plant.qd;
  ControllerOutput out;
  switch (how) {
    case How::kAbort:
      CHECK(ok(c.abort()));
      CHECK(c.state() == ControllerState::kReady);
      break;
    case How::kNonFiniteMeasurement:
      in.qd(9) = NAN;
      CHECK(c.tick(in, out) == Status::kFallback);
      CHECK(out.tau.allFinite());
      CHECK(c.state() == ControllerState::kFaulted);
      CHECK(c.last_error() == Status::kNonFinite);
      break;
    case How::kArmStopped:
      in.arm = {ArmLink::kCommanding, ArmLink::kStopped};
      (void)c.tick(in, out);
      CHECK(c.state() == ControllerState::kFaulted);
      CHECK(c.last_error() == Status::kArmStopped);
      break;
    case How::kArmMonitoring:
      in.arm = {ArmLink::kMonitoring, ArmLink::kCommanding};
      (void)c.tick(in, out);
      CHECK(c.state() == ControllerState::kReady);
      CHECK(c.last_error() == Status::kArmNotCommanding);
      break;
  }
  // the background, given every chance to finish what it had, publishes nothing
  for (int i = 0; i < 3000; ++i) (void)r->tick();
  CHECK(c.state() == ControllerState::kFaulted || c.state() == ControllerState::kReady);
  CHECK_FALSE(c.learning_pending());
  CHECK_EQUAL(n, c.skill().repetitions);
  blob_of(c.skill(), *after);
  CHECK(same(*before, *after));
  if (c.state() == ControllerState::kFaulted) {
    CHECK(ok(c.clear_fault()));
    CHECK(c.state() == ControllerState::kReady);
    blob_of(c.skill(), *after);
    CHECK(same(*before, *after));
  }
  go_back(*r);
  learns_normally(*r);
}

}  // namespace

TEST_GROUP(LearningIntegrity){};

TEST(LearningIntegrity, ARepetitionThatEndsNormallyIsLearned) {
  auto r = rig_with_skill();
  learns_normally(*r);
}

TEST(LearningIntegrity, AbortWhileCooperating) { interrupted_repetition_is_not_learned(When::kCooperating, How::kAbort); }
TEST(LearningIntegrity, AbortWhileThePlateSettles) { interrupted_repetition_is_not_learned(When::kAdaptingSettling, How::kAbort); }
TEST(LearningIntegrity, NonFiniteMeasurementWhileThePlateSettles) {
  interrupted_repetition_is_not_learned(When::kAdaptingSettling, How::kNonFiniteMeasurement);
}
TEST(LearningIntegrity, TransportSafeStateWhileThePlateSettles) {
  interrupted_repetition_is_not_learned(When::kAdaptingSettling, How::kArmStopped);
}
TEST(LearningIntegrity, AbortWhileTheUpdateRuns) { interrupted_repetition_is_not_learned(When::kAdaptingUpdating, How::kAbort); }
TEST(LearningIntegrity, AbortAfterTheUpdateFinished) { interrupted_repetition_is_not_learned(When::kAdaptingFinished, How::kAbort); }

TEST(LearningIntegrity, NonFiniteMeasurementWhileCooperating) {
  interrupted_repetition_is_not_learned(When::kCooperating, How::kNonFiniteMeasurement);
}
TEST(LearningIntegrity, NonFiniteMeasurementWhileTheUpdateRuns) {
  interrupted_repetition_is_not_learned(When::kAdaptingUpdating, How::kNonFiniteMeasurement);
}
TEST(LearningIntegrity, NonFiniteMeasurementAfterTheUpdateFinished) {
  interrupted_repetition_is_not_learned(When::kAdaptingFinished, How::kNonFiniteMeasurement);
}

TEST(LearningIntegrity, TransportSafeStateWhileCooperating) {
  interrupted_repetition_is_not_learned(When::kCooperating, How::kArmStopped);
}
TEST(LearningIntegrity, TransportSafeStateWhileTheUpdateRuns) {
  interrupted_repetition_is_not_learned(When::kAdaptingUpdating, How::kArmStopped);
}
TEST(LearningIntegrity, TransportSafeStateAfterTheUpdateFinished) {
  interrupted_repetition_is_not_learned(When::kAdaptingFinished, How::kArmStopped);
}

TEST(LearningIntegrity, ArmStopsApplyingTheTorqueWhileCooperating) {
  interrupted_repetition_is_not_learned(When::kCooperating, How::kArmMonitoring);
}
TEST(LearningIntegrity, ArmStopsApplyingTheTorqueAfterTheUpdateFinished) {
  interrupted_repetition_is_not_learned(When::kAdaptingFinished, How::kArmMonitoring);
}
