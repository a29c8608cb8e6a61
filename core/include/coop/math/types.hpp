// Fixed-size linear-algebra types of the core. Nothing dynamic: no dynamic-size Eigen type appears in core/.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "coop/config.hpp"

namespace coop {

using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
using Vec4 = Eigen::Matrix<Scalar, 4, 1>;
using Vec6 = Eigen::Matrix<Scalar, 6, 1>;
using Vec7 = Eigen::Matrix<Scalar, 7, 1>;
using Vec12 = Eigen::Matrix<Scalar, 12, 1>;
using Vec14 = Eigen::Matrix<Scalar, 14, 1>;
using Mat3 = Eigen::Matrix<Scalar, 3, 3>;
using Mat4 = Eigen::Matrix<Scalar, 4, 4>;
using Mat6 = Eigen::Matrix<Scalar, 6, 6>;
using Mat7 = Eigen::Matrix<Scalar, 7, 7>;
using Mat67 = Eigen::Matrix<Scalar, 6, 7>;
using Mat12 = Eigen::Matrix<Scalar, 12, 12>;
using Mat14 = Eigen::Matrix<Scalar, 14, 14>;
using Mat12x14 = Eigen::Matrix<Scalar, 12, 14>;
/// Unit quaternion, Hamilton convention, q = (w, x, y, z) = (v, u) of eq. (28).
using Quat = Eigen::Quaternion<Scalar>;

/// A rigid transform: rotation R and translation p, x_parent = R x_child + p.
struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
};

}  // namespace coop
