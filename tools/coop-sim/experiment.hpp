// coop-sim's experiment runner: the paper's section V (Nemec et al. 2016) end to end in simulation.
// The controller (coop::Controller, Algorithm 1) runs in the loop over the simulation robot port
// (hal/sim: MuJoCo or the model plant) with the simulated co-worker guiding the plate:
//
//   demonstration (kinesthetic, slow) -> encode -> N cooperative repetitions (each: the robot carries the
//   plate back to the start, the person guides it over the obstacle onto the rod, the skill adapts)
//   -> the rod moves (displacement) -> repetitions until relearned (at most max_relearn_repetitions)
//   -> the sloppy co-worker once with the learned skill and once with the initial skill.
//
// docs/experiment.md documents the scenario, the co-worker, the metrics, the outputs and the results.
// Host tool code: it may allocate (the controller object is large and lives on the heap here).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "coop/controller/controller.hpp"
#include "coop/controller/controller_params.hpp"
#include "coop/hal/sim/coworker.hpp"
#include "coop/hal/sim/plant.hpp"
#include "coop/hal/sim/scene.hpp"
#include "coop/tools/run_log.hpp"

namespace coop::experiment {

/// Everything a run is made of. Defaults: the paper's section V (docs/experiment.md).
struct Scenario {
  std::string plant = "mujoco";         ///< "mujoco" | "model"
  /// The robot port between the controller and the plant (transports.hpp, docs/experiment.md): "sim" (in
  /// process), "fri" (FRI over loopback UDP against the emulated KRC), "can-fd", "can-classic" (CANopen over
  /// socketpairs), "ethercat-udp", "ethercat-raw" (EtherCAT-style frames; raw needs CAP_NET_RAW), each
  /// against the simulated CiA 402 drives.
  std::string transport = "sim";
  std::uint64_t seed = 1;               ///< co-worker deviations (per repetition)
  int repetitions = 8;                  ///< cooperative repetitions before the displacement
  int max_relearn_repetitions = 8;      ///< after the displacement: until relearned, at most this many
  double displacement_y_m = -0.10;      ///< rod displacement in global y [m]; 0: no displacement phase
  bool sloppy = false;                  ///< the co-worker of the main sequence is sloppy (sloppy_scope)
  bool sloppy_check = true;             ///< run the sloppy co-worker with the learned and the initial skill
  /// Where the sloppy co-worker deviates 5x more: "near-goal", "precision" (every precision segment), "all".
  std::string sloppy_scope = "precision";
  bool realtime = false;                ///< pace the loop at 1 kHz wall time (PeriodicClock)
  std::string output_dir = "results/paper-experiment";
  bool write_files = true;              ///< CSV logs, summary.json, scenario.json
  int csv_decimation = coop::tools::kPhaseCsvDecimation;  ///< one CSV row every this many ticks (10: 100 Hz)
  // --- the controller (paper values) ---
  double zeta = 0.4;                    ///< learning factor of (30)-(32)
  double zeta_sigma = 0;                ///< the covariance's own forgetting factor in (31); 0: zeta (the paper)
  bool covariance_about_updated_mean = false;  ///< (31) about the updated mean (beyond the paper)
  bool spread_from_impedance_force = false;    ///< (31)'s spread from the impedance's force (beyond the paper)
  double K_rp = 800.0;                  ///< relative stiffness [paper's N/m]
  /// Rotational stiffness of the absolute and the relative task [Nm/rad in the force mode, 1/s^2 in the
  /// acceleration mode]; not in the paper (ImpedanceGains' defaults: like the positions).
  double K_aq = 100.0;
  double K_rq = 800.0;
  double K_ap_initial = 100.0;          ///< initial absolute stiffness [paper's N/m]
  double v0 = 0.1;                      ///< speed threshold of (36) [m/s]
  /// "force": K, D physical (N/m, Ns/m), the paper's numbers as a KUKA LWR's impedance means them (default,
  /// docs/experiment.md); "acceleration": the law's (24) literally, K in 1/s^2 times M_e (about 14 kg here).
  std::string stiffness_mode = "force";
  /// (34)-(35) across the path (docs/adaptation.md): "principal" (f of the covariance block orthogonal to the
  /// tangent, default) or "path-frame" (the paper's diagonal in the Frenet frame).
  std::string across_path_form = "principal";
  /// The speed switch of (36): "absolute" (the paper: |v_a| against v_0) or "relative" (nu_l(x) / nu).
  std::string speed_switch = "absolute";
  /// The force mode's damping (docs/control.md): "inertia" (per block of the task inertia with the modal ratio
  /// damping_ratio, default) or "gains" ((37)'s D = 2 sqrt(K) as given: critical for a unit mass only).
  std::string force_damping = "inertia";
  double damping_ratio = 1.0;
  double k_ao = 0.02;                   ///< k_a,o of (34) [N m]
  double eps = 1.0e-5;                  ///< epsilon of (34) [m^2]
  double gamma1 = 0.4, gamma2 = 0.2, gamma3 = 0.02;  ///< (36), docs/adaptation.md
  double lambda = 15.0;                 ///< (38) [1/m]
  /// Beyond the paper: the command waits for a person who holds back (LeadBoundParams; docs/adaptation.md
  /// "A command that waits for the person"): free lead and stopping lead [m]; free_lead_m 0: off (the paper).
  double free_lead_m = 0.0;
  double stop_lead_m = 0.03;
  /// When the lead bound acts: "person-force" (as far as the measured person's force holds the plate back; the
  /// default) or "always" (on the lead alone).
  std::string lead_bound_gate = "person-force";
  double hold_force_start_N = 2.0;  ///< "person-force": the gate opens from this force against the motion [N]
  double hold_force_full_N = 5.0;   ///< and is fully open from this one [N]
  /// A reading of Algorithm 1: the update's goal sample is where the plate settled after the person's placement
  /// (ControllerParams::goal_from_settled_pose; docs/adaptation.md); false: the sample at x_min, literally.
  bool goal_from_settled_pose = true;
  /// Beyond the paper: null-space joint-limit avoidance (core/include/coop/control/joint_limits.hpp), gain
  /// [Nm/rad] and zone [rad] before each limit; gain 0: off.
  double joint_limit_gain = 100.0;
  double joint_limit_zone_rad = 0.35;
  // --- the scene ---
  /// The plant's joint friction, a fraction of the bare LWR-4 joint's (JointExtras::friction_scale): 0.1 is
  /// the LWR-4 behind KUKA's joint-torque loop (FRI), 1.0 drives in cyclic torque mode without one
  /// (docs/simulation.md "Joint friction and armature").
  double friction_scale = 0.1;
  /// The fraction of that friction the controller compensates from its model (ControlParams::
  /// friction_compensation, docs/control.md "Friction compensation"); 0: off.
  double friction_compensation = 0.0;
  double friction_smoothing_velocity_radps = 0.02;  ///< its smooth sign's velocity scale
  // --- the co-worker ---
  double preferred_duration_s = 6.0;    ///< T_pref
  double demo_slowness = 2.0;           ///< demonstration duration / T_pref
  double coworker_stiffness_Npm = 1000.0; ///< K_h (hal/sim default 300; 100..1000 N/m reported)
  double coworker_damping_Nspm = 30.0;    ///< D_h
  double coworker_max_force_N = 40.0;     ///< F_max
  /// Where the person's force acts: "centre" (the plate frame's origin: the person's wrist keeps the plate
  /// level, docs/experiment.md) or "edge" (hal/sim's grip point, the middle of the far edge, force only).
  std::string coworker_grip = "centre";
  /// The careful person places the plate at the rod (hal/sim CoWorkerConfig::placement, docs/simulation.md);
  /// false: a pure spring-damper hand (the behaviour before the placement existed).
  bool coworker_placement = true;
  // --- timing of a repetition ---
  double dwell_s = 1.0;                 ///< the person keeps guiding this long after the robot stopped [s]
  double max_repetition_s = 60.0;       ///< a repetition longer than this is an error
  // --- the person lets go (docs/experiment.md "Letting go") ---
  /// After the `repetitions` (the learned skill), one repetition per entry in which the person's hand lets go
  /// of the plate at this phase progress ln(1/x) / alpha_x in (0, 1) and never takes it again; each starts from
  /// the learned skill, and the learned skill is restored after them. Empty: none.
  std::vector<double> release_phases;
  /// The rod creeps this far in global y after every main repetition (the soak, docs/reliability.md) and the
  /// person follows it [m]; within +-5 mm. Its metrics are against the rod where it stands. 0: it stays.
  double goal_drift_m_per_repetition = 0.0;
};

/// Parse a JSON scenario (keys as the field names above; unknown keys are an error). On error `error` says
/// why and `scenario` is unchanged.
[[nodiscard]] bool scenario_from_json(const nlohmann::json& j, Scenario& scenario, std::string& error);
[[nodiscard]] nlohmann::json scenario_to_json(const Scenario& scenario);

/// What a scenario makes of the pieces: the controller's parameters, the scene (the plant's friction), the
/// co-worker starting with the hole at hole_start_b. A separate process that simulates the robot and the person
/// for coop-run (tools/scripted-session) builds them from the same scenario file the same way.
[[nodiscard]] ControllerParams controller_params(const Scenario& scenario);
[[nodiscard]] hal::sim::SceneParams scene_params(const Scenario& scenario);
[[nodiscard]] hal::sim::CoWorkerConfig coworker_config(const Scenario& scenario, const hal::sim::SceneParams& scene,
                                                       const Vec3& hole_start_b);
/// When the person ends the demonstration (docs/experiment.md "Scenario", step 1): kRest_s after their
/// intention has arrived, at the first tick the plate moves slower than kMoveSpeed_mps. The person's clock
/// decides, not a speed threshold: the final placement makes the plate creep at about 5 mm/s, and any rule
/// of "at rest below a speed" decided by chance, run to run, how much of that creep the skill encodes.
class DemonstrationEnd {
 public:
  static constexpr double kRest_s = 0.5;
  static constexpr double kMoveSpeed_mps = 0.010;
  /// One control period dt: true once the person is done.
  [[nodiscard]] bool step(bool intention_finished, double plate_speed_mps, double dt) noexcept {
    if (!intention_finished) {
      since_s_ = 0.0;
      return false;
    }
    since_s_ += dt;
    return since_s_ >= kRest_s - 1e-9 && plate_speed_mps < kMoveSpeed_mps;
  }
  void reset() noexcept { since_s_ = 0.0; }

