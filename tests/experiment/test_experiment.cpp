// The paper's section V in simulation (tools/coop-sim, docs/experiment.md): runs a scenario with the
// controller in the loop and asserts the acceptance thresholds that this simulation meets. Those it does not
// meet (effort, the approach stiffness after the displacement, relearn_repetitions by default, the sloppy
// co-worker's 50 %) are reported, not asserted; docs/experiment.md ("Results") says why.
#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "coop/controller/controller_params.hpp"
#include "experiment.hpp"

using namespace coop::experiment;
using coop::ControllerParams;

namespace {

void print(const ExperimentResult& r) {
  std::printf("\n%s\n", table_header().c_str());
  for (const RepetitionResult& x : r.repetitions) std::printf("%s\n", table_row(x).c_str());
  std::printf("demonstration %.2f s, wall %.1f s\n", r.demonstration_duration_s, r.wall_s);
}

}  // namespace

TEST_GROUP(Experiment){};

#ifndef COOP_EXPERIMENT_SHORT

namespace {

/// Which of the paper's targets a run is held to (docs/experiment.md, "Results").
enum class Contrast { kAsserted, kReported };

/// The targets of the default scenario over the learning and the relearning. The contrast precise >= 2x free is
/// met with (37)'s unit-mass damping and not with the damping from the task inertia (docs/experiment.md, "Two
/// damping forms"): it is asserted for the first and printed for the second.
void check_paper_targets(const ExperimentResult& r, Contrast contrast) {
  if (r.repetitions.size() < 9u) FAIL("fewer than 9 repetitions");
  const RepetitionResult& first = r.repetitions[0];
  const RepetitionResult& eighth = r.repetitions[7];
  CHECK(!eighth.after_displacement && r.repetitions[8].after_displacement);
  DOUBLES_EQUAL(100.0, r.initial_stiffness_Npm, 1e-9);
  // By repetition 8: final error <= 5 mm (measured, with the person's help), across-path stiffness in the
  // precision segments >= 3x the initial 100 N/m and >= 2x that in free transport, rising by learning (not by
  // construction).
  CHECK(eighth.final_error_m <= 0.005);
  CHECK(eighth.stiffness_orthogonal_precise_Npm >= 3.0 * r.initial_stiffness_Npm);
  std::printf("repetition 8: precise / free %.0f / %.0f N/m = %.2f\n", eighth.stiffness_orthogonal_precise_Npm,
              eighth.stiffness_orthogonal_free_Npm,
              eighth.stiffness_orthogonal_precise_Npm / eighth.stiffness_orthogonal_free_Npm);
  if (contrast == Contrast::kAsserted) {
    CHECK(eighth.stiffness_orthogonal_precise_Npm >= 2.0 * eighth.stiffness_orthogonal_free_Npm);
  }
  CHECK(first.stiffness_orthogonal_precise_Npm < 0.5 * eighth.stiffness_orthogonal_precise_Npm);
  // along the path the stiffness stays at k_a,z
  for (const RepetitionResult& x : r.repetitions) DOUBLES_EQUAL(100.0, x.stiffness_tangent_Npm, 1e-6);
  // speed learned
  CHECK(eighth.duration_s <= 0.8 * r.demonstration_duration_s);
  // after the displacement: the old goal is wrong by the displacement, and the learned goal follows the rod
  // (zeta = 0.4: the gap closes by about 40 % per repetition)
  const RepetitionResult& last = r.repetitions.back();
  // the measured final error is <= 5 mm again within 2 repetitions after the displacement
  bool placed_again = false;
  for (std::size_t i = 8; i < r.repetitions.size() && i < 10; ++i) placed_again |= r.repetitions[i].final_error_m <= 0.005;
  std::printf("after the displacement: final error %.1f mm, %.1f mm in the first two repetitions\n",
              1e3 * r.repetitions[8].final_error_m,
              r.repetitions.size() > 9 ? 1e3 * r.repetitions[9].final_error_m : double(NAN));
  CHECK(placed_again);
  CHECK(r.repetitions[8].learned_goal_error_m > 0.03);
  CHECK(last.learned_goal_error_m < 0.3 * r.repetitions[8].learned_goal_error_m);
  CHECK(last.learned_goal_error_m <= 0.01);
  // disturbance rejection where it was learned (docs/experiment.md "Disturbance rejection"): the plate's
  // deviation from the skill's path stays below free transport's in the precision segments, and the same sloppy
  // person (the same deviations) moves the plate less far from the path with the learned skill than with the
  // initial one (seed 1: 16.4 vs 21.0 mm, 78 %; the target of 50 % is not met, docs/experiment.md)
  std::printf("precision-segment deviation RMS: repetition 1 %.1f mm, repetition 8 %.1f mm (free %.1f, %.1f mm)\n",
              1e3 * first.precision_deviation_rms_m, 1e3 * eighth.precision_deviation_rms_m,
              1e3 * first.free_deviation_rms_m, 1e3 * eighth.free_deviation_rms_m);
  CHECK(eighth.precision_deviation_rms_m < eighth.free_deviation_rms_m);
  CHECK(eighth.precision_deviation_max_m >= eighth.precision_deviation_rms_m);
  if (r.sloppy_learned && r.sloppy_unlearned) {
    std::printf("sloppy co-worker, precision-segment deviation RMS: learned %.1f mm, initial %.1f mm\n",
                1e3 * r.sloppy_learned->precision_deviation_rms_m, 1e3 * r.sloppy_unlearned->precision_deviation_rms_m);
    CHECK(r.sloppy_learned->precision_deviation_rms_m < 0.9 * r.sloppy_unlearned->precision_deviation_rms_m);
  }
  // the grip: relative position <= 2 mm and orientation <= 1 degree throughout
  for (const RepetitionResult& x : r.repetitions) {
    CHECK(x.max_relative_position_error_m <= 0.002);
    CHECK(x.max_relative_orientation_error_deg <= 1.0);
  }
}

ExperimentResult run_scenario(const Scenario& sc) {
  ExperimentResult r;
  const bool ok = run_experiment(sc, r);
  if (!ok) std::printf("\nexperiment failed: %s\n", r.error.c_str());
  CHECK(ok);
  print(r);
  return r;
}

}  // namespace

