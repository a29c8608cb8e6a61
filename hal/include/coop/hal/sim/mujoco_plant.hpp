// The MuJoCo plant (default simulation): the generated scene (mujoco_scene.hpp) stepped by MuJoCo 2.2.2
// with SceneParams::mujoco_substeps fixed timesteps per control period; motor torques as generalised
// forces, the person's force as a Cartesian force on the plate. Deterministic: the same inputs give
// bit-identical states. Host only (MuJoCo allocates its model and data once, in create()).
#pragma once

#include <memory>
#include <string>

#include "coop/hal/sim/mujoco_scene.hpp"
#include "coop/hal/sim/plant.hpp"

struct mjModel_;
struct mjData_;

namespace coop::hal::sim {

class MujocoPlant final : public Plant {
 public:
  MujocoPlant();
  ~MujocoPlant();
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  /// Generate the MJCF, compile it and allocate the data. On failure, error() says why.
  [[nodiscard]] Status create(const SceneParams& scene, const MujocoSceneOptions& options = {});

  [[nodiscard]] Status reset(const Vec14& q) noexcept override;
  [[nodiscard]] Status set_plate_force(const PlateForce& force) noexcept override;
  [[nodiscard]] Status step(const Vec14& tau_motor) noexcept override;
  [[nodiscard]] const PlantState& state() const noexcept override { return state_; }
  [[nodiscard]] const char* name() const noexcept override { return "mujoco"; }

  /// Joint accelerations at the current state with tau_motor (mj_forward, no integration).
  [[nodiscard]] Status accelerations(const Vec14& tau_motor, Vec14& qdd) noexcept;

  [[nodiscard]] const std::string& mjcf() const noexcept { return mjcf_; }
  [[nodiscard]] const std::string& error() const noexcept { return error_; }
  [[nodiscard]] const mjModel_* model() const noexcept { return m_; }
  [[nodiscard]] mjData_* data() noexcept { return d_; }
  /// Pose of the TCP site of an arm, tau_b.
  [[nodiscard]] Pose tcp_b(std::size_t arm) const noexcept;

 private:
  void apply_inputs(const Vec14& tau_motor) noexcept;
  void publish() noexcept;

  SceneParams scene_{};
  MujocoSceneOptions options_{};
  std::string mjcf_;
  std::string error_;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  int qpos_adr_[kJoints] = {};
  int dof_adr_[kJoints] = {};
  int tcp_site_[kArms] = {};
  int plate_body_ = -1;
  int plate_qpos_ = -1;
  int plate_dof_ = -1;
  PlateForce force_{};
  PlantState state_{};
  int bad_qacc_warnings_ = 0;
};

}  // namespace coop::hal::sim
