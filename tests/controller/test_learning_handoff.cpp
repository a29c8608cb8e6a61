// The learning outside the tick (Controller::background_step, docs/controller.md "Learning outside the
// tick"): the tick alone never learns; the deterministic schedule and a real background thread learn the
// same skill bit for bit; cancels are clean and a new job cannot start on a half-dropped one. The threaded
// tests also run in coop_test_learning_handoff_tsan, built with ThreadSanitizer, which fails on any data
// race between the tick and the background.
#include <CppUTest/TestHarness.h>

#include <atomic>
#include <cstring>
#include <memory>
#include <thread>

#include "coop/adapt/skill_store.hpp"
#include "coop/controller/controller.hpp"
#include "controller_rig.hpp"

using namespace coop;

namespace {

using Rig = test::ControllerRig;
using test::guide;


/// A rig after a 1 s demonstration 8 cm to the side, stopped: Encoding, the job posted.
std::unique_ptr<Rig> demonstrated() {
  std::unique_ptr<Rig> r(new Rig);
  CHECK(ok(r->controller.init(r->plant.model, ControllerParams{})));
  (void)r->tick_alone();
  r->start = r->plant.x.p_a;
  CHECK(ok(r->controller.start_demonstration()));
  for (int i = 0; i < 1000; ++i) {
    const double s = double(i) / 999.0, u = s * s * s * (10 - 15 * s + 6 * s * s);
    (void)r->tick_alone(guide(*r, r->start + Vec3(0, -0.08 * u, 0)));
  }
  for (int i = 0; i < 100; ++i) (void)r->tick_alone(guide(*r, r->start + Vec3(0, -0.08, 0)));
  CHECK(ok(r->controller.stop_demonstration()));
  CHECK(r->controller.state() == ControllerState::kEncoding);
  CHECK(r->controller.learning_pending());
  return r;
}

/// The skill as its blob (bit-for-bit comparison).
struct Blob {
  std::uint8_t bytes[config::kSkillBlobCapacity];
  std::size_t size = 0;
};
[[maybe_unused]] void blob_of(const Skill& s, Blob& b) { CHECK(ok(save_skill(s, b.bytes, sizeof b.bytes, b.size))); }

/// Calls background_step in a loop on its own thread while it runs.
class BackgroundThread {
 public:
  explicit BackgroundThread(Controller& c) : thread_([this, &c] {
      while (!stop_.load(std::memory_order_acquire)) {
        std::size_t work = 0;
        if (c.background_step(config::kEncodeSamplesPerSlice, work) == Status::kBusy) {
          units_.fetch_add(1, std::memory_order_relaxed);
        } else {
          std::this_thread::yield();
        }
      }
    }) {}
  ~BackgroundThread() {
    stop_.store(true, std::memory_order_release);
    thread_.join();
  }
  long units() const { return units_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<long> units_{0};
  std::thread thread_;
};

}  // namespace

TEST_GROUP(LearningHandoff){};

TEST(LearningHandoff, TheTickAloneNeverLearns) {
  auto r = demonstrated();
  for (int i = 0; i < 300; ++i) (void)r->tick_alone();  // 0.3 s of ticks (the encoding needs ~60 units), no background
  CHECK(r->controller.state() == ControllerState::kEncoding);
  CHECK(r->out.learning_pending);
  CHECK_FALSE(r->controller.has_skill());
  int ticks = 0;
  for (; ticks < 20000 && r->controller.state() == ControllerState::kEncoding; ++ticks) (void)r->tick();
  CHECK(r->controller.state() == ControllerState::kReady);
  CHECK(r->controller.has_skill());
  CHECK_FALSE(r->controller.learning_pending());
  CHECK(ticks > 10);  // spread over many units
}

TEST(LearningHandoff, CancelIsCleanAndNothingStartsOnAHalfDroppedJob) {
  auto r = demonstrated();
  Controller& c = r->controller;
  for (int i = 0; i < 5; ++i) (void)r->tick();  // the job is under way
  CHECK(ok(c.abort()));
  CHECK(c.state() == ControllerState::kIdle);
  CHECK(c.learning_pending());  // the background has not seen the cancel yet
  CHECK(c.start_demonstration() == Status::kBusy);
  std::size_t work = 99;
  CHECK(ok(c.background_step(config::kEncodeSamplesPerSlice, work)));  // drops the job
  CHECK_EQUAL(0u, work);
  CHECK_FALSE(c.learning_pending());
  CHECK_FALSE(c.has_skill());
  (void)r->tick_alone();
  CHECK(ok(c.start_demonstration()));
}

// The threaded tests run in the optimised builds (Release, and ThreadSanitizer, which is what judges them);
// the unoptimised sanitizer build runs the single-context tests above.
#ifdef NDEBUG
TEST(LearningHandoff, ABackgroundThreadLearnsTheSameSkillAsTheSchedule) {
  auto a = demonstrated();
  for (int i = 0; i < 20000 && a->controller.state() == ControllerState::kEncoding; ++i) (void)a->tick();
  CHECK(a->controller.state() == ControllerState::kReady);
  std::unique_ptr<Blob> expected(new Blob), got(new Blob);
  blob_of(a->controller.skill(), *expected);

  auto b = demonstrated();
  {
    BackgroundThread background(b->controller);
    for (int i = 0; i < 2000000 && b->controller.state() == ControllerState::kEncoding; ++i) (void)b->tick_alone();
    CHECK(b->controller.state() == ControllerState::kReady);
    CHECK(background.units() > 10);
    // A repetition with the background running beside the tick: Adapting ends with the updated skill.
    Status s = Status::kBusy;
    for (int i = 0; i < 1000 && s == Status::kBusy; ++i) s = b->controller.start_repetition();
    CHECK(ok(s));
    for (int i = 0; i < 2000000 && b->controller.state() != ControllerState::kReady; ++i) {
      (void)b->tick_alone();
      CHECK(b->controller.state() != ControllerState::kFaulted);
    }
    CHECK(b->controller.state() == ControllerState::kReady);
    CHECK_EQUAL(1u, b->controller.skill().repetitions);
  }
  // The first skill, before the repetition, is the same bit for bit: re-encode it from b's demonstration.
  auto c = demonstrated();
  {
    BackgroundThread background(c->controller);
    for (int i = 0; i < 2000000 && c->controller.state() == ControllerState::kEncoding; ++i) (void)c->tick_alone();
  }
  blob_of(c->controller.skill(), *got);
  CHECK_EQUAL(expected->size, got->size);
  CHECK(std::memcmp(expected->bytes, got->bytes, expected->size) == 0);
}

// Aborts at many points of the job while the background thread works: an aborted encoding never publishes,
// the next demonstration waits until the background has dropped the job, and the last encoding completes.
TEST(LearningHandoff, AbortsWhileTheBackgroundWorksLeaveNoTrace) {
  auto r = demonstrated();
  Controller& c = r->controller;
  BackgroundThread background(c);
  for (int round = 0; round < 6; ++round) {
    for (int i = 0; i < 9 * round && c.state() == ControllerState::kEncoding; ++i) (void)r->tick_alone();
    const bool encoding = c.state() == ControllerState::kEncoding;
    const bool had_skill = c.has_skill();
    if (encoding) {
      CHECK(ok(c.abort()));
      CHECK_EQUAL(had_skill, c.has_skill());  // an aborted encoding never publishes
    }
    Status s = Status::kBusy;
    for (int i = 0; i < 10000000 && s == Status::kBusy; ++i) s = c.start_demonstration();
    CHECK(ok(s));
    for (int i = 0; i < 600; ++i) (void)r->tick_alone(guide(*r, r->start + Vec3(0, -0.04 * i / 600.0, 0)));
    CHECK(ok(c.stop_demonstration()));
  }
  for (int i = 0; i < 2000000 && c.state() == ControllerState::kEncoding; ++i) (void)r->tick_alone();
  CHECK(c.state() == ControllerState::kReady);
  std::unique_ptr<Blob> b(new Blob);
  blob_of(c.skill(), *b);  // finite and complete
  CHECK(b->size == skill_blob_size());
}
#endif  // NDEBUG