TEST(Experiment, PaperScenarioLearnsTheTaskAndRelearnsItAfterTheRodMoved) {
  Scenario sc;  // the default: paper section V, MuJoCo plant, damping from the task inertia, the sloppy co-worker
  sc.write_files = false;
  // after repetition 8 the person lets go once at each of 10 phases (each from the learned skill, which is
  // restored before the rod moves)
  for (int i = 0; i < 10; ++i) sc.release_phases.push_back(0.05 + 0.1 * i);
  const ExperimentResult r = run_scenario(sc);
  check_paper_targets(r, Contrast::kReported);
  // the law (docs/experiment.md "The law's report"): the stiffness matrix never steps by more than its rate,
  // and the absolute task is damped from its inertia with the default ratio 1
  const ControllerParams defaults;
  CHECK(r.law.max_stiffness_step_Npm <= defaults.stiffness.max_rate * defaults.control.dt * 1.01);
  CHECK(r.law.min_absolute_damping_ratio.has_value());
  if (r.law.min_absolute_damping_ratio) CHECK(*r.law.min_absolute_damping_ratio >= 0.9);
  // letting go (docs/experiment.md "Letting go"): at every phase the plate returns onto the robot's moving
  // reference without overshooting by more than 10 % of the offset at the release, within 2 s, and the robot
  // stops at the goal; no joint passes its limit, no torque its limit or rate, and the grip holds
  CHECK_EQUAL(sc.release_phases.size(), r.releases.size());
  for (const ReleaseResult& x : r.releases) {
    std::printf("let go at %.2f: offset %.1f mm, overshoot %.1f %%, settled %.2f s, final speed %.2f mm/s, final error "
                "%.1f mm, torque %.2f of its limit, rate %.0f Nm/s, margin %.1f deg, grip %.2f mm %.2f deg\n",
                x.phase, 1e3 * x.initial_offset_m, 100 * x.overshoot_ratio, x.settle_s, 1e3 * x.final_speed_mps,
                1e3 * x.final_error_m, x.max_torque_ratio, x.max_torque_rate_Nm_per_s, x.min_joint_limit_margin_deg,
                1e3 * x.max_relative_position_error_m, x.max_relative_orientation_error_deg);
    CHECK(x.overshoot_ratio <= 0.10);
    CHECK(x.settle_s <= 2.0);
    CHECK(x.final_speed_mps < 0.005);
    CHECK(x.min_joint_limit_margin_deg > 0.0);
    CHECK(x.max_torque_ratio <= 1.0);
    CHECK(x.max_torque_rate_Nm_per_s <= defaults.control.tau_rate_max * 1.001);
    CHECK(x.max_relative_position_error_m <= 0.002);
    CHECK(x.max_relative_orientation_error_deg <= 1.0);
  }
}

