// The loop coop-sim's runs are made of (internal to coop_experiment): the rig (plant, transport, controller,
// the control cycle), one control period, the per-repetition recorder and the return to the skill's start.
// experiment.cpp (the paper's experiment) and campaign.cpp (the fault campaign) are built on it.
#pragma once

#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coop/controller/controller.hpp"
#include "coop/hal/control_cycle.hpp"
#include "coop/hal/posix/periodic_pacer.hpp"
#include "coop/hal/sim/coworker.hpp"
#include "coop/hal/sim/model_plant.hpp"
#include "coop/hal/sim/scene.hpp"
#include "coop/tools/run_log.hpp"
#include "experiment.hpp"
#include "path_distance.hpp"
#include "transports.hpp"
#ifdef COOP_SIM_HAVE_MUJOCO
#include "coop/hal/sim/mujoco_plant.hpp"
#endif

namespace coop::experiment::detail {

using hal::sim::CoWorker;
using hal::sim::CoWorkerConfig;
using hal::sim::CoWorkerOutput;
using hal::sim::Plant;
using hal::sim::PlateForce;
using hal::sim::SceneParams;
using hal::sim::SegmentKind;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDt = config::kControlPeriod_s;

struct Rig {
  SceneParams scene;
  Vec3 rod_base = Vec3::Zero();  // where the rod stands now (metrics)
#ifdef COOP_SIM_HAVE_MUJOCO
  std::unique_ptr<hal::sim::MujocoPlant> mujoco;
#endif
  std::unique_ptr<hal::sim::ModelPlant> model_plant;
  Plant* plant = nullptr;
  std::unique_ptr<Transport> transport;
  hal::RobotPort* port = nullptr;
  hal::PeriodicPacer clock;
  std::unique_ptr<Controller> ctrl;
  hal::ControlCycle cycle{hal::BackgroundSchedule::kBeforeEachTick};  // the cycle of the run (deterministic schedule)
  CoWorkerOutput cw_out;
  LawReport law;            // over every tick of the run
  bool has_previous_tick = false;
  Mat3 K_ap_previous = Mat3::Zero();
  Vec14 tau_previous = Vec14::Zero();
  double t = 0;  // simulated time [s]
  bool commanding = false;  // the port has applied the controller's torque since the start-up
  RunObserver* observer = nullptr;  // sees every tick (may be null)
  std::string error;
};

/// The plate's hole centre now [m], base frame.
[[nodiscard]] Vec3 hole_position(const Rig& r);
[[nodiscard]] double horizontal_distance_to_rod(const Vec3& p, const Vec3& rod_base);
/// The skill's goal as a hole position: the absolute frame is the plate centre with the TCPs' orientation.
[[nodiscard]] Vec3 skill_goal_hole(const Rig& r, const Skill& skill);
/// Damping ratio of M e'' + D e' + K e = 0 as LawReport documents it; none when K or M is not positive definite.
[[nodiscard]] std::optional<double> damping_ratio(const Mat3& M, const Mat3& K, const Mat3& D);
/// The law's report of one tick (LawReport).
void report_law(Rig& r);
/// One control period: the person's force (from `cw` when given, else `carry_force` at the plate centre), the
/// controller, the plant. False (and r.error) when the port, the co-worker or the controller failed.
[[nodiscard]] bool tick(Rig& r, CoWorker* cw, const Vec3* carry_force = nullptr);
/// The scenario's plant in r.plant.
[[nodiscard]] bool make_plant(Rig& r, const Scenario& sc);
/// The scenario's scene, plant (at the home pose), transport and controller (initialised), through the
/// transport's start-up until the port commands, then 200 idle ticks. False and r.error on failure.
[[nodiscard]] bool start_rig(Rig& r, const Scenario& sc, int& startup_ticks);
[[nodiscard]] std::string rep_csv_path(const Scenario& sc, const std::string& name);

/// Per-repetition CSV and the running metrics.
class Recorder {
 public:
  Recorder(const Rig& rig, const Scenario& sc, const std::string& path) : rig_(rig), decimation_(sc.csv_decimation) {
    if (!path.empty()) {
      file_.open(path);
      file_ << coop::tools::kPhaseCsvHeader;
    }
  }
  bool good() const { return !file_.is_open() || file_.good(); }

