// Encoding: from phase-indexed samples (shape + nu of (10)), sliced vs one-shot, bad inputs.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "coop/dmp/cartesian_dmp.hpp"
#include "coop/dmp/encoder.hpp"
#include "synthetic.hpp"
#include "test_helpers.hpp"

using namespace coop;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kDt = config::kControlPeriod_s;

/// The synthetic trajectory sampled on the phase grid (nominal time t_k = T k / (B - 1)), with a nu profile.
class SyntheticPhase : public PhaseSource {
 public:
  SyntheticPhase(const test::Synthetic& s, std::size_t bins, bool vary_nu) : s_(s), bins_(bins), vary_(vary_nu) {}
  std::size_t size() const noexcept override { return bins_; }
  void sample(std::size_t k, PhaseSample& out) const noexcept override {
    const double t = s_.T * double(k) / double(bins_ - 1);
    out.p = s_.position(t);
    out.q = s_.orientation(t);
    if (k % 3 == 0) out.q = Quat(-out.q.w(), -out.q.x(), -out.q.y(), -out.q.z());
    out.nu = vary_ ? nu_of(t / s_.T) : 1.0;
  }
  static double nu_of(double s) { return 1.25 + 0.75 * std::sin(2.0 * M_PI * s); }  // in [0.5, 2]

 private:
  test::Synthetic s_;
  std::size_t bins_;
  bool vary_;
};

struct PhaseErrors {
  double rms_p = 0, max_o_deg = 0, final_p = 0, final_o_deg = 0;
};

/// Replay with the learned nu and compare at equal phase: the demo's point at nominal time -tau ln(x)/alpha_x.
PhaseErrors replay_at_phase(const CartesianDmp& d, const test::Synthetic& s) {
  DmpState st;
  dmp_start(d, st);
  DmpOutput out;
  PhaseErrors e;
  double sum2 = 0;
  long n = 0;
  const double x_end = std::exp(-d.gains.alpha_x);
  for (;;) {
    CHECK(ok(dmp_step(d, st, out)));
    if (out.x < x_end) break;
    const double t_nom = -d.tau * std::log(out.x) / d.gains.alpha_x;
    const double ep = (out.p - s.position(t_nom)).norm();
    sum2 += ep * ep;
    ++n;
    e.max_o_deg = std::fmax(e.max_o_deg, orientation_error(out.q, s.orientation(t_nom)).norm() / kDeg);
    e.final_p = (out.p - d.g_p).norm();
    e.final_o_deg = orientation_error(out.q, d.g_o).norm() / kDeg;
  }
  e.rms_p = std::sqrt(sum2 / double(n));
  return e;
}

DmpEncoder g_encoder;
DmpEncoder g_encoder2;

}  // namespace

TEST_GROUP(DmpPhaseEncoding){};

TEST(DmpPhaseEncoding, RecoversTrajectoryAsWellAsTimeSamples) {
  const test::Synthetic s;
  CartesianDmp from_time, from_phase;
  CHECK(ok(g_encoder.encode(test::SyntheticDemo(s, 1000.0))));
  CHECK(ok(g_encoder.install(from_time)));
  const SyntheticPhase phase(s, config::kPhaseBins, false);
  CHECK(ok(g_encoder.encode(phase, s.T)));
  CHECK(ok(g_encoder.install(from_phase)));
  CHECK(from_phase.v.cwiseAbs().maxCoeff() <= 1e-9);  // nu = 1 sampled -> v = 0
  const PhaseErrors et = replay_at_phase(from_time, s);
  const PhaseErrors ep = replay_at_phase(from_phase, s);
  std::printf("\n  time samples : rms %.4f mm, max ori %.4f deg, final %.5f mm / %.5f deg", et.rms_p * 1e3,
              et.max_o_deg, et.final_p * 1e3, et.final_o_deg);
  std::printf("\n  phase samples: rms %.4f mm, max ori %.4f deg, final %.5f mm / %.5f deg", ep.rms_p * 1e3,
              ep.max_o_deg, ep.final_p * 1e3, ep.final_o_deg);
  CHECK(ep.rms_p <= 1e-3);
  CHECK(ep.max_o_deg <= 0.5);
  CHECK(ep.final_p <= 1e-4);
  CHECK(ep.final_o_deg <= 0.05);
  // "as well as": within 10 % (+ 10 um / 0.01 deg) of the time-sample encoding.
  CHECK(ep.rms_p <= 1.1 * et.rms_p + 1e-5);
  CHECK(ep.max_o_deg <= 1.1 * et.max_o_deg + 0.01);
}

