// The simulated scene shared by both plants and the co-worker (docs/simulation.md, "The scene"):
// the core's bimanual model (arms, layout, grasps), the real plate (with its hole), what the plant adds
// that the controller does not model (joint friction, rotor armature), the obstacle and the rod.
// Portable, no heap.
#pragma once

#include "coop/hal/sim/coworker.hpp"
#include "coop/model/bimanual_model.hpp"

namespace coop::hal::sim {

/// The plate as it really is: a homogeneous box with a through hole (the controller's model knows the
/// plain box). Plate frame: centre of the box, x toward the person (the far end), y toward arm 1, z up.
struct PlateGeometry {
  Vec3 size_m = Vec3(0.30, 0.40, 0.01);      ///< outer box (the core's default plate)
  double density_kgpm3 = 2.0 / (0.30 * 0.40 * 0.01);  ///< the core's 2.0 kg over the plain box
  Vec3 hole_center_plate = Vec3(0.09, 0.0, 0.0);      ///< hole at the far end [m]
  double hole_radius_m = 0.015;
  Vec3 grip_point_plate = Vec3(0.15, 0.0, 0.0);       ///< the person holds the middle of the far edge
};

/// Mass, centre of mass and inertia of the plate with its hole, in the plate frame (exact: box minus a
/// cylinder through the thickness).
[[nodiscard]] RigidBodyInertia plate_inertia(const PlateGeometry& plate) noexcept;

/// What the plants add to the arms beyond the controller's model. Defaults documented in
/// docs/simulation.md ("Joint friction and armature").
struct JointExtras {
  /// Scale on the identified friction of the bare LWR-4 joints (Jubien et al. 2014, lwr4::friction):
  /// in torque control the arm's joint-torque feedback removes most of it; 0.1 leaves ~1 Nm Coulomb.
  double friction_scale = 0.1;
  bool coulomb = true;
  bool viscous = true;
  /// Rotor inertia reflected to the joints, as it remains after the torque feedback [kg m^2].
  Vec7 armature = (Vec7() << 0.10, 0.10, 0.05, 0.05, 0.02, 0.01, 0.01).finished();
  bool use_armature = true;
  /// The model plant smooths Coulomb friction as F_c tanh(qd / coulomb_velocity) [rad/s].
  double coulomb_velocity_radps = 0.01;
  /// Joint stops of the model plant at the model's joint limits (MuJoCo: the joints' range constraint): a
  /// one-sided spring-damper, tau = -k pen - d qd while the joint is past its limit, never pulling it in.
  bool joint_stops = true;
  double stop_stiffness_Nmprad = 2000.0;
  double stop_damping_Nmsprad = 20.0;
};

/// A vertical cylinder standing on the table (z = 0) of tau_b.
struct Rod {
  Vec3 base_b = Vec3(0.64, -0.30, 0.0);
  double height_m = 0.33;
  double radius_m = 0.008;
};

struct Obstacle {
  Vec3 center_b = Vec3(0.64, -0.15, 0.21);
  Vec3 size_m = Vec3(0.10, 0.04, 0.42);   ///< full edge lengths
};

struct SceneParams {
  BimanualModel model;       ///< the core's model: arms (their base_b), grasps, q_home, gravity
  PlateGeometry plate;
  JointExtras extras;
  Rod rod;
  Obstacle obstacle;
  /// Plate contact with the rod and the obstacle (MuJoCo only). Off by default: the person's intention
  /// avoids the obstacle and the metrics measure the hole to the rod axis.
  bool contacts = false;
  /// Physics substeps per control period (MuJoCo: timestep = period / substeps).
  int mujoco_substeps = 2;
  int model_substeps = 4;
  /// MuJoCo: time constant of the weld constraints (solref, critically damped) [s]; >= 2 timesteps.
  double weld_timeconst_s = 0.002;
  /// Model plant: spring-damper between each flange and its grasp on the plate.
  double coupling_stiffness_Npm = 2.0e5;
  double coupling_damping_Nspm = 600.0;
  double coupling_stiffness_Nmprad = 1.0e4;
  double coupling_damping_Nmsprad = 4.0;
  /// How far the plate slides down onto the rod at the goal [m].
  double insertion_depth_m = 0.03;
};

/// The default scene: the core's default bimanual model, the plate above, rod and obstacle as above.
[[nodiscard]] SceneParams default_scene() noexcept;

/// Plate frame in tau_b when arm 1's TCP is at tcp1_b (the grasp object_in_tcp[0]).
[[nodiscard]] Pose plate_from_tcp1(const SceneParams& scene, const Pose& tcp1_b) noexcept;

/// Where the hole centre sits on the rod at the goal (rod top minus the insertion depth), tau_b.
[[nodiscard]] Vec3 goal_hole_position(const SceneParams& scene) noexcept;

/// The co-worker of the default task in this scene: start at the hole's position at q_home, over the
/// obstacle, down onto the rod; segments free / over obstacle (precision) / free / approach (precision).
/// hole_start_b: the hole at the start (from the plant's state after reset).
[[nodiscard]] CoWorkerConfig default_coworker(const SceneParams& scene, const Vec3& hole_start_b) noexcept;

}  // namespace coop::hal::sim
