// Algorithm 1 of the paper as a state machine: the whole cooperative controller for both arms.
//
//   Idle --start_demonstration--> Demonstrating --stop_demonstration--> Encoding --(slices done)--> Ready
//   Ready --start_repetition--> Cooperating --(x < x_min)--> Adapting --(slices done, skill swapped)--> Ready
//   Ready --start_return--> Returning --(arrived)--> Ready
//   any --(non-finite measurement, model or control failure)--> Faulted --clear_fault--> Idle | Ready
//   Demonstrating/Cooperating/Returning --abort--> Idle (no demonstration) | Ready (nothing learned)
//
// Every call to tick() runs in bounded time: the model and the law of both arms, one DMP step per task
// subspace, the stiffness and speed adaptation, one phase sample, and at most one slice of re-encoding
// (config::kEncodeSamplesPerSlice samples or grid points). The controller object is large (demonstration
// buffers, phase grid, tables): give it static storage. docs/controller.md documents states and outputs.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "coop/adapt/covariance.hpp"
#include "coop/adapt/phase_samples.hpp"
#include "coop/adapt/repetition_update.hpp"
#include "coop/adapt/skill_store.hpp"
#include "coop/adapt/speed.hpp"
#include "coop/adapt/stiffness.hpp"
#include "coop/control/impedance.hpp"
#include "coop/control/joint_limits.hpp"
#include "coop/control/joint_limits.hpp"
#include "coop/dmp/cartesian_dmp.hpp"
#include "coop/dmp/demonstration.hpp"
#include "coop/dmp/encoder.hpp"
#include "coop/model/bimanual_model.hpp"
#include "coop/status.hpp"

namespace coop {

enum class ControllerState : std::uint8_t {
  kIdle = 0,
  kDemonstrating,
  kEncoding,
  kReady,
  kCooperating,
  kAdapting,
  kReturning,
  kFaulted,
};

[[nodiscard]] const char* to_string(ControllerState state) noexcept;

struct ControllerParams {
  ImpedanceGains gains;            ///< initial gains; K_ap, D_ap are set by the adaptation every tick
  ControlParams control;           ///< law, damping floor, saturation, rate limit
  /// Beyond the paper (on by default): the null space pushes the joints out of a 20 deg zone before their
  /// limits with 100 Nm/rad (joint_limits.hpp; docs/control.md "Joint limits"); gain 0 turns it off.
  JointLimitAvoidance joint_limits{Scalar(0.35), Scalar(100)};
  StiffnessParams stiffness;       ///< (33)-(37)
  SpeedParams speed;               ///< (38)
  DmpGains dmp;                    ///< alpha_z, beta_z, alpha_x
  Scalar zeta = 0.4;               ///< learning factor of (30)-(32), paper: 0.4
  /// Beyond the paper (off by default): track the orientation variance Sigma_o (3x3, tangent space, tau_b)
  /// across repetitions like (31) and adapt the rotational stiffness the same way as (34)-(36):
  /// K_aq,i = K_aq,0,i * clamp(rho (s0_o + eps_o) / (Sigma_o,ii + eps_o), 0, max_factor), rate-limited.
  bool track_orientation_variance = false;
  Scalar orientation_s0 = 1e-2;          ///< [rad^2]: initial Sigma_o = s0_o I (a spread of ~6 deg)
  Scalar orientation_eps = 5e-4;         ///< [rad^2]: caps the factor at (s0_o + eps_o) / eps_o = 21
  Scalar orientation_max_factor = 10.0;  ///< largest multiple of the configured K_aq
  Scalar orientation_factor_rate = 5.0;  ///< [1/s]: rate limit of the factor
  bool adapt_speed = true;         ///< (38) on
  /// During the demonstration the absolute task is free (zero stiffness, this damping [1/s or Ns/m]) while
  /// the relative task keeps the grip at its K_rp, K_rq.
  Scalar demo_absolute_damping = 5.0;
  Scalar return_duration_s = 3.0;  ///< duration of the minimum-jerk move back to the skill's start
  Scalar settle_speed = 0.005;     ///< [m/s]: Adapting ends only when the finishing DMP moves slower
};

[[nodiscard]] Status validate(const ControllerParams& params) noexcept;

/// Measured state of both arms for one tick (from the robot port).
struct ControllerInput {
  Vec14 q = Vec14::Zero();   ///< joint positions [rad], arm 1 then arm 2
  Vec14 qd = Vec14::Zero();  ///< joint velocities [rad/s]
};

/// What one tick did: the torque and everything worth logging.
struct ControllerOutput {
  Vec14 tau = Vec14::Zero();                 ///< joint torques [Nm] to send; always finite
  ControllerState state = ControllerState::kIdle;
  std::uint32_t repetition = 0;              ///< l of Algorithm 1 (1 = first cooperative repetition)
  Scalar x = 1.0;                            ///< phase
  Scalar nu = 1.0;                           ///< speed scaling used this tick
  Scalar v_a = 0.0;                          ///< commanded absolute speed |p_a,l'| [m/s]
  Mat3 R_bp = Mat3::Identity();              ///< path frame [n b t] in tau_b
  Mat3 K_ap = Mat3::Identity();              ///< absolute positional stiffness in tau_b
  Vec3 k_path = Vec3::Zero();                ///< diagonal of R_bp^T K_ap R_bp: (k_n, k_b, k_t)
  Vec3 K_aq = Vec3::Zero();                  ///< absolute rotational stiffness (diagonal, tau_b)
  Scalar joint_limit_margin = 0.0;           ///< smallest distance of a joint to its limit [rad] (< 0: beyond)
  BimanualReference reference;               ///< desired absolute and relative motion
  TaskSpaceLog task;                         ///< measured task state and errors
  std::size_t work_samples = 0;              ///< re-encoding samples/grid points processed this tick
  Status status = Status::kOk;               ///< the tick's status (kFallback etc.)
  Status last_error = Status::kOk;           ///< the last failure that changed the state
};

class Controller {
 public:
  /// Set model and parameters; builds the RBF tables and fits (not for the tick). State -> Idle.
  [[nodiscard]] Status init(const BimanualModel& model, const ControllerParams& params) noexcept;

