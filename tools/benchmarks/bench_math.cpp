// Benchmarks of core/.../math. Comparisons (README.md): compare/<name>/coop vs compare/<name>/<peer>.
//  - spd_sqrt: coop::spd_sqrt (the 3x3 fixed-size eigen-solver path, eq. 37) against Eigen's generic
//    SelfAdjointEigenSolver::operatorSqrt() (iterative QR on the same fixed-size matrix).
//  - quat_log_exp: coop's exp(log(q)) of (28)-(29) against the same round trip through Eigen's
//    AngleAxis (quaternion -> axis-angle -> quaternion).
#include <benchmark/benchmark.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <array>
#include <random>

#include "coop/math/linalg.hpp"
#include "coop/math/quaternion.hpp"

namespace {

constexpr std::size_t kSamples = 256;

std::array<coop::Mat3, kSamples> random_spd() {
  std::mt19937_64 rng(37);
  std::normal_distribution<double> n(0.0, 1.0);
  std::array<coop::Mat3, kSamples> out;
  for (auto& A : out) {
    coop::Mat3 B;
    for (int i = 0; i < 9; ++i) B(i) = n(rng);
    A = B * B.transpose() + 0.01 * coop::Mat3::Identity();
  }
  return out;
}

std::array<coop::Quat, kSamples> random_quats() {
  std::mt19937_64 rng(29);
  std::normal_distribution<double> n(0.0, 1.0);
  std::array<coop::Quat, kSamples> out;
  for (auto& q : out) q = coop::Quat(n(rng), n(rng), n(rng), n(rng)).normalized();
  return out;
}

void spd_sqrt_coop(benchmark::State& state) {
  const auto samples = random_spd();
  std::size_t i = 0;
  for (auto _ : state) {
    coop::Mat3 S = coop::spd_sqrt(samples[i++ % kSamples]);
    benchmark::DoNotOptimize(S);
  }
}
BENCHMARK(spd_sqrt_coop)->Name("compare/spd_sqrt/coop");

void spd_sqrt_eigen(benchmark::State& state) {
  const auto samples = random_spd();
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::SelfAdjointEigenSolver<coop::Mat3> es(samples[i++ % kSamples]);
    coop::Mat3 S = es.operatorSqrt();
    benchmark::DoNotOptimize(S);
  }
}
BENCHMARK(spd_sqrt_eigen)->Name("compare/spd_sqrt/eigen");

void quat_log_exp_coop(benchmark::State& state) {
  const auto samples = random_quats();
  std::size_t i = 0;
  for (auto _ : state) {
    coop::Quat q = coop::quat_exp(coop::quat_log(samples[i++ % kSamples]));
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(quat_log_exp_coop)->Name("compare/quat_log_exp/coop");

void quat_log_exp_eigen(benchmark::State& state) {
  const auto samples = random_quats();
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::AngleAxis<double> aa(samples[i++ % kSamples]);
    coop::Quat q(aa);
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(quat_log_exp_eigen)->Name("compare/quat_log_exp/eigen");

void orientation_error(benchmark::State& state) {
  const auto samples = random_quats();
  std::size_t i = 0;
  for (auto _ : state) {
    coop::Vec3 e = coop::orientation_error(samples[i % kSamples], samples[(i + 1) % kSamples]);
    ++i;
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(orientation_error)->Name("math/orientation_error");

}  // namespace
