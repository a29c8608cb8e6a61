// RBF basis (eq. 7-10) and the precomputed phase-grid tables.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <type_traits>

#include "coop/config.hpp"
#include "coop/rbf/rbf.hpp"
#include "test_helpers.hpp"

using namespace coop;

namespace {
constexpr std::size_t kN = config::kShapeKernels;
constexpr std::size_t kBins = config::kPhaseBins;
RbfTable<kN, kBins> g_table;  // static storage, as in the core
}  // namespace

TEST_GROUP(Rbf){};

TEST(Rbf, CentresAndWidthsFollowTheRule) {
  const auto b = RbfBasis<kN>::make(config::kAlphaX);
  DOUBLES_EQUAL(1.0, b.centres(0), 0.0);
  DOUBLES_EQUAL(std::exp(-config::kAlphaX), b.centres(int(kN - 1)), 1e-15);
  for (std::size_t i = 0; i + 1 < kN; ++i) {
    const double d = b.centres(int(i + 1)) - b.centres(int(i));
    CHECK(d < 0.0);  // decreasing with i
    DOUBLES_EQUAL(2.0 / (d * d), b.widths(int(i)), 1e-9);
  }
  DOUBLES_EQUAL(b.widths(int(kN - 2)), b.widths(int(kN - 1)), 0.0);
}

TEST(Rbf, NormalisedBasisSumsToOneOnTheGrid) {
  const auto b = RbfBasis<kN>::make(config::kAlphaX);
  g_table.build(b, config::kAlphaX);
  for (std::size_t k = 0; k < kBins; ++k) {
    DOUBLES_EQUAL(1.0, g_table.rows[k].sum(), 1e-14);
    CHECK(g_table.rows[k].minCoeff() >= 0.0);
  }
  DOUBLES_EQUAL(1.0, g_table.phase[0], 0.0);
  DOUBLES_EQUAL(std::exp(-config::kAlphaX), g_table.phase[kBins - 1], 1e-15);
}

TEST(Rbf, TableEqualsDirectEvaluation) {
  const auto b = RbfBasis<kN>::make(config::kAlphaX);
  g_table.build(b, config::kAlphaX);
  test::Rng rng(21);
  RbfBasis<kN>::Vector w;
  for (std::size_t i = 0; i < kN; ++i) w(int(i)) = rng.uniform(-5, 5);
  for (std::size_t k = 0; k < kBins; ++k) {
    const double x = std::exp(-config::kAlphaX * double(k) / double(kBins - 1));
    // direct evaluation from eq. (9), independent of the class
    double num = 0, den = 0;
    for (std::size_t i = 0; i < kN; ++i) {
      const double psi = std::exp(-b.widths(int(i)) * (x - b.centres(int(i))) * (x - b.centres(int(i))));
      num += w(int(i)) * psi;
      den += psi;
    }
    DOUBLES_EQUAL(num / den, g_table.evaluate(w, k), 1e-12);
    DOUBLES_EQUAL(num / den, b.evaluate(w, x), 1e-12);
  }
}

TEST(Rbf, ConstantWeightsReproduceConstant) {
  const auto b = RbfBasis<config::kSpeedKernels>::make(config::kAlphaX);
  RbfBasis<config::kSpeedKernels>::Vector w = RbfBasis<config::kSpeedKernels>::Vector::Constant(0.7);
  for (double x = 0.0; x <= 1.0; x += 0.01) DOUBLES_EQUAL(0.7, b.evaluate(w, x), 1e-14);
  // far outside the centres the fallback still sums to one
  RbfBasis<config::kSpeedKernels>::Vector phi;
  b.normalised(-50.0, phi);
  DOUBLES_EQUAL(1.0, phi.sum(), 0.0);
}

// The normalised basis against eq. (9) evaluated directly in long double, coefficient by coefficient, on a
// dense sweep of the phase domain [0, 1]: every coefficient within 2e-15 (absolute; phi <= 1). Beyond the
// domain it still sums to one.
TEST(Rbf, NormalisedBasisEqualsEquationNineCoefficientByCoefficient) {
  const auto shape = RbfBasis<kN>::make(config::kAlphaX);
  const auto speed = RbfBasis<config::kSpeedKernels>::make(config::kAlphaX);
  auto check = [](const auto& basis, double x) {
    constexpr int n = int(std::decay_t<decltype(basis)>::Vector::RowsAtCompileTime);
    typename std::decay_t<decltype(basis)>::Vector phi;
    basis.normalised(x, phi);
    long double psi[n], sum = 0;
    for (int i = 0; i < n; ++i) {
      const long double d = (long double)x - basis.centres(i);
      psi[i] = std::exp(-(long double)basis.widths(i) * d * d);
      sum += psi[i];
    }
    for (int i = 0; i < n; ++i) DOUBLES_EQUAL(double(psi[i] / sum), phi(i), 2e-15);
    DOUBLES_EQUAL(1.0, phi.sum(), 1e-15);
  };
  for (int k = 0; k <= 20000; ++k) {
    const double x = k / 20000.0;
    check(shape, x);
    check(speed, x);
  }
  for (double x : {-0.05, -1.0, 1.05, 3.0}) {
    RbfBasis<kN>::Vector phi;
    shape.normalised(x, phi);
    DOUBLES_EQUAL(1.0, phi.sum(), 1e-15);
    CHECK(phi.minCoeff() >= 0.0);
  }
}
