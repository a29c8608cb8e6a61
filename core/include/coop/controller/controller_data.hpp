// The controller split as Pinocchio splits Model and Data: ControllerModel is what init() builds and the
// tick only reads (the arm models, the parameters, the RBF tables of the covariance and its fit);
// ControllerData is everything a tick or a command changes, grouped by the state that owns it. The step
// of each state is a plain function of (const ControllerModel&, ControllerData&) in core/src/controller/.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "coop/adapt/covariance.hpp"
#include "coop/adapt/phase_samples.hpp"
#include "coop/adapt/repetition_update.hpp"
#include "coop/adapt/skill_store.hpp"
#include "coop/adapt/speed.hpp"
#include "coop/adapt/stiffness.hpp"
#include "coop/config.hpp"
#include "coop/control/impedance.hpp"
#include "coop/controller/controller_params.hpp"
#include "coop/dmp/cartesian_dmp.hpp"
#include "coop/dmp/demonstration.hpp"
#include "coop/dmp/encoder.hpp"
#include "coop/model/bimanual_model.hpp"
#include "coop/rbf/rbf.hpp"
#include "coop/status.hpp"
#include "coop/task_space/bimanual_task_space.hpp"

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

/// Constant after Controller::init.
struct ControllerModel {
  BimanualModel model{};
  /// The parameters as given, with the law's torque limits taken from the model (params_with_model_limits).
  ControllerParams params{};
  RbfBasis<config::kCovarianceKernels> cov_basis = RbfBasis<config::kCovarianceKernels>::make(config::kAlphaX);
  PhaseTable cov_table{};   ///< the covariance kernels on the fixed phase grid
  CovarianceFit cov_fit{};  ///< the factorised normal equations of the covariance fit on that grid
};

/// The measured state of the last tick that had a valid measurement.
struct MeasuredState {
  std::array<ArmKinDyn, config::kArms> arms{};
  TaskCoordinates task{};  ///< measured absolute and relative pose (11)-(17)
  bool valid = false;      ///< a measurement has been taken since init
  bool arms_commanding = false;  ///< both arms applied the torque in the last tick (stale counts as applied)
  bool arm_stopped = false;      ///< an arm reported stopped in the last tick
  /// The external force on the object besides its weight [N, tau_b], from the arms' external joint torques
  /// (person_force_from_external_torques): valid when the input had them and both TCP Jacobians were usable.
  Vec3 f_person_b = Vec3::Zero();
  bool has_person_force = false;
};

/// The active skill's DMPs as they run in a repetition (a copy: the skill stays untouched).
struct RunningSkill {
  CartesianDmp absolute{}, relative{};
  DmpState absolute_state{}, relative_state{};
  DmpOutput absolute_out{}, relative_out{};
};

struct DemonstrationData {
  DemoBuffer absolute{}, relative{};
  std::uint32_t tick = 0;
  Scalar time_s = 0;
};

/// The adaptation of one repetition: stiffness (33)-(37), speed (38), the phase samples of line 11.
struct CooperationData {
  StiffnessState stiffness{};
  SpeedState speed{};
  LeadBoundState lead{};                   ///< the command's lead over the plate (lead_bound.hpp)
  PhaseSampler sampler{};
  Vec3 p_al_prev = Vec3::Zero();           ///< the last commanded absolute position (for (38))
  Vec3 t_prev = Vec3::UnitZ();             ///< the last path tangent (for (38))
  Vec3 orientation_factor = Vec3::Ones();  ///< update_orientation_factor (track_orientation_variance)
  /// spread_from_impedance_force: K_ap^-1 D_ap (p_m' - p_l') of the last tick's law (PhaseTick::dp_rate)
  Vec3 dp_rate = Vec3::Zero();
  // goal_from_settled_pose: Adapting waits for the plate to settle before it posts the update
  bool settling = false;
  Scalar settling_s = 0;                   ///< time in Adapting so far [s]
  Scalar settled_s = 0;                    ///< how long the DMP and the plate have been slower than settle_speed [s]
};

