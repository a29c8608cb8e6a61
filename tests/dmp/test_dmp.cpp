// SS-DMP replay (eq. 2-10): reproduction of a demonstration, path invariance under non-uniform nu(x),
// goal convergence with zero forcing, derivative outputs against numeric differentiation, step errors.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "coop/dmp/cartesian_dmp.hpp"
#include "coop/dmp/encoder.hpp"
#include "synthetic.hpp"
#include "test_helpers.hpp"

using namespace coop;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kDt = config::kControlPeriod_s;

struct ReplayErrors {
  double rms_p = 0, max_p = 0, max_o_deg = 0, final_p = 0, final_o_deg = 0;
};

/// Replay with nu = nu_l over the demonstration duration and compare at equal time.
ReplayErrors replay_against(const CartesianDmp& d, const test::Synthetic& s) {
  DmpState st;
  dmp_start(d, st);
  DmpOutput out;
  ReplayErrors e;
  const long ticks = std::lround(d.tau / kDt);
  double sum2 = 0;
  for (long k = 0; k <= ticks; ++k) {
    CHECK(ok(dmp_step(d, st, out)));
    const double ep = (out.p - s.position(out.t)).norm();
    const double eo = orientation_error(out.q, s.orientation(out.t)).norm() / kDeg;
    sum2 += ep * ep;
    e.max_p = std::fmax(e.max_p, ep);
    e.max_o_deg = std::fmax(e.max_o_deg, eo);
  }
  e.rms_p = std::sqrt(sum2 / double(ticks + 1));
  e.final_p = (out.p - d.g_p).norm();
  e.final_o_deg = orientation_error(out.q, d.g_o).norm() / kDeg;
  return e;
}

void print(const char* what, const ReplayErrors& e) {
  std::printf("\n  %s: rms %.4f mm, max %.4f mm, max ori %.4f deg, final %.5f mm / %.5f deg", what, e.rms_p * 1e3,
              e.max_p * 1e3, e.max_o_deg, e.final_p * 1e3, e.final_o_deg);
}

CartesianDmp encode_demo(const DemoSource& src) {
  static DmpEncoder enc;
  CHECK(ok(enc.encode(src)));
  CartesianDmp d;
  CHECK(ok(enc.install(d)));
  return d;
}

}  // namespace

TEST_GROUP(DmpReproduction){};

TEST(DmpReproduction, MinJerkWithViaPointAndRotationAboutMovingAxis) {
  const test::Synthetic s;
  const test::SyntheticDemo demo(s, 1000.0);
  const CartesianDmp d = encode_demo(demo);
  DOUBLES_EQUAL(5.0, d.tau, 1e-12);
  CHECK(d.v.isZero());
  // The demonstration really is 0.6 m and 90 degrees.
  DOUBLES_EQUAL(0.6, (d.g_p - d.p0).norm(), 1e-3);
  DOUBLES_EQUAL(90.0, orientation_error(d.g_o, d.q0).norm() / kDeg, 1e-9);
  const ReplayErrors e = replay_against(d, s);
  print("1 kHz, numeric derivatives", e);
  CHECK(e.rms_p <= 1e-3);
  CHECK(e.max_o_deg <= 0.5);
  CHECK(e.final_p <= 1e-4);
  CHECK(e.final_o_deg <= 0.05);
}

TEST(DmpReproduction, GivenDerivativesAndRecordedBufferAtDemoRate) {
  const test::Synthetic s;
  const ReplayErrors e1 = replay_against(encode_demo(test::SyntheticDemo(s, 1000.0, true)), s);
  print("1 kHz, given derivatives", e1);
  CHECK(e1.rms_p <= 1e-3);
  CHECK(e1.max_o_deg <= 0.5);
  CHECK(e1.final_p <= 1e-4);
  CHECK(e1.final_o_deg <= 0.05);

  // Through the static demonstration buffer at the recording rate (float storage, 3-point differences).
  static DemoBuffer buffer;
  buffer.clear();
  const test::SyntheticDemo src(s, config::kDemoSampleRate_Hz);
  for (std::size_t k = 0; k < src.size(); ++k) {
    DemoSample smp;
    src.sample(k, smp);
    CHECK(ok(buffer.push(smp.t, smp.p, smp.q)));
  }
  const ReplayErrors e2 = replay_against(encode_demo(buffer), s);
  print("DemoBuffer at 125 Hz", e2);
  CHECK(e2.rms_p <= 1e-3);
  CHECK(e2.max_o_deg <= 0.5);
  CHECK(e2.final_p <= 1e-4);
  CHECK(e2.final_o_deg <= 0.05);
  std::printf("\n  static memory: DemoBuffer %zu B, CartesianDmp %zu B, DmpState %zu B, DmpEncoder %zu B",
              DemoBuffer::bytes(), sizeof(CartesianDmp), sizeof(DmpState), sizeof(DmpEncoder));
}

