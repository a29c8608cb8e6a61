// Phase-indexed sampling and the updates after a repetition, eq. (30)-(32).
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <memory>

#include <Eigen/Eigenvalues>

#include "coop/adapt/repetition_update.hpp"
#include "coop/math/quaternion.hpp"
#include "test_helpers.hpp"

using namespace coop;

namespace {
constexpr std::size_t kB = config::kPhaseBins;

struct Fixture {
  PhaseTable table;
  CovarianceFit fit;
  RbfBasis<config::kCovarianceKernels> basis = RbfBasis<config::kCovarianceKernels>::make(config::kAlphaX);
  PhaseSampler sampler;
  RepetitionUpdate update;
  Fixture() {
    table.build(basis, config::kAlphaX);
    CHECK(ok(fit.prepare(table)));
  }
};
Fixture& fx() {
  static std::unique_ptr<Fixture> f(new Fixture);  // large: keep it off the stack
  return *f;
}

Vec3 path(double s) { return Vec3(0.4 * s, 0.1 * std::sin(M_PI * s), 0.2 * s * s); }  // s in [0, 1]
Quat orient(double s) { return Quat(Eigen::AngleAxisd(1.2 * s, Vec3(0.2, 1, 0.3).normalized())); }

// Run one synthetic repetition: ticks at nominal time with `ticks` samples, commanded = grid trajectory
// (interpolated between grid points), measured = commanded + measured_offset(s).
template <typename Measured>
void run_repetition(Fixture& f, const GridTrajectory& commanded, Measured measured, int ticks = 4000) {
  f.sampler.reset(config::kAlphaX);
  for (int i = 0; i < ticks; ++i) {
    const double s = double(i) / double(ticks - 1) * (1.0 + 1e-12);
    const double x = std::exp(-config::kAlphaX * s);
    const double kf = s * double(kB - 1);
    const std::size_t k0 = std::min<std::size_t>(std::size_t(kf), kB - 2);
    const double u = kf - double(k0);
    PhaseTick t;
    t.x = x;
    t.p_l = (1 - u) * commanded.p[k0] + u * commanded.p[k0 + 1];
    t.q_l = commanded.q[k0].slerp(u, commanded.q[k0 + 1]);
    measured(s, t);
    t.nu = 1.0;
    CHECK(ok(f.sampler.add(t)));
  }
  CHECK(f.sampler.complete());
}

GridTrajectory& initial_grid() {
  static GridTrajectory g;
  for (std::size_t k = 0; k < kB; ++k) {
    const double s = double(k) / double(kB - 1);
    g.p[k] = path(s);
    g.q[k] = orient(s);
    g.nu[k] = 1.0;
  }
  return g;
}

// The initial covariances s0 I (position) and 1e-2 I (orientation), and a repetition measured at a constant
// offset from the command, with the rate term dp_rate of (31)'s spread.
void constant_covariances(CovarianceModel& cov_p, CovarianceModel& cov_o, double s0) {
  cov_p.set_constant(s0);
  cov_o.set_constant(1e-2);
}
void run_at_offset(Fixture& f, const GridTrajectory& commanded, const Vec3& offset,
                   const Vec3& dp_rate = Vec3::Zero()) {
  run_repetition(f, commanded, [&](double, PhaseTick& t) {
    t.p_m = t.p_l + offset;
    t.q_m = t.q_l;
    t.dp_rate = dp_rate;
  });
}

void apply_update(Fixture& f, CovarianceModel& cov_p, CovarianceModel& cov_o, double zeta, GridTrajectory& grid,
                  bool track_o = false, double zeta_sigma = -1, bool about_updated_mean = false) {
  if (zeta_sigma < 0) {
    CHECK(ok(f.update.begin(f.sampler, cov_p, cov_o, zeta, track_o)));
  } else {
    CHECK(ok(f.update.begin(f.sampler, cov_p, cov_o, zeta, track_o, zeta_sigma, about_updated_mean)));
  }
  bool done = false;
  int slices = 0;
  while (!done) {
    CHECK(ok(f.update.step(f.table, config::kEncodeSamplesPerSlice, done)));
    ++slices;
  }
  CHECK_EQUAL(int((kB + config::kEncodeSamplesPerSlice - 1) / config::kEncodeSamplesPerSlice), slices);
  CHECK(ok(f.update.finish(f.fit, cov_p, cov_o)));
  grid = f.update.trajectory();
}
}  // namespace

