// MJCF (MuJoCo XML) from the core's arm parameters: the simulated plant and the MuJoCo cross-check use the
// same numbers as the controller's model (coop/model/lwr4.hpp), written with 17 significant digits.
//
// Body layout per arm (docs/model.md): <prefix>base = link frame 0 at ArmModel::base_b in the world (= tau_b);
// <prefix>link<i> = link frame i-1 rotated by joint i about its z axis (MuJoCo puts the hinge at the body
// origin), so link i's DH frame is the fixed transform Tz(d_i) Tx(a_i) Rx(alpha_i) inside body link<i>, and
// body link<i+1> sits exactly there. <prefix>tcp is a body welded to link7 at the TCP, with a site of the
// same name; the arm's payload share is its inertial (when included). Joint <prefix>j<i>, motor <prefix>m<i>.
// Dynamics options match rigid-body dynamics exactly: no armature, damping, friction loss or springs
// unless friction is asked for (the plant may add the LWR-4 joint friction, lwr4::friction()).
#pragma once

#include <string>

#include "coop/model/arm_model.hpp"
#include "coop/model/bimanual_model.hpp"

namespace coop::mjcf {

struct ArmOptions {
  std::string prefix = "arm1_";
  bool include_payload = true;    ///< the arm's payload share as the inertial of the <prefix>tcp body
  bool include_actuators = true;  ///< torque motors, ctrlrange = +- tau_max
  bool include_visuals = true;    ///< capsules between joint origins (no collision: contype = conaffinity = 0)
  bool include_friction = false;  ///< joint damping / frictionloss from lwr4::friction() (a plant that differs)
};

struct SceneOptions {
  std::string model_name = "coop";
  double timestep_s = 0.001;
  std::string integrator = "RK4";
  std::string extra_worldbody;  ///< appended inside <worldbody> (e.g. a free plate)
  std::string extra_sections;   ///< appended inside <mujoco> after the actuators (e.g. <equality>, <sensor>)
};

/// The <body> tree of one arm (to place inside <worldbody>).
[[nodiscard]] std::string arm_bodies(const ArmModel& model, const ArmOptions& options, int indent = 4);

/// The <motor> elements of one arm (to place inside <actuator>); empty without actuators.
[[nodiscard]] std::string arm_motors(const ArmModel& model, const ArmOptions& options, int indent = 4);

/// A complete MJCF document with one arm; gravity from model.gravity_b.
[[nodiscard]] std::string arm_mjcf(const ArmModel& model, const ArmOptions& arm_options = ArmOptions{},
                                   const SceneOptions& scene = SceneOptions{});

/// A complete MJCF document with both arms (prefixes arm1_, arm2_), a table, and (when
/// scene.extra_worldbody is empty) a keyframe "home" at q_home.
/// With include_payload each arm carries its share of the object at its TCP (as the controller's model);
/// without, the object is left to scene.extra_worldbody.
[[nodiscard]] std::string bimanual_mjcf(const BimanualModel& model, bool include_payload = true,
                                        const SceneOptions& scene = SceneOptions{}, bool include_friction = false);

}  // namespace coop::mjcf
