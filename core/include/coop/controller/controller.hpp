// Algorithm 1 of the paper as a state machine: the whole cooperative controller for both arms.
//
//   Idle --start_demonstration--> Demonstrating --stop_demonstration--> Encoding --(background done)--> Ready
//   Ready --start_repetition--> Cooperating --(x < x_min)--> Adapting --(background done, settled)--> Ready
//   Ready --start_return--> Returning --(arrived)--> Ready
//   any --(non-finite measurement, model or control failure)--> Faulted --clear_fault--> Idle | Ready
//   Demonstrating/Cooperating/Returning --abort--> Idle (no demonstration) | Ready (nothing learned)
//
// Every call to tick() runs in bounded time: the model and the law of both arms, one DMP step per task
// subspace, the stiffness and speed adaptation and one phase sample. The learning (encoding, the updates
// and the re-encoding) runs outside the tick, in background_step(), in bounded units. The controller object is large (demonstration
// buffers, phase grid, tables): give it static storage. docs/controller.md documents states and outputs.
//
// Inside, the Controller is a ControllerModel (constant after init) and a ControllerData (what ticks and
// commands change), controller_data.hpp; tick() dispatches to one step function per state.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "coop/controller/controller_data.hpp"
#include "coop/controller/controller_params.hpp"
#include "coop/status.hpp"

namespace coop {

/// What the robot port reports about one arm in this tick (the core's view of hal::ArmStatus; the policy the
/// controller applies to it is in docs/robot-port.md "What the controller does with an arm's status").
enum class ArmLink : std::uint8_t {
  kCommanding = 0,  ///< measured, and the commanded torque is applied
  kMonitoring,      ///< measured, the torque is not applied (start-up, FRI monitor mode, drives disabled)
  kStale,           ///< no fresh measurement in this tick: q, qd are the last good ones
  kStopped,         ///< the arm stopped (fault, brakes, lost link); re-enabled only outside the controller
};

[[nodiscard]] const char* to_string(ArmLink link) noexcept;

/// Measured state of both arms for one tick (from the robot port).
struct ControllerInput {
  Vec14 q = Vec14::Zero();   ///< joint positions [rad], arm 1 then arm 2
  Vec14 qd = Vec14::Zero();  ///< joint velocities [rad/s]
  std::array<ArmLink, config::kArms> arm{ArmLink::kCommanding, ArmLink::kCommanding};
  /// The external joint torques acting on the arms [Nm] (FRI: KUKA's estimate from its joint torque sensors),
  /// when both arms' ports report them: the person's force for the lead bound's gate (lead_bound.hpp). Optional:
  /// a non-finite value counts as not reported (the gate stays shut), never as a fault.
  Vec14 tau_external = Vec14::Zero();
  bool has_tau_external = false;
};

/// What one tick did: the torque and everything worth logging.
struct ControllerOutput {
  Vec14 tau = Vec14::Zero();                 ///< joint torques [Nm] to send; always finite
  ControllerState state = ControllerState::kIdle;
  std::uint32_t repetition = 0;              ///< l of Algorithm 1 (1 = first cooperative repetition)
  Scalar x = 1.0;                            ///< phase
  Scalar nu = 1.0;                           ///< speed scaling used this tick
  Scalar v_a = 0.0;                          ///< commanded absolute speed |p_a,l'| [m/s]
  Scalar command_lead_m = 0.0;               ///< the command's lead over the plate along the path (lead_bound.hpp)
  Scalar phase_rate_factor = 1.0;            ///< g of the lead bound this tick (1: the command does not wait)
  /// The person's force on the plate against the command's direction [N], from tau_external (lead_bound.hpp);
  /// 0 when not measured (person_force_measured false).
  Scalar person_hold_force_N = 0.0;
  bool person_force_measured = false;
  Mat3 R_bp = Mat3::Identity();              ///< path frame [n b t] in tau_b
  Mat3 K_ap = Mat3::Identity();              ///< absolute positional stiffness in tau_b
  Mat3 D_ap = Mat3::Identity();              ///< absolute positional damping the law applied, in tau_b
  Vec3 k_path = Vec3::Zero();                ///< diagonal of R_bp^T K_ap R_bp: (k_n, k_b, k_t)
  Vec3 K_aq = Vec3::Zero();                  ///< absolute rotational stiffness (diagonal, tau_b)
  Scalar joint_limit_margin = 0.0;           ///< smallest distance of a joint to its limit [rad] (< 0: beyond)
  BimanualReference reference;               ///< desired absolute and relative motion
  TaskSpaceLog task;                         ///< measured task state and errors
  bool learning_pending = false;             ///< a learning job is posted and not yet done by the background
  ControlFlags flags;                        ///< the law's limits this tick: task wrench bounded, torques clipped
  Vec12 wrench = Vec12::Zero();              ///< the impedance's task wrench after its bounds [N, Nm]
  Status status = Status::kOk;               ///< the tick's status (kFallback etc.)
  Status last_error = Status::kOk;           ///< the last failure that changed the state
};

class Controller {
 public:
  /// Set model and parameters; builds the RBF tables and fits (not for the tick, and not while a
  /// background_step runs). State -> Idle.
  [[nodiscard]] Status init(const BimanualModel& model, const ControllerParams& params) noexcept;

