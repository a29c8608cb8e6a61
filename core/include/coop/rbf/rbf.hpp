// Radial basis functions on the DMP phase x in (0, 1] (eq. 7-10) and precomputed tables of their
// normalised values on the adaptation's fixed phase grid.
//
// Rule (docs/math.md, the paper's group's convention): K kernels with centres
//   c_i = exp(-alpha_x i / (K - 1)), i = 0..K-1   (evenly spaced in nominal time, c_0 = 1),
// widths h_i = 2 / (c_{i+1} - c_i)^2, the last width copying the one before, and
//   psi_i(x) = exp(-h_i (x - c_i)^2).
// The normalised basis phi_i(x) = psi_i(x) / sum_k psi_k(x) sums to 1 everywhere.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include "coop/config.hpp"
#include "coop/math/types.hpp"

namespace coop {

/// Phase of grid point k of the adaptation grid with `bins` points: x_k = exp(-alpha_x k / (bins - 1)).
[[nodiscard]] inline Scalar phase_grid_point(std::size_t k, std::size_t bins, Scalar alpha_x) noexcept {
  return std::exp(-alpha_x * Scalar(k) / Scalar(bins - 1));
}

template <std::size_t K>
struct RbfBasis {
  static_assert(K >= 2, "an RBF basis needs at least two kernels");
  using Vector = Eigen::Matrix<Scalar, int(K), 1>;

  Vector centres;
  Vector widths;

  /// Centres and widths by the documented rule for phase decay alpha_x.
  static RbfBasis make(Scalar alpha_x) noexcept {
    RbfBasis b;
    for (std::size_t i = 0; i < K; ++i) b.centres(int(i)) = std::exp(-alpha_x * Scalar(i) / Scalar(K - 1));
    for (std::size_t i = 0; i + 1 < K; ++i) {
      const Scalar d = b.centres(int(i + 1)) - b.centres(int(i));
      b.widths(int(i)) = Scalar(2) / (d * d);
    }
    b.widths(int(K - 1)) = b.widths(int(K - 2));
    return b;
  }

  /// Raw kernel values psi_i(x) (eq. 9).
  void kernels(Scalar x, Vector& psi) const noexcept {
    for (std::size_t i = 0; i < K; ++i) {
      const Scalar d = x - centres(int(i));
      psi(int(i)) = std::exp(-widths(int(i)) * d * d);
    }
  }

  /// Normalised basis phi_i(x) = psi_i / sum psi. The sum is never 0 for x in [0, 1] with this rule;
  /// a vanishing sum (x far outside) falls back to the nearest kernel, so the result always sums to 1.
  void normalised(Scalar x, Vector& phi) const noexcept {
    kernels(x, phi);
    const Scalar s = phi.sum();
    if (s > Scalar(1e-300)) {
      phi /= s;
    } else {
      phi.setZero();
      phi(x >= centres(int(K - 1)) ? 0 : int(K - 1)) = Scalar(1);
    }
  }

  /// sum(w_i psi_i(x)) / sum(psi_i(x)) (eq. 7, 8, 10 without their extra factors).
  [[nodiscard]] Scalar evaluate(const Vector& weights, Scalar x) const noexcept {
    Vector phi;
    normalised(x, phi);
    return weights.dot(phi);
  }
};

/// Normalised basis values on the fixed adaptation phase grid, computed once (never on the tick):
/// row k holds phi(x_k). Static storage of Bins x K values of type Storage (Scalar by default; the
/// covariance fit stores float, coop/adapt/covariance.hpp). row(k) gives the row as Scalars.
template <std::size_t K, std::size_t Bins, typename Storage = Scalar>
struct RbfTable {
  static_assert(Bins >= 2, "the phase grid needs at least two points");
  using Basis = RbfBasis<K>;
  using Vector = typename Basis::Vector;
  using StoredVector = Eigen::Matrix<Storage, int(K), 1>;

  std::array<StoredVector, Bins> rows;
  std::array<Scalar, Bins> phase;

  void build(const Basis& basis, Scalar alpha_x) noexcept {
    for (std::size_t k = 0; k < Bins; ++k) {
      phase[k] = phase_grid_point(k, Bins, alpha_x);
      Vector phi;
      basis.normalised(phase[k], phi);
      rows[k] = phi.template cast<Storage>();
    }
  }

  /// Row k as Scalars (a no-op view when Storage = Scalar).
  [[nodiscard]] auto row(std::size_t k) const noexcept { return rows[k].template cast<Scalar>(); }
  /// sum(w phi) at grid point k.
  [[nodiscard]] Scalar evaluate(const Vector& weights, std::size_t k) const noexcept { return weights.dot(row(k)); }
};

}  // namespace coop
