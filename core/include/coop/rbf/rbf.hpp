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
#include <limits>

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

  /// Kernels further than this in exponent from the nearest one are not evaluated (normalised()).
  static constexpr Scalar kDroppedExponent = Scalar(40);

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

  /// Normalised basis phi_i(x) = psi_i / sum psi (eq. 7, 8, 10). Computed from the exponents
  /// e_i = h_i (x - c_i)^2 shifted by the smallest one, phi_i = exp(e_min - e_i) / sum_k exp(e_min - e_k),
  /// which is the same ratio without underflow anywhere. Kernels with e_i - e_min > kDroppedExponent are
  /// not evaluated: each is below e^-40 = 4e-18 of the largest term (which is 1), so together they are
  /// below the sum's rounding and change phi by less than 1e-16. That skips the exp() of all but the
  /// kernels near x (4-10 of 25 with this rule's widths). Always sums to 1; a non-finite x gives the
  /// nearer end kernel.
  void normalised(Scalar x, Vector& phi) const noexcept {
    Vector e;
    Scalar e_min = std::numeric_limits<Scalar>::infinity();
    for (std::size_t i = 0; i < K; ++i) {
      const Scalar d = x - centres(int(i));
      e(int(i)) = widths(int(i)) * d * d;
      if (e(int(i)) < e_min) e_min = e(int(i));
    }
    if (!(e_min < std::numeric_limits<Scalar>::infinity())) {  // x is NaN or infinite
      phi.setZero();
      phi(x >= centres(int(K - 1)) ? 0 : int(K - 1)) = Scalar(1);  // +inf: the first, -inf and NaN: the last
      return;
    }
    Scalar sum = Scalar(0);
    for (std::size_t i = 0; i < K; ++i) {
      const Scalar r = e(int(i)) - e_min;
      phi(int(i)) = r <= kDroppedExponent ? std::exp(-r) : Scalar(0);
      sum += phi(int(i));
    }
    phi /= sum;  // >= 1: the smallest exponent's term is exp(0)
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