TEST_GROUP(DmpSpeedScaling){};

namespace {

struct Trace {
  std::vector<double> u;  // ln x
  std::vector<Vec3> p;
  std::vector<Quat> q;
  double crossing_time = 0;  // time when x = x_end, interpolated in ln x
};

Trace run_to_phase(const CartesianDmp& d, double x_end) {
  Trace tr;
  DmpState st;
  dmp_start(d, st);
  DmpOutput out;
  const double u_end = std::log(x_end);
  double u_prev = 0, t_prev = 0;
  for (int k = 0; k < 100000; ++k) {
    CHECK(ok(dmp_step(d, st, out)));
    const double u = std::log(out.x);
    if (u <= u_end) {
      tr.crossing_time = t_prev + (out.t - t_prev) * (u_prev - u_end) / (u_prev - u);
      break;
    }
    tr.u.push_back(u);
    tr.p.push_back(out.p);
    tr.q.push_back(out.q);
    u_prev = u;
    t_prev = out.t;
  }
  return tr;
}

}  // namespace

TEST(DmpSpeedScaling, PathAtEqualPhaseIsInvariantAndDurationFollowsIntegralOfNu) {
  const test::Synthetic s;
  const CartesianDmp base = encode_demo(test::SyntheticDemo(s, 1000.0));
  CartesianDmp fast_slow = base;
  for (int j = 0; j < int(kDmpSpeedKernels); ++j) {
    fast_slow.v(j) = 0.25 + 0.75 * std::sin(2.0 * M_PI * j / double(kDmpSpeedKernels - 1));  // nu in [0.5, 2]
  }
  CHECK(ok(validate_dmp(fast_slow)));
  double nu_min = 10, nu_max = 0;
  for (int i = 0; i <= 1000; ++i) {
    const double nu = dmp_speed_scaling(fast_slow, std::exp(-base.gains.alpha_x * i / 1000.0));
    nu_min = std::fmin(nu_min, nu);
    nu_max = std::fmax(nu_max, nu);
  }
  std::printf("\n  nu range over the demonstration [%.3f, %.3f]", nu_min, nu_max);
  CHECK(nu_min >= 0.5 - 1e-9 && nu_min < 0.6);
  CHECK(nu_max <= 2.0 + 1e-9 && nu_max > 1.8);

  const double x_end = std::exp(-base.gains.alpha_x);  // the end of the demonstration
  const Trace ref = run_to_phase(base, x_end);
  const Trace var = run_to_phase(fast_slow, x_end);
  // Compare the varied path with the reference at the same phase (linear interpolation in ln x; the
  // reference advances by at most 2/5000 in ln x per tick).
  double max_err = 0, max_err_o = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < var.u.size(); ++i) {
    while (j + 2 < ref.u.size() && ref.u[j + 1] > var.u[i]) ++j;
    const double w = (ref.u[j] - var.u[i]) / (ref.u[j] - ref.u[j + 1]);
    const Vec3 p_ref = (1 - w) * ref.p[j] + w * ref.p[j + 1];
    const Quat q_ref = ref.q[j].slerp(w, ref.q[j + 1]);
    max_err = std::fmax(max_err, (var.p[i] - p_ref).norm());
    max_err_o = std::fmax(max_err_o, orientation_error(var.q[i], q_ref).norm());
  }
  const double t_pred = dmp_predicted_duration(fast_slow, x_end, 20000);
  std::printf("\n  path at equal phase: max %.4f mm, %.4f deg; duration %.5f s (nu=1: %.5f s), predicted %.5f s",
              max_err * 1e3, max_err_o / kDeg, var.crossing_time, ref.crossing_time, t_pred);
  CHECK(max_err <= 0.5e-3);
  DOUBLES_EQUAL(base.tau, ref.crossing_time, kDt);
  DOUBLES_EQUAL(t_pred, var.crossing_time, kDt);
  CHECK(std::fabs(var.crossing_time - base.tau) > 0.5);  // the profile really changed the timing
}

