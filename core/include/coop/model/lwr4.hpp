// KUKA LWR-4 parameters: the one place where the numbers live (controller model and simulated plant both
// come from here; tools/mjcf writes the MuJoCo model from them). Sources are named in core/src/model/lwr4.cpp
// beside each table and in docs/model.md.
#pragma once

#include "coop/model/arm_model.hpp"

namespace coop::lwr4 {

inline constexpr Scalar kShoulderHeight_m = Scalar(0.3105);  ///< d_1: mounting surface to shoulder
inline constexpr Scalar kUpperArm_m = Scalar(0.4);           ///< d_3
inline constexpr Scalar kForearm_m = Scalar(0.39);           ///< d_5
inline constexpr Scalar kFlange_m = Scalar(0.078);           ///< wrist centre to flange

using coop::JointFriction;
/// Joint-level Coulomb and viscous friction of the bare arm joint (Jubien et al. 2014); make_arm_model puts it
/// in ArmModel::friction. Not in the dynamics: the law may compensate a fraction of it, a simulated plant adds a
/// fraction of it (docs/simulation.md "Joint friction and armature").
[[nodiscard]] JointFriction friction(std::size_t joint) noexcept;

/// Joint j's position, velocity and torque limits (SI units), the table every layer takes them from.
[[nodiscard]] JointLimits joint_limits(std::size_t joint) noexcept;
/// The torque limits of both arms [Nm], arm 1 then arm 2 (the defaults of the law, the simulation port, the
/// FRI port and the emulated KRC).
[[nodiscard]] Vec14 bimanual_torque_limits() noexcept;
/// The symmetric position limits of one arm's joints [rad]: q_min,j = -q_max,j (the FRI port and the
/// emulated KRC clip commanded positions to them).
[[nodiscard]] Vec7 position_limits() noexcept;
/// The velocity limits of one arm's joints [rad/s].
[[nodiscard]] Vec7 velocity_limits() noexcept;

/// One LWR-4 arm: DH, inertias, limits, joint friction; base at the identity of tau_b, TCP = flange, no payload.
/// Finalized (finalize_arm_model has succeeded).
[[nodiscard]] ArmModel make_arm_model() noexcept;

}  // namespace coop::lwr4