TEST_GROUP(Repetition){};

TEST(Repetition, SamplerAveragesAndFillsGaps) {
  Fixture& f = fx();
  f.sampler.reset(config::kAlphaX);
  DOUBLES_EQUAL(0.0, f.sampler.nominal_time(1.0), 0.0);
  DOUBLES_EQUAL(1.0, f.sampler.nominal_time(std::exp(-config::kAlphaX)), 1e-15);
  // few ticks: every tick skips bins, which get interpolated; positions linear in s stay exact
  for (int i = 0; i < 100; ++i) {
    const double s = double(i) / 99.0 * (1.0 + 1e-12);  // the last tick passes the end of the grid
    PhaseTick t;
    t.x = std::exp(-config::kAlphaX * s);
    t.p_l = Vec3(s, 2 * s, 0);
    t.p_m = Vec3(s, 2 * s, 0.01);
    t.nu = 1.0 + s;
    CHECK(ok(f.sampler.add(t)));
  }
  CHECK(f.sampler.complete());
  CHECK(f.sampler.max_points_per_tick() <= 11);  // 1000 points over 99 steps
  for (std::size_t k = 0; k < kB; ++k) {
    const double s = double(k) / double(kB - 1);
    const PhaseBinMean m = f.sampler.mean(k);
    COOP_CHECK_NEAR_MAT(Vec3(s, 2 * s, 0), m.p_l, 1e-12);
    DOUBLES_EQUAL(1.0 + s, m.nu, 1e-12);
  }
  // bad input is refused and records nothing
  PhaseTick bad;
  bad.p_m = Vec3(NAN, 0, 0);
  CHECK(f.sampler.add(bad) == Status::kNonFinite);
  bad = PhaseTick{};
  bad.q_m = Quat(2, 0, 0, 0);
  CHECK(f.sampler.add(bad) == Status::kNonFinite);
  bad = PhaseTick{};
  bad.x = 0.0;
  CHECK(f.sampler.add(bad) == Status::kNonFinite);
}

TEST(Repetition, TrajectoryConvergesAsOneMinusZetaToTheL) {
  Fixture& f = fx();
  const Vec3 offset(0.01, -0.02, 0.005);
  const Vec3 rot_offset(0.0, 0.0, 0.1);  // measured orientation rotated 0.1 rad about base z
  for (double zeta : {0.0, 0.4, 1.0}) {
    GridTrajectory grid = initial_grid();
    CovarianceModel cov_p, cov_o;
    cov_p.set_constant(1.9e-4);
    cov_o.set_constant(1e-2);
    for (int l = 1; l <= 5; ++l) {
      run_repetition(f, grid, [&](double s, PhaseTick& t) {
        t.p_m = path(s) + offset;                               // a fixed measured trajectory
        t.q_m = quat_from_rotation_vector(rot_offset) * orient(s);
      });
      apply_update(f, cov_p, cov_o, zeta, grid);
      const double expected_gap = std::pow(1.0 - zeta, l);
      for (std::size_t k = 0; k < kB; k += 37) {
        const double s = double(k) / double(kB - 1);
        const Vec3 gap = path(s) + offset - grid.p[k];
        COOP_CHECK_NEAR_MAT(Vec3(expected_gap * offset), gap, 1e-6);
        const Vec3 e = orientation_error(quat_from_rotation_vector(rot_offset) * orient(s), grid.q[k]);
        COOP_CHECK_NEAR_MAT(Vec3(expected_gap * rot_offset), e, 1e-5);
      }
    }
  }
}

