// coop-sim --seeds (sweep.hpp).
#include "sweep.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

extern char** environ;

namespace coop::experiment {

namespace {

bool parse_number(const std::string& text, std::uint64_t& value) {
  if (text.empty() || text.size() > 19 || text.find_first_not_of("0123456789") != std::string::npos) return false;
  value = std::stoull(text);
  return value >= 1 && value <= (std::uint64_t(1) << 63);
}

nlohmann::json number_or_null(bool has, double value) { return has ? nlohmann::json(value) : nlohmann::json(nullptr); }

double at(const nlohmann::json& j, const char* key) { return j.at(key).get<double>(); }

/// learned / unlearned of a sloppy pair {learned, unlearned}; null unless it is such a pair of numbers and
/// unlearned > 0 (null too for a summary written before the pair existed).
nlohmann::json learned_over_unlearned(const nlohmann::json& pair) {
  const bool both = pair.is_object() && pair.value("learned", nlohmann::json()).is_number() &&
                    pair.value("unlearned", nlohmann::json()).is_number();
  const bool has = both && pair.at("unlearned").get<double>() > 0;
  return number_or_null(has, has ? pair.at("learned").get<double>() / pair.at("unlearned").get<double>() : 0);
}

/// j[key] when j is an object that has it, else null (summaries written before the key existed).
nlohmann::json field_or_null(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) ? j.at(key) : nlohmann::json(nullptr);
}

}  // namespace

bool parse_seeds(const std::string& spec, std::vector<std::uint64_t>& seeds, std::string& error) {
  std::vector<std::uint64_t> out;
  std::size_t start = 0;
  while (start <= spec.size()) {
    const std::size_t comma = std::min(spec.find(',', start), spec.size());
    const std::string part = spec.substr(start, comma - start);
    const std::size_t dash = part.find('-');
    std::uint64_t first = 0, last = 0;
    const bool good = dash == std::string::npos
                          ? parse_number(part, first) && (last = first, true)
                          : parse_number(part.substr(0, dash), first) && parse_number(part.substr(dash + 1), last);
    if (!good || last < first) {
      error = "--seeds: '" + part + "' is not a seed (1, 2, ...) or a range FIRST-LAST with FIRST <= LAST";
      return false;
    }
    if (last - first >= 1000 || out.size() + (last - first + 1) > 1000) {
      error = "--seeds: at most 1000 seeds";
      return false;
    }
    for (std::uint64_t s = first; s <= last; ++s) {
      if (std::find(out.begin(), out.end(), s) != out.end()) {
        error = "--seeds: seed " + std::to_string(s) + " is given twice";
        return false;
      }
      out.push_back(s);
    }
    start = comma + 1;
  }
  seeds = out;
  return true;
}

nlohmann::json target_metrics(const nlohmann::json& summary) {
  nlohmann::json m = nlohmann::json::object();
  const nlohmann::json& reps = summary.at("repetitions");
  std::vector<const nlohmann::json*> main, moved;
  for (const nlohmann::json& r : reps) (r.at("after_displacement").get<bool>() ? moved : main).push_back(&r);
  if (main.empty()) return m;
  const nlohmann::json& first = *main.front();
  const nlohmann::json& last = *main.back();
  const double free = at(last, "stiffness_orthogonal_free_Npm");
  m["final_error_m"] = at(last, "final_error_m");
  m["precise_over_initial"] = at(last, "stiffness_orthogonal_precise_Npm") / at(summary, "initial_stiffness_Npm");
  m["precise_over_free"] = number_or_null(free > 0, at(last, "stiffness_orthogonal_precise_Npm") / free);
  m["duration_over_demonstration"] = at(last, "duration_s") / at(summary, "demonstration_duration_s");
  m["effort_ratio"] = at(last, "human_effort_Ns") / at(first, "human_effort_Ns");
  m["precision_deviation_rms_m"] = at(last, "precision_deviation_rms_m");
  double grip_m = 0, grip_deg = 0;
  for (const nlohmann::json& r : reps) {
    grip_m = std::max(grip_m, at(r, "max_relative_position_error_m"));
    grip_deg = std::max(grip_deg, at(r, "max_relative_orientation_error_deg"));
  }
  m["grip_max_m"] = grip_m;
  m["grip_max_deg"] = grip_deg;
  const nlohmann::json& dev = summary.at("sloppy_precision_deviation_rms_m");
  const bool sloppy = dev.at("learned").is_number() && dev.at("unlearned").is_number();
  m["sloppy_deviation_learned_m"] = sloppy ? dev.at("learned") : nlohmann::json(nullptr);
  m["sloppy_deviation_unlearned_m"] = sloppy ? dev.at("unlearned") : nlohmann::json(nullptr);
  m["sloppy_deviation_ratio"] = learned_over_unlearned(dev);
  m["sloppy_tracking_across_ratio"] = learned_over_unlearned(field_or_null(summary, "sloppy_precision_tracking_across_rms_m"));
  if (!moved.empty()) {
    double best = at(*moved.front(), "final_error_m");
    if (moved.size() > 1) best = std::min(best, at(*moved[1], "final_error_m"));
    m["moved_best_final_error_2_m"] = best;
    const double approach8 = at(last, "stiffness_orthogonal_min_final_approach_Npm");
    m["moved_approach_stiffness_ratio"] =
        number_or_null(approach8 > 0, at(*moved.front(), "stiffness_orthogonal_min_final_approach_Npm") / approach8);
    nlohmann::json goal = nullptr;
    for (std::size_t k = 0; k < moved.size(); ++k)
      if (at(*moved[k], "learned_goal_error_m") <= 0.01) {
        goal = int(k + 1);
        break;
      }
    m["goal_within_1cm_repetitions"] = goal;
  }
  m["effort_along_ratio"] = last.contains("human_effort_along_Ns") && at(first, "human_effort_along_Ns") > 0
                                ? nlohmann::json(at(last, "human_effort_along_Ns") / at(first, "human_effort_along_Ns"))
                                : nlohmann::json(nullptr);
  const nlohmann::json y = summary.value("yield_after_displacement", nlohmann::json(nullptr));
  m["yield_stiffness_ratio"] = field_or_null(y, "stiffness_ratio");
  m["yield_delay_s"] = field_or_null(y, "delay_s");
  m["yield_stiffness_ratio_at_start"] = field_or_null(y, "stiffness_ratio_at_start");
  m["yield_earlier_ratio_at_start"] = field_or_null(y, "earlier_ratio_at_start");
  m["yield_delay_at_start_s"] = field_or_null(y, "delay_at_start_s");
  m["relearn_repetitions"] = summary.at("relearn_repetitions");
  return m;
}

