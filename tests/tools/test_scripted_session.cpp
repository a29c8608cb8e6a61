// The scripted session's pieces (coop/tools/scripted_session.hpp): the session's steps as the simulators parse
// them, and the person on a plant: what it refuses, what it does when told.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "coop/hal/sim/model_plant.hpp"
#include "coop/tools/scripted_session.hpp"

using namespace coop;
using namespace coop::tools::session;

TEST_GROUP(SessionSteps){};

TEST(SessionSteps, StepsAndCountsAreParsedStrictly) {
  std::vector<SessionStep> steps;
  std::string why;
  CHECK(parse_session("demonstrate,repeat:2,save,quit,repeat,status,quit", steps, why));
  CHECK_EQUAL(7u, steps.size());
  STRCMP_EQUAL("repeat", steps[1].verb.c_str());
  CHECK_EQUAL(2, steps[1].count);
  CHECK_EQUAL(1, steps[4].count);
  const std::vector<SessionStep> before = steps;
  for (const char* bad : {"", "demonstrate,,quit", "repeat:0", "repeat:101", "repeat:2x", "repeat:-1", "dance",
                          "save:2", "quit,"}) {
    CHECK_FALSE_TEXT(parse_session(bad, steps, why), bad);
    CHECK_FALSE(why.empty());
    CHECK_EQUAL(before.size(), steps.size());  // unchanged on error
  }
  CHECK(!parse_session("repeat:2x", steps, why));
  CHECK(why.find("repeat:2x") != std::string::npos);
}

TEST_GROUP(SessionPerson) {
  std::unique_ptr<hal::sim::ModelPlant> plant{new hal::sim::ModelPlant};
  std::unique_ptr<Person> person{new Person};
  experiment::Scenario scenario;
  hal::sim::SceneParams scene;
  void setup() override {
    scenario.plant = "model";
    scene = experiment::scene_params(scenario);
    CHECK(ok(plant->configure(scene)));
    Vec14 q;
    q << scene.model.q_home[0], scene.model.q_home[1];
    CHECK(ok(plant->reset(q)));
    CHECK(ok(person->configure(scenario, scene, 3.0)));
  }
};

TEST(SessionPerson, ABadReturnDurationIsRefused) {
  Person p;
  CHECK(p.configure(scenario, scene, 0.0) == Status::kInvalidArgument);
  CHECK(p.configure(scenario, scene, NAN) == Status::kInvalidArgument);
}

TEST(SessionPerson, CarryingBackBeforeADemonstrationIsAnErrorNotAGuess) {
  person->request(PersonTask::kCarryBack);
  person->step(*plant);
  CHECK_EQUAL(1u, person->requests_taken());
  STRCMP_CONTAINS("carry back before a demonstration", person->error());
  CHECK_FALSE(person->carried_back());
}

TEST(SessionPerson, TheDemonstrationIsGuidedAndEachPhaseIsReportedWhenItEnds) {
  person->request(PersonTask::kDemonstrate);
  // the plate held where it is (no motor torque would drop it: the test looks at the person's force only)
  for (int i = 0; i < 500; ++i) person->step(*plant);
  STRCMP_EQUAL("", person->error());
  CHECK_FALSE(person->demonstration_finished());  // 0.5 s into a 12 s demonstration
  CHECK_EQUAL(0u, person->phases());
  person->robot_stopped();
  person->request(PersonTask::kIdle);
  person->step(*plant);
  CHECK_EQUAL(1u, person->phases());
  const PersonPhaseResult& r = person->phase(0);
  CHECK(r.task == PersonTask::kDemonstrate);
  DOUBLES_EQUAL(0.5, r.duration_s, 1e-9);
  CHECK(r.human_effort_Ns > 0 && std::isfinite(r.human_effort_Ns));  // the hand pulls the plate along its path
  CHECK(r.human_peak_force_N <= scenario.coworker_max_force_N + 1e-9);
  CHECK(std::isfinite(r.final_error_m) && r.final_error_m > 0.1);  // the hole is far from the rod at the start
}

TEST_GROUP(DemonstrationEnd){};

TEST(DemonstrationEnd, ThePersonsClockDecidesAndOnlyARealMotionDelaysIt) {
  using experiment::DemonstrationEnd;
  const double dt = 0.001;
  auto ticks_to_end = [&](DemonstrationEnd& e, double speed) {
    int n = 0;
    while (!e.step(true, speed, dt) && n < 100000) ++n;
    return n + 1;
  };
  DemonstrationEnd e;
  // the intention still on its way: never done, however still the plate is
  for (int i = 0; i < 2000; ++i) CHECK(!e.step(false, 0.0, dt));
  // done kRest_s after the intention arrived, whether the plate rests or creeps below kMoveSpeed
  CHECK_EQUAL(500, ticks_to_end(e, 0.0));
  e.reset();
  CHECK_EQUAL(500, ticks_to_end(e, 0.006));
  // a creep at the old 5 mm/s threshold, crossing it back and forth, ends on the same tick
  e.reset();
  int n = 0;
  while (!e.step(true, (n % 7 < 3) ? 0.0055 : 0.0045, dt)) ++n;
  CHECK_EQUAL(500, n + 1);
  // a real motion at the end delays it until the plate is slower again
  e.reset();
  for (int i = 0; i < 499; ++i) CHECK(!e.step(true, 0.002, dt));
  for (int i = 0; i < 100; ++i) CHECK(!e.step(true, 0.012, dt));
  CHECK(e.step(true, 0.002, dt));
  // the intention moving again starts the count again
  e.reset();
  for (int i = 0; i < 300; ++i) CHECK(!e.step(true, 0.002, dt));
  CHECK(!e.step(false, 0.002, dt));
  CHECK_EQUAL(500, ticks_to_end(e, 0.002));
  // a non-finite speed is never slow enough
  e.reset();
  for (int i = 0; i < 1000; ++i) CHECK(!e.step(true, NAN, dt));
}

TEST_GROUP(SessionStatus){};

TEST(SessionStatus, TheRepetitionCounterIsReadFromCoopRunsStatusOnly) {
  std::uint32_t n = 7;
  CHECK(status_repetition(
      "ok status: ready, repetition 4, x 0.126, nu 0.94, k_n/k_b/k_t 100/100/100 N/m, arms commanding/commanding, "
      "cycle 40963",
      n));
  LONGS_EQUAL(4, n);
  CHECK(status_repetition("ok status: faulted, repetition 12, x 0.8, fault: an arm stopped", n));
  LONGS_EQUAL(12, n);
  n = 7;
  CHECK_FALSE(status_repetition("ok status: no cycle yet", n));
  CHECK_FALSE(status_repetition("error status: ready, repetition 4, x 0", n));
  CHECK_FALSE(status_repetition("ok status: ready, repetition -1, x 0", n));
  CHECK_FALSE(status_repetition("ok status: ready, repetition 4x, x 0", n));
  CHECK_FALSE(status_repetition("ok status: ready, repetition 99999999999, x 0", n));
  LONGS_EQUAL(7, n);  // untouched when refused
}
