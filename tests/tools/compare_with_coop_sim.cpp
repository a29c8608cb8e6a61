// compare_with_coop_sim: coop-run's logs of a scripted session (tools/scripted-session) against coop-sim's
// in-process run of the same scenario, within the tolerances of docs/deployment-config.md ("Scripted sessions").
//
//   compare_with_coop_sim COOP_SIM_DIR SESSION_REPORT COOP_RUN_DIR [COOP_RUN_DIR ...]
//
// COOP_SIM_DIR: coop-sim's output folder (summary.json, demonstration.csv, repetition_NN.csv). SESSION_REPORT: the simulator's
// session report (the person's measurements). COOP_RUN_DIR: coop-run's run folders in order (a restart makes a
// second one); their repetitions together are coop-sim's, by index. The same quantities are computed from both
// sides' phase CSVs the same way. Prints the table; exit 0 when every repetition agrees, 1 when one does not,
// 2 when the inputs are missing or malformed.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "coop/config.hpp"
#include "coop/tools/run_log.hpp"

namespace {

// docs/deployment-config.md, "Scripted sessions". coop-sim runs the scenario over the same emulated KRC in its own
// process, in lock step; the session differs from it only in that the processes meet through the operator's
// commands, which reach the controller a few milliseconds from where coop-sim has them, and in real time.
constexpr double kDurationTolerance = 0.03;      // relative: the cooperating time of a repetition
constexpr double kStiffnessTolerance = 0.05;     // relative: the mean across-path stiffness while cooperating
constexpr double kEffortTolerance = 0.10;        // relative: the person's effort while the robot moves
constexpr double kFinalErrorTolerance_m = 0.001; // absolute: the hole to the rod after the dwell
constexpr double kDemonstrationTolerance = 0.02; // relative: the demonstration's duration
constexpr double kMaxGripError_m = 0.002;        // coop-run's own: the relative position error, any repetition

struct PhaseStats {
  double time_s = 0;  // in the state asked for
  double mean_k_across_Npm = 0;
  bool found = false;
};

bool read_json(const std::string& path, nlohmann::json& j) {
  std::ifstream in(path);
  if (!in) return false;
  j = nlohmann::json::parse(in, nullptr, false);
  return !j.is_discarded();
}

/// One phase-CSV row every kPhaseCsvDecimation control cycles, on both sides. Durations are counted in rows: in a
/// simulator the world advances one period per cycle the controller runs (a stall of either process pauses it),
/// so the controller's cycles are the simulated time, and the rows' wall-clock times would measure the machine.
constexpr double kRow_s = coop::tools::kPhaseCsvDecimation * coop::config::kControlPeriod_s;

/// From a phase CSV: the time in `state` (rows x kRow_s) and the mean (k_n + k_b) / 2 there.
bool phase_stats(const std::string& path, const char* state, PhaseStats& out) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  if (!std::getline(in, line)) return false;
  double k_sum = 0;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    if (f.size() < 15 || f[1] != state) continue;
    k_sum += 0.5 * (std::stod(f[12]) + std::stod(f[13]));
    ++n;
  }
  if (n == 0) return false;
  out.time_s = double(n) * kRow_s;
  out.mean_k_across_Npm = k_sum / double(n);
  out.found = true;
  return true;
}

std::string csv_name(int index) {
  char b[32];
  std::snprintf(b, sizeof b, "repetition_%02d.csv", index);
  return b;
}

