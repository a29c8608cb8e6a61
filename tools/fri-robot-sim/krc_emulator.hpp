// The emulated KUKA robot controller (KRC) of both LWR-4 arms for FRI (docs/fri.md, "The emulator"):
// one FRI connection per arm over one simulated bimanual plant (hal/sim: the model plant or MuJoCo).
// Every cycle it answers nothing itself: it steps the plant with the command the remote answered to the
// previous measurement (joint impedance: K (q_cmd - q) - D qd + addJntTrq + the arm's gravity, which the
// KRC compensates and reports), then sends the new measurement. It computes the quality from the answer
// rate and latency over the last 100 packets like the real one, runs the KRL program's start-up
// (MONITOR -> quality PERFECT -> friStart on the remote's request -> COMMAND; friStop when the request is
// cleared or the quality falls to UNACCEPTABLE), and injects faults into the datagrams it sends.
// No heap, no OS: the driver (krc_udp.hpp, or the tests' lock-step link) moves the bytes and gives time.
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/model/lwr4.hpp"
#include "coop/hal/fri/fri_codec.hpp"
#include "coop/hal/sim/plant.hpp"
#include "coop/model/arm_data.hpp"
#include "coop/model/arm_model.hpp"
#include "coop/model/bimanual_model.hpp"

namespace coop::fri_sim {

using hal::fri::FriCommand;
using hal::fri::FriMeasurement;
using hal::fri::FriQuality;
using hal::fri::FriState;

/// Faults injected into the measurement datagrams (KRC -> remote) unless marked otherwise. Rates are per
/// datagram in [0, 1]. Only arms in arm_mask (bit 0 = arm 1) are hit.
struct KrcFaults {
  double loss_rate = 0.0;             ///< random loss
  double command_loss_rate = 0.0;     ///< random loss of the remote's commands (remote -> KRC)
  std::uint64_t burst_start_cycle = 0;  ///< deterministic loss of burst_length datagrams from this cycle
  std::uint32_t burst_length = 0;
  double duplicate_rate = 0.0;        ///< sent twice
  double reorder_rate = 0.0;          ///< held back and sent after the next one
  double delay_rate = 0.0;            ///< sent delay_cycles later (arrives with or after newer ones)
  std::uint32_t delay_cycles = 3;
  double corrupt_rate = 0.0;          ///< one random byte replaced by another value
  double truncate_rate = 0.0;         ///< cut at a random length
  std::uint8_t arm_mask = 0x3;
  /// Override of the computed quality (-2: none) during cycles [force_from_cycle, force_to_cycle).
  int force_quality = -2;
  std::uint64_t force_from_cycle = 0;
  std::uint64_t force_to_cycle = ~std::uint64_t(0);
  std::uint64_t seed = 1;
};

/// Quality from the last 100 packets: the best level whose miss-rate and mean-latency limits both hold
/// (latency as a share of the cycle); UNACCEPTABLE if none.
struct KrcQualityLimits {
  double perfect_miss = 0.02, ok_miss = 0.05, bad_miss = 0.10;
  double perfect_latency = 0.4, ok_latency = 0.6, bad_latency = 0.8;
};

struct KrcEmulatorConfig {
  double cycle_s = 0.001;                  ///< friOpen(1)
  /// The first friStart on quality alone (no request bit needed); a remote that set the request and cleared it
  /// still gets friStop, and after any friStop (the remote's or a quality drop) friStart needs the request, as
  /// the KRL program in docs/fri.md does it
  bool auto_start = false;
  FriQuality start_quality = FriQuality::kPerfect;
  std::uint32_t start_delay_cycles = 5;    ///< friStart takes this long
  double monitor_stiffness_Nmprad = 2000;  ///< MONITOR: the KRC holds the arm (position control)
  double monitor_damping = 0.7;
  Vec14 tau_max = lwr4::bimanual_torque_limits();
  Vec7 q_max = lwr4::position_limits();
  /// A commanded joint position further than this from the measured one counts as a jump [rad].
  double max_position_offset_rad = 0.01;
  KrcQualityLimits quality;
  KrcFaults faults;
};

struct KrcArmStats {
  std::uint64_t msr_sent = 0, msr_dropped = 0, msr_duplicated = 0, msr_reordered = 0, msr_delayed = 0,
                msr_corrupted = 0, msr_truncated = 0, outbox_full = 0;
  std::uint64_t cmd_received = 0;   ///< command datagrams that arrived
  std::uint64_t cmd_lost = 0;       ///< dropped by command_loss_rate
  std::uint64_t cmd_invalid = 0;    ///< rejected by the decoder (must stay 0 with coop's remote)
  std::uint64_t cmd_late = 0;       ///< answer to an older measurement
  std::uint64_t cmd_duplicate = 0;  ///< a second answer to the same measurement
  std::uint64_t cmd_applied = 0;    ///< answers applied in COMMAND
  std::uint64_t cmd_missing = 0;    ///< cycles without an on-time answer (the missCounter)
  std::uint64_t limit_violations = 0;  ///< addJntTrq beyond tau_max or position beyond q_max
  std::uint64_t position_jumps = 0;    ///< commanded position further than max_position_offset_rad from
                                       ///< the measured one (clipped to q_max)
  /// Cycles in which a measured joint was beyond q_max (the plant's soft stop gives way a little; a real
  /// KRC would stop the arm at its software limit here).
  std::uint64_t joint_limit_cycles = 0;
  std::uint64_t starts = 0, stops = 0;  ///< friStart / friStop
  std::uint64_t commanding_cycles = 0;  ///< cycles in COMMAND
  double max_abs_add_trq = 0.0;         ///< largest |addJntTrq| received [Nm]
  double max_latency_s = 0.0;
};

class KrcEmulator {
 public:
  /// Called before every plant step (e.g. to set the person's force): hook(user, plant, cycle).
  using StepHook = void (*)(void* user, hal::sim::Plant& plant, std::uint64_t cycle);