TEST(Repetition, CovarianceShrinksWhereRepetitionsAgreeAndStaysWhereTheyScatter) {
  Fixture& f = fx();
  test::Rng rng(41);
  GridTrajectory grid = initial_grid();
  CovarianceModel cov_p, cov_o;
  const double s0 = 1.9e-4;
  cov_p.set_constant(s0);
  cov_o.set_constant(1e-2);
  for (int l = 1; l <= 8; ++l) {
    // a smooth random deviation, large (3 cm) in the first half, tiny (0.3 mm) in the second
    const Vec3 d = rng.vec3(-1, 1).normalized();
    const double phase_shift = rng.uniform(0, 2 * M_PI);
    run_repetition(f, grid, [&](double s, PhaseTick& t) {
      const double amp = (s < 0.5) ? 0.03 : 0.0003;
      t.p_m = t.p_l + amp * std::sin(2 * M_PI * 2 * s + phase_shift) * d + amp * 0.5 * d;
      t.q_m = t.q_l;
    });
    apply_update(f, cov_p, cov_o, 0.4, grid);
  }
  double free_trace = 0, precise_trace = 0;
  for (double s : {0.1, 0.2, 0.3}) free_trace += cov_p.at(f.basis, std::exp(-config::kAlphaX * s)).trace();
  for (double s : {0.7, 0.8, 0.9}) precise_trace += cov_p.at(f.basis, std::exp(-config::kAlphaX * s)).trace();
  CHECK(precise_trace < 0.05 * 3 * 3 * s0);  // shrunk by far more than 20x from s_0 I
  CHECK(free_trace > 10.0 * precise_trace);
  // positive definite everywhere
  for (std::size_t k = 0; k < kB; ++k) {
    const Eigen::SelfAdjointEigenSolver<Mat3> es(cov_p.at_grid(f.table, k));
    CHECK(es.eigenvalues().minCoeff() > 0.0);
  }
}

// (31) against its closed form: after one repetition with a known smooth deviation Delta p(s) (about 15 mm,
// so that zeta Delta p Delta p^T and (1 - zeta) s_0 I are of the same size), the new covariance at every
// inner grid point is (1 - zeta) s_0 I + zeta Delta p Delta p^T within 1 % (Frobenius; the fit of 25 kernels
// and the (10 um)^2 floor are all that separate them). zeta^2, zeta and 1 - zeta swapped, or a |Delta p|-scaled
// update each miss it by far more.
TEST(Repetition, CovarianceUpdateIsEquationThirtyOne) {
  Fixture& f = fx();
  GridTrajectory grid = initial_grid();
  CovarianceModel cov_p, cov_o;
  const double s0 = 1.9e-4, zeta = 0.4;
  cov_p.set_constant(s0);
  cov_o.set_constant(1e-2);
  auto delta = [](double s) { return Vec3(0.015 * std::cos(M_PI * s), 0.008 * std::sin(M_PI * s), 0.005); };
  run_repetition(f, grid, [&](double s, PhaseTick& t) {
    t.p_m = t.p_l + delta(s);
    t.q_m = t.q_l;
  });
  apply_update(f, cov_p, cov_o, zeta, grid);
  double worst = 0;
  for (std::size_t k = kB / 20; k < kB - kB / 20; ++k) {
    const double s = double(k) / double(kB - 1);
    const Vec3 d = delta(s);
    const Mat3 I = Mat3::Identity();
    const Mat3 expected = (1 - zeta) * s0 * I + zeta * d * d.transpose();
    const Mat3 got = cov_p.at_grid(f.table, k);
    worst = std::max(worst, (got - expected).norm() / expected.norm());
  }
  CHECK(worst <= 0.01);  // 0.2 % measured
  // the wrong readings are off by more than 10 % at some grid point each (26-36 % measured)
  double far_swapped = 0, far_squared = 0, far_scaled = 0;
  for (std::size_t k = kB / 20; k < kB - kB / 20; ++k) {
    const double s = double(k) / double(kB - 1);
    const Vec3 d = delta(s);
    const Mat3 I = Mat3::Identity();
    const Mat3 got = cov_p.at_grid(f.table, k);
    far_swapped = std::max(far_swapped, (got - (zeta * s0 * I + (1 - zeta) * d * d.transpose())).norm() / got.norm());
    far_squared = std::max(far_squared, (got - ((1 - zeta * zeta) * s0 * I + zeta * zeta * d * d.transpose())).norm() / got.norm());
    far_scaled = std::max(far_scaled, (got - ((1 - zeta) * s0 * I + zeta * d.norm() * d * d.transpose())).norm() / got.norm());
  }
  CHECK(far_swapped > 0.1);
  CHECK(far_squared > 0.1);
  CHECK(far_scaled > 0.1);
}