  void record(bool human_active) {
    const ControllerOutput& o = rig_.cycle.output();
    const double e_rp = o.task.e_rp.norm();
    const double e_rq_deg = o.task.e_rq.norm() * 180.0 / kPi;
    max_e_rp_ = std::max(max_e_rp_, e_rp);
    max_e_rq_deg_ = std::max(max_e_rq_deg_, e_rq_deg);
    min_margin_deg_ = std::min(min_margin_deg_, o.joint_limit_margin * 180.0 / kPi);
    const double F = human_active ? rig_.cw_out.force_b.norm() : 0.0;
    const bool moving = o.state == ControllerState::kCooperating || o.state == ControllerState::kAdapting;
    if (moving) {
      effort_ += F * kDt;
      peak_ = std::max(peak_, F);
    }
    if (moving && human_active) {
      const Vec3 t = o.R_bp.col(2);
      const double along = t.dot(rig_.cw_out.force_b);
      effort_along_ += std::abs(along) * kDt;
      effort_across_ += (rig_.cw_out.force_b - along * t).norm() * kDt;
    }
    if (o.state == ControllerState::kCooperating) path_.add(o.reference.absolute.p);
    if (o.state == ControllerState::kCooperating && human_active) {
      const double k_across = 0.5 * (o.k_path(0) + o.k_path(1));
      if (coop_ticks_++ % 10 == 0) {
        StiffnessSample sample;
        sample.t_s = double(coop_ticks_ - 1) * kDt;
        sample.s_plate_m = rig_.cw_out.s_plate_m;
        sample.k_across_Npm = k_across;
        sample.hold_back = rig_.cw_out.hold_back;
        profile_.push_back(sample);
      }
      max_lead_ = std::max(max_lead_, double(o.command_lead_m));
      min_rate_ = std::min(min_rate_, double(o.phase_rate_factor));
      tangent_sum_ += o.k_path(2);
      ++tangent_n_;
      // the tracking error across the path (the n and b components of p_a - p_d); the deviation from the
      // path is the distance from the traced path, once the repetition has traced all of it (fill)
      const Vec3 e_b = o.task.p_a - o.reference.absolute.p;
      const double across = (o.R_bp.leftCols<2>().transpose() * e_b).norm();
      const bool precise = rig_.cw_out.kind == SegmentKind::kPrecision;
      plate_.push_back({o.task.p_a, precise});
      if (precise) {
        precise_sum_ += k_across;
        ++precise_n_;
        precise_track_sq_ += across * across;
      } else {
        free_sum_ += k_across;
        ++free_n_;
        free_track_sq_ += across * across;
      }
      // the final approach: where the person's intention is in the near-goal segment
      if (cw_->config().segments[cw_->segment_at(rig_.cw_out.s_intended_m)].near_goal) {
        min_approach_ = std::min(min_approach_, std::min(o.k_path(0), o.k_path(1)));
      }
    }
    if (file_.is_open() && (count_++ % decimation_) == 0) {
      const Vec3 h = hole_position(rig_);
      coop::tools::PhaseRow row;
      row.t_s = rig_.t;
      row.state = to_string(o.state);
      row.x = o.x;
      row.nu = o.nu;
      for (int i = 0; i < 3; ++i) {
        row.p_desired[i] = o.reference.absolute.p(i);
        row.p_measured[i] = o.task.p_a(i);
        row.k_path[i] = o.k_path(i);
        row.force[i] = human_active ? rig_.cw_out.force_b(i) : 0.0;
        row.hole[i] = h(i);
        row.intended[i] = rig_.cw_out.p_intended_b(i);
      }
      row.v_a = o.v_a;
      row.force_abs = F;
      row.e_rp_m = e_rp;
      row.e_rq_deg = e_rq_deg;
      row.segment = human_active ? int(rig_.cw_out.segment) : -1;
      row.kind = human_active ? (rig_.cw_out.kind == SegmentKind::kPrecision ? "precision" : "free") : "none";
      char buf[768];
      (void)coop::tools::format_phase_row(row, buf, sizeof buf);
      file_ << buf;
    }
  }
  void set_coworker(const CoWorker* cw) { cw_ = cw; }

