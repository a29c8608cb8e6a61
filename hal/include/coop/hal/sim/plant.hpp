// The plant interface: a simulated bimanual robot carrying the plate (docs/simulation.md).
// Two implementations: MujocoPlant (hal/sim/mujoco_plant.hpp, host) and ModelPlant (hal/sim/model_plant.hpp,
// portable, no heap). The simulation robot port (sim_robot_port.hpp) drives either one.
#pragma once

#include <cstdint>

#include "coop/hal/robot_port.hpp"
#include "coop/math/types.hpp"
#include "coop/status.hpp"

namespace coop::hal::sim {

/// Everything a plant reports after a step. Base frame tau_b = the simulation's world frame.
struct PlantState {
  double time_s = 0.0;               ///< simulated time [s]
  std::uint64_t steps = 0;           ///< control periods simulated since reset
  Vec14 q = Vec14::Zero();           ///< joint positions [rad], arm 1 then arm 2
  Vec14 qd = Vec14::Zero();          ///< joint velocities [rad/s]
  Vec14 qdd = Vec14::Zero();         ///< joint accelerations of the last substep [rad/s^2]
  Vec14 tau_motor = Vec14::Zero();   ///< torque applied by the motors in the last period [Nm]
  Vec14 tau_friction = Vec14::Zero();  ///< joint friction torque acting on the joints (last substep) [Nm]
  /// Torque on the joints from outside the arms: the plate coupling, the person (through the plate) and
  /// contacts (last substep) [Nm]. What a joint-torque-sensing robot would estimate as external.
  Vec14 tau_external = Vec14::Zero();
  Pose plate_b;                      ///< plate frame (centre of the plate's outer box) in tau_b
  Vec3 plate_v_b = Vec3::Zero();     ///< linear velocity of the plate frame origin [m/s], tau_b
  Vec3 plate_omega_b = Vec3::Zero(); ///< angular velocity of the plate [rad/s], tau_b
  Pose flange_b[kArms];              ///< flange frames in tau_b
};

/// A force on the plate from outside the robot (the person's hand).
struct PlateForce {
  Vec3 force_b = Vec3::Zero();       ///< [N], tau_b
  Vec3 point_plate = Vec3::Zero();   ///< point of application, plate frame [m]
};

class Plant {
 public:
  /// Put both arms at rest at q (the plate where the flanges hold it, at rest), time 0.
  [[nodiscard]] virtual Status reset(const Vec14& q) noexcept = 0;
  /// The force on the plate held during the following steps (until changed).
  [[nodiscard]] virtual Status set_plate_force(const PlateForce& force) noexcept = 0;
  /// Advance one control period (config::kControlPeriod_s) with the motor torque tau held constant.
  /// Non-finite tau: kNonFinite and nothing happens. kNonFinite also when the simulation diverged.
  [[nodiscard]] virtual Status step(const Vec14& tau_motor) noexcept = 0;
  [[nodiscard]] virtual const PlantState& state() const noexcept = 0;
  /// Short name ("mujoco", "model").
  [[nodiscard]] virtual const char* name() const noexcept = 0;

 protected:
  Plant() = default;
  ~Plant() = default;
  Plant(const Plant&) = default;
  Plant& operator=(const Plant&) = default;
};

}  // namespace coop::hal::sim