TEST(DmpPhaseEncoding, FitsSpeedWeightsAndKeepsThePath) {
  const test::Synthetic s;
  const SyntheticPhase phase(s, config::kPhaseBins, true);
  CartesianDmp d;
  CHECK(ok(g_encoder.encode(phase, s.T)));
  CHECK(ok(g_encoder.install(d)));
  double max_nu_err = 0, sum2 = 0;
  for (std::size_t k = 0; k < config::kPhaseBins; ++k) {
    const double x = phase_grid_point(k, config::kPhaseBins, d.gains.alpha_x);
    const double want = SyntheticPhase::nu_of(double(k) / double(config::kPhaseBins - 1));
    max_nu_err = std::fmax(max_nu_err, std::fabs(dmp_speed_scaling(d, x) - want));
    sum2 += (dmp_speed_scaling(d, x) - want) * (dmp_speed_scaling(d, x) - want);
  }
  const PhaseErrors e = replay_at_phase(d, s);
  const double rms_nu = std::sqrt(sum2 / double(config::kPhaseBins));
  std::printf("\n  nu fit: max |nu_l - nu| %.4f, rms %.4f; path with learned nu: rms %.4f mm, max ori %.4f deg",
              max_nu_err, rms_nu, e.rms_p * 1e3, e.max_o_deg);
  // M = 15 kernels for one full sine period of amplitude 0.75: ~2-3 % at the ends of the grid, less inside.
  CHECK(max_nu_err <= 0.03);
  CHECK(rms_nu <= 0.01);
  CHECK(e.rms_p <= 1e-3);
  CHECK(e.max_o_deg <= 0.5);
  // The duration is the integral of nu: int_0^1 nu(s) T ds = 1.25 T.
  DmpState st;
  dmp_start(d, st);
  DmpOutput out;
  while (st.x >= std::exp(-d.gains.alpha_x)) CHECK(ok(dmp_step(d, st, out)));
  DOUBLES_EQUAL(1.25 * s.T, st.t, 0.02 * s.T);
}

TEST_GROUP(DmpSlicedEncoding){};

TEST(DmpSlicedEncoding, BitIdenticalToOneShot) {
  const test::Synthetic s;
  const test::SyntheticDemo demo(s, 1000.0);
  CHECK(ok(g_encoder.encode(demo)));
  const CartesianDmp& one_shot = g_encoder.result();

  const std::size_t slice = config::kEncodeSamplesPerSlice;
  CHECK(ok(g_encoder2.begin(demo)));
  CHECK(!g_encoder2.done());
  Status st = Status::kBusy;
  std::size_t calls = 0, last_done = 0;
  while (st == Status::kBusy) {
    st = g_encoder2.step(slice);
    ++calls;
    CHECK(g_encoder2.samples_done() - last_done <= slice);
    last_done = g_encoder2.samples_done();
    CartesianDmp dummy;
    if (st == Status::kBusy) CHECK(Status::kNotReady == g_encoder2.install(dummy));  // not before it finished
  }
  CHECK(ok(st));
  CHECK_EQUAL(demo.size(), g_encoder2.samples_total());
  CHECK_EQUAL(demo.size(), g_encoder2.samples_done());
  CHECK_EQUAL((demo.size() + slice - 1) / slice + 1, calls);  // + the solve slice
  const CartesianDmp& sliced = g_encoder2.result();
  CHECK(test::bitwise_equal(one_shot, sliced));

  // Phase samples, odd slice size.
  const SyntheticPhase phase(s, config::kPhaseBins, true);
  CHECK(ok(g_encoder.encode(phase, s.T)));
  CHECK(ok(g_encoder2.begin(phase, s.T)));
  while ((st = g_encoder2.step(7)) == Status::kBusy) {
  }
  CHECK(ok(st));
  CHECK(test::bitwise_equal(g_encoder.result(), g_encoder2.result()));
}

TEST_GROUP(DmpBadInput){};

namespace {

/// The synthetic demonstration with one defect.
class BadDemo : public DemoSource {
 public:
  enum class Defect { kNone, kShort, kRepeatedTime, kBackwardTime, kNaN, kInfTime, kBadNorm, kZeroDuration, kNaNFirst };
  BadDemo(const test::SyntheticDemo& good, Defect d, std::size_t at = 0) : good_(good), d_(d), at_(at) {}
  std::size_t size() const noexcept override { return d_ == Defect::kShort ? kDmpShapeKernels - 1 : good_.size(); }
  void sample(std::size_t k, DemoSample& out) const noexcept override {
    good_.sample(k, out);
    if (d_ == Defect::kZeroDuration) out.t = 3.0;
    if (k != at_) return;
    switch (d_) {
      case Defect::kRepeatedTime: good_.sample(k - 1, out); out.p.x() += 1e-4; break;
      case Defect::kBackwardTime: out.t -= 0.01; break;
      case Defect::kNaN: out.p.y() = NAN; break;
      case Defect::kInfTime: out.t = INFINITY; break;
      case Defect::kBadNorm: out.q.coeffs() *= 1.002; break;
      case Defect::kNaNFirst: out.q.x() = NAN; break;
      default: break;
    }
  }

 private:
  const test::SyntheticDemo& good_;
  Defect d_;
  std::size_t at_;
};

class BadPhase : public PhaseSource {
 public:
  BadPhase(const PhaseSource& good, double nu_at_100) : good_(good), nu_(nu_at_100) {}
  std::size_t size() const noexcept override { return good_.size(); }
  void sample(std::size_t k, PhaseSample& out) const noexcept override {
    good_.sample(k, out);
    if (k == 100) out.nu = nu_;
  }

