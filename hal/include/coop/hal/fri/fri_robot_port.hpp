// The FRI robot port: coop's RobotPort (robot_port.hpp) over two KUKA LWR-4 FRI connections, one per arm
// (docs/fri.md). Portable: the datagrams come and go through a FriTransport (POSIX UDP in
// hal/fri/posix/fri_udp_transport.hpp; a lock-step in-memory link to the emulated KRC in the tests).
// No heap, no exceptions, bounded time per call.
//
// Torque commanding as the paper's setup did it: joint-impedance strategy with zero joint stiffness and
// damping, the law's torque sent as addJntTrq, the commanded joint positions tracking the measured
// ones. The KRC compensates the arm's own gravity and reports it (RobotData::gravity): the port subtracts
// that reported gravity from the controller's full torque before sending.
//
// Phases (both arms together):
//   kWaitMonitor --both arms MONITOR--> kWaitQuality --both quality >= start_quality for
//   start_quality_cycles--> kSwitching (start request set in the KRL data; the KRL program calls
//   friStart) --both COMMAND for switch_cycles--> kCommanding
//   kCommanding --max_consecutive_bad_cycles bad cycles on either arm--> kSafe --reenable()--> kWaitMonitor
//   any phase but kSafe --request_stop()--> kStopping (start request cleared: the KRL program calls friStop;
//   the controller's torque is still sent to an arm in COMMAND) --both arms MONITOR--> kStopped
//   --reenable()--> kWaitMonitor
// Until kCommanding every measurement is answered with the measured positions and zero added torque
// (nothing jumps). In kSafe the arms are held where they were (joint impedance hold_stiffness), the
// start request is cleared (the KRL program calls friStop), read() returns kWrongState and every
// ArmStatus is kFault until reenable().
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/model/lwr4.hpp"
#include "coop/hal/fri/fri_protocol.hpp"
#include "coop/hal/fri/fri_supervisor.hpp"
#include "coop/hal/robot_port.hpp"

namespace coop::hal::fri {

/// Datagrams of both arms' connections. Implementations must not block in receive() or send().
class FriTransport {
 public:
  /// Take one datagram of `arm` if one has arrived: kOk and its size (the whole datagram's size, even
  /// when it was longer than capacity: the bytes beyond are cut), kNotReady when none.
  [[nodiscard]] virtual Status receive(std::size_t arm, std::uint8_t* buffer, std::size_t capacity,
                                       std::size_t& size) noexcept = 0;
  /// Send one datagram to `arm`'s KRC.
  [[nodiscard]] virtual Status send(std::size_t arm, const std::uint8_t* data, std::size_t size) noexcept = 0;
  /// Return when a datagram of either arm may have arrived, or at deadline_ns of now_ns().
  virtual void wait_until(std::uint64_t deadline_ns) noexcept = 0;
  /// Monotonic clock [ns].
  [[nodiscard]] virtual std::uint64_t now_ns() noexcept = 0;

 protected:
  FriTransport() = default;
  ~FriTransport() = default;
  FriTransport(const FriTransport&) = default;
  FriTransport& operator=(const FriTransport&) = default;
};

enum class FriPortPhase : std::uint8_t {
  kWaitMonitor = 0,  ///< waiting for both KRCs' measurements in MONITOR
  kWaitQuality,      ///< waiting for the start quality on both
  kSwitching,        ///< start requested; echoing until both are in COMMAND and settled
  kCommanding,       ///< the controller's torque is sent
  kSafe,             ///< safe state: holding; needs reenable()
  kStopping,         ///< request_stop(): start request cleared, waiting for both KRCs to leave COMMAND
  kStopped,          ///< both KRCs in MONITOR after request_stop() (they hold the arms); needs reenable()
};
const char* to_string(FriPortPhase phase) noexcept;

struct FriPortConfig {
  double cycle_s = 0.001;               ///< the KRC's cycle (friOpen(1))
  /// read() waits for both arms' measurements until this long after the previous cycle's first
  /// measurement arrived (one cycle plus half a cycle of margin by default); an arm without a fresh
  /// measurement by then has a bad cycle (timeout).
  double receive_timeout_s = 0.0015;
  /// Consecutive bad cycles on either arm that put the port into kSafe (the N-th one does).
  std::uint32_t max_consecutive_bad_cycles = 20;
  FriQuality start_quality = FriQuality::kPerfect;   ///< KUKA's start-up: wait for PERFECT
  std::uint32_t start_quality_cycles = 10;           ///< ... on both arms for this many cycles
  FriQuality min_command_quality = FriQuality::kBad; ///< below this nothing is commanded (UNACCEPTABLE)
  std::uint32_t switch_cycles = 10;   ///< echo cycles after both arms report COMMAND
  /// Symmetric limits of the controller's full torque [Nm]: write() clips to them (kSaturated); addJntTrq
  /// is clipped to them too.
  Vec14 tau_max = lwr4::bimanual_torque_limits();
  /// Joint position limits of the commanded positions [rad] (the LWR-4 table: 170, 120, 170, 120, 170, 120, 170 deg).
  Vec7 q_max = lwr4::position_limits();
  /// Faster than this between two measurements is implausible (a corrupted datagram) [rad/s].
  double qd_plausible_max = 4.0;
  /// Once a velocity is known: a measurement farther than 1.5 qdd_plausible_max (dt step)^2 + 1e-4 rad from
  /// the position the last velocity predicts is implausible [rad/s^2] (a corrupted byte that stays below
  /// qd_plausible_max would otherwise reach the controller as a wrong pose for a tick). Accepted anyway after
  /// three in a row, as a real jolt would be.
  double qdd_plausible_max = 100.0;
  double hold_stiffness_Nmprad = 1000.0;  ///< kSafe: joint stiffness holding the latched positions
  double hold_damping = 0.7;              ///< kSafe: normalized joint damping
  bool subtract_reported_gravity = true;  ///< subtract RobotData::gravity (the KRC compensates it)
  /// Velocity from the positions by backward difference over the sequence step; optionally low-passed
  /// (first order) at this cut-off [Hz]; 0: unfiltered.
  double velocity_cutoff_Hz = 0.0;
  std::uint16_t max_sequence_jump = 64;   ///< larger sendSeqCount steps are dropped (see SequenceTracker)
  std::uint8_t resync_after = 4;
};

/// Port-level counters (beyond each arm's FriArmCounters).
struct FriPortCounters {
  std::uint64_t cycles = 0;
  std::uint64_t missed_writes = 0;     ///< cycles without a write() before the next read()
  std::uint64_t rejected_writes = 0;   ///< write() with a non-finite torque
  std::uint64_t saturated_writes = 0;  ///< write() clipped
  std::uint64_t safe_entries = 0;      ///< times kSafe was entered
  std::uint64_t reenables = 0;
};

class FriRobotPort final : public RobotPort {
 public:
  FriRobotPort(FriTransport& transport, const FriPortConfig& config) noexcept;

