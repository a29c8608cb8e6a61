// Simulated CiA 402 drives for the fieldbus HAL (docs/fieldbus.md, "Simulated drives"): 14 drives (the
// device-side state machine of hal/cia402) backed by a simulation plant (hal/sim), served over CANopen
// (CanDriveSim, any CanCarrier per bus) or the EtherCAT-style exchange (EthercatDriveSim), with fault
// injection: a drive fault, lost frames, a wrong working counter, late frames.
//
// Timing model: RPDO / frame outputs act on reception (CANopen transmission type 0xFE); at each SYNC (CAN)
// or frame (EtherCAT) the plant advances one period with the targets received since the last one, then
// the drives report. The simulated brakes hold the arms: the plant advances only while all 14 drives have
// been applying torque (operation enabled, CST) since the previous cycle. This makes a run over a
// transport follow the same trajectory as SimRobotPort in process, up to the drive units' quantization.
#pragma once

#include <cstdint>

#include "coop/hal/can/canopen.hpp"
#include "coop/hal/cia402/cia402_port.hpp"
#include "coop/hal/ethercat/ethercat.hpp"
#include "coop/hal/sim/plant.hpp"

namespace coop::tools {

using hal::cia402::kDrives;

struct FaultPlan {
  std::int64_t drive_fault_cycle = -1;  ///< sim cycle at which drive_fault_drive faults (-1: never)
  std::size_t drive_fault_drive = 0;
  std::uint16_t drive_fault_code = 0x2310;  ///< EMCY code (continuous over-current)
  std::int64_t lost_from = -1;          ///< first sim cycle without any answer
  std::uint32_t lost_count = 0;
  std::int64_t wrong_wkc_from = -1;     ///< EtherCAT: answers with WKC - 1 (one slave did not process)
  std::uint32_t wrong_wkc_count = 0;
  std::int64_t late_from = -1;          ///< answers held back by late_delay_ns
  std::uint32_t late_count = 0;
  std::int64_t late_delay_ns = 5'000'000;
  [[nodiscard]] static bool in(std::int64_t from, std::uint32_t count, std::int64_t cycle) noexcept {
    return from >= 0 && cycle >= from && cycle < from + std::int64_t(count);
  }
};

/// 14 drives on a plant. Not thread-safe: one server thread uses it.
class SimDrives {
 public:
  /// clock: the time the late-frame delays are measured in (a lock-step run's simulated clock,
  /// lockstep.hpp); nullptr: CLOCK_MONOTONIC.
  SimDrives(hal::sim::Plant& plant, const hal::cia402::JointScaling* scaling, const FaultPlan& faults,
            hal::cia402::MonotonicClock* clock = nullptr) noexcept;

  void power_on() noexcept;
  /// Called before every plant step (e.g. to set the person's force): hook(user, plant, cycle).
  using StepHook = void (*)(void* user, hal::sim::Plant& plant, std::uint64_t cycle);
  void set_step_hook(StepHook hook, void* user) noexcept {
    hook_ = hook;
    hook_user_ = user;
  }
  /// Outputs of drive i received (RPDO or frame).
  void apply_outputs(std::size_t i, const hal::cia402::RxPdo& out) noexcept;
  /// One SYNC / frame: plant step (if all drives applied torque since the last cycle), automatic
  /// transitions, fault injection. Returns the sim cycle index it completed.
  std::int64_t cycle() noexcept;
  [[nodiscard]] hal::cia402::TxPdo inputs(std::size_t i) const noexcept;

  [[nodiscard]] const hal::cia402::DriveDevice& device(std::size_t i) const noexcept { return dev_[i]; }
  [[nodiscard]] std::int64_t cycles() const noexcept { return cycles_; }
  [[nodiscard]] std::uint64_t plant_steps() const noexcept { return plant_steps_; }
  /// Largest |target torque| received per drive [per-mille] and targets received beyond the joint limit.
  [[nodiscard]] int max_abs_target(std::size_t i) const noexcept { return max_abs_target_[i]; }
  [[nodiscard]] std::uint64_t limit_violations() const noexcept { return limit_violations_; }
  /// A drive fault raised in the last cycle() (for EMCY), or kDrives.
  [[nodiscard]] std::size_t new_fault() const noexcept { return new_fault_; }
  [[nodiscard]] const FaultPlan& faults() const noexcept { return faults_; }
  [[nodiscard]] hal::sim::Plant& plant() noexcept { return plant_; }
  /// Now on the drives' clock [ns].
  [[nodiscard]] std::int64_t now_ns() noexcept;