nlohmann::json sweep_json(const std::vector<std::uint64_t>& seeds, const std::vector<nlohmann::json>& summaries,
                          const std::vector<int>& exit_codes) {
  nlohmann::json runs = nlohmann::json::array();
  std::map<std::string, std::vector<std::pair<std::uint64_t, nlohmann::json>>> per_metric;
  std::vector<std::string> order;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    nlohmann::json run = {{"seed", seeds[i]}, {"exit_code", exit_codes[i]}};
    if (summaries[i].is_object()) {
      const nlohmann::json metrics = target_metrics(summaries[i]);
      run["metrics"] = metrics;
      run["summary"] = summaries[i];
      for (auto it = metrics.begin(); it != metrics.end(); ++it) {
        if (!per_metric.count(it.key())) order.push_back(it.key());
        per_metric[it.key()].push_back({seeds[i], it.value()});
      }
    } else {
      run["summary"] = nullptr;
    }
    runs.push_back(run);
  }
  nlohmann::json stats = nlohmann::json::object();
  for (const std::string& key : order) {
    std::vector<double> values;
    nlohmann::json per_seed = nlohmann::json::object();
    for (const auto& [seed, value] : per_metric[key]) {
      per_seed[std::to_string(seed)] = value;
      if (value.is_number()) values.push_back(value.get<double>());
    }
    std::sort(values.begin(), values.end());
    nlohmann::json s = {{"per_seed", per_seed}, {"count", values.size()}};
    if (values.empty()) {
      s["min"] = s["median"] = s["max"] = nullptr;
    } else {
      const std::size_t n = values.size();
      s["min"] = values.front();
      s["max"] = values.back();
      s["median"] = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
    }
    stats[key] = s;
  }
  return {{"seeds", seeds}, {"runs", runs}, {"metrics", stats}};
}

int run_sweep(const SweepConfig& c, nlohmann::json& sweep, std::string& error, void (*report)(const std::string&)) {
  std::error_code ec;
  std::filesystem::create_directories(c.output_dir, ec);
  if (ec) {
    error = "cannot create " + c.output_dir + ": " + ec.message();
    return 1;
  }
  const std::size_t n = c.seeds.size();
  std::vector<int> exit_codes(n, -1);
  std::vector<pid_t> pids(n, -1);
  std::size_t next = 0, running = 0, done = 0;
  auto dir_of = [&](std::size_t i) { return c.output_dir + "/seed-" + std::to_string(c.seeds[i]); };
  while (done < n) {
    while (next < n && running < std::size_t(std::max(c.jobs, 1))) {
      std::vector<std::string> argv_s;
      argv_s.push_back(c.program);
      argv_s.insert(argv_s.end(), c.args.begin(), c.args.end());
      for (const std::string& a : {std::string("--seed"), std::to_string(c.seeds[next]), std::string("--output"),
                                   dir_of(next), std::string("--quiet")})
        argv_s.push_back(a);
      std::vector<char*> argv;
      for (std::string& a : argv_s) argv.push_back(a.data());
      argv.push_back(nullptr);
      const std::string log = dir_of(next) + ".log";
      posix_spawn_file_actions_t fa;
      posix_spawn_file_actions_init(&fa);
      posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
      pid_t pid = -1;
      const int rc = posix_spawn(&pid, c.program.c_str(), &fa, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&fa);
      if (rc != 0) {
        error = "cannot start " + c.program + ": " + std::strerror(rc);
        for (std::size_t i = 0; i < n; ++i)
          if (pids[i] > 0 && exit_codes[i] < 0) (void)::waitpid(pids[i], nullptr, 0);
        return 1;
      }
      pids[next++] = pid;
      ++running;
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      error = std::string("waitpid: ") + std::strerror(errno);
      return 1;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (pids[i] != pid) continue;
      exit_codes[i] = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
      --running;
      ++done;
      if (report)
        report("seed " + std::to_string(c.seeds[i]) + ": exit " + std::to_string(exit_codes[i]) + " (" + dir_of(i) +
               ".log)");
    }
  }
  std::vector<nlohmann::json> summaries(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::ifstream f(dir_of(i) + "/summary.json");
    if (exit_codes[i] != 0 || !f) continue;
    try {
      f >> summaries[i];
    } catch (const std::exception&) {
      summaries[i] = nullptr;
    }
  }
  sweep = sweep_json(c.seeds, summaries, exit_codes);
  std::ofstream out(c.output_dir + "/sweep.json");
  out << sweep.dump(2) << "\n";
  if (!out.good()) {
    error = "cannot write " + c.output_dir + "/sweep.json";
    return 1;
  }
  return std::all_of(exit_codes.begin(), exit_codes.end(), [](int e) { return e == 0; }) ? 0 : 1;
}

}  // namespace coop::experiment
