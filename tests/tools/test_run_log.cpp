// The logs tools/plot reads (coop/tools/run_log.hpp): a run's rows split into demonstration.csv and one
// repetition_NN.csv per repetition, every decimation-th row, summary.json with the repetitions; and tools/plot
// drawing the figures from such a run unchanged (when gnuplot is installed).
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../runtime/temp_dir.hpp"
#include "coop/tools/run_log.hpp"

using coop::tools::PhaseLog;
using coop::tools::PhaseRow;

namespace {

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(f, l);) out.push_back(l);
  return out;
}

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

std::string text_of(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// A run like the robot's: idle, a demonstration, encoding, ready, two repetitions (cooperating, adapting).
void feed_run(PhaseLog& log) {
  double t = 0.0;
  auto rows = [&](const char* state, int n, std::uint32_t rep, double k_across, double k_along) {
    for (int i = 0; i < n; ++i) {
      PhaseRow r;
      r.t_s = t;
      r.state = state;
      r.x = std::exp(-0.5 * double(i) / double(n));
      r.p_desired[0] = 0.5 + 0.001 * i;
      r.p_measured[0] = 0.5 + 0.001 * i - 0.002;  // 2 mm behind
      r.k_path[0] = r.k_path[1] = k_across;
      r.k_path[2] = k_along;
      r.v_a = 0.1;
      r.e_rp_m = 0.001 * (rep + 1);
      log.add(r, rep);
      t += 0.001;
    }
  };
  rows("idle", 50, 1, 0, 0);
  rows("demonstrating", 1000, 1, 0, 0);
  rows("encoding", 30, 1, 100, 100);
  rows("ready", 20, 1, 100, 100);
  rows("cooperating", 2000, 1, 300, 100);
  rows("adapting", 10, 1, 300, 100);
  rows("ready", 20, 2, 100, 100);
  rows("cooperating", 1500, 2, 500, 100);
  rows("ready", 20, 3, 100, 100);
}

}  // namespace

TEST_GROUP(RunLog){};

TEST(RunLog, PhasesAreSplitIntoTheFilesToolsPlotReadsWithUnknownValuesAsNan) {
  coop::test::TempDir dir("coop-run-log");
  PhaseLog log;
  CHECK(log.open(dir.path, 10, "test"));
  feed_run(log);
  CHECK(log.finish());

  const std::vector<std::string> demo = lines_of(dir.file("demonstration.csv"));
  CHECK_EQUAL(std::string(coop::tools::kPhaseCsvHeader), demo.at(0) + "\n");
  CHECK_EQUAL(1u + 100u, demo.size());  // 1000 rows at 1 in 10
  const std::vector<std::string> rep1 = lines_of(dir.file("repetition_01.csv"));
  CHECK_EQUAL(1u + 201u, rep1.size());  // 2010 rows (cooperating and adapting) at 1 in 10
  const std::vector<std::string> rep2 = lines_of(dir.file("repetition_02.csv"));
  CHECK_EQUAL(1u + 150u, rep2.size());
  std::ifstream none(dir.file("repetition_03.csv"));
  CHECK_FALSE(none.good());  // Ready with the next index is no repetition

  const std::vector<std::string> header = fields(demo.at(0));
  const std::vector<std::string> row = fields(rep1.at(1));
  CHECK_EQUAL(header.size(), row.size());
  CHECK_EQUAL(29u, row.size());
  CHECK_EQUAL(std::string("cooperating"), row.at(1));
  DOUBLES_EQUAL(300.0, std::atof(row.at(12).c_str()), 1e-9);  // k_n: tools/plot's column 13
  DOUBLES_EQUAL(0.0, std::atof(row.at(3).c_str()), 1e-9);      // s_nominal = ln(1/x)/alpha_x at x = 1
  CHECK(row.at(15).find("nan") != std::string::npos);          // the person's force: unknown
  CHECK_EQUAL(std::string("-1"), row.at(27));
  CHECK_EQUAL(std::string("none"), row.at(28));

  const std::vector<coop::tools::PhaseSummary>& reps = log.repetitions();
  CHECK_EQUAL(2u, reps.size());
  CHECK_EQUAL(1u, reps[0].index);
  CHECK_EQUAL(2u, reps[1].index);
  DOUBLES_EQUAL(2.009, reps[0].duration_s, 1e-9);
  DOUBLES_EQUAL(1.499, reps[1].duration_s, 1e-9);
  DOUBLES_EQUAL(300.0, reps[0].mean_k_across_Npm, 1e-9);  // the cooperating rows only
  DOUBLES_EQUAL(500.0, reps[1].mean_k_across_Npm, 1e-9);
  DOUBLES_EQUAL(0.002, reps[0].final_position_error_m, 1e-9);
  DOUBLES_EQUAL(0.003, reps[1].max_relative_position_error_m, 1e-12);
  DOUBLES_EQUAL(0.999, log.demonstration_duration_s(), 1e-9);
  const std::string summary = text_of(dir.file("summary.json"));
  CHECK(summary.find("\"index\": 1, \"after_displacement\": false") != std::string::npos);
  CHECK(summary.find("\"index\": 2, \"after_displacement\": false") != std::string::npos);
  CHECK(summary.find("nan") == std::string::npos);  // JSON has no NaN
}

TEST(RunLog, ToolsPlotDrawsTheFiguresOfARunLogUnchanged) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) return;  // tools/bootstrap installs gnuplot-nox
  coop::test::TempDir dir("coop-run-plot");
  PhaseLog log;
  CHECK(log.open(dir.path, 10, "test"));
  feed_run(log);
  CHECK(log.finish());
  const std::string cmd = std::string("bash ") + COOP_SOURCE_DIR + "/tools/plot '" + dir.path + "' > /dev/null 2>&1";
  CHECK_EQUAL(0, std::system(cmd.c_str()));
  for (const char* fig : {"fig4_paths_before.png", "fig6_gains_before.png"}) {
    std::ifstream f(dir.file(fig), std::ios::binary);
    CHECK(f.good());
    f.seekg(0, std::ios::end);
    CHECK(f.tellg() > 10000);  // a drawn figure, not an empty canvas
  }
}
