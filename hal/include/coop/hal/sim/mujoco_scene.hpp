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

/// Names in the generated model: bodies "arm1_link1".."arm1_link7", joints "arm1_joint1".., sites
/// "arm1_tcp", "arm1_flange"; body "plate" (free joint "plate_free"), site "plate_hole", site "plate_grip";
/// welds "grasp1", "grasp2"; geoms "rod", "obstacle".
[[nodiscard]] std::string make_scene_mjcf(const SceneParams& scene, const MujocoSceneOptions& options);

}  // namespace coop::hal::sim
