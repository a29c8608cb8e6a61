#include "coop/math/linalg.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace coop {

Mat3 spd_sqrt(const Mat3& A) noexcept {  // used by (37): D = 2 sqrt(K)
  const Eigen::SelfAdjointEigenSolver<Mat3> es(symmetrised(A), Eigen::ComputeEigenvectors);
  Vec3 s = es.eigenvalues();
  for (int i = 0; i < 3; ++i) s(i) = (s(i) > Scalar(0)) ? std::sqrt(s(i)) : Scalar(0);
  const Mat3& V = es.eigenvectors();
  return symmetrised(V * s.asDiagonal() * V.transpose());
}

bool modal_damping(const Mat3& M, const Mat3& K, Scalar ratio, Mat3& D) noexcept {
  const Eigen::LLT<Mat3> llt(symmetrised(M));
  if (llt.info() != Eigen::Success) return false;
  Mat3 L_inv = Mat3::Identity();
  // column by column: Eigen's matrix-RHS triangular solve goes through its blocked (heap-capable) kernel
  for (int c = 0; c < 3; ++c) llt.matrixL().solveInPlace(L_inv.col(c));
  const Mat3 K_t = L_inv * symmetrised(K) * L_inv.transpose();
  const Mat3 L = llt.matrixL();
  D = symmetrised(Scalar(2) * ratio * (L * spd_sqrt(K_t) * L.transpose()));
  return true;
}

namespace {

Mat3 frame_from_tangent(const Vec3& t) noexcept {
  // The base axis least aligned with t gives a well-conditioned cross product.
  const Vec3 a = t.cwiseAbs();
  Vec3 e = Vec3::UnitX();
  if (a.y() <= a.x() && a.y() <= a.z()) e = Vec3::UnitY();
  else if (a.z() <= a.x() && a.z() <= a.y()) e = Vec3::UnitZ();
  const Vec3 b = t.cross(e).normalized();
  const Vec3 n = b.cross(t);
  Mat3 R;
  R.col(0) = n;
  R.col(1) = b;
  R.col(2) = t;
  return R;
}

/// The tangent follows t while n and b are kept: n re-orthogonalised against t (parallel transport), or b
/// when n is nearly along t. Exactly the old frame when t did not change.
void follow_tangent(PathFrame& frame, const Vec3& t) noexcept {
  if (!frame.has_frame) {
    frame.R_bp = frame_from_tangent(t);
    frame.has_frame = true;
    return;
  }
  const Vec3 n_old = frame.R_bp.col(0);
  const Vec3 b_old = frame.R_bp.col(1);
  Vec3 n = n_old - n_old.dot(t) * t;
  Vec3 b;
  if (n.norm() > Scalar(0.5)) {
    n.normalize();
    b = t.cross(n);
  } else {
    b = (b_old - b_old.dot(t) * t).normalized();
    n = b.cross(t);
  }
  frame.R_bp.col(0) = n;
  frame.R_bp.col(1) = b;
  frame.R_bp.col(2) = t;
}

}  // namespace

bool update_path_frame(PathFrame& frame, const Vec3& v, const Vec3& a, Scalar eps_v, Scalar eps_va,
                       Scalar eps_t) noexcept {
  // eq. (33): t = v/|v|, b = v x a / |v x a|, n = b x t; suspended for slow or straight motion.
  const Scalar vn = v.norm();
  if (!std::isfinite(vn) || !a.allFinite()) {
    frame.last_suspended = true;
    return false;
  }
  if (!(vn >= eps_v)) {
    // slow: the frame is kept, except that an existing frame's tangent keeps following v down to eps_t
    if (frame.has_frame && vn >= eps_t && vn > Scalar(0)) follow_tangent(frame, v / vn);
    frame.last_suspended = true;
    return false;
  }
  const Vec3 t = v / vn;
  const Vec3 va = v.cross(a);
  const Scalar van = va.norm();
  if (!(van >= eps_va)) {
    // Straight motion: the normal is undefined, so n and b are kept (suspended) but the tangent
    // follows v, so the direction of motion always gets the along-path stiffness.
    follow_tangent(frame, t);
    frame.last_suspended = true;
    return false;
  }
  const Vec3 b = va / van;
  const Vec3 n = b.cross(t);
  frame.R_bp.col(0) = n;
  frame.R_bp.col(1) = b;
  frame.R_bp.col(2) = t;
  frame.has_frame = true;
  frame.last_suspended = false;
  return true;
}

bool seed_path_frame(PathFrame& frame, const Vec3& t) noexcept {
  const Scalar n = t.norm();
  if (!(n > Scalar(0)) || !std::isfinite(n)) return false;
  frame.R_bp = frame_from_tangent(t / n);
  frame.has_frame = true;
  frame.last_suspended = true;
  return true;
}

}  // namespace coop