bool relative_ok(double a, double ref, double tol) { return std::fabs(a - ref) <= tol * std::fabs(ref); }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: compare_with_coop_sim COOP_SIM_DIR SESSION_REPORT COOP_RUN_DIR [COOP_RUN_DIR ...]\n");
    return 2;
  }
  const std::string sim_dir = argv[1];
  nlohmann::json sim_summary, report;
  if (!read_json(sim_dir + "/summary.json", sim_summary) || !read_json(argv[2], report)) {
    std::fprintf(stderr, "compare_with_coop_sim: cannot read %s/summary.json or %s\n", sim_dir.c_str(), argv[2]);
    return 2;
  }
  // coop-run's repetitions by index, and the folder each is in; the demonstration's folder
  std::map<int, std::string> run_dir_of;
  std::map<int, double> run_grip_error;
  std::string demo_dir;
  for (int i = 3; i < argc; ++i) {
    nlohmann::json s;
    if (!read_json(std::string(argv[i]) + "/summary.json", s)) {
      std::fprintf(stderr, "compare_with_coop_sim: cannot read %s/summary.json\n", argv[i]);
      return 2;
    }
    if (demo_dir.empty() && std::ifstream(std::string(argv[i]) + "/demonstration.csv")) demo_dir = argv[i];
    for (const auto& r : s["repetitions"]) {
      run_dir_of[r["index"].get<int>()] = argv[i];
      run_grip_error[r["index"].get<int>()] = r["max_relative_position_error_m"].get<double>();
    }
  }
  std::map<int, nlohmann::json> person;
  for (const auto& p : report["phases"])
    if (p["task"] == "guide") person[p["index"].get<int>()] = p;

  bool good = true;
  PhaseStats demo_run, demo_sim;
  const bool have_demo = !demo_dir.empty() && phase_stats(demo_dir + "/demonstration.csv", "demonstrating", demo_run) &&
                         phase_stats(sim_dir + "/demonstration.csv", "demonstrating", demo_sim);
  const bool demo_ok = have_demo && relative_ok(demo_run.time_s, demo_sim.time_s, kDemonstrationTolerance);
  good = good && demo_ok;
  std::printf("demonstration: coop-run %.2f s, coop-sim %.2f s (within %.0f %%: %s)\n", demo_run.time_s,
              demo_sim.time_s, 100 * kDemonstrationTolerance, demo_ok ? "yes" : "NO");
  std::printf("%4s  %15s  %17s  %17s  %15s  %9s  %s\n", "rep", "cooperating [s]", "k across [N/m]",
              "final error [mm]", "effort [Ns]", "grip [mm]", "agrees");
  std::printf("%4s  %15s  %17s  %17s  %15s  %9s\n", "", "run / sim", "run / sim", "session / sim", "session / sim", "run");
  int compared = 0;
  for (const auto& r : sim_summary["repetitions"]) {
    const int index = r["index"];
    if (!run_dir_of.count(index)) {
      std::printf("%4d  coop-run has no such repetition\n", index);
      good = false;
      continue;
    }
    PhaseStats a, b;
    if (!phase_stats(run_dir_of[index] + "/" + csv_name(index), "cooperating", a) ||
        !phase_stats(sim_dir + "/" + csv_name(index), "cooperating", b)) {
      std::printf("%4d  a phase CSV is missing or has no cooperating rows\n", index);
      good = false;
      continue;
    }
    if (!person.count(index)) {
      std::printf("%4d  the session report has no such repetition\n", index);
      good = false;
      continue;
    }
    const double err = person[index]["final_error_m"], err_sim = r["final_error_m"];
    const double effort = person[index]["human_effort_Ns"], effort_sim = r["human_effort_Ns"];
    const double grip = run_grip_error[index];
    const bool agrees = relative_ok(a.time_s, b.time_s, kDurationTolerance) &&
                        relative_ok(a.mean_k_across_Npm, b.mean_k_across_Npm, kStiffnessTolerance) &&
                        std::fabs(err - err_sim) <= kFinalErrorTolerance_m &&
                        relative_ok(effort, effort_sim, kEffortTolerance) && grip <= kMaxGripError_m;
    good = good && agrees;
    ++compared;
    std::printf("%4d  %6.2f / %6.2f  %7.1f / %7.1f  %7.2f / %7.2f  %6.1f / %6.1f  %9.3f  %s\n", index, a.time_s,
                b.time_s, a.mean_k_across_Npm, b.mean_k_across_Npm, 1e3 * err, 1e3 * err_sim, effort, effort_sim,
                1e3 * grip, agrees ? "yes" : "NO");
  }
  std::printf("tolerances: cooperating %.0f %%, k across %.0f %%, final error %.1f mm, effort %.0f %%, grip <= %.1f mm\n",
              100 * kDurationTolerance, 100 * kStiffnessTolerance, 1e3 * kFinalErrorTolerance_m, 100 * kEffortTolerance,
              1e3 * kMaxGripError_m);
  if (compared == 0) good = false;
  std::printf("compare_with_coop_sim: %s\n", good ? "agrees" : "DOES NOT AGREE");
  return good ? 0 : 1;
}