  [[nodiscard]] Status read(RobotState& state) noexcept override;
  [[nodiscard]] Status write(const RobotCommand& command) noexcept override;

  /// Leave kSafe: the start-up runs again (monitor, quality, command). kWrongState unless in kSafe.
  [[nodiscard]] Status reenable() noexcept override;
  /// End commanding under control (friStop through the KRL data): kBusy until both KRCs report MONITOR,
  /// then kOk. From kSafe: kOk once both have left COMMAND.
  [[nodiscard]] Status request_stop() noexcept override;
  /// Enter kSafe now (e.g. the application's own watchdog).
  void enter_safe_state() noexcept;

  [[nodiscard]] FriPortPhase phase() const noexcept { return phase_; }
  [[nodiscard]] bool in_safe_state() const noexcept { return phase_ == FriPortPhase::kSafe; }
  [[nodiscard]] const FriArmCounters& counters(std::size_t arm) const noexcept { return arm_[arm].counters; }
  [[nodiscard]] const FriPortCounters& port_counters() const noexcept { return counters_; }
  /// The last accepted measurement of an arm (decoded).
  [[nodiscard]] const FriMeasurement& measurement(std::size_t arm) const noexcept { return arm_[arm].msr; }
  /// The last command sent to an arm.
  [[nodiscard]] const FriCommand& last_command(std::size_t arm) const noexcept { return arm_[arm].cmd; }
  [[nodiscard]] const FriPortConfig& config() const noexcept { return config_; }

 private:
  struct Arm {
    SequenceTracker seq;
    FriArmCounters counters;
    FriMeasurement msr;            // last accepted
    FriCommand cmd;                // last sent
    Vec7 q = Vec7::Zero();         // last accepted positions
    Vec7 qd = Vec7::Zero();        // velocity estimate
    Vec7 qd_raw = Vec7::Zero();    // the last backward difference (the plausibility's prediction)
    bool have_qd_raw = false;
    Vec7 q_hold = Vec7::Zero();    // kSafe
    std::uint16_t answer_seq = 0;  // our sendSeqCount
    std::uint32_t last_miss_counter = 0;
    std::uint32_t pending_krc_miss = 0;
    bool have_miss_counter = false;
    bool have_q = false;
    bool fresh = false;            // a new measurement in this cycle
    std::uint8_t implausible_run = 0;
  };

  void process(std::size_t a, const std::uint8_t* data, std::size_t size) noexcept;
  void end_cycle(std::size_t a) noexcept;
  void advance_phase() noexcept;
  [[nodiscard]] bool arm_commanding(std::size_t a) const noexcept;
  void fill_state(RobotState& state) const noexcept;
  void send_answer(std::size_t a, const Vec7* add_torque) noexcept;

  FriMeasurement scratch_{};         // decode target (kept off the stack)

  FriTransport& transport_;
  FriPortConfig config_;
  Arm arm_[kArms];
  FriPortCounters counters_{};
  FriPortPhase phase_ = FriPortPhase::kWaitMonitor;
  std::uint32_t phase_cycles_ = 0;   // cycles the current phase condition has held
  std::uint64_t cycle_ = 0;
  std::uint64_t cycle_ref_ns_ = 0;   // expected start of the current cycle
  bool have_ref_ = false;
  bool cycle_open_ = false;
  Vec14 held_tau_ = Vec14::Zero();   // last valid full torque
  double velocity_alpha_ = 1.0;
};

}  // namespace coop::hal::fri