  // --- the application's API (all refuse with kWrongState where the state machine forbids it) ----------
  [[nodiscard]] Status start_demonstration() noexcept;  ///< Idle | Ready -> Demonstrating
  [[nodiscard]] Status stop_demonstration() noexcept;   ///< Demonstrating -> Encoding
  [[nodiscard]] Status start_repetition() noexcept;     ///< Ready -> Cooperating
  [[nodiscard]] Status start_return() noexcept;         ///< Ready -> Returning (to the skill's start pose)
  [[nodiscard]] Status abort() noexcept;                ///< Demonstrating | Cooperating | Returning | Encoding | Adapting -> Idle | Ready
  [[nodiscard]] Status clear_fault() noexcept;          ///< Faulted -> Ready (a skill exists) | Idle
  /// Idle | Ready: make `skill` the active skill (validated first; on error nothing changes).
  [[nodiscard]] Status reset_to_skill(const Skill& skill) noexcept;

  /// One control period. Always writes a finite torque.
  [[nodiscard]] Status tick(const ControllerInput& in, ControllerOutput& out) noexcept;

  [[nodiscard]] ControllerState state() const noexcept { return state_; }
  [[nodiscard]] bool has_skill() const noexcept { return has_skill_; }
  [[nodiscard]] const Skill& skill() const noexcept { return skill_; }
  [[nodiscard]] std::uint32_t repetition() const noexcept { return skill_.repetitions + 1; }
  [[nodiscard]] const ControllerParams& params() const noexcept { return params_; }
  [[nodiscard]] const BimanualModel& model() const noexcept { return model_; }
  [[nodiscard]] const PhaseSampler& sampler() const noexcept { return sampler_; }
  [[nodiscard]] const DemoBuffer& absolute_demonstration() const noexcept { return demo_abs_; }
  [[nodiscard]] Status last_error() const noexcept { return last_error_; }

 private:
  class GridSource final : public PhaseSource {
   public:
    const GridTrajectory* grid = nullptr;
    [[nodiscard]] std::size_t size() const noexcept override { return GridTrajectory::kBins; }
    void sample(std::size_t k, PhaseSample& out) const noexcept override {
      out.p = grid->p[k];
      out.q = grid->q[k];
      out.nu = grid->nu[k];
    }
  };
  enum class AdaptStage : std::uint8_t { kUpdate, kEncode, kSettle, kDone };
  enum class EncodeStage : std::uint8_t { kAbsolute, kRelative, kDone };

  void fault(Status why) noexcept;
  void hold_here() noexcept;
  void set_state(ControllerState s) noexcept { state_ = s; }
  Status encode_slice(std::size_t& work) noexcept;
  Status adapt_slice(std::size_t& work) noexcept;
  Status step_dmps(Scalar nu) noexcept;
  void reference_from_dmps() noexcept;
  void return_reference() noexcept;
  void initial_gains(ImpedanceGains& g) const noexcept;

  BimanualModel model_{};
  BimanualData model_data_{};
  ControllerParams params_{};
  ControlData control_data_{};
  ControllerState state_ = ControllerState::kIdle;
  Status last_error_ = Status::kOk;
  bool initialised_ = false;

  // the measured state of the last tick
  std::array<ArmKinDyn, config::kArms> arms_{};
  TaskCoordinates x_{};  // measured absolute and relative pose of the last tick
  bool have_measurement_ = false;

  // skills: the active one, a candidate being built, the running copies of the DMPs
  Skill skill_{};
  Skill candidate_{};
  bool has_skill_ = false;
  CartesianDmp running_abs_{}, running_rel_{};
  DmpState dmp_abs_{}, dmp_rel_{};
  DmpOutput out_abs_{}, out_rel_{};

  // demonstration
  DemoBuffer demo_abs_{}, demo_rel_{};
  std::uint32_t demo_tick_ = 0;
  Scalar demo_time_ = 0;
  DmpEncoder encoder_{};
  EncodeStage encode_stage_ = EncodeStage::kAbsolute;

  // adaptation
  StiffnessState stiffness_{};
  SpeedState speed_{};
  PhaseSampler sampler_{};
  RepetitionUpdate update_{};
  GridSource grid_source_{};
  AdaptStage adapt_stage_ = AdaptStage::kDone;
  PhaseTable cov_table_{};
  CovarianceFit cov_fit_{};
  RbfBasis<config::kCovarianceKernels> cov_basis_ = RbfBasis<config::kCovarianceKernels>::make(config::kAlphaX);
  Vec3 p_al_prev_ = Vec3::Zero();
  Vec3 rotation_factor_ = Vec3::Ones();  // orientation-variance stiffness factor (track_orientation_variance)
  Vec3 t_prev_ = Vec3::UnitZ();

  // holding and returning
  BimanualReference reference_{};
  BimanualReference return_from_{};
  BimanualReference return_to_{};
  ImpedanceGains gains_{};
  bool adapt_failed_ = false;
  Scalar return_time_ = 0;
};

}  // namespace coop