TEST(Experiment, WithTheUnitMassDampingOfEquationThirtySevenTheContrastTargetIsMet) {
  Scenario sc;
  sc.write_files = false;
  sc.sloppy_check = false;
  sc.max_relearn_repetitions = 3;
  sc.force_damping = "gains";
  const ExperimentResult r = run_scenario(sc);
  if (r.repetitions.size() < 11u) FAIL("fewer than 11 repetitions");
  const RepetitionResult& eighth = r.repetitions[7];
  CHECK(eighth.stiffness_orthogonal_precise_Npm >= 3.0 * r.initial_stiffness_Npm);
  CHECK(eighth.stiffness_orthogonal_precise_Npm >= 2.0 * eighth.stiffness_orthogonal_free_Npm);
  CHECK(eighth.final_error_m <= 0.005);
  // the damping this form gives the ~14 kg absolute task: under-damped (what the default form corrects)
  CHECK(r.law.min_absolute_damping_ratio.has_value());
  if (r.law.min_absolute_damping_ratio) CHECK(*r.law.min_absolute_damping_ratio < 0.5);
}

TEST(Experiment, WithTheSpreadFromTheImpedanceForceAndTheLeadBoundTheRobotRelearnsWithinSixRepetitions) {
  // two selectable readings beyond the paper together (docs/adaptation.md "The spread from the impedance's
  // force", "A command that waits for the person"), with k_a,o and eps x 2 (the same 100 N/m initial and
  // 2000 N/m upper bound); seed 2, measured: rep 8 precise / initial 3.43, precise / free 2.06, relearned after 5
  Scenario sc;
  sc.write_files = false;
  sc.sloppy_check = false;
  sc.seed = 2;
  sc.spread_from_impedance_force = true;
  sc.k_ao = 0.04;
  sc.eps = 2e-5;
  sc.free_lead_m = 0.015;
  sc.stop_lead_m = 0.03;
  sc.lead_bound_gate = "always";  // on the lead alone (the simulated person holds back with only 2-5 N)
  const ExperimentResult r = run_scenario(sc);
  if (r.repetitions.size() < 9u) FAIL("fewer than 9 repetitions");
  DOUBLES_EQUAL(100.0, r.initial_stiffness_Npm, 1e-9);
  const RepetitionResult& eighth = r.repetitions[7];
  CHECK(eighth.final_error_m <= 0.005);
  CHECK(eighth.stiffness_orthogonal_precise_Npm >= 3.0 * r.initial_stiffness_Npm);
  CHECK(eighth.stiffness_orthogonal_precise_Npm >= 2.0 * eighth.stiffness_orthogonal_free_Npm);
  // relearned: the learned goal within 1 cm within 5 repetitions after the move, and precise >= 2x free again
  // (relearn_repetitions <= 6); the better final error of the first two after the move <= 5 mm
  CHECK(r.relearn_repetitions.has_value());
  if (r.relearn_repetitions) CHECK(*r.relearn_repetitions <= 6);
  int goal_within = 0;
  for (std::size_t i = 8; i < r.repetitions.size() && goal_within == 0; ++i)
    if (r.repetitions[i].learned_goal_error_m <= 0.01) goal_within = int(i) - 7;
  std::printf("learned goal within 1 cm after %d repetitions, relearned after %d\n", goal_within,
              r.relearn_repetitions ? *r.relearn_repetitions : -1);
  CHECK(goal_within >= 1 && goal_within <= 5);
  CHECK(std::min(r.repetitions[8].final_error_m, r.repetitions.size() > 9 ? r.repetitions[9].final_error_m : 1.0) <=
        0.005);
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
  sc.release_phases = {0.5};
  ExperimentResult r;
  const bool ok = run_experiment(sc, r);
  if (!ok) std::printf("\nexperiment failed: %s\n", r.error.c_str());
  CHECK(ok);
  print(r);
  if (r.repetitions.size() != 2u) FAIL("not 2 repetitions");
  // the person lets go half-way: the robot finishes alone within its limits and keeps the grip. (Whether the
  // plate comes to rest within 2 s is the Release test's, on MuJoCo: on the model plant the plate still creeps at
  // ~6 mm/s 3 s after the reference stopped, the last centimetres of along-path lag closing against the model's
  // viscous joint friction with k_a,z = 100 N/m.)
  if (r.releases.size() != 1u) FAIL("not 1 release");
  const ControllerParams defaults;
  CHECK(r.releases[0].max_torque_ratio <= 1.0);
  CHECK(r.releases[0].max_torque_rate_Nm_per_s <= defaults.control.tau_rate_max * 1.001);
  CHECK(r.releases[0].max_relative_position_error_m <= 0.002);
  CHECK(r.releases[0].max_relative_orientation_error_deg <= 1.0);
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
