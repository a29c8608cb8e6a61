// A tiny check harness for board images (no CppUTest, no stdio, no heap): checks are grouped, each
// group prints one PASS/FAIL line with its count and the worst error seen against its tolerance.
#pragma once

#include <cstddef>

#include "coop/platform/text.hpp"

namespace coop::selftest {

class Group {
 public:
  explicit Group(const char* name) noexcept : name_(name) {}
  Group(const Group&) = delete;
  Group& operator=(const Group&) = delete;
  ~Group() noexcept { finish(); }

  /// A boolean check; `what` is printed on the first few failures.
  void check(bool ok, const char* what) noexcept {
    ++checks_;
    if (!ok) fail(what, nullptr);
  }

  /// err <= tol (NaN fails); tracks the largest error of the group.
  void near(double err, double tol, const char* what) noexcept {
    ++checks_;
    if (err > worst_ || err != err) worst_ = err;
    if (tol > tol_) tol_ = tol;
    if (!(err <= tol)) fail(what, &err);
  }

  void finish() noexcept;

  static int total_checks() noexcept { return s_checks; }
  static int total_failures() noexcept { return s_failures; }
  static int groups_failed() noexcept { return s_groups_failed; }

 private:
  void fail(const char* what, const double* err) noexcept;

  const char* name_;
  int checks_ = 0;
  int failures_ = 0;
  double worst_ = 0;
  double tol_ = 0;
  bool finished_ = false;

  static int s_checks;
  static int s_failures;
  static int s_groups_failed;
};

/// Deterministic pseudo-random numbers (xorshift64*), the same on every target.
class Rng {
 public:
  explicit Rng(unsigned long long seed) noexcept : state_(seed ? seed : 0x9E3779B97F4A7C15ull) {}
  unsigned long long next() noexcept {
    state_ ^= state_ >> 12;
    state_ ^= state_ << 25;
    state_ ^= state_ >> 27;
    return state_ * 0x2545F4914F6CDD1Dull;
  }
  /// Uniform in [0, 1).
  double uniform() noexcept { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box-Muller).
  double normal() noexcept;

 private:
  unsigned long long state_;
};

// The check suites (one file each).
void check_quaternions();
void check_spd_sqrt();
void check_path_frame();
void check_rbf();

}  // namespace coop::selftest
