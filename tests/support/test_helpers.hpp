// Small helpers shared by the host test suites.
#pragma once

#include <CppUTest/TestHarness.h>

#include <cstdint>
#include <random>

#include "coop/math/quaternion.hpp"
#include "coop/math/types.hpp"

namespace coop::test {

/// Deterministic random source for tests (fixed seed per suite: failures reproduce).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(engine_); }
  Vec3 vec3(double lo, double hi) { return Vec3(uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)); }
  /// Uniformly distributed unit quaternion (normalised 4-D Gaussian).
  Quat quat() {
    Quat q(normal(), normal(), normal(), normal());
    q.normalize();
    return q;
  }
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace coop::test

/// CHECK that |a - b| <= tol for Eigen expressions, printing the norm when it fails.
#define COOP_CHECK_NEAR_MAT(expected, actual, tol)                                      \
  do {                                                                                  \
    const double coop_err_ = ((expected) - (actual)).cwiseAbs().maxCoeff();             \
    if (!(coop_err_ <= (tol))) {                                                        \
      char coop_msg_[160];                                                              \
      snprintf(coop_msg_, sizeof coop_msg_, "max abs error %.3e > tol %.3e", coop_err_, \
               double(tol));                                                            \
      FAIL(coop_msg_);                                                                  \
    }                                                                                   \
  } while (0)