TEST(DmpSpeedScaling, ScaledAndOverrideModesAndDerivativeOutputs) {
  const test::Synthetic s;
  const CartesianDmp d = encode_demo(test::SyntheticDemo(s, 1000.0));
  DmpState st;
  dmp_start(d, st);
  DmpOutput prev, out;
  double max_da = 0, max_dw = 0, max_a = 0;
  for (int k = 0; k < 4000; ++k) {
    // A time-varying multiplier, like exp(lambda e_zp) of (38).
    const double m = 1.0 + 0.4 * std::sin(2.0 * M_PI * k * kDt / 1.3);
    SpeedCommand cmd = (k % 500 < 250) ? SpeedCommand::scaled(m) : SpeedCommand::override_nu(m);
    CHECK(ok(dmp_step(d, st, kDt, cmd, out)));
    const double expect_nu = cmd.mode == SpeedCommand::Mode::kScaled ? m * out.nu_learned : m;
    DOUBLES_EQUAL(expect_nu, out.nu, 1e-15);
    DOUBLES_EQUAL(1.0, out.nu_learned, 1e-15);
    if (k > 1 && k % 250 > 2) {
      // a and omega_dot against the backward difference of the velocity outputs (first order: O(dt)).
      max_da = std::fmax(max_da, ((out.v - prev.v) / kDt - 0.5 * (out.a + prev.a)).norm());
      max_dw = std::fmax(max_dw, ((out.omega - prev.omega) / kDt - 0.5 * (out.omega_dot + prev.omega_dot)).norm());
      max_a = std::fmax(max_a, out.a.norm());
      // omega against the orientation's finite difference
      const Vec3 w_fd = orientation_error(out.q, prev.q) / kDt;
      CHECK((w_fd - 0.5 * (out.omega + prev.omega)).norm() <= 2e-3 * (1 + out.omega.norm()));
    }
    prev = out;
  }
  std::printf("\n  derivative outputs vs finite differences: |da| %.2e (|a| up to %.2f), |dw_dot| %.2e", max_da,
              max_a, max_dw);
  CHECK(max_da <= 0.02 * (1 + max_a));
  CHECK(max_dw <= 0.05);
}

TEST_GROUP(DmpConvergence){};

TEST(DmpConvergence, ZeroForcingConvergesToGoalAndKeepsUnitNorm) {
  CartesianDmp d;
  CHECK(ok(make_dmp(DmpGains{}, 2.0, d)));
  d.p0 = Vec3(0.3, -0.2, 0.5);
  d.g_p = Vec3(-0.1, 0.25, 0.05);
  d.q0 = quat_from_rotation_vector(Vec3(0.4, 1.2, -0.7));
  d.g_o = quat_from_rotation_vector(Vec3(-0.9, 0.2, 0.6));
  CHECK(ok(validate_dmp(d)));
  DmpState st;
  dmp_start(d, st);
  DmpOutput out;
  double max_norm_dev = 0, prev_dp = 1e9, prev_do = 1e9;
  bool monotone = true;
  for (int k = 0; k < 100000; ++k) {
    CHECK(ok(dmp_step(d, st, out)));
    max_norm_dev = std::fmax(max_norm_dev, std::fabs(out.q.norm() - 1.0));
    const double dp = (out.p - d.g_p).norm(), d_o = orientation_error(d.g_o, out.q).norm();
    if (dp > prev_dp + 1e-15 || d_o > prev_do + 1e-15) monotone = false;  // critically damped: no overshoot
    prev_dp = dp;
    prev_do = d_o;
  }
  std::printf("\n  after 1e5 ticks: |p - g| %.2e m, |e_o| %.2e rad, max ||q| - 1| %.2e", prev_dp, prev_do,
              max_norm_dev);
  CHECK(monotone);
  CHECK(prev_dp <= 1e-12);
  CHECK(prev_do <= 1e-12);
  CHECK(max_norm_dev <= 1e-12);
  CHECK(out.v.norm() <= 1e-12);
  CHECK(out.omega.norm() <= 1e-12);
}

