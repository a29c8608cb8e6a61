// Small fixed-size linear algebra of the paper: the SPD square root of (37) and the
// Frenet-Serret path frame of (33) with the paper's suspension rule.
#pragma once

#include "coop/math/types.hpp"

namespace coop {

/// Principal square root of a symmetric positive semi-definite 3x3 matrix: S = S^T, S S = A.
/// A is symmetrised first; eigenvalues below 0 (round-off) are clamped to 0. Bounded time
/// (Eigen's fixed-size self-adjoint solver, at most 30 n QR sweeps).
[[nodiscard]] Mat3 spd_sqrt(const Mat3& A) noexcept;

/// The path frame R_bp = [n b t] of (33), as columns in the base frame (it maps path-frame
/// coordinates to base coordinates: x_b = R_bp x_p). Its third column t is the direction of motion.
///
/// Suspension (paper, after (33)): when |v| < eps_v the frame is not updated at all and the previous
/// one is kept. When |v x a| < eps_va (straight motion) the normal is undefined: n and b are kept
/// (re-orthogonalised to the new tangent), while t = v/|v| still follows the motion; on a straight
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
bool update_path_frame(PathFrame& frame, const Vec3& v, const Vec3& a, Scalar eps_v, Scalar eps_va) noexcept;

/// Symmetrise: (A + A^T) / 2.
[[nodiscard]] inline Mat3 symmetrised(const Mat3& A) noexcept { return Scalar(0.5) * (A + A.transpose()); }

}  // namespace coop