 private:
  double since_s_ = 0.0;  // since the intention arrived [s]
};

/// The plate's hole centre [m], base frame, in the plant's state.
[[nodiscard]] Vec3 hole_position_b(const hal::sim::PlantState& state, const hal::sim::SceneParams& scene);

/// Metrics of one cooperative repetition (the fields of summary.json, docs/experiment.md).
/// One sample (100 Hz) of a repetition's across-path stiffness along the path, for the yield after the task
/// changed (ExperimentResult::yield_after_displacement).
struct StiffnessSample {
  double t_s = 0;          ///< since the repetition's Cooperating began
  double s_plate_m = 0;    ///< the plate's projection on the person's path (arc length)
  double k_across_Npm = 0; ///< (k_n + k_b) / 2
  double hold_back = 1;    ///< the person's hold-back pace factor (1: not holding back)
};

struct RepetitionResult {
  int index = 0;                          ///< 1, 2, ... over the whole run
  bool after_displacement = false;
  double duration_s = 0;                  ///< Cooperating: start_repetition until the phase passed x_min
  double final_error_m = 0;               ///< measured hole to rod axis (horizontal) after the dwell
  double learned_goal_error_m = 0;        ///< the updated skill's goal (hole) to the rod axis
  double human_effort_Ns = 0;             ///< integral of |F_h| over the robot's motion (Cooperating, Adapting)
  double human_peak_force_N = 0;
  double max_command_lead_m = 0;          ///< largest lead of the command over the plate while Cooperating
  double min_phase_rate_factor = 1;       ///< smallest g of the lead bound (1: the command never waited)
  double stiffness_orthogonal_precise_Npm = 0;  ///< mean (k_n + k_b)/2 over the precision segments
  double stiffness_orthogonal_free_Npm = 0;     ///< the same over free transport
  double stiffness_orthogonal_min_final_approach_Npm = 0;  ///< min(k_n, k_b) over the approach segment
  double stiffness_tangent_Npm = 0;       ///< mean k_t (along the path)
  double max_relative_position_error_m = 0;       ///< whole repetition incl. return and dwell
  double max_relative_orientation_error_deg = 0;
  double min_joint_limit_margin_deg = 0;  ///< smallest distance of a joint to its limit (< 0: beyond)
  /// The plate's across-path deviation from the skill's path while Cooperating: the distance of p_a from the
  /// path p_d traced in this repetition (TracedPath, docs/experiment.md "Metrics"), RMS and largest, in the
  /// precision segments and in free transport (where the person's plate projection is).
  double precision_deviation_rms_m = 0;
  double precision_deviation_max_m = 0;
  double free_deviation_rms_m = 0;
  double free_deviation_max_m = 0;
  /// The tracking error across the path at the command's point, |[n b]^T (p_a - p_d)| with the law's path
  /// frame R_bp = [n b t] at p_d, RMS in the same segments: what the across stiffness acts on. Where the
  /// command lags the plate along a curved path it holds the lag's chord too.
  double precision_tracking_across_rms_m = 0;
  double free_tracking_across_rms_m = 0;
  /// The person's force while the robot moves (Cooperating, Adapting) split about the path frame's tangent t:
  /// the integrals of |t . F_h| and |F_h - (t . F_h) t| [N s].
  double human_effort_along_Ns = 0;
  double human_effort_across_Ns = 0;
  std::vector<StiffnessSample> stiffness_profile;  ///< Cooperating, 100 Hz
};

/// The first repetition after the rod moved against the last one before (docs/experiment.md "Yield"): from the
/// tick the person starts holding back (hold-back pace factor < 0.95), the across-path stiffness over repetition
/// 8's at the same plate position (nearest arc length).
struct YieldResult {
  double hold_back_t_s = 0;     ///< when the person starts holding back (since Cooperating began)
  double hold_back_s_m = 0;     ///< where the plate is then (arc length)
  double stiffness_ratio = 0;   ///< the smallest ratio within 0.2 s of the hold-back start
  std::optional<double> delay_s;  ///< from the hold-back start until the ratio is <= 0.5 (none: never)
  /// The same over the earlier repetition's stiffness where the hold-back started (one position, fixed)
  /// rather than where the plate is at each instant (docs/experiment.md "Metrics").
  double stiffness_ratio_at_start = 0;
  std::optional<double> delay_at_start_s;
  /// The control for that reading: the earlier repetition against itself, the smallest ratio of its stiffness
  /// within 0.2 s after its plate passed the hold-back position over its stiffness there. A robot that did not
  /// yield at all would show this.
  double earlier_ratio_at_start = 0;
};

/// What the law did over the whole run (summary.json's top-level keys, docs/experiment.md "The law's report").
struct LawReport {
  /// Largest Frobenius norm of the change of K_ap between two consecutive ticks, every state [N/m].
  double max_stiffness_step_Npm = 0;
  /// Largest |tau_i(k) - tau_i(k-1)| / dt of any joint, every state [Nm/s].
  double max_torque_rate_Nm_per_s = 0;
  /// Smallest damping ratio of the absolute translational impedance over the Cooperating ticks:
  /// lambda_min(1/2 K~^-1/4 D~ K~^-1/4), K~ = L^-1 K_ap L^-T, D~ = L^-1 D_ap L^-T, M = L L^T the absolute
  /// positional block of the law's task inertia M_e (force mode) or I (acceleration mode). For K~ and D~
  /// with common eigenvectors it is the smallest modal damping ratio. None: no Cooperating tick.
  std::optional<double> min_absolute_damping_ratio;
  /// Ticks whose task wrench was scaled to its bounds, and ticks with a joint torque clipped (tau_max or the
  /// rate limit): the law's two limits, the second the last resort.
  std::uint64_t wrench_limited_ticks = 0;
  std::uint64_t torque_limited_ticks = 0;
};

/// One repetition in which the person let go (Scenario::release_phases, docs/experiment.md "Letting go"): the
/// controller cannot tell a release from a person who lets the robot lead, so it carries on along its learned
/// path at the pace (38) gives it and stops at the goal. Measured like a step response from the release position
/// p_0 to the rest position p_rest (where the plate ends, 3 s after the reference stopped).
struct ReleaseResult {
  double phase = 0;                  ///< the release phase progress
  double initial_offset_m = 0;       ///< |p_rest - p_0|: the way the robot carried the plate alone
  /// max over t of (p_a(t) - p_rest) . u / |p_rest - p_0|, u = (p_rest - p_0) / |p_rest - p_0| (>= 0): how far the
  /// plate went past where it came to rest
  double overshoot_ratio = 0;
  /// from the reference's stop (the controller Ready after Adapting) until |v_a| stays below 5 mm/s (0: at once)
  double settle_s = 0;
  double max_lag_m = 0;              ///< largest |t . e_ap| after the release: along the path (compliant, k_a,z)
  double final_speed_mps = 0;        ///< |v_a| at the end
  double final_error_m = 0;          ///< hole to rod axis at the end, without the person's placement
  double max_torque_ratio = 0;       ///< max_i |tau_i| / tau_max,i after the release
  double max_torque_rate_Nm_per_s = 0;  ///< after the release
  double min_joint_limit_margin_deg = 0;  ///< smallest distance of a joint to its limit after the release
  double max_relative_position_error_m = 0;  ///< the grip after the release
  double max_relative_orientation_error_deg = 0;
};

struct ExperimentResult {
  std::vector<RepetitionResult> repetitions;
  std::vector<ReleaseResult> releases;     ///< Scenario::release_phases, in their order
  LawReport law;
  double initial_stiffness_Npm = 0;
  double demonstration_duration_s = 0;
  double preferred_duration_s = 0;
  std::optional<int> relearn_repetitions;  ///< none: never relearned
  std::optional<YieldResult> yield_after_displacement;  ///< none: no displacement, or the person never held back
  /// The scene's geometry for the figures (summary.json "scene"): rod base (original and moved), rod height,
  /// obstacle centre and size, base frame [m].
  nlohmann::json scene = nlohmann::json::object();
  std::optional<double> sloppy_final_error_learned_m;
  std::optional<double> sloppy_final_error_unlearned_m;
  /// The sloppy co-worker's repetitions (sloppy_check): with the learned skill and with the initial one.
  std::optional<RepetitionResult> sloppy_learned;
  std::optional<RepetitionResult> sloppy_unlearned;
  /// The skill after the main repetitions (before the rod moves), as its blob (coop/adapt/skill_store.hpp).
  std::vector<std::uint8_t> learned_skill_blob;
  std::string transport;                   ///< the transport the run went over
  nlohmann::json transport_stats;          ///< its counters at the end (transport.json)
  double simulated_s = 0;                  ///< simulated time of the whole run
  double wall_s = 0;                       ///< wall time of the whole run
  std::string error;                       ///< empty when the run completed
};

/// The summary.json document (exactly the fields).
[[nodiscard]] nlohmann::json summary_json(const ExperimentResult& result);

/// Watches a run tick by tick and after each repetition (the soak, docs/reliability.md).
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  /// After every control tick of the run.
  virtual void on_tick(const ControllerOutput& out) = 0;
  /// After every cooperative repetition, the controller Ready with its skill; false ends the run with `error`.
  [[nodiscard]] virtual bool on_repetition(const RepetitionResult& repetition, const Controller& controller,
                                           std::string& error) = 0;
};

/// Run the scenario. `progress` (may be empty) gets one line per repetition and per phase. Returns false
/// (and result.error) when something failed (plant, controller fault, repetition timeout, files).
[[nodiscard]] bool run_experiment(const Scenario& scenario, ExperimentResult& result,
                                  const std::function<void(const std::string&)>& progress = {},
                                  RunObserver* observer = nullptr);

/// One line of the per-repetition table (tools/demo, the progress output).
[[nodiscard]] std::string table_header();
[[nodiscard]] std::string table_row(const RepetitionResult& r);

}  // namespace coop::experiment
