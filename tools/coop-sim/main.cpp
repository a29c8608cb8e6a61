// coop-sim: the paper's experiment (section V) with the controller in the loop over the simulation HAL.
// Usage: coop-sim [--scenario FILE.json] [options]   (coop-sim --help; docs/experiment.md)
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "coop/tools/cli.hpp"
#include "campaign.hpp"
#include "experiment.hpp"
#include "sweep.hpp"

namespace {

void usage() {
  std::puts(
      "coop-sim: the paper's experiment (Nemec et al. 2016, section V) in simulation\n"
      "usage: coop-sim [--scenario FILE.json] [options]   (options override the file)\n"
      "  --plant mujoco|model     simulated robot (default mujoco)\n"
      "  --transport T            robot port: sim (in process, default), fri (FRI over loopback UDP against\n"
      "                           the emulated KRC), can-fd, can-classic (CANopen), ethercat-udp, ethercat-raw\n"
      "                           (EtherCAT-style), each against the simulated CiA 402 drives; can-fd-factory,\n"
      "                           can-classic-factory: factory-default drives configured by SDO first\n"
      "  --seed N                 co-worker deviations (default 1)\n"
      "  --repetitions N          cooperative repetitions before the displacement (default 8, at most 1000)\n"
      "  --relearn-max N          at most N repetitions after the displacement (default 8)\n"
      "  --displacement M         rod displacement in global y [m] (default -0.10; 0: none)\n"
      "  --sloppy                 the main co-worker is sloppy (as the sloppy co-worker)\n"
      "  --sloppy-scope S         where the sloppy co-worker deviates 5x: near-goal, precision (default), all\n"
      "  --no-sloppy-check        skip the sloppy co-worker runs (learned / initial skill)\n"
      "  --realtime               pace the 1 kHz loop in wall time\n"
      "  --output DIR             output folder (default results/paper-experiment)\n"
      "  --no-files               write nothing (metrics on stdout only)\n"
      "  --quiet                  no progress lines\n"
      "seeds (docs/experiment.md \"Seeds\"): the same run for several co-worker seeds\n"
      "  --seeds LIST             e.g. 1-5 or 1,3,7: one coop-sim per seed, its outputs in DIR/seed-N (--output\n"
      "                           DIR, default results/sweep), and DIR/sweep.json with every summary and the\n"
      "                           min / median / max of each target metric\n"
      "  --jobs N                 runs at once (default: the machine's processors)\n"
      "fault campaign (docs/reliability.md): instead of the experiment, learn the skill and run every fault\n"
      "  --faults FILE.json       run the campaign, write its results to FILE.json (and a table on stdout);\n"
      "                           exit 0 when every run held every invariant, 1 otherwise\n"
      "  --fault-transports LIST  comma-separated: fri, can-fd, can-classic, ethercat-udp, ethercat-raw, sim\n"
      "                           (sim: the person's faults; default fri,can-fd,ethercat-udp,sim)\n"
      "  --fault-phase P          phase progress of the injection, in (0, 1) (default 0.35)\n"
      "  --learn-repetitions N    repetitions that make the learned skill (default 4)\n"
      "  --fault-only TEXT        only the runs whose name contains TEXT (repeatable)\n"
      "JSON keys: the same as scenario.json in the output folder (docs/experiment.md).");
}

/// coop-sim --seeds: the other options go to every run (sweep.hpp).
int sweep_main(int argc, char** argv) {
  using namespace coop::experiment;
  SweepConfig c;
  c.output_dir = "results/sweep";
  c.jobs = int(std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN)));
  std::string error;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--seeds" || a == "--jobs" || a == "--output") {
      if (!has_value) {
        std::fprintf(stderr, "coop-sim: %s needs a value\n", a.c_str());
        return 2;
      }
      const std::string v = argv[++i];
      if (a == "--seeds" && !parse_seeds(v, c.seeds, error)) {
        std::fprintf(stderr, "coop-sim: %s\n", error.c_str());
        return 2;
      }
      if (a == "--jobs") {
        if (v.empty() || v.size() > 3 || v.find_first_not_of("0123456789") != std::string::npos || std::stoi(v) < 1) {
          std::fprintf(stderr, "coop-sim: --jobs: '%s' is not a number of processes (1..999)\n", v.c_str());
          return 2;
        }
        c.jobs = std::stoi(v);
      }
      if (a == "--output") c.output_dir = v;
    } else if (a == "--seed" || a == "--no-files" || a == "--faults" || a == "--quiet") {
      std::fprintf(stderr, "coop-sim: %s does not go with --seeds (each run gets its own seed and folder)\n", a.c_str());
      return 2;
    } else {
      c.args.push_back(a);
    }
  }
  char self[4096];
  const ssize_t len = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (len <= 0) {
    std::fprintf(stderr, "coop-sim: cannot find this program's path (/proc/self/exe)\n");
    return 1;
  }
  self[len] = 0;
  c.program = self;
  std::printf("coop-sim: %zu seeds, %d at once, output %s\n", c.seeds.size(), c.jobs, c.output_dir.c_str());
  std::fflush(stdout);
  nlohmann::json sweep;
  const int rc = run_sweep(c, sweep, error, [](const std::string& line) {
    std::printf("  %s\n", line.c_str());
    std::fflush(stdout);
  });
  if (!error.empty()) {
    std::fprintf(stderr, "coop-sim: sweep: %s\n", error.c_str());
    return 1;
  }
  std::printf("\n%-32s %10s %10s %10s   per seed\n", "metric", "min", "median", "max");
  for (auto it = sweep.at("metrics").begin(); it != sweep.at("metrics").end(); ++it) {
    const nlohmann::json& m = it.value();
    auto cell = [](const nlohmann::json& v) { return v.is_number() ? std::to_string(v.get<double>()).substr(0, 8) : std::string("-"); };
    std::string per;
    for (auto s = m.at("per_seed").begin(); s != m.at("per_seed").end(); ++s) per += " " + cell(s.value());
    std::printf("%-32s %10s %10s %10s  %s\n", it.key().c_str(), cell(m.at("min")).c_str(), cell(m.at("median")).c_str(),
                cell(m.at("max")).c_str(), per.c_str());
  }
  std::printf("\n%s/sweep.json\n", c.output_dir.c_str());
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace coop::experiment;
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--seeds") == 0) return sweep_main(argc, argv);
  Scenario sc;
  bool quiet = false;
  // the scenario file first, then the options on top
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--scenario") == 0) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "coop-sim: --scenario needs a value\n");
        return 2;
      }
      std::ifstream f(argv[i + 1]);
      if (!f) {
        std::fprintf(stderr, "coop-sim: cannot open %s\n", argv[i + 1]);
        return 2;
      }
      nlohmann::json j;
      try {
        f >> j;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "coop-sim: %s: %s\n", argv[i + 1], e.what());
        return 2;
      }
      std::string error;
      if (!scenario_from_json(j, sc, error)) {
        std::fprintf(stderr, "coop-sim: %s: %s\n", argv[i + 1], error.c_str());
        return 2;
      }
    }
  }
  nlohmann::json overrides = nlohmann::json::object();
  std::string faults_file;
  CampaignConfig campaign;
  coop::tools::cli::Args args("coop-sim", argc, argv);
  while (args.more()) {
    const std::string a = args.option();
    const char* text = nullptr;
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--scenario") {
      if (!args.text_value(text)) return args.fail();  // read above
    } else if (a == "--plant") {
      if (!args.text_value(text)) return args.fail();
      overrides["plant"] = text;
    } else if (a == "--transport") {
      if (!args.text_value(text)) return args.fail();
      overrides["transport"] = text;
    } else if (a == "--seed") {
      std::uint64_t seed = 0;
      if (!args.unsigned_value(seed, 0, UINT64_MAX)) return args.fail();
      overrides["seed"] = seed;
    } else if (a == "--repetitions") {
      int n = 0;
      if (!args.unsigned_value(n, 1, 1000)) return args.fail();
      overrides["repetitions"] = n;
    } else if (a == "--relearn-max") {
      int n = 0;
      if (!args.unsigned_value(n, 0, 100)) return args.fail();
      overrides["max_relearn_repetitions"] = n;
    } else if (a == "--displacement") {
      double y = 0;
      if (!args.real_value(y, -0.5, 0.5)) return args.fail();  // [m]: the rod stays within the arms' reach
      overrides["displacement_y_m"] = y;
    } else if (a == "--sloppy") {
      overrides["sloppy"] = true;
    } else if (a == "--sloppy-scope") {
      if (!args.text_value(text)) return args.fail();
      overrides["sloppy_scope"] = text;
    } else if (a == "--no-sloppy-check") {
      overrides["sloppy_check"] = false;
    } else if (a == "--realtime") {
      overrides["realtime"] = true;
    } else if (a == "--output") {
      if (!args.text_value(text)) return args.fail();
      overrides["output_dir"] = text;
    } else if (a == "--no-files") {
      overrides["write_files"] = false;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--faults") {
      if (!args.text_value(text)) return args.fail();
      faults_file = text;
    } else if (a == "--fault-transports") {
      if (!args.text_value(text)) return args.fail();
      campaign.transports.clear();
      std::string list = text;
      for (std::size_t at = 0; at <= list.size();) {
        const std::size_t comma = std::min(list.find(',', at), list.size());
        campaign.transports.push_back(list.substr(at, comma - at));
        at = comma + 1;
      }
    } else if (a == "--fault-phase") {
      if (!args.real_value(campaign.phase, 0.0, 1.0)) return args.fail();
    } else if (a == "--learn-repetitions") {
      if (!args.unsigned_value(campaign.learn_repetitions, 1, 100)) return args.fail();
    } else if (a == "--fault-only") {
      if (!args.text_value(text)) return args.fail();
      campaign.only.push_back(text);
    } else {
      return args.unknown();
    }
  }
  std::string error;
  if (!scenario_from_json(overrides, sc, error)) {
    std::fprintf(stderr, "coop-sim: %s\n", error.c_str());
    return 2;
  }
  if (!faults_file.empty()) {
    campaign.scenario = sc;
    std::string why;
    if (!validate(campaign, why)) {
      std::fprintf(stderr, "coop-sim: %s\n", why.c_str());
      return 2;
    }
    CampaignResult cr;
    const bool good = run_campaign(campaign, cr, [&](const std::string& line) {
      if (!quiet) {
        std::printf("  %s\n", line.c_str());
        std::fflush(stdout);
      }
    });
    if (!good) {
      std::fprintf(stderr, "coop-sim: fault campaign FAILED: %s\n", cr.error.c_str());
      return 1;
    }
    const nlohmann::json j = faults_json(cr);
    std::ofstream f(faults_file);
    f << j.dump(2) << "\n";
    if (!f.good()) {
      std::fprintf(stderr, "coop-sim: cannot write %s\n", faults_file.c_str());
      return 1;
    }
    std::printf("\n%s\n%zu runs, %zu held every invariant; worst torque rate %.0f Nm/s, plate drop %.1f mm, grip %.3f mm / %.3f deg; "
                "%.1f s wall; %s\n",
                campaign_table(cr).c_str(), cr.runs.size(), j.at("runs_held_every_invariant").get<std::size_t>(),
                j.at("worst_torque_rate_Nm_per_s").get<double>(), 1e3 * j.at("worst_plate_drop_m").get<double>(),
                1e3 * j.at("worst_grip_error_m").get<double>(), j.at("worst_grip_error_deg").get<double>(), cr.wall_s,
                faults_file.c_str());
    return j.at("runs_held_every_invariant").get<std::size_t>() == cr.runs.size() ? 0 : 1;
  }
  if (!quiet) {
    std::printf("coop-sim: plant %s, transport %s, seed %llu, %d repetitions, rod displacement %+.3f m, output %s\n", sc.plant.c_str(),
                sc.transport.c_str(), static_cast<unsigned long long>(sc.seed), sc.repetitions, sc.displacement_y_m,
                sc.write_files ? sc.output_dir.c_str() : "(none)");
    std::fflush(stdout);
  }
  ExperimentResult result;
  const bool ok = run_experiment(sc, result, [&](const std::string& line) {
    if (!quiet) {
      std::printf("  %s\n", line.c_str());
      std::fflush(stdout);
    }
  });
  if (!ok) {
    std::fprintf(stderr, "coop-sim: FAILED: %s\n", result.error.c_str());
    return 1;
  }
  std::printf("\n%s\n", table_header().c_str());
  for (const RepetitionResult& r : result.repetitions) std::printf("%s\n", table_row(r).c_str());
  std::printf("\ndemonstration %.2f s (preferred %.2f s); relearned after the displacement: %s\n",
              result.demonstration_duration_s, result.preferred_duration_s,
              result.relearn_repetitions ? (std::to_string(*result.relearn_repetitions) + " repetition(s)").c_str() : "no");
  if (result.sloppy_learned && result.sloppy_unlearned) {
    const RepetitionResult& l = *result.sloppy_learned;
    const RepetitionResult& u = *result.sloppy_unlearned;
    std::printf("sloppy co-worker (%s): final error %.1f mm with the learned skill, %.1f mm with the initial skill\n",
                sc.sloppy_scope.c_str(), 1e3 * l.final_error_m, 1e3 * u.final_error_m);
    std::printf("  across-path deviation, precision segments: RMS %.1f vs %.1f mm (%.0f %%), max %.1f vs %.1f mm; "
                "free transport: RMS %.1f vs %.1f mm\n",
                1e3 * l.precision_deviation_rms_m, 1e3 * u.precision_deviation_rms_m,
                100.0 * l.precision_deviation_rms_m / std::max(u.precision_deviation_rms_m, 1e-12),
                1e3 * l.precision_deviation_max_m, 1e3 * u.precision_deviation_max_m, 1e3 * l.free_deviation_rms_m,
                1e3 * u.free_deviation_rms_m);
    std::printf("  tracking error across the path at the command, precision segments: RMS %.1f vs %.1f mm (%.0f %%)\n",
                1e3 * l.precision_tracking_across_rms_m, 1e3 * u.precision_tracking_across_rms_m,
                100.0 * l.precision_tracking_across_rms_m / std::max(u.precision_tracking_across_rms_m, 1e-12));
  }
  std::printf("simulated %.1f s in %.1f s wall time (%.1fx real time)\n", result.simulated_s, result.wall_s,
              result.simulated_s / std::max(result.wall_s, 1e-9));
  if (sc.write_files) std::printf("outputs: %s/summary.json, CSV logs per repetition\n", sc.output_dir.c_str());
  return 0;
}
