// The logs tools/plot reads (docs/experiment.md "Output files"): per phase one CSV file in one row format,
// demonstration.csv and repetition_NN.csv, and summary.json with the repetitions. coop-sim writes the rows
// of the simulated experiment; coop-run writes the same from the real robots' tick records through PhaseLog,
// with NaN where the robot cannot know a value (the person's force, the hole, the person's intention).
#pragma once

#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

namespace coop::tools {

inline constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
/// One phase-CSV row every this many 1 ms ticks unless the caller says otherwise (100 Hz).
inline constexpr int kPhaseCsvDecimation = 10;
inline constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

/// One row of a phase's CSV.
struct PhaseRow {
  double t_s = 0.0;
  const char* state = "";     ///< to_string(ControllerState)
  double x = 1.0;             ///< the phase
  double nu = 1.0;            ///< the speed factor of (38)
  double p_desired[3] = {0, 0, 0}, p_measured[3] = {0, 0, 0};  ///< p_a commanded and measured [m]
  double v_a = 0.0;           ///< |p_a,l'| of the command [m/s]
  double k_path[3] = {0, 0, 0};  ///< k_n, k_b, k_t [N/m]
  double force[3] = {kUnknown, kUnknown, kUnknown};  ///< the person's force on the plate [N]
  double force_abs = kUnknown;
  double e_rp_m = kUnknown, e_rq_deg = kUnknown;      ///< relative position / orientation error
  double hole[3] = {kUnknown, kUnknown, kUnknown};    ///< the plate's hole [m] (simulation)
  double intended[3] = {kUnknown, kUnknown, kUnknown};  ///< where the person means the plate to be (simulation)
  int segment = -1;           ///< the co-worker's path segment (simulation; -1: none)
  const char* kind = "none";  ///< "precision", "free" or "none"
};

/// The header line of every phase CSV (ends with a newline). Column 4, s_nominal = ln(1/x) / alpha_x, is the
/// nominal time tools/plot draws the gains over.
extern const char* const kPhaseCsvHeader;

/// One CSV line (with its newline) into buf; the length, as snprintf returns it.
int format_phase_row(const PhaseRow& row, char* buf, std::size_t size) noexcept;

/// What summary.json says about one repetition.
struct PhaseSummary {
  std::uint32_t index = 0;
  double duration_s = 0.0;
  double mean_k_across_Npm = 0.0;  ///< mean of (k_n + k_b) / 2 while cooperating
  double mean_k_along_Npm = 0.0;   ///< mean k_t while cooperating
  double max_relative_position_error_m = 0.0;
  double final_position_error_m = 0.0;  ///< |p_a desired - measured| at the repetition's last row
};

/// Splits a run's rows into demonstration.csv (the rows in state "demonstrating") and repetition_NN.csv (one
/// file per repetition: the rows in "cooperating" and "adapting", NN the controller's repetition index), every
/// `decimation`-th row of a phase; finish() writes summary.json and scenario.json. A second demonstration
/// replaces the first file. Host only (files, heap).
class PhaseLog {
 public:
  /// false when the folder cannot be used (it must exist).
  bool open(const std::string& dir, int decimation, const std::string& source);
  void add(const PhaseRow& row, std::uint32_t repetition);
  /// Close the open phase and write summary.json / scenario.json; false when a file could not be written.
  bool finish();
  [[nodiscard]] const std::vector<PhaseSummary>& repetitions() const noexcept { return reps_; }
  [[nodiscard]] double demonstration_duration_s() const noexcept { return demo_duration_s_; }

 private:
  enum class Phase { kNone, kDemonstration, kRepetition };
  void close_phase();
  void start_phase(Phase p, std::uint32_t repetition, double t_s);

  std::string dir_, source_;
  int decimation_ = 1;
  Phase phase_ = Phase::kNone;
  std::FILE* file_ = nullptr;
  bool write_failed_ = false;
  std::uint64_t rows_in_phase_ = 0;
  double t_start_ = 0.0, t_last_ = 0.0;
  double k_across_sum_ = 0.0, k_along_sum_ = 0.0;
  std::uint64_t k_n_ = 0;
  double max_e_rp_ = 0.0, last_error_m_ = 0.0;
  std::uint32_t repetition_ = 0;
  double demo_duration_s_ = 0.0;
  std::vector<PhaseSummary> reps_;
};

}  // namespace coop::tools
