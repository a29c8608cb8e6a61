// The simulation robot port: the RobotPort contract (robot_port.hpp) over a simulated Plant.
// Simulated time by default (read() returns at once, the plant advances in write()); real-time pacing
// when given a CyclePacer (hal::PeriodicPacer over platform/posix). No heap.
#pragma once

#include "coop/model/lwr4.hpp"
#include "coop/hal/robot_port.hpp"
#include "coop/hal/sim/plant.hpp"

namespace coop::hal::sim {

struct SimPortConfig {
  /// Symmetric torque limits per joint [Nm]; write() clips to them (default: the LWR-4 table).
  Vec14 tau_max = lwr4::bimanual_torque_limits();
  /// Consecutive missed cycles tolerated (the last command is held); one more puts both arms in fault.
  std::uint32_t max_missed_cycles = 20;
  /// In fault the simulated brakes act as joint damping [Nm s/rad] (no motor torque).
  double brake_damping_Nms = 200.0;
  /// Report PlantState::tau_external as ArmMeasurement::tau_external.
  bool report_tau_external = true;
  CyclePacer* pacer = nullptr;  ///< real-time pacing; nullptr: simulated time
};

class SimRobotPort final : public RobotPort {
 public:
  SimRobotPort(Plant& plant, const SimPortConfig& config) noexcept : plant_(plant), config_(config) {}

  [[nodiscard]] Status read(RobotState& state) noexcept override;
  [[nodiscard]] Status write(const RobotCommand& command) noexcept override;

  /// Leave the fault state (explicit re-enable): the held command becomes zero torque.
  [[nodiscard]] Status reenable() noexcept override;
  /// The brakes at once (the fault state's joint damping): kOk.
  [[nodiscard]] Status request_stop() noexcept override;
  /// Start over after plant.reset(): cycle 0, counters cleared.
  void restart() noexcept;

  [[nodiscard]] bool in_fault() const noexcept { return fault_; }
  [[nodiscard]] std::uint32_t missed_cycles() const noexcept { return missed_; }
  [[nodiscard]] std::uint32_t saturated_cycles() const noexcept { return saturated_; }
  [[nodiscard]] const Vec14& applied_torque() const noexcept { return held_; }
  [[nodiscard]] Plant& plant() noexcept { return plant_; }

 private:
  Status advance(const Vec14& tau) noexcept;

  Plant& plant_;
  SimPortConfig config_;
  Vec14 held_ = Vec14::Zero();
  std::uint64_t cycle_ = 0;
  std::uint32_t missed_ = 0;
  std::uint32_t consecutive_missed_ = 0;
  std::uint32_t saturated_ = 0;
  bool cycle_open_ = false;
  bool fault_ = false;
};

}  // namespace coop::hal::sim