  void fill(RepetitionResult& r) const {
    r.human_effort_Ns = effort_;
    r.human_peak_force_N = peak_;
    r.max_command_lead_m = max_lead_;
    r.min_phase_rate_factor = min_rate_;
    r.stiffness_orthogonal_precise_Npm = precise_n_ ? precise_sum_ / double(precise_n_) : 0.0;
    r.stiffness_orthogonal_free_Npm = free_n_ ? free_sum_ / double(free_n_) : 0.0;
    r.stiffness_orthogonal_min_final_approach_Npm = std::isfinite(min_approach_) ? min_approach_ : 0.0;
    r.stiffness_tangent_Npm = tangent_n_ ? tangent_sum_ / double(tangent_n_) : 0.0;
    r.max_relative_position_error_m = max_e_rp_;
    r.max_relative_orientation_error_deg = max_e_rq_deg_;
    r.min_joint_limit_margin_deg = min_margin_deg_;
    TracedPath path = path_;
    path.close();
    double precise_sq = 0, free_sq = 0, precise_max = 0, free_max = 0;
    for (const PlateSample& x : plate_) {
      const double d = path.distance(x.p_a);
      (x.precise ? precise_sq : free_sq) += d * d;
      double& largest = x.precise ? precise_max : free_max;
      largest = std::max(largest, d);
    }
    r.precision_deviation_rms_m = precise_n_ ? std::sqrt(precise_sq / double(precise_n_)) : 0.0;
    r.precision_deviation_max_m = precise_max;
    r.free_deviation_rms_m = free_n_ ? std::sqrt(free_sq / double(free_n_)) : 0.0;
    r.free_deviation_max_m = free_max;
    r.precision_tracking_across_rms_m = precise_n_ ? std::sqrt(precise_track_sq_ / double(precise_n_)) : 0.0;
    r.free_tracking_across_rms_m = free_n_ ? std::sqrt(free_track_sq_ / double(free_n_)) : 0.0;
    r.human_effort_along_Ns = effort_along_;
    r.human_effort_across_Ns = effort_across_;
    r.stiffness_profile = profile_;
  }

 private:
  const Rig& rig_;
  const CoWorker* cw_ = nullptr;
  int decimation_ = 10;
  std::ofstream file_;
  std::uint64_t count_ = 0;
  double effort_ = 0, peak_ = 0;
  double max_lead_ = 0, min_rate_ = 1;
  double precise_sum_ = 0, free_sum_ = 0, tangent_sum_ = 0;
  std::uint64_t precise_n_ = 0, free_n_ = 0, tangent_n_ = 0;
  double effort_along_ = 0, effort_across_ = 0;
  std::uint64_t coop_ticks_ = 0;
  std::vector<StiffnessSample> profile_;
  struct PlateSample {
    Vec3 p_a;
    bool precise;
  };
  std::vector<PlateSample> plate_;  // p_a while Cooperating with the person, and the kind of segment there
  TracedPath path_;                 // p_d while Cooperating: the skill's path as this repetition traced it
  double precise_track_sq_ = 0, free_track_sq_ = 0;
  double min_approach_ = INFINITY;
  double max_e_rp_ = 0, max_e_rq_deg_ = 0;
  double min_margin_deg_ = INFINITY;
};

/// Return to the skill's start. The robot leads (the controller's minimum-jerk return); the person carries the
/// plate along with it: their hand follows the robot's return reference with the same spring-damper and force
/// limit as when guiding (docs/experiment.md). Without that help a 100 N/m robot stops short by the joints'
/// stiction (several cm) and the next repetition would start (and learn its start) elsewhere.
[[nodiscard]] bool return_to_start(Rig& r, const Scenario& sc, Recorder& rec);

}  // namespace coop::experiment::detail
