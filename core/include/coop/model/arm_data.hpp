// Preallocated workspace of the arm algorithms (Pinocchio-style Data). One per arm; no heap.
// Positions marked _r are relative to the arm's base origin (tau_b axes): the algorithms work about that
// point to keep the numbers small; the _b poses are absolute in tau_b.
#pragma once

#include <array>

#include "coop/config.hpp"
#include "coop/math/types.hpp"

namespace coop {

struct ArmData {
  static constexpr std::size_t kJoints = config::kJointsPerArm;

  // --- forward kinematics ---
  std::array<Pose, kJoints + 1> frame_b{};  ///< link frames 0..7 in tau_b
  Pose tcp_b;                               ///< TCP in tau_b
  std::array<Vec3, kJoints + 1> p_r{};      ///< frame origins relative to the base origin
  Vec3 tcp_r = Vec3::Zero();                ///< TCP relative to the base origin
  std::array<Vec3, kJoints> axis{};         ///< unit axis of joint i+1 (= z of frame i)
  std::array<Vec3, kJoints> axis_moment{};  ///< p_r[i] x axis[i]: linear part of the motion subspace S_i

  // --- link inertias in tau_b axes about the base origin: mass, first moment m c, rotational inertia ---
  std::array<Vec3, kJoints> link_first_moment{};
  std::array<Mat3, kJoints> link_rot_inertia{};
  // composite (subtree) inertias of links i..7 for the CRBA (and the gravity torques)
  std::array<Scalar, kJoints> sub_mass{};
  std::array<Vec3, kJoints> sub_first_moment{};
  std::array<Mat3, kJoints> sub_rot_inertia{};

  // --- velocity / bias-acceleration recursion (spatial, tau_b axes, base origin) ---
  std::array<Vec3, kJoints> omega{};  ///< angular velocity of link i+1
  std::array<Vec3, kJoints> vel_o{};  ///< linear velocity of the link point at the base origin
  std::array<Vec3, kJoints> acc_w{};  ///< angular acceleration (bias, or with q'' for rnea)
  std::array<Vec3, kJoints> acc_o{};  ///< spatial linear acceleration at the base origin
  std::array<Vec3, kJoints> force_n{};  ///< moment about the base origin of the subtree force
  std::array<Vec3, kJoints> force_f{};  ///< force of the subtree
};

}  // namespace coop