TEST(Repetition, CovarianceWithItsOwnForgettingFactorAboutTheUpdatedMean) {
  // (31) with zeta_sigma in place of zeta and (1 - zeta) Delta p: a task change (a constant 10 cm shift) enters
  // the covariance with zeta_sigma (1 - zeta)^2 instead of zeta; the mean (30) is unchanged
  const double s0 = 1.9e-4, zeta = 0.4, zeta_sigma = 0.7;
  const Vec3 shift(0, -0.10, 0);
  for (bool about_mean : {false, true}) {
    Fixture& f = fx();
    GridTrajectory grid = initial_grid();
    CovarianceModel cov_p, cov_o;
    constant_covariances(cov_p, cov_o, s0);
    run_at_offset(f, grid, shift);
    apply_update(f, cov_p, cov_o, zeta, grid, false, zeta_sigma, about_mean);
    const double w = about_mean ? (1 - zeta) * (1 - zeta) : 1.0;
    double worst = 0, worst_mean = 0;
    for (std::size_t k = kB / 20; k < kB - kB / 20; ++k) {
      const double s = double(k) / double(kB - 1);
      const Mat3 expected = (1 - zeta_sigma) * s0 * Mat3::Identity() + zeta_sigma * w * shift * shift.transpose();
      worst = std::max(worst, (cov_p.at_grid(f.table, k) - expected).norm() / expected.norm());
      worst_mean = std::max(worst_mean, (grid.p[k] - (path(s) + zeta * shift)).norm());
    }
    CHECK(worst <= 0.01);
    CHECK(worst_mean <= 1e-3);
  }
  // zeta_sigma out of [0, 1] is refused
  Fixture& f = fx();
  CovarianceModel cov_p, cov_o;
  constant_covariances(cov_p, cov_o, s0);
  CHECK(f.update.begin(f.sampler, cov_p, cov_o, zeta, false, 1.5, false) == Status::kInvalidArgument);
  CHECK(f.update.begin(f.sampler, cov_p, cov_o, zeta, false, NAN, true) == Status::kInvalidArgument);
}

TEST(Repetition, TheImpedanceForcesRateTermEntersTheCovarianceAndNotTheMean) {
  // (31)'s spread Delta p + dp_rate (PhaseTick::dp_rate, interpolated like p_m): a constant 4 mm offset across
  // the path and a rate term of 6 mm at right angles to it; the mean (30) takes the offset alone
  const double s0 = 1.9e-4, zeta = 0.4;
  const Vec3 offset(0, 0.004, 0), rate_term(0, 0, 0.006);
  Fixture& f = fx();
  GridTrajectory grid = initial_grid();
  CovarianceModel cov_p, cov_o;
  constant_covariances(cov_p, cov_o, s0);
  run_at_offset(f, grid, offset, rate_term);
  for (std::size_t k = 0; k < kB; ++k) COOP_CHECK_NEAR_MAT(rate_term, f.sampler.mean(k).dp_rate, 1e-12);
  apply_update(f, cov_p, cov_o, zeta, grid);
  const Vec3 spread = offset + rate_term;
  const Mat3 expected = (1 - zeta) * s0 * Mat3::Identity() + zeta * spread * spread.transpose();
  double worst = 0, worst_mean = 0;
  for (std::size_t k = kB / 20; k < kB - kB / 20; ++k) {
    const double s = double(k) / double(kB - 1);
    worst = std::max(worst, (cov_p.at_grid(f.table, k) - expected).norm() / expected.norm());
    worst_mean = std::max(worst_mean, (grid.p[k] - (path(s) + zeta * offset)).norm());
  }
  CHECK(worst <= 0.01);
  CHECK(worst_mean <= 1e-3);
  // a non-finite rate term is refused like any other non-finite sample
  PhaseTick bad;
  bad.dp_rate = Vec3(0, NAN, 0);
  CHECK(f.sampler.add(bad) == Status::kNonFinite);
}

