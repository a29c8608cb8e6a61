// Small fixed-size linear algebra of the paper: the SPD square root of (37) and the
// Frenet-Serret path frame of (33) with the paper's suspension rule.
#pragma once

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

#include "coop/math/types.hpp"

namespace coop {

/// Principal square root of a symmetric positive semi-definite 3x3 matrix: S = S^T, S S = A.
/// A is symmetrised first; eigenvalues below 0 (round-off) are clamped to 0. Bounded time
/// (Eigen's fixed-size self-adjoint solver, at most 30 n QR sweeps).
[[nodiscard]] Mat3 spd_sqrt(const Mat3& A) noexcept;

/// Damping of M e'' + D e' + K e = 0 with modal damping ratio `ratio` in every mode (Albu-Schaeffer et al.
/// 2003, "Cartesian impedance control of redundant robots": factorisation design): with M = L L^T,
///   D = L (2 ratio (L^-1 K L^-T)^1/2) L^T,
/// so L^-1 D L^-T = 2 ratio K~^1/2 and every mode of K~ = L^-1 K L^-T is damped with `ratio`. K symmetric
/// positive semi-definite (negative eigenvalues of K~ from round-off count as 0). False (D unchanged) when M is
/// not positive definite. M = I gives (37)'s D = 2 ratio sqrt(K).
[[nodiscard]] bool modal_damping(const Mat3& M, const Mat3& K, Scalar ratio, Mat3& D) noexcept;

/// The path frame R_bp = [n b t] of (33), as columns in the base frame (it maps path-frame
/// coordinates to base coordinates: x_b = R_bp x_p). Its third column t is the direction of motion.
///
/// Suspension (paper, after (33)): when |v| < eps_v the frame is not updated at all and the previous
/// one is kept. When |v x a| < eps_va (straight motion) the normal is undefined: n and b are kept
/// (re-orthogonalised to the current tangent), while t = v/|v| still follows the motion; on a straight
/// line this is exactly the previous frame. Before the first valid frame:
///  - if |v| >= eps_v but the motion is straight, t = v/|v| and n, b complete it deterministically
///    (b = t x e, e the base axis least aligned with t, normalised; n = b x t);
///  - if |v| < eps_v, the identity (t = base z) is used.
/// Never produces NaN: the frame is orthonormal and right-handed (det = +1) at all times.
struct PathFrame {
  Mat3 R_bp = Mat3::Identity();
  bool has_frame = false;     ///< a frame from real motion exists
  bool last_suspended = true; ///< the last update kept the previous frame
};

/// Update the path frame from the DMP's velocity v and acceleration a (eq. 33).
/// Returns true when the frame was recomputed, false when suspended.
/// eps_t <= eps_v: below eps_v, an existing frame's tangent still follows v/|v| (n and b kept, as on a
/// straight line) while |v| >= eps_t; the default eps_t = infinity keeps the paper's whole-frame suspension.
bool update_path_frame(PathFrame& frame, const Vec3& v, const Vec3& a, Scalar eps_v, Scalar eps_va,
                       Scalar eps_t = std::numeric_limits<Scalar>::infinity()) noexcept;

/// Start a frame from a known direction of motion t (e.g. a DMP's first non-zero velocity) before any real
/// motion: t normalised, n and b completed as for straight motion, has_frame set so that the next slow ticks
/// keep it instead of falling back to the identity. False (frame unchanged) when t is zero or not finite.
bool seed_path_frame(PathFrame& frame, const Vec3& t) noexcept;

/// Symmetrise: (A + A^T) / 2.
[[nodiscard]] inline Mat3 symmetrised(const Mat3& A) noexcept { return Scalar(0.5) * (A + A.transpose()); }

}  // namespace coop

