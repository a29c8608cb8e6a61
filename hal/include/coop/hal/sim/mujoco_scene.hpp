// MJCF of the simulated scene, generated from the core's parameters (docs/simulation.md, "The MuJoCo
// scene"): both LWR-4 arms of SceneParams::model (standard DH chains, link inertias, limits) with the
// plant's joint friction and armature, the plate with its hole (exact inertia) welded to both TCPs, the
// obstacle and the rod. Host only (std::string).
#pragma once

#include <string>

#include "coop/hal/sim/scene.hpp"

namespace coop::hal::sim {

struct MujocoSceneOptions {
  bool with_plate = true;   ///< false: the arms alone (no plate, no welds), for model comparisons
  bool with_extras = true;  ///< false: no friction, no armature (the controller's model exactly)
};

/// Names in the generated model (the arms come from tools/mjcf's arm writer): bodies "arm1_link1".."arm1_link7"
/// and "arm1_tcp" (site "arm1_tcp"), joints "arm1_j1".."arm1_j7", the same with "arm2_"; body "plate" (free
/// joint "plate_free"), sites "plate_hole", "plate_grip"; welds "grasp1", "grasp2"; geoms "rod", "obstacle".
/// The joint friction and armature are not in the text: MujocoPlant sets them on the compiled model
/// (dof_damping, dof_frictionloss, dof_armature) and the text says so in a comment.
[[nodiscard]] std::string make_scene_mjcf(const SceneParams& scene, const MujocoSceneOptions& options);

}  // namespace coop::hal::sim