/// The learning work: encoding after the demonstration (line 2) and the updates of lines 12-13 after a
/// repetition. The tick posts a job; Controller::background_step does it in bounded units outside the tick
/// (the board's main loop, which the control interrupt preempts, or a lower-priority thread on the host) and
/// hands the result back through the candidate skill (ControllerData::skills). The handoff (docs/controller.md "Learning outside the tick"):
///  - the tick writes `posted` = (id << 2) | kind with release order, after everything the job reads;
///  - the background reads `posted` with acquire order, owns the candidate skill, the encoder and the update while it
///    works, writes `result`, and then stores `idle` = that word (nothing more for it) with release order;
///  - the tick reads `result` and publishes the candidate (flips `active`) only when `idle` == `posted`
///    (acquire), and changes what a job reads (the skill, the demonstration, the phase samples) only then;
///  - a cancel is a job of kind kNone: the background drops its work at the next unit; it has no result.
/// Both words are lock-free 32-bit atomics with plain loads and stores (no read-modify-write), so the
/// handoff works between an interrupt and the code it preempts as well as between two threads.
struct LearningData {
  enum class Job : std::uint32_t { kNone = 0, kEncodeDemonstration = 1, kUpdateSkill = 2 };
  enum class EncodeStage : std::uint8_t { kAbsolute, kRelative, kDone };
  enum class AdaptStage : std::uint8_t { kUpdate, kEncode, kDone };
  static constexpr std::uint32_t word(std::uint32_t id, Job job) noexcept { return (id << 2) | std::uint32_t(job); }
  static constexpr Job kind(std::uint32_t word) noexcept { return Job(word & 3u); }

  // written by the tick (and the application's calls)
  std::atomic<std::uint32_t> posted{0};
  std::uint32_t next_id = 0;  ///< the tick's job counter

  // written by the background
  std::atomic<std::uint32_t> idle{0};
  Status result = Status::kOk;  ///< of the job `idle` names (a cancel has none)
  std::uint32_t running = 0;    ///< the posted word the background works on
  DmpEncoder encoder{};
  EncodeStage encode_stage = EncodeStage::kAbsolute;
  RepetitionUpdate update{};
  Vec3 measured_end_shift = Vec3::Zero();  ///< goal_from_settled_pose: settled pose - measured pose at x_min (tick-written before the post)
  GridPhaseSource grid_source{};
  AdaptStage adapt_stage = AdaptStage::kDone;
};

/// The minimum-jerk move back to the skill's start.
struct ReturnData {
  BimanualReference from{}, to{};
  Scalar time_s = 0;
};

struct ControllerData {
  ControllerState state = ControllerState::kIdle;
  Status last_error = Status::kOk;
  bool initialised = false;

  BimanualData model_data{};
  ControlData control{};
  MeasuredState measured{};

  /// The double buffer of skills: skills[active] is the active one, skills[active ^ 1] the candidate the
  /// background builds; the tick publishes a complete, valid candidate by flipping `active` (no copy).
  std::array<Skill, 2> skills{};
  std::uint8_t active = 0;
  bool has_skill = false;
  RunningSkill running{};

  DemonstrationData demonstration{};
  CooperationData cooperation{};
  LearningData learning{};
  ReturnData ret{};

  BimanualReference reference{};  ///< what the law tracks this tick
  ImpedanceGains gains{};         ///< with which gains: the state's target
  /// The gains the law applies: the state's `gains` with K_ap moved toward them by at most
  /// StiffnessParams::max_rate dt per tick (Frobenius norm) and, while it ramps, D_ap = 2 sqrt(K_ap) (37)
  /// of the applied K_ap (the demonstration keeps its damping; in the force mode the law takes D from the task
  /// inertia, ControlParams::force_damping). K_ap = D_ap = 0 while the law does not run.
  ImpedanceGains applied{};
};

[[nodiscard]] inline const Skill& active_skill(const ControllerData& d) noexcept { return d.skills[d.active & 1u]; }
[[nodiscard]] inline Skill& active_skill(ControllerData& d) noexcept { return d.skills[d.active & 1u]; }
[[nodiscard]] inline Skill& candidate_skill(ControllerData& d) noexcept { return d.skills[(d.active & 1u) ^ 1u]; }
/// The tick, once the background has finished the candidate: it becomes the active skill.
inline void publish_candidate(ControllerData& d) noexcept { d.active = std::uint8_t((d.active & 1u) ^ 1u); }

}  // namespace coop
