// RBF encoding of the phase-dependent covariance Sigma_ap(x) of eq. (31) (Algorithm 1, lines 2 and 13).
//
// Positive definiteness by construction: the six coefficients that are encoded are those of the Cholesky
// factor L of Sigma = L L^T with its diagonal stored as logarithms,
//   c = (ln L00, L10, ln L11, L20, L21, ln L22),
// each approximated as c_j(x) = sum_i w_ij phi_i(x) with the normalised basis of coop/rbf/rbf.hpp. Any
// weights give a symmetric positive definite Sigma(x) = L(x) L(x)^T, and a constant Sigma (s_0 I) is
// reproduced exactly.
//
// Fitting uses the fixed phase grid: the normal matrix A = sum_k phi(x_k) phi(x_k)^T depends only on the grid
// and the basis, so it is factorised once at start-up (FixedGridFit) and a fit is an accumulation of
// sum_k phi(x_k) y_k^T (sliceable) plus two triangular solves.
#pragma once

#include <Eigen/Cholesky>

#include "coop/config.hpp"
#include "coop/math/types.hpp"
#include "coop/rbf/rbf.hpp"
#include "coop/status.hpp"

namespace coop {

using CovarianceCoeffs = Eigen::Matrix<Scalar, 6, 1>;

/// Floor added to a covariance before it is factorised [m^2 or rad^2]: (10 um)^2, far below eps of (34).
inline constexpr Scalar kCovarianceFloor = 1e-10;

/// Sigma -> c. Sigma is symmetrised and floored by kCovarianceFloor I. kNonFinite or kSingular on bad input.
[[nodiscard]] Status covariance_to_coeffs(const Mat3& Sigma, CovarianceCoeffs& c) noexcept;
/// c -> Sigma = L L^T (always symmetric positive definite for finite c).
[[nodiscard]] Mat3 covariance_from_coeffs(const CovarianceCoeffs& c) noexcept;

/// The covariance fit's basis table, stored in float to take 50 kB instead of 100 kB of the board's
/// 512 KiB static-RAM budget). phi in [0, 1] rounded to float errs by <= 6e-8; the fit is exact for the
/// rounded basis it is fitted and evaluated with on the grid (A and the right-hand side use the same rows),
/// and evaluating at an arbitrary phase with the exact basis (CovarianceModel::at) differs from the grid
/// by ~1e-7 relative: far below the repetition-to-repetition variance the covariance describes.
using PhaseTableStorage = float;
using PhaseTable = RbfTable<config::kCovarianceKernels, config::kPhaseBins, PhaseTableStorage>;
using CovarianceWeights = Eigen::Matrix<Scalar, int(config::kCovarianceKernels), 6>;

/// Sigma(x) from RBF weights.
struct CovarianceModel {
  CovarianceWeights weights = CovarianceWeights::Zero();

  /// Sigma(x) = s I for every x.
  void set_constant(Scalar s) noexcept;
  /// Sigma at phase x.
  [[nodiscard]] Mat3 at(const RbfBasis<config::kCovarianceKernels>& basis, Scalar x) const noexcept;
  /// Sigma at grid point k (from the precomputed table).
  [[nodiscard]] Mat3 at_grid(const PhaseTable& table, std::size_t k) const noexcept;
};

/// Least squares on the fixed phase grid for K kernels: factorise once, then fit any number of outputs.
template <std::size_t K, std::size_t Bins, int Outputs, typename Storage = PhaseTableStorage>
class FixedGridFit {
 public:
  using Table = RbfTable<K, Bins, Storage>;
  using Weights = Eigen::Matrix<Scalar, int(K), Outputs>;
  using Row = Eigen::Matrix<Scalar, 1, Outputs>;

  /// Build and factorise A = sum phi phi^T + ridge I (ridge = 1e-10 trace(A) / K). Not for the tick.
  [[nodiscard]] Status prepare(const Table& table) noexcept {
    Eigen::Matrix<Scalar, int(K), int(K)> A = Eigen::Matrix<Scalar, int(K), int(K)>::Zero();
    for (std::size_t k = 0; k < Bins; ++k) {
      const typename Table::Vector phi = table.row(k);
      A.noalias() += phi * phi.transpose();
    }
    A.diagonal().array() += Scalar(1e-10) * A.trace() / Scalar(K);
    llt_.compute(A);
    prepared_ = (llt_.info() == Eigen::Success);
    return prepared_ ? Status::kOk : Status::kSingular;
  }
  [[nodiscard]] bool prepared() const noexcept { return prepared_; }

  /// Add the target y_k of grid point k to the right-hand side sum phi(x_k) y_k^T (caller-owned).
  static void add(const Table& table, std::size_t k, const Row& y, Weights& rhs) noexcept {
    const typename Table::Vector phi = table.row(k);
    rhs.noalias() += phi * y;
  }
  /// Solve A w = rhs (bounded: two K x K triangular solves).
  [[nodiscard]] Status solve(const Weights& rhs, Weights& w) const noexcept {
    if (!prepared_) return Status::kNotReady;
    Weights solution;
    // Column by column: Eigen's matrix right-hand-side solve compiles in a heap fallback for its workspace.
    for (int c = 0; c < Outputs; ++c) solution.col(c) = llt_.solve(rhs.col(c));
    if (!solution.allFinite()) return Status::kNonFinite;
    w = solution;
    return Status::kOk;
  }

 private:
  Eigen::LLT<Eigen::Matrix<Scalar, int(K), int(K)>> llt_;
  bool prepared_ = false;
};

}  // namespace coop
