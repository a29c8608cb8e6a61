// RBF kernels and the precomputed phase table on the target (eq. 7-10).
#include <cmath>

#include "check.hpp"
#include "coop/config.hpp"
#include "coop/platform/console.h"
#include "coop/rbf/rbf.hpp"

namespace coop::selftest {
namespace {

using Basis = RbfBasis<config::kShapeKernels>;
using Table = RbfTable<config::kShapeKernels, config::kPhaseBins>;

// The adaptation's table: kPhaseBins x kShapeKernels doubles (200 KB), built once, placed in the
// board's explicit static buffer region (.buffers in linker/mps2_an500.ld).
COOP_STATIC_BUFFER(rbf_table) Table g_table;

}  // namespace

void check_rbf() {
  const Basis basis = Basis::make(config::kAlphaX);
  g_table.build(basis, config::kAlphaX);
  Group g("RBF basis: normalised sums = 1 on the grid, table = direct evaluation, constant weights");
  Basis::Vector w;
  for (int i = 0; i < int(config::kShapeKernels); ++i) w(i) = std::sin(0.3 * i) + 0.1 * i;
  const Basis::Vector constant = Basis::Vector::Constant(2.5);
  for (std::size_t k = 0; k < config::kPhaseBins; ++k) {
    const double x = g_table.phase[k];
    g.near(std::fabs(g_table.rows[k].sum() - 1.0), 1e-14, "sum phi = 1");
    g.check(g_table.rows[k].minCoeff() >= 0.0, "phi >= 0");
    Basis::Vector direct;
    basis.normalised(x, direct);
    g.near((direct - g_table.rows[k]).cwiseAbs().maxCoeff(), 0.0, "table row = direct evaluation");
    g.near(std::fabs(g_table.evaluate(w, k) - basis.evaluate(w, x)), 1e-14, "sum(w phi): table = direct");
    g.near(std::fabs(basis.evaluate(constant, x) - 2.5), 1e-13, "constant weights give the constant");
  }
  g.near(std::fabs(g_table.phase[0] - 1.0), 0.0, "grid starts at x = 1");
  g.near(std::fabs(g_table.phase[config::kPhaseBins - 1] - std::exp(-config::kAlphaX)), 1e-15, "grid ends at exp(-alpha_x)");
}

}  // namespace coop::selftest
