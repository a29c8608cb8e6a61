#include "coop/adapt/covariance.hpp"

#include <cmath>

#include "coop/math/linalg.hpp"

namespace coop {

Status covariance_to_coeffs(const Mat3& Sigma, CovarianceCoeffs& c) noexcept {
  if (!Sigma.allFinite()) return Status::kNonFinite;
  const Mat3 S = symmetrised(Sigma) + kCovarianceFloor * Mat3::Identity();
  const Eigen::LLT<Mat3> llt(S);
  if (llt.info() != Eigen::Success) return Status::kSingular;
  const Mat3 L = llt.matrixL();
  if (!(L(0, 0) > 0 && L(1, 1) > 0 && L(2, 2) > 0)) return Status::kSingular;
  c << std::log(L(0, 0)), L(1, 0), std::log(L(1, 1)), L(2, 0), L(2, 1), std::log(L(2, 2));
  return Status::kOk;
}

Mat3 covariance_from_coeffs(const CovarianceCoeffs& c) noexcept {
  Mat3 L = Mat3::Zero();
  L(0, 0) = std::exp(c(0));
  L(1, 0) = c(1);
  L(1, 1) = std::exp(c(2));
  L(2, 0) = c(3);
  L(2, 1) = c(4);
  L(2, 2) = std::exp(c(5));
  return L * L.transpose();
}

void CovarianceModel::set_constant(Scalar s) noexcept {
  // Normalised basis sums to one, so constant weights give constant coefficients.
  const Scalar log_l = Scalar(0.5) * std::log(s);
  weights.setZero();
  weights.col(0).setConstant(log_l);
  weights.col(2).setConstant(log_l);
  weights.col(5).setConstant(log_l);
}

Mat3 CovarianceModel::at(const RbfBasis<config::kCovarianceKernels>& basis, Scalar x) const noexcept {
  RbfBasis<config::kCovarianceKernels>::Vector phi;
  basis.normalised(x, phi);
  const CovarianceCoeffs c = weights.transpose() * phi;
  return covariance_from_coeffs(c);
}

Mat3 CovarianceModel::at_grid(const PhaseTable& table, std::size_t k) const noexcept {
  const CovarianceCoeffs c = weights.transpose() * table.row(k);
  return covariance_from_coeffs(c);
}

}  // namespace coop