TEST(Repetition, ZetaOutOfRangeAndIncompleteRepetitionAreRefused) {
  Fixture& f = fx();
  GridTrajectory grid = initial_grid();
  CovarianceModel cov_p, cov_o;
  cov_p.set_constant(1e-4);
  cov_o.set_constant(1e-4);
  run_repetition(f, grid, [](double, PhaseTick& t) { t.p_m = t.p_l; t.q_m = t.q_l; });
  CHECK(f.update.begin(f.sampler, cov_p, cov_o, -0.1, false) == Status::kInvalidArgument);
  CHECK(f.update.begin(f.sampler, cov_p, cov_o, 1.1, false) == Status::kInvalidArgument);
  CHECK(f.update.begin(f.sampler, cov_p, cov_o, NAN, false) == Status::kInvalidArgument);
  f.sampler.reset(config::kAlphaX);
  PhaseTick t;
  CHECK(ok(f.sampler.add(t)));
  CHECK(f.update.begin(f.sampler, cov_p, cov_o, 0.4, false) == Status::kNotReady);
  bool done = false;
  CHECK(f.update.step(f.table, 10, done) == Status::kWrongState);
}

TEST(Repetition, OrientationVarianceIsTrackedWhenEnabled) {
  Fixture& f = fx();
  GridTrajectory grid = initial_grid();
  CovarianceModel cov_p, cov_o;
  cov_p.set_constant(1e-4);
  cov_o.set_constant(1e-2);
  const CovarianceModel cov_o_before = cov_o;
  run_repetition(f, grid, [](double, PhaseTick& t) { t.p_m = t.p_l; t.q_m = t.q_l; });
  apply_update(f, cov_p, cov_o, 0.4, grid, false);
  COOP_CHECK_NEAR_MAT(cov_o_before.weights, cov_o.weights, 0.0);  // off: unchanged
  run_repetition(f, grid, [](double, PhaseTick& t) { t.p_m = t.p_l; t.q_m = t.q_l; });
  apply_update(f, cov_p, cov_o, 0.4, grid, true);
  const Mat3 S = cov_o.at(f.basis, 0.5);
  DOUBLES_EQUAL(0.6 * 1e-2, S(0, 0), 1e-5);  // (1 - zeta) Sigma_o with zero deviation
}

TEST(Repetition, CovarianceCoefficientsRoundTrip) {
  test::Rng rng(42);
  for (int i = 0; i < 1000; ++i) {
    const Mat3 R = rng.quat().toRotationMatrix();
    const Vec3 d(std::pow(10.0, rng.uniform(-8, -1)), std::pow(10.0, rng.uniform(-8, -1)), std::pow(10.0, rng.uniform(-8, -1)));
    const Mat3 S = R * d.asDiagonal() * R.transpose();
    CovarianceCoeffs c;
    CHECK(ok(covariance_to_coeffs(S, c)));
    const Mat3 back = covariance_from_coeffs(c);
    CHECK((back - S - kCovarianceFloor * Mat3::Identity()).norm() <= 1e-12 * S.norm() + 1e-18);
  }
  CovarianceCoeffs c;
  CHECK(covariance_to_coeffs(Mat3::Constant(NAN), c) == Status::kNonFinite);
  CHECK(covariance_to_coeffs(-Mat3::Identity(), c) == Status::kSingular);
}
