// The paper's section V in simulation (tools/coop-sim, docs/experiment.md): runs a scenario with the
// controller in the loop and asserts the acceptance thresholds that this simulation meets. Those it does not
// meet (effort, the approach stiffness after the displacement, relearn_repetitions, the sloppy co-worker)
// are reported, not asserted; docs/experiment.md ("Results") says why.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>

#include "experiment.hpp"

using namespace coop::experiment;

namespace {

void print(const ExperimentResult& r) {
  std::printf("\n%s\n", table_header().c_str());
  for (const RepetitionResult& x : r.repetitions) std::printf("%s\n", table_row(x).c_str());
  std::printf("demonstration %.2f s, wall %.1f s\n", r.demonstration_duration_s, r.wall_s);
}

}  // namespace

TEST_GROUP(Experiment){};

#ifndef COOP_EXPERIMENT_SHORT

TEST(Experiment, PaperScenarioLearnsTheTaskAndRelearnsItAfterTheRodMoved) {
  Scenario sc;  // the default: paper section V, MuJoCo plant
  sc.write_files = false;
  sc.sloppy_check = false;
  ExperimentResult r;
  const bool ok = run_experiment(sc, r);
  if (!ok) std::printf("\nexperiment failed: %s\n", r.error.c_str());
  CHECK(ok);
  print(r);
  if (r.repetitions.size() < 9u) FAIL("fewer than 9 repetitions");
  const RepetitionResult& first = r.repetitions[0];
  const RepetitionResult& eighth = r.repetitions[7];
  CHECK(!eighth.after_displacement && r.repetitions[8].after_displacement);
  DOUBLES_EQUAL(100.0, r.initial_stiffness_Npm, 1e-9);
  // By repetition 8 (docs/experiment.md, "Results"): final error <= 5 mm (measured, with the person's help),
  // across-path stiffness in the precision segments >= 3x the initial 100 N/m and >= 2x that in free
  // transport, rising by learning (not by construction).
  CHECK(eighth.final_error_m <= 0.005);
  CHECK(eighth.stiffness_orthogonal_precise_Npm >= 3.0 * r.initial_stiffness_Npm);
  CHECK(eighth.stiffness_orthogonal_precise_Npm >= 2.0 * eighth.stiffness_orthogonal_free_Npm);
  CHECK(first.stiffness_orthogonal_precise_Npm < 0.5 * eighth.stiffness_orthogonal_precise_Npm);
  // along the path the stiffness stays at k_a,z
  for (const RepetitionResult& x : r.repetitions) DOUBLES_EQUAL(100.0, x.stiffness_tangent_Npm, 1e-6);
  // speed learned
  CHECK(eighth.duration_s <= 0.8 * r.demonstration_duration_s);
  // after the displacement: the old goal is wrong by the displacement, and the learned goal follows the rod
  // (zeta = 0.4: the gap closes by about 40 % per repetition)
  const RepetitionResult& last = r.repetitions.back();
  // the measured final error is <= 5 mm again within 3 repetitions after the displacement
  bool placed_again = false;
  for (std::size_t i = 8; i < r.repetitions.size() && i < 11; ++i) placed_again |= r.repetitions[i].final_error_m <= 0.005;
  CHECK(placed_again);
  CHECK(r.repetitions[8].learned_goal_error_m > 0.03);
  CHECK(last.learned_goal_error_m < 0.3 * r.repetitions[8].learned_goal_error_m);
  CHECK(last.learned_goal_error_m <= 0.01);
  // the grip: relative position <= 2 mm and orientation <= 1 degree throughout
  for (const RepetitionResult& x : r.repetitions) {
    CHECK(x.max_relative_position_error_m <= 0.002);
    CHECK(x.max_relative_orientation_error_deg <= 1.0);
  }
}

#else

// Sanitizer build: two repetitions on the model plant, no displacement. What holds from the start.
TEST(Experiment, ShortScenarioOnTheModelPlant) {
  Scenario sc;
  sc.plant = "model";
  sc.repetitions = 2;
  sc.max_relearn_repetitions = 0;
  sc.sloppy_check = false;
  sc.write_files = false;
  ExperimentResult r;
  const bool ok = run_experiment(sc, r);
  if (!ok) std::printf("\nexperiment failed: %s\n", r.error.c_str());
  CHECK(ok);
  print(r);
  if (r.repetitions.size() != 2u) FAIL("not 2 repetitions");
  CHECK(r.demonstration_duration_s >= 1.5 * r.preferred_duration_s);
  for (const RepetitionResult& x : r.repetitions) {
    DOUBLES_EQUAL(100.0, x.stiffness_tangent_Npm, 1e-6);
    CHECK(x.max_relative_position_error_m <= 0.002);
    CHECK(x.max_relative_orientation_error_deg <= 1.0);
    CHECK(x.duration_s < r.demonstration_duration_s);  // the person pulls ahead: faster than demonstrated
  }
  // learning raised the across-path stiffness where the person was precise
  CHECK(r.repetitions[1].stiffness_orthogonal_precise_Npm > r.repetitions[0].stiffness_orthogonal_precise_Npm);
}

#endif