 private:
  const PhaseSource& good_;
  double nu_;
};

/// Replay 2000 ticks and return a checksum-free copy of the outputs' positions for bitwise comparison.
void replay_signature(const CartesianDmp& d, Vec3* p, Quat* q, int n) {
  DmpState st;
  dmp_start(d, st);
  DmpOutput out;
  for (int k = 0; k < n; ++k) {
    CHECK(ok(dmp_step(d, st, out)));
    p[k] = out.p;
    q[k] = out.q;
  }
}

}  // namespace

TEST(DmpBadInput, EveryDefectGetsItsStatusAndTheActiveDmpIsUntouched) {
  const test::Synthetic s;
  const test::SyntheticDemo good(s, 1000.0);
  CartesianDmp active;
  CHECK(ok(g_encoder.encode(good)));
  CHECK(ok(g_encoder.install(active)));
  const CartesianDmp active_copy = active;
  constexpr int kN = 2000;
  static Vec3 p_ref[kN], p_now[kN];
  static Quat q_ref[kN], q_now[kN];
  replay_signature(active, p_ref, q_ref, kN);

  using D = BadDemo::Defect;
  struct Case {
    D defect;
    std::size_t at;
    Status expected;
  };
  const Case cases[] = {
      {D::kShort, 0, Status::kTooFewSamples},       {D::kRepeatedTime, 2000, Status::kNonIncreasingTime},
      {D::kBackwardTime, 3000, Status::kNonIncreasingTime}, {D::kNaN, 1234, Status::kNonFinite},
      {D::kInfTime, 4000, Status::kNonFinite},      {D::kBadNorm, 2500, Status::kBadQuaternion},
      {D::kZeroDuration, 0, Status::kZeroDuration}, {D::kNaNFirst, 0, Status::kNonFinite},
      {D::kBadNorm, good.size() - 1, Status::kBadQuaternion},
  };
  for (const Case& c : cases) {
    const BadDemo bad(good, c.defect, c.at);
    // Sliced, as on the controller: the defect is found in the middle of the work.
    Status st = g_encoder.begin(bad);
    while (st == Status::kBusy || (ok(st) && g_encoder.busy())) st = g_encoder.step(config::kEncodeSamplesPerSlice);
    CHECK_EQUAL(int(c.expected), int(st));
    CHECK_EQUAL(int(c.expected), int(g_encoder.error()));
    CHECK(Status::kNotReady == g_encoder.install(active));
    // One-shot gives the same code.
    CHECK_EQUAL(int(c.expected), int(g_encoder.encode(bad)));
    CHECK(Status::kNotReady == g_encoder.install(active));
  }
  // Capacity exceeded: an overflowing demonstration buffer.
  static DemoBuffer buffer;
  buffer.clear();
  Status st = Status::kOk;
  std::size_t k = 0;
  for (; ok(st); ++k) st = buffer.push(0.008 * double(k), Vec3(0.001 * double(k), 0, 0), Quat::Identity());
  CHECK(Status::kCapacityExceeded == st);
  CHECK_EQUAL(DemoBuffer::kCapacity + 1, k);
  CHECK(buffer.overflowed());
  CHECK(Status::kCapacityExceeded == g_encoder.encode(buffer));
  CHECK(Status::kNotReady == g_encoder.install(active));
  // The buffer's own checks.
  buffer.clear();
  CHECK(ok(buffer.push(0.0, Vec3::Zero(), Quat::Identity())));
  CHECK(Status::kNonIncreasingTime == buffer.push(0.0, Vec3::Zero(), Quat::Identity()));
  CHECK(Status::kNonFinite == buffer.push(1.0, Vec3(NAN, 0, 0), Quat::Identity()));
  CHECK(Status::kBadQuaternion == buffer.push(1.0, Vec3::Zero(), Quat(1.01, 0, 0, 0)));
  CHECK_EQUAL(1u, buffer.size());
  // Phase samples: bad nu, non-finite nu, zero tau.
  const SyntheticPhase phase(s, config::kPhaseBins, true);
  CHECK(Status::kInvalidArgument == g_encoder.encode(BadPhase(phase, 0.0), s.T));
  CHECK(Status::kInvalidArgument == g_encoder.encode(BadPhase(phase, -1.0), s.T));
  CHECK(Status::kNonFinite == g_encoder.encode(BadPhase(phase, NAN), s.T));
  CHECK(Status::kZeroDuration == g_encoder.encode(phase, 0.0));
  CHECK(Status::kNotReady == g_encoder.install(active));
  CHECK(Status::kNotReady == g_encoder2.step(10));  // nothing started on a fresh encoder is kNotReady...
  g_encoder2.cancel();
  CHECK(Status::kNotReady == g_encoder2.step(10));

  CHECK(test::bitwise_equal(active, active_copy));
  replay_signature(active, p_now, q_now, kN);
  CHECK(std::memcmp(p_ref, p_now, sizeof p_ref) == 0);
  CHECK(std::memcmp(q_ref, q_now, sizeof q_ref) == 0);
}
