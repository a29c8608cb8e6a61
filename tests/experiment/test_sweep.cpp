// coop-sim --seeds (tools/coop-sim/sweep.hpp): the seed list, the target metrics of a summary, and the
// statistics over seeds.
#include <CppUTest/TestHarness.h>

#include <string>
#include <vector>

#include "sweep.hpp"

using coop::experiment::parse_seeds;
using coop::experiment::sweep_json;
using coop::experiment::target_metrics;
using nlohmann::json;

namespace {

json repetition(bool moved, double final_error, double goal_error, double precise, double free, double effort,
                double approach) {
  return {{"after_displacement", moved},
          {"duration_s", 8.0},
          {"final_error_m", final_error},
          {"learned_goal_error_m", goal_error},
          {"human_effort_Ns", effort},
          {"stiffness_orthogonal_precise_Npm", precise},
          {"stiffness_orthogonal_free_Npm", free},
          {"stiffness_orthogonal_min_final_approach_Npm", approach},
          {"max_relative_position_error_m", 0.001},
          {"max_relative_orientation_error_deg", 0.1},
          {"precision_deviation_rms_m", 0.005}};
}

json summary(double final8, double sloppy_learned) {
  json reps = json::array();
  reps.push_back(repetition(false, 0.003, 0.001, 100, 100, 100, 50));
  reps.push_back(repetition(false, final8, 0.001, 300, 150, 80, 60));
  reps.push_back(repetition(true, 0.006, 0.05, 250, 150, 150, 30));
  reps.push_back(repetition(true, 0.004, 0.009, 250, 150, 150, 30));
  return {{"repetitions", reps},
          {"initial_stiffness_Npm", 100.0},
          {"demonstration_duration_s", 16.0},
          {"relearn_repetitions", nullptr},
          {"sloppy_precision_deviation_rms_m", {{"learned", sloppy_learned}, {"unlearned", 0.02}}},
          {"sloppy_precision_tracking_across_rms_m", {{"learned", 0.012}, {"unlearned", 0.016}}},
          {"yield_after_displacement",
           {{"stiffness_ratio", 0.9}, {"delay_s", nullptr}, {"stiffness_ratio_at_start", 0.6}, {"delay_at_start_s", 0.3},
            {"earlier_ratio_at_start", 0.4}}}};
}

}  // namespace

TEST_GROUP(Sweep){};

TEST(Sweep, SeedListsAndRanges) {
  std::vector<std::uint64_t> s;
  std::string error;
  CHECK(parse_seeds("1-5", s, error));
  CHECK((s == std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
  CHECK(parse_seeds("7,2,10-11", s, error));
  CHECK((s == std::vector<std::uint64_t>{7, 2, 10, 11}));
  for (const char* bad : {"", "0", "5-1", "1,,2", "a", "1-", "-3", "2,2", "1-2000", "3-4,4"}) {
    const std::vector<std::uint64_t> before = s;
    CHECK_FALSE(parse_seeds(bad, s, error));
    CHECK(s == before);  // untouched
    CHECK(error.rfind("--seeds: ", 0) == 0);
  }
}

TEST(Sweep, TargetMetricsOfASummary) {
  const json m = target_metrics(summary(0.002, 0.01));
  DOUBLES_EQUAL(0.002, m.at("final_error_m").get<double>(), 0);
  DOUBLES_EQUAL(3.0, m.at("precise_over_initial").get<double>(), 1e-12);
  DOUBLES_EQUAL(2.0, m.at("precise_over_free").get<double>(), 1e-12);
  DOUBLES_EQUAL(0.5, m.at("duration_over_demonstration").get<double>(), 1e-12);
  DOUBLES_EQUAL(0.8, m.at("effort_ratio").get<double>(), 1e-12);
  DOUBLES_EQUAL(0.5, m.at("sloppy_deviation_ratio").get<double>(), 1e-12);
  DOUBLES_EQUAL(0.75, m.at("sloppy_tracking_across_ratio").get<double>(), 1e-12);
  DOUBLES_EQUAL(0.9, m.at("yield_stiffness_ratio").get<double>(), 0);
  CHECK(m.at("yield_delay_s").is_null());  // never <= 0.5
  DOUBLES_EQUAL(0.6, m.at("yield_stiffness_ratio_at_start").get<double>(), 0);
  DOUBLES_EQUAL(0.3, m.at("yield_delay_at_start_s").get<double>(), 0);
  DOUBLES_EQUAL(0.4, m.at("yield_earlier_ratio_at_start").get<double>(), 0);
  DOUBLES_EQUAL(0.004, m.at("moved_best_final_error_2_m").get<double>(), 0);  // the better of the first two
  DOUBLES_EQUAL(0.5, m.at("moved_approach_stiffness_ratio").get<double>(), 1e-12);
  LONGS_EQUAL(2, m.at("goal_within_1cm_repetitions").get<int>());  // 9 mm in the second after the move
  CHECK(m.at("relearn_repetitions").is_null());
  DOUBLES_EQUAL(0.001, m.at("grip_max_m").get<double>(), 0);
  // a summary from before the tracking error and the fixed-position yield were reported: no such metrics
  json older = summary(0.002, 0.01);
  older.erase("sloppy_precision_tracking_across_rms_m");
  older["yield_after_displacement"] = {{"stiffness_ratio", 0.9}, {"delay_s", 1.2}};
  const json m_older = target_metrics(older);
  CHECK(m_older.at("sloppy_tracking_across_ratio").is_null());
  CHECK(m_older.at("yield_stiffness_ratio_at_start").is_null());
  CHECK(m_older.at("yield_earlier_ratio_at_start").is_null());
  DOUBLES_EQUAL(1.2, m_older.at("yield_delay_s").get<double>(), 0);
}

TEST(Sweep, MinMedianMaxOverTheSeedsThatHaveTheMetric) {
  const std::vector<std::uint64_t> seeds{1, 2, 3, 4};
  std::vector<json> summaries{summary(0.004, 0.01), summary(0.001, 0.02), json(nullptr), summary(0.002, 0.015)};
  const json sw = sweep_json(seeds, summaries, {0, 0, 1, 0});
  const json& f = sw.at("metrics").at("final_error_m");
  LONGS_EQUAL(3, f.at("count").get<int>());  // seed 3 failed
  DOUBLES_EQUAL(0.001, f.at("min").get<double>(), 0);
  DOUBLES_EQUAL(0.002, f.at("median").get<double>(), 0);
  DOUBLES_EQUAL(0.004, f.at("max").get<double>(), 0);
  DOUBLES_EQUAL(0.004, f.at("per_seed").at("1").get<double>(), 0);
  CHECK(sw.at("runs").at(2).at("summary").is_null());
  LONGS_EQUAL(1, sw.at("runs").at(2).at("exit_code").get<int>());
  // an even count: the mean of the middle two
  const json sw2 = sweep_json({1, 2}, {summary(0.004, 0.01), summary(0.001, 0.02)}, {0, 0});
  DOUBLES_EQUAL(0.0025, sw2.at("metrics").at("final_error_m").at("median").get<double>(), 1e-15);
  // a metric no seed has: no statistics
  CHECK(sw.at("metrics").at("relearn_repetitions").at("median").is_null());
}