  // --- the application's API (all refuse with kWrongState where the state machine forbids it) ----------
  // The three start_* need the last tick's measurement with both arms applying the torque (kNotReady);
  // start_demonstration, start_repetition and reset_to_skill also wait (kBusy) until the background has
  // dropped a cancelled learning job.
  [[nodiscard]] Status start_demonstration() noexcept;  ///< Idle | Ready -> Demonstrating
  [[nodiscard]] Status stop_demonstration() noexcept;   ///< Demonstrating -> Encoding
  [[nodiscard]] Status start_repetition() noexcept;     ///< Ready -> Cooperating
  [[nodiscard]] Status start_return() noexcept;         ///< Ready -> Returning (to the skill's start pose)
  [[nodiscard]] Status abort() noexcept;                ///< Demonstrating | Cooperating | Returning | Encoding | Adapting -> Idle | Ready
  [[nodiscard]] Status clear_fault() noexcept;          ///< Faulted -> Ready (a skill exists) | Idle; kNotReady while an arm is stopped
  /// Idle | Ready: make `skill` the active skill (validated first; on error nothing changes).
  [[nodiscard]] Status reset_to_skill(const Skill& skill) noexcept;

  /// The background's entry point (docs/controller.md "Learning outside the tick"): one unit of the
  /// posted learning job, at most `max_samples` samples or grid points (`work` = how many it did). kBusy:
  /// more work remains; kOk: nothing (more) to do. Call it from one context only, one that the tick may
  /// preempt or run beside (the board's main loop, a lower-priority thread, or in simulation before each
  /// tick); never from the tick's own context. Bounded time per call.
  [[nodiscard]] Status background_step(std::size_t max_samples, std::size_t& work) noexcept;
  /// A learning job is posted and the background has not yet finished or dropped it.
  [[nodiscard]] bool learning_pending() const noexcept;

  /// One control period. Always writes a finite torque. Before the state's step, the arms' links decide:
  /// a stopped arm faults the controller (kArmStopped) from every state; an arm that does not apply the
  /// torque ends a motion (Demonstrating, Cooperating, Adapting, Returning) as abort() does
  /// (kArmNotCommanding); a stale measurement is used as it is (the port's own limit stops the arm).
  [[nodiscard]] Status tick(const ControllerInput& in, ControllerOutput& out) noexcept;

  [[nodiscard]] ControllerState state() const noexcept { return data_.state; }
  [[nodiscard]] bool has_skill() const noexcept { return data_.has_skill; }
  [[nodiscard]] const Skill& skill() const noexcept { return active_skill(data_); }
  [[nodiscard]] std::uint32_t repetition() const noexcept { return active_skill(data_).repetitions + 1; }
  [[nodiscard]] const ControllerParams& params() const noexcept { return model_.params; }
  [[nodiscard]] const BimanualModel& model() const noexcept { return model_.model; }
  [[nodiscard]] const PhaseSampler& sampler() const noexcept { return data_.cooperation.sampler; }
  [[nodiscard]] const DemoBuffer& absolute_demonstration() const noexcept { return data_.demonstration.absolute; }
  [[nodiscard]] Status last_error() const noexcept { return data_.last_error; }
  /// The task-space inertia M_e (12 x 12, the law's own, damping floor included) of the last tick, for
  /// reports and tests; kNotReady when the last tick did not compute the law. Not for the tick (O(12^3) when
  /// the last tick took the Cholesky path).
  [[nodiscard]] Status task_inertia(Mat12& M_e) const noexcept { return coop::task_inertia(data_.control, M_e); }

 private:
  void fill_output(const ControlOutput& co, const ControllerInput& in, ControllerOutput& out) const noexcept;

  ControllerModel model_{};  // constant after init
  ControllerData data_{};
};

}  // namespace coop