  KrcEmulator() = default;
  /// Take the plant and the configuration; the arm models (no payload: the KRC's own load data) come from
  /// `model`'s arms. kInvalidArgument on a bad cycle.
  [[nodiscard]] Status configure(hal::sim::Plant& plant, const BimanualModel& model,
                                 const KrcEmulatorConfig& config) noexcept;
  /// friOpen: reset the plant at q, both arms MONITOR, counters and sequence numbers zero.
  [[nodiscard]] Status reset(const Vec14& q) noexcept;
  void set_step_hook(StepHook hook, void* user) noexcept {
    hook_ = hook;
    hook_user_ = user;
  }
  void set_faults(const KrcFaults& faults) noexcept { config_.faults = faults; }
  /// Called with every on-time answer's round trip (measurement sent -> command arrived) [s].
  using LatencySink = void (*)(void* user, std::size_t arm, double latency_s);
  void set_latency_sink(LatencySink sink, void* user) noexcept {
    latency_sink_ = sink;
    latency_user_ = user;
  }

  /// One KRC cycle at time now_s [s]: close the previous cycle (answer on time?), quality, state machine,
  /// step the plant, build and queue the new measurements (through the fault injection).
  [[nodiscard]] Status tick(double now_s) noexcept;
  /// A datagram from arm's remote arrived at now_s.
  void on_command(std::size_t arm, const std::uint8_t* data, std::size_t size, double now_s) noexcept;
  /// The next datagram due to be sent by now: true and its arm, bytes and size; false when none.
  bool pop(std::size_t& arm, std::uint8_t* buffer, std::size_t capacity, std::size_t& size) noexcept;

  [[nodiscard]] FriState state(std::size_t arm) const noexcept { return arm_[arm].state; }
  [[nodiscard]] FriQuality quality(std::size_t arm) const noexcept { return arm_[arm].quality; }
  [[nodiscard]] const KrcArmStats& stats(std::size_t arm) const noexcept { return arm_[arm].stats; }
  [[nodiscard]] const Vec14& motor_torque() const noexcept { return tau_motor_; }
  /// addJntTrq applied in the last step (zero outside COMMAND) [Nm].
  [[nodiscard]] const Vec14& applied_add_torque() const noexcept { return add_applied_; }
  [[nodiscard]] std::uint64_t cycle() const noexcept { return cycle_; }
  [[nodiscard]] hal::sim::Plant& plant() noexcept { return *plant_; }
  [[nodiscard]] const KrcEmulatorConfig& config() const noexcept { return config_; }

 private:
  static constexpr std::size_t kWindow = 100;
  static constexpr std::size_t kOutbox = 64;
  struct Arm {
    FriState state = FriState::kMonitor;
    FriQuality quality = FriQuality::kUnacceptable;
    std::uint16_t seq = 0;            // next sendSeqCount
    std::uint16_t last_sent = 0;
    bool sent_any = false;
    double sent_time_s = 0.0;
    FriCommand pending{};             // on-time answer to the last measurement
    bool pending_valid = false;
    double pending_latency_s = 0.0;
    FriCommand active{};              // applied in COMMAND
    bool request = false;             // remote's start request (KRL bool bit 0)
    bool request_seen = false;        // set since the last friStart (a cleared request then means friStop)
    bool stopped_once = false;        // a friStop happened: auto_start no longer applies
    std::uint16_t last_cmd_seq = 0;
    std::uint32_t start_count = 0;
    Vec7 q_latch = Vec7::Zero();
    bool answered[kWindow] = {};
    float latency[kWindow] = {};
    std::size_t window_at = 0;
    std::uint32_t miss_counter = 0;
    float answer_rate = 0, miss_rate = 1, mean_latency = 0, jitter = 0;
    KrcArmStats stats;
  };
  struct Outgoing {
    std::size_t arm = 0;
    std::uint64_t release = 0;
    std::uint64_t order = 0;
    std::size_t size = 0;
    std::uint8_t bytes[hal::fri::kMeasurementSize] = {};
    bool used = false;
  };

  void close_cycle(std::size_t a) noexcept;
  void update_state(std::size_t a) noexcept;
  void build_measurement(std::size_t a, const ArmKinDyn& kd, FriMeasurement& m) noexcept;
  void queue(std::size_t a, const std::uint8_t* bytes, std::size_t size) noexcept;
  double uniform() noexcept;
  std::uint64_t next_random() noexcept;

  hal::sim::Plant* plant_ = nullptr;
  KrcEmulatorConfig config_{};
  ArmModel model_[2]{};             // bare arms (the KRC's gravity and dynamics)
  ArmData data_[2]{};
  Arm arm_[2]{};
  Outgoing outbox_[kOutbox]{};
  std::uint64_t order_ = 0;
  std::uint64_t cycle_ = 0;         // cycles ticked since reset
  double now_s_ = 0.0;
  Vec14 tau_motor_ = Vec14::Zero();
  Vec14 add_applied_ = Vec14::Zero();
  std::uint64_t rng_ = 1;
  LatencySink latency_sink_ = nullptr;
  void* latency_user_ = nullptr;
  StepHook hook_ = nullptr;
  void* hook_user_ = nullptr;
  bool configured_ = false;
  FriMeasurement scratch_{};
};

}  // namespace coop::fri_sim
