// The logs tools/plot reads (run_log.hpp).
#include "coop/tools/run_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "coop/config.hpp"

namespace coop::tools {

const char* const kPhaseCsvHeader =
    "t_s,state,phase_x,s_nominal,nu,pd_x,pd_y,pd_z,pm_x,pm_y,pm_z,v_a,k_n,k_b,k_t,F_x,F_y,F_z,F_abs,"
    "e_rp_m,e_rq_deg,hole_x,hole_y,hole_z,intended_x,intended_y,intended_z,segment,kind\n";

int format_phase_row(const PhaseRow& r, char* buf, std::size_t size) noexcept {
  const double s_nominal = std::log(1.0 / std::max(r.x, 1e-12)) / config::kAlphaX;
  return std::snprintf(buf, size,
                       "%.3f,%s,%.6f,%.5f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.2f,%.2f,%.2f,%.3f,%.3f,%.3f,%.3f,"
                       "%.3e,%.3e,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d,%s\n",
                       r.t_s, r.state, r.x, s_nominal, r.nu, r.p_desired[0], r.p_desired[1], r.p_desired[2],
                       r.p_measured[0], r.p_measured[1], r.p_measured[2], r.v_a, r.k_path[0], r.k_path[1],
                       r.k_path[2], r.force[0], r.force[1], r.force[2], r.force_abs, r.e_rp_m, r.e_rq_deg,
                       r.hole[0], r.hole[1], r.hole[2], r.intended[0], r.intended[1], r.intended[2], r.segment,
                       r.kind);
}

namespace {

bool is(const char* a, const char* b) { return std::strcmp(a, b) == 0; }

/// A JSON number, or null for a value JSON cannot hold.
std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

bool write_text(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  return std::fclose(f) == 0 && wrote;
}

}  // namespace

bool PhaseLog::open(const std::string& dir, int decimation, const std::string& source) {
  dir_ = dir;
  source_ = source;
  decimation_ = std::max(decimation, 1);
  phase_ = Phase::kNone;
  reps_.clear();
  demo_duration_s_ = 0.0;
  write_failed_ = false;
  const std::string probe = dir_ + "/.phase-log-probe";
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (f == nullptr) return false;
  std::fclose(f);
  std::remove(probe.c_str());
  return true;
}

void PhaseLog::start_phase(Phase p, std::uint32_t repetition, double t_s) {
  char name[64];
  if (p == Phase::kDemonstration) std::snprintf(name, sizeof name, "demonstration.csv");
  else std::snprintf(name, sizeof name, "repetition_%02u.csv", unsigned(repetition));
  file_ = std::fopen((dir_ + "/" + name).c_str(), "w");
  if (file_ == nullptr || std::fputs(kPhaseCsvHeader, file_) < 0) write_failed_ = true;
  phase_ = p;
  repetition_ = repetition;
  rows_in_phase_ = 0;
  t_start_ = t_last_ = t_s;
  k_across_sum_ = k_along_sum_ = 0.0;
  k_n_ = 0;
  max_e_rp_ = last_error_m_ = 0.0;
}

void PhaseLog::close_phase() {
  if (phase_ == Phase::kNone) return;
  if (file_ != nullptr && std::fclose(file_) != 0) write_failed_ = true;
  file_ = nullptr;
  const double duration = t_last_ - t_start_;
  if (phase_ == Phase::kDemonstration) {
    demo_duration_s_ = duration;
  } else {
    PhaseSummary s;
    s.index = repetition_;
    s.duration_s = duration;
    s.mean_k_across_Npm = k_n_ ? k_across_sum_ / double(k_n_) : 0.0;
    s.mean_k_along_Npm = k_n_ ? k_along_sum_ / double(k_n_) : 0.0;
    s.max_relative_position_error_m = max_e_rp_;
    s.final_position_error_m = last_error_m_;
    reps_.push_back(s);
  }
  phase_ = Phase::kNone;
}

void PhaseLog::add(const PhaseRow& row, std::uint32_t repetition) {
  Phase p = Phase::kNone;
  if (is(row.state, "demonstrating")) p = Phase::kDemonstration;
  else if (is(row.state, "cooperating") || is(row.state, "adapting")) p = Phase::kRepetition;
  if (p != phase_ || (p == Phase::kRepetition && repetition != repetition_)) {
    close_phase();
    if (p != Phase::kNone) start_phase(p, repetition, row.t_s);
  }
  if (phase_ == Phase::kNone) return;
  t_last_ = row.t_s;
  if (is(row.state, "cooperating")) {
    k_across_sum_ += 0.5 * (row.k_path[0] + row.k_path[1]);
    k_along_sum_ += row.k_path[2];
    ++k_n_;
  }
  if (std::isfinite(row.e_rp_m)) max_e_rp_ = std::max(max_e_rp_, row.e_rp_m);
  const double dx = row.p_desired[0] - row.p_measured[0], dy = row.p_desired[1] - row.p_measured[1],
               dz = row.p_desired[2] - row.p_measured[2];
  last_error_m_ = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (file_ != nullptr && (rows_in_phase_++ % std::uint64_t(decimation_)) == 0) {
    char b[768];
    const int n = format_phase_row(row, b, sizeof b);
    if (n < 0 || std::size_t(n) >= sizeof b || std::fputs(b, file_) < 0) write_failed_ = true;
  }
}

bool PhaseLog::finish() {
  close_phase();
  std::string reps;
  for (const PhaseSummary& s : reps_) {
    if (!reps.empty()) reps += ",\n    ";
    reps += "{\"index\": " + std::to_string(s.index) + ", \"after_displacement\": false, \"duration_s\": " +
            number(s.duration_s) + ", \"final_error_m\": " + number(s.final_position_error_m) +
            ", \"stiffness_orthogonal_mean_Npm\": " + number(s.mean_k_across_Npm) +
            ", \"stiffness_tangent_Npm\": " + number(s.mean_k_along_Npm) +
            ", \"max_relative_position_error_m\": " + number(s.max_relative_position_error_m) + "}";
  }
  const std::string summary = "{\n  \"source\": " + quoted(source_) + ",\n  \"demonstration_duration_s\": " +
                              number(demo_duration_s_) + ",\n  \"repetitions\": [" +
                              (reps.empty() ? "" : "\n    " + reps + "\n  ") + "]\n}\n";
  const bool a = write_text(dir_ + "/summary.json", summary);
  const bool b = write_text(dir_ + "/scenario.json", "{\"source\": " + quoted(source_) + "}\n");
  return a && b && !write_failed_;
}

}  // namespace coop::tools
