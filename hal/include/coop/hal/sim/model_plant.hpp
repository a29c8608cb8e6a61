// The model-based plant: both arms integrated with the core's own rigid-body dynamics (CRBA + RNEA of
// coop/model), plus the joint friction and armature of SceneParams::extras, and the plate as a free rigid
// body (its exact inertia, with the hole) coupled to each TCP by a stiff 6-D spring-damper
// (docs/simulation.md, "The model plant"). Semi-implicit Euler with model_substeps per control period.
// Portable C++: no MuJoCo, no heap, no exceptions; bounded time per step, so it can run on the board.
#pragma once

#include "coop/hal/sim/plant.hpp"
#include "coop/hal/sim/scene.hpp"
#include "coop/model/arm_data.hpp"

namespace coop::hal::sim {

class ModelPlant final : public Plant {
 public:
  ModelPlant() = default;

  /// Take the scene (copied). kInvalidArgument for bad coupling or substep values.
  [[nodiscard]] Status configure(const SceneParams& scene) noexcept;

  [[nodiscard]] Status reset(const Vec14& q) noexcept override;
  [[nodiscard]] Status set_plate_force(const PlateForce& force) noexcept override;
  [[nodiscard]] Status step(const Vec14& tau_motor) noexcept override;
  [[nodiscard]] const PlantState& state() const noexcept override { return state_; }
  [[nodiscard]] const char* name() const noexcept override { return "model"; }

  /// Joint accelerations for the current state and tau_motor (one evaluation, no integration).
  [[nodiscard]] Status accelerations(const Vec14& tau_motor, Vec14& qdd) noexcept;

 private:
  Status substep(const Vec14& tau_motor, double dt) noexcept;
  Status evaluate(const Vec14& tau_motor, Vec14& qdd, Vec3& a_com, Vec3& omega_dot) noexcept;
  void publish() noexcept;

  SceneParams scene_{};
  ArmModel arm_[kArms]{};    // the arms without payload (the plate is simulated as a body)
  ArmData data_[kArms]{};
  RigidBodyInertia plate_{};  // exact plate, plate frame
  Pose grasp_in_plate_[kArms]{};  // TCP frames in the plate frame when held
  bool configured_ = false;
  // state
  Vec14 q_ = Vec14::Zero();
  Vec14 qd_ = Vec14::Zero();
  Vec3 p_com_ = Vec3::Zero();  // plate centre of mass, tau_b
  Vec3 v_com_ = Vec3::Zero();
  Mat3 R_plate_ = Mat3::Identity();
  Vec3 omega_ = Vec3::Zero();
  PlateForce force_{};
  PlantState state_{};
  Vec14 last_friction_ = Vec14::Zero();
  Vec14 last_external_ = Vec14::Zero();
  Vec14 last_qdd_ = Vec14::Zero();
  Pose tcp_[kArms]{};
};

}  // namespace coop::hal::sim