namespace coop {

/// Eigen-decomposition of a symmetric N x N matrix by the cyclic Jacobi method with a FIXED number of sweeps
/// (bounded, data-independent time; no heap: Eigen's dense solver for N > 3 runs through dynamic-size blocks
/// whose temporaries may reach the heap). A = V diag(lambda) V^T, V orthonormal, lambda unsorted.
/// 12 sweeps reduce the off-diagonal norm of a 12 x 12 matrix to round-off (quadratic convergence).
template <int N>
void symmetric_eigen_jacobi(const Eigen::Matrix<Scalar, N, N>& A_in, Eigen::Matrix<Scalar, N, 1>& lambda,
                            Eigen::Matrix<Scalar, N, N>& V, int sweeps = 12) noexcept {
  Eigen::Matrix<Scalar, N, N> A = Scalar(0.5) * (A_in + A_in.transpose());
  V.setIdentity();
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    for (int p = 0; p < N - 1; ++p) {
      for (int q = p + 1; q < N; ++q) {
        const Scalar apq = A(p, q);
        if (apq == Scalar(0)) continue;
        // rotation angle that zeroes A(p, q) (Golub and Van Loan, symmetric Schur 2x2)
        const Scalar tau = (A(q, q) - A(p, p)) / (Scalar(2) * apq);
        const Scalar t = (tau >= Scalar(0) ? Scalar(1) : Scalar(-1)) / (std::abs(tau) + std::sqrt(Scalar(1) + tau * tau));
        const Scalar c = Scalar(1) / std::sqrt(Scalar(1) + t * t);
        const Scalar s = t * c;
        for (int k = 0; k < N; ++k) {  // A <- A J (columns p, q)
          const Scalar akp = A(k, p), akq = A(k, q);
          A(k, p) = c * akp - s * akq;
          A(k, q) = s * akp + c * akq;
        }
        for (int k = 0; k < N; ++k) {  // A <- J^T A (rows p, q)
          const Scalar apk = A(p, k), aqk = A(q, k);
          A(p, k) = c * apk - s * aqk;
          A(q, k) = s * apk + c * aqk;
        }
        for (int k = 0; k < N; ++k) {  // V <- V J
          const Scalar vkp = V(k, p), vkq = V(k, q);
          V(k, p) = c * vkp - s * vkq;
          V(k, q) = s * vkp + c * vkq;
        }
      }
    }
  }
  lambda = A.diagonal();
}

/// True when every coefficient of m is finite. One multiply-add per coefficient and one comparison at the
/// end: 0 * x is (+-)0 for a finite x and NaN for +-inf or NaN, and a sum of (+-)0 is (+-)0. Cheaper on the
/// control tick than a compare and branch per coefficient (Eigen's allFinite), with the same answer.
template <typename Derived>
[[nodiscard]] inline bool all_finite(const Eigen::DenseBase<Derived>& m) noexcept {
  return (m.derived().array() * Scalar(0)).sum() == Scalar(0);
}

/// Smallest eigenvalue of a symmetric positive definite N x N matrix A = L L^T (llt its Cholesky factor) by
/// inverse iteration: x <- A^-1 x / |A^-1 x|, `iterations` times from the start vector x (any non-zero
/// vector; normalised here), then the Rayleigh quotient x^T A x / x^T x, which is >= lambda_min(A) for any x
/// and converges to it. x returns the last unit iterate, the start of the next call when A changes slowly
/// (warm start). Returns NaN when an iterate is zero or not finite. Bounded time: `iterations` solves.
template <int N>
[[nodiscard]] Scalar smallest_eigenvalue_estimate(const Eigen::LLT<Eigen::Matrix<Scalar, N, N>>& llt,
                                                  const Eigen::Matrix<Scalar, N, N>& A,
                                                  Eigen::Matrix<Scalar, N, 1>& x, int iterations) noexcept {
  Scalar nx = x.norm();
  if (!(nx > Scalar(0)) || !std::isfinite(nx)) return std::numeric_limits<Scalar>::quiet_NaN();
  x /= nx;
  for (int k = 0; k < iterations; ++k) {
    x = llt.solve(x);
    nx = x.norm();
    if (!(nx > Scalar(0)) || !std::isfinite(nx)) return std::numeric_limits<Scalar>::quiet_NaN();
    x /= nx;
  }
  return x.dot(A * x);
}

}  // namespace coop
