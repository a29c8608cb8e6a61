// Benchmarks of the SS-DMP: the per-tick cost of one Cartesian step, and one complete encoding of
// a 10 s, 1 kHz demonstration (10001 samples, streamed from a DemoSource: it exceeds the DemoBuffer's
// config::kDemoCapacity = 3000 samples, and the encoder never needs the samples stored anyway). Peers in
// the same run: the RBF basis evaluation alone (the step's floor) and one encoding slice of the
// adaptation's phase samples.
// Instruction counts (callgrind) and the measured numbers: docs/dmp.md. The main is support/main.cpp.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "coop/dmp/cartesian_dmp.hpp"
#include "coop/dmp/encoder.hpp"
#include "coop/math/quaternion.hpp"

namespace {

using namespace coop;

double mj(double s) { return s * s * s * (10 - 15 * s + 6 * s * s); }

/// The tests' synthetic demonstration shape: 0.6 m min-jerk with a via point, 90 deg about a moving axis.
void pose_at(double s, Vec3& p, Quat& q) {
  s = std::fmin(std::fmax(s, 0.0), 1.0);
  const double g = s - s * s;
  p = Vec3(0.4, -0.3, 0.2) + Vec3(0.48, 0, 0.36) * mj(s) + Vec3(0, 0.15, 0) * (64 * g * g * g);
  const double turn = M_PI * mj(s);
  const Vec3 k = Vec3(1.0, std::sin(turn), std::cos(turn) - 0.5).normalized();
  q = quat_from_rotation_vector(0.5 * M_PI * mj(s) * k) * quat_from_rotation_vector(Vec3(0.3, -0.2, 0.1));
}

class VectorDemo final : public DemoSource {
 public:
  VectorDemo(double duration, double rate) {
    const std::size_t n = std::size_t(std::lround(duration * rate)) + 1;
    samples_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      samples_[k].t = double(k) / rate;
      pose_at(samples_[k].t / duration, samples_[k].p, samples_[k].q);
    }
  }
  std::size_t size() const noexcept override { return samples_.size(); }
  void sample(std::size_t k, DemoSample& out) const noexcept override { out = samples_[k]; }

 private:
  std::vector<DemoSample> samples_;
};

class VectorPhase final : public PhaseSource {
 public:
  explicit VectorPhase(std::size_t bins) : samples_(bins) {
    for (std::size_t k = 0; k < bins; ++k) {
      const double s = double(k) / double(bins - 1);
      pose_at(s, samples_[k].p, samples_[k].q);
      samples_[k].nu = 1.0 + 0.5 * std::sin(2 * M_PI * s);
    }
  }
  std::size_t size() const noexcept override { return samples_.size(); }
  void sample(std::size_t k, PhaseSample& out) const noexcept override { out = samples_[k]; }

 private:
  std::vector<PhaseSample> samples_;
};

DmpEncoder g_encoder;

const CartesianDmp& skill() {
  static CartesianDmp d;
  static bool made = false;
  if (!made) {
    const VectorDemo demo(5.0, 1000.0);
    if (!ok(g_encoder.encode(demo)) || !ok(g_encoder.install(d))) std::abort();
    made = true;
  }
  return d;
}

void BM_DmpStep(benchmark::State& state) {
  const CartesianDmp& d = skill();
  DmpState s;
  dmp_start(d, s);
  DmpOutput out;
  for (auto _ : state) {
    if (!ok(dmp_step(d, s, out))) state.SkipWithError("step failed");
    benchmark::DoNotOptimize(out);
    if (s.ticks == 6000) dmp_start(d, s);  // stay inside the motion
  }
}
BENCHMARK(BM_DmpStep)->Name("dmp/step");

void BM_DmpStepScaledNu(benchmark::State& state) {  // the adaptation's tick: nu = exp(lambda e_zp) nu_l(x)
  const CartesianDmp& d = skill();
  DmpState s;
  dmp_start(d, s);
  DmpOutput out;
  double m = 1.0;
  for (auto _ : state) {
    m = (m > 1.2) ? 0.8 : m + 1e-4;
    if (!ok(dmp_step(d, s, config::kControlPeriod_s, SpeedCommand::scaled(m), out))) state.SkipWithError("step");
    benchmark::DoNotOptimize(out);
    if (s.ticks == 6000) dmp_start(d, s);
  }
}
BENCHMARK(BM_DmpStepScaledNu)->Name("dmp/step_scaled_nu");

void BM_PeerRbfBasesOnly(benchmark::State& state) {  // floor of the step: N + M normalised kernels
  const CartesianDmp& d = skill();
  DmpShapeBasis::Vector phi;
  double x = 1.0;
  for (auto _ : state) {
    d.shape_basis.normalised(x, phi);
    benchmark::DoNotOptimize(phi);
    benchmark::DoNotOptimize(dmp_speed_scaling(d, x));
    x = (x < 0.14) ? 1.0 : x * 0.9996;
  }
}
BENCHMARK(BM_PeerRbfBasesOnly)->Name("dmp/rbf_bases_only");

void BM_EncodeDemo_10s_1kHz(benchmark::State& state) {
  static const VectorDemo demo(10.0, 1000.0);
  for (auto _ : state) {
    if (!ok(g_encoder.encode(demo))) state.SkipWithError("encode failed");
    benchmark::DoNotOptimize(g_encoder.result().w_p.data());
  }
  state.counters["samples"] = double(demo.size());
  state.counters["per_sample_ns"] =
      benchmark::Counter(double(demo.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_EncodeDemo_10s_1kHz)->Name("dmp/encode_demo_10s_1kHz")->Unit(benchmark::kMillisecond);

void BM_EncodePhaseSlice(benchmark::State& state) {  // one re-encoding slice of the adaptation
  static const VectorPhase phase(config::kPhaseBins);
  const std::size_t slice = config::kEncodeSamplesPerSlice;
  if (!ok(g_encoder.begin(phase, 5.0))) std::abort();
  for (auto _ : state) {
    if (g_encoder.samples_done() + slice >= g_encoder.samples_total()) {
      state.PauseTiming();
      if (!ok(g_encoder.begin(phase, 5.0))) std::abort();
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(g_encoder.step(slice));
  }
  state.counters["samples_per_slice"] = double(slice);
}
BENCHMARK(BM_EncodePhaseSlice)->Name("dmp/encode_phase_slice_50");

void BM_EncodeSolveSlice(benchmark::State& state) {  // the final slice: 25x25 LLT, 6 + 1 right-hand sides
  static const VectorPhase phase(config::kPhaseBins);
  for (auto _ : state) {
    state.PauseTiming();
    if (!ok(g_encoder.begin(phase, 5.0))) std::abort();
    (void)g_encoder.step(config::kPhaseBins);
    state.ResumeTiming();
    benchmark::DoNotOptimize(g_encoder.step(1));
  }
}
BENCHMARK(BM_EncodeSolveSlice)->Name("dmp/encode_solve_slice");

}  // namespace