TEST(DmpConvergence, StepRejectsBadInputWithoutTouchingState) {
  CartesianDmp d;
  CHECK(ok(make_dmp(DmpGains{}, 1.0, d)));
  d.g_p = Vec3(1, 0, 0);
  DmpState st;
  dmp_start(d, st);
  DmpOutput out;
  for (int k = 0; k < 10; ++k) CHECK(ok(dmp_step(d, st, out)));
  const DmpState before = st;
  const DmpOutput out_before = out;
  CHECK(Status::kInvalidArgument == dmp_step(d, st, 0.0, SpeedCommand::learned(), out));
  CHECK(Status::kInvalidArgument == dmp_step(d, st, -1e-3, SpeedCommand::learned(), out));
  CHECK(Status::kNonFinite == dmp_step(d, st, NAN, SpeedCommand::learned(), out));
  CHECK(Status::kInvalidArgument == dmp_step(d, st, kDt, SpeedCommand::override_nu(0.0), out));
  CHECK(Status::kInvalidArgument == dmp_step(d, st, kDt, SpeedCommand::scaled(-2.0), out));
  CHECK(Status::kNonFinite == dmp_step(d, st, kDt, SpeedCommand::scaled(INFINITY), out));
  auto same_state = [](const DmpState& a, const DmpState& b) {
    return a.x == b.x && a.p == b.p && a.z == b.z && a.q.coeffs() == b.q.coeffs() && a.eta == b.eta &&
           a.nu_prev == b.nu_prev && a.t == b.t && a.ticks == b.ticks;
  };
  CHECK(same_state(before, st));
  CHECK(out_before.p == out.p && out_before.v == out.v && out_before.a == out.a && out_before.x == out.x &&
        out_before.q.coeffs() == out.q.coeffs() && out_before.nu == out.nu);

  CHECK(Status::kBadQuaternion == dmp_start_from(d, Vec3::Zero(), Quat(1.01, 0, 0, 0), st));
  CHECK(Status::kNonFinite == dmp_start_from(d, Vec3(NAN, 0, 0), Quat::Identity(), st));
  CHECK(same_state(before, st));
  CHECK(ok(dmp_start_from(d, Vec3(0.1, 0, 0), Quat(-1, 0, 0, 0), st)));
  DOUBLES_EQUAL(1.0, st.q.w(), 0);  // put on q0's hemisphere

  CartesianDmp bad = d;
  bad.v(3) = -1.0;  // nu could reach 0
  CHECK(Status::kInvalidArgument == validate_dmp(bad));
  bad = d;
  bad.w_p(2, 1) = NAN;
  CHECK(Status::kNonFinite == validate_dmp(bad));
  bad = d;
  bad.tau = 0;
  CHECK(Status::kInvalidArgument == validate_dmp(bad));
  bad = d;
  bad.g_o = Quat(0.9, 0, 0, 0);
  CHECK(Status::kBadQuaternion == validate_dmp(bad));
  bad = d;
  bad.gains.alpha_x = 3.0;  // bases no longer match
  CHECK(Status::kInvalidArgument == validate_dmp(bad));
  CHECK(Status::kInvalidArgument == make_dmp(DmpGains{}, 0.0, bad));
  CHECK(Status::kNonFinite == make_dmp(DmpGains{NAN, 12, 2}, 1.0, bad));
}

namespace {

/// The synthetic demonstration with jittered, non-uniform time stamps (+-30 % of the period), as a loaded
/// recording loop produces: checks the non-uniform 3-point differentiation.
class JitteredDemo : public DemoSource {
 public:
  explicit JitteredDemo(const test::Synthetic& s) : s_(s) {}
  std::size_t size() const noexcept override { return 5001; }
  void sample(std::size_t k, DemoSample& out) const noexcept override {
    const bool end = (k == 0 || k + 1 == size());
    const double t = 1e-3 * (double(k) + (end ? 0.0 : 0.3 * std::sin(1.7 * double(k))));
    out.t = t;
    out.p = s_.position(t);
    out.q = s_.orientation(t);
    out.has_derivatives = false;
  }

 private:
  test::Synthetic s_;
};

}  // namespace

TEST(DmpReproduction, NonUniformTimeStamps) {
  const test::Synthetic s;
  const ReplayErrors e = replay_against(encode_demo(JitteredDemo(s)), s);
  print("1 kHz with +-30 % time-stamp jitter", e);
  CHECK(e.rms_p <= 1e-3);
  CHECK(e.max_o_deg <= 0.5);
  CHECK(e.final_p <= 1e-4);
  CHECK(e.final_o_deg <= 0.05);
}