 private:
  hal::sim::Plant& plant_;
  hal::cia402::MonotonicClock* clock_;
  hal::cia402::JointScaling scaling_[kDrives];
  FaultPlan faults_;
  hal::cia402::DriveDevice dev_[kDrives];
  std::int16_t target_[kDrives] = {};
  std::int16_t applied_[kDrives] = {};
  int max_abs_target_[kDrives] = {};
  std::uint64_t limit_violations_ = 0;
  std::int64_t cycles_ = 0;
  std::uint64_t plant_steps_ = 0;
  bool all_enabled_before_ = false;
  std::size_t new_fault_ = kDrives;
  StepHook hook_ = nullptr;
  void* hook_user_ = nullptr;
};

struct CanSimConfig {
  bool fd = true;
  bool brs = true;
  std::size_t buses = 2;
  std::size_t drives_per_bus = 7;
  std::uint8_t first_node = 1;
  std::uint32_t heartbeat_period_cycles = 100;  ///< producer heartbeat time (0: none)
};

/// The drives' side of CANopen over one carrier per bus.
class CanDriveSim {
 public:
  CanDriveSim(SimDrives& drives, hal::can::CanCarrier* const* buses, const CanSimConfig& config) noexcept;
  /// Boot-up heartbeats (the nodes are pre-operational until NMT start).
  void power_on() noexcept;
  /// Wait up to timeout_ns for traffic and serve it. kOk, or a carrier error.
  [[nodiscard]] Status poll(std::int64_t timeout_ns) noexcept;
  [[nodiscard]] std::uint64_t frames_in() const noexcept { return frames_in_; }
  /// When the earliest held-back (late) frame is due on the drives' clock [ns], or -1 if none is held.
  [[nodiscard]] std::int64_t next_due_ns() const noexcept { return late_count_ > 0 ? late_[0].due_ns : -1; }

 private:
  void serve(std::size_t bus, const hal::can::CanFrame& f) noexcept;
  void respond(std::size_t bus) noexcept;
  void send(std::size_t bus, const hal::can::CanFrame& f, bool late) noexcept;
  void flush_late(bool all) noexcept;

  SimDrives& drives_;
  hal::can::CanCarrier* buses_[hal::can::kMaxBuses] = {};
  CanSimConfig config_;
  bool operational_[kDrives] = {};
  bool sync_pending_[hal::can::kMaxBuses] = {};
  std::uint8_t sync_counter_ = 0;
  std::uint8_t stepped_counter_ = 0;
  std::uint64_t frames_in_ = 0;
  struct Late {
    std::int64_t due_ns;
    std::size_t bus;
    hal::can::CanFrame frame;
  };
  Late late_[64];
  std::size_t late_count_ = 0;
};

/// The slaves' side of the EtherCAT-style exchange.
class EthercatDriveSim {
 public:
  EthercatDriveSim(SimDrives& drives, hal::ethercat::EthercatCarrier& carrier) noexcept
      : drives_(drives), carrier_(carrier) {}
  [[nodiscard]] Status poll(std::int64_t timeout_ns) noexcept;
  [[nodiscard]] std::uint64_t frames_in() const noexcept { return frames_in_; }
  /// When the held-back (late) answer is due on the drives' clock [ns], or -1 if none is held.
  [[nodiscard]] std::int64_t next_due_ns() const noexcept { return held_due_ns_; }
  hal::ethercat::Mac mac{{0x02, 0, 0, 0, 0, 0x02}};

 private:
  SimDrives& drives_;
  hal::ethercat::EthercatCarrier& carrier_;
  std::uint64_t frames_in_ = 0;
  std::uint8_t held_[hal::ethercat::kEthernetFrameBytes] = {};
  std::size_t held_size_ = 0;
  std::int64_t held_due_ns_ = -1;
};

/// CLOCK_MONOTONIC [ns].
[[nodiscard]] std::int64_t monotonic_ns() noexcept;

}  // namespace coop::tools
