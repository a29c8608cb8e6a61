// The coop-board scenario (scenario.hpp): Algorithm 1 end to end on the model plant with the scripted
// co-worker, identical on host and board.
#include "scenario.hpp"

#include <cmath>
#include <new>

#include "coop/adapt/skill_store.hpp"
#include "coop/platform/console.h"
#include "coop/platform/text.hpp"

namespace coop::board {

namespace {

using coop::platform::Text;
using namespace coop::hal::sim;

constexpr double kDt = config::kControlPeriod_s;
constexpr std::uint32_t kIdleTicks = 200;
constexpr std::uint32_t kSettleTicks = 300;
constexpr std::uint32_t kDwellTicks = 200;
/// The demonstration ends when the co-worker's intention has arrived and the plate is still this long.
constexpr std::uint32_t kStillTicks = 200;
constexpr double kStillSpeed_mps = 0.005;

// The simulated world (plant and co-worker: what a real board replaces by the robot and its transport), in
// its own input sections so the memory report counts it apart from the firmware (linker/coop_sections.ld).
#if defined(COOP_BOARD_MPS2_AN500)
#define COOP_SIM_OBJECT(name) __attribute__((section(".bss.coop_sim." #name), aligned(16)))
#else
#define COOP_SIM_OBJECT(name)
#endif
COOP_SIM_OBJECT(coop_board_model_plant) ModelPlant g_plant;
COOP_SIM_OBJECT(coop_board_coworker) CoWorker g_coworker;

// Large objects in the board's buffer region (.buffers; an ordinary static on the host).
COOP_STATIC_BUFFER(coop_board_scenario) Scenario g_scenario;
COOP_STATIC_BUFFER(coop_board_skill_blob) std::uint8_t g_blob[skill_blob_size()];
COOP_STATIC_BUFFER(coop_board_skill_copy) Skill g_reloaded;

constexpr int kDigits = 15;  // significant digits of every traced number

template <typename Derived>
void put_values(Text<1024>& line, const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      line << ' ';
      line.scientific(double(m(r, c)), kDigits);
    }
}

void put_dmp(const char* name, const CartesianDmp& d) {
  Text<1024> line;
  line << "skill " << name << " p0";
  put_values(line, d.p0);
  line << " g_p";
  put_values(line, d.g_p);
  line << " tau ";
  line.scientific(d.tau, kDigits);
  line << '\n';
  line.flush();
  line << "skill " << name << " v";
  put_values(line, d.v);
  line << '\n';
  line.flush();
  // shape weights: one line per kernel (position x y z, orientation x y z)
  for (Eigen::Index k = 0; k < d.w_p.rows(); ++k) {
    line << "skill " << name << " w " << int(k);
    put_values(line, d.w_p.row(k));
    put_values(line, d.w_o.row(k));
    line << '\n';
    line.flush();
  }
}

}  // namespace

Scenario& scenario() noexcept { return g_scenario; }

Scenario::Scenario() noexcept : plant_(g_plant), coworker_(g_coworker) {}

const char* to_string(Phase phase) noexcept {
  switch (phase) {
    case Phase::kIdle: return "idle";
    case Phase::kDemonstrating: return "demonstrating";
    case Phase::kEncoding: return "encoding";
    case Phase::kReturning: return "returning";
    case Phase::kSettling: return "settling";
    case Phase::kCooperating: return "cooperating";
    case Phase::kDwell: return "dwell";
    case Phase::kDone: return "done";
    case Phase::kFailed: return "failed";
  }
  return "?";
}

void Scenario::fail(const char* why) noexcept {
  Text<256> line;
  line << "coop-board: FAIL at tick " << static_cast<unsigned long>(tick_) << " (" << to_string(phase_) << "): " << why
       << " [controller " << coop::to_string(controller_.state()) << ", last error "
       << coop::to_string(controller_.last_error()) << "]\n";
  line.flush();
  phase_ = Phase::kFailed;
}

void Scenario::enter(Phase p) noexcept {
  phase_ = p;
  phase_ticks_ = 0;
  Text<128> line;
  line << "phase " << to_string(p) << " at tick " << static_cast<unsigned long>(tick_) << '\n';
  line.flush();
}

Vec3 Scenario::hole_position() const noexcept {
  const PlantState& s = plant_.state();
  return s.plate_b.R * scene_.plate.hole_center_plate + s.plate_b.p;
}

bool Scenario::init(void (*probe)(const char*)) noexcept {
  static SimRobotPort port(plant_, SimPortConfig{});  // constructed here, after the plant
  port_ = &port;
  // Constructed in place (guaranteed copy elision): no 6 kB temporary on the stack.
  scene_.~SceneParams();
  ::new (&scene_) SceneParams(default_scene());
  if (probe) probe("scene");
  Vec14 q_home;
  q_home << scene_.model.q_home[0], scene_.model.q_home[1];
  if (!ok(plant_.configure(scene_)) || !ok(plant_.reset(q_home))) {
    fail("model plant configure/reset");
    return false;
  }
  port_->restart();
  if (probe) probe("plant");
  ControllerParams params;  // the paper's defaults (docs/controller.md)
#ifdef COOP_BOARD_FORCE_MODE
  // physical stiffness (N/m) as the experiment runs it, with the force mode's damping from the task inertia
  params.control.mode = StiffnessMode::kForce;
#endif
  if (!ok(controller_.init(scene_.model, params))) {
    fail("controller init");
    return false;
  }
  if (probe) probe("controller");
  // The co-worker's intended path starts at the hole where the plant holds the plate at rest.
  static CoWorkerConfig cfg;
  cfg = default_coworker(scene_, hole_position());
  cfg.preferred_duration_s = 2.5;  // short script: about 4 s of demonstration, 2.5 s repetitions
  cfg.demo_slowness = 1.6;
  if (!ok(coworker_.configure(cfg))) {
    fail("co-worker configure");
    return false;
  }
  if (probe) probe("co-worker");
  phase_ = Phase::kIdle;
  return true;
}

void Scenario::sense() noexcept {
  if (!ok(cycle_.read(*port_))) fail("robot port read");
  PlateForce force;
  if (coworker_active_) {
    const PlantState& ps = plant_.state();
    if (!ok(coworker_.step(kDt, ps.plate_b, ps.plate_v_b, ps.plate_omega_b, cw_out_))) fail("co-worker step");
    force.force_b = cw_out_.force_b;
    force.point_plate = cw_out_.point_plate;
  } else {
    cw_out_ = CoWorkerOutput{};
  }
  (void)plant_.set_plate_force(force);
}

std::size_t Scenario::background() noexcept {
  std::size_t work = 0;
  if (controller_.learning_pending()) (void)controller_.background_step(config::kEncodeSamplesPerSlice, work);
  return work;
}

void Scenario::control() noexcept { (void)cycle_.control(controller_); }

void Scenario::trace() noexcept {
  Text<1024> line;
  line << "trace " << static_cast<unsigned long>(tick_) << ' ' << coop::to_string(cycle_.output().state) << " x ";
  line.scientific(cycle_.output().x, kDigits);
  line << " nu ";
  line.scientific(cycle_.output().nu, kDigits);
  line << " tau";
  put_values(line, cycle_.output().tau);
  line << '\n';
  line.flush();
}

bool Scenario::actuate() noexcept {
  if (phase_ == Phase::kFailed || phase_ == Phase::kDone) return false;
  if (cycle_.output().state == ControllerState::kFaulted) {
    fail("controller faulted");
    return false;
  }
  const Status w = cycle_.write(*port_);
  if (!(ok(w) || w == Status::kSaturated)) {
    fail("robot port write");
    return false;
  }
  if (tick_ % kTraceEvery == 0) trace();
  ++tick_;
  ++phase_ticks_;
  if (tick_ >= kMaxTicks) {
    fail("the script did not finish within kMaxTicks");
    return false;
  }

  const ControllerState cs = controller_.state();
  switch (phase_) {
    case Phase::kIdle:
      if (phase_ticks_ >= kIdleTicks) {
        if (!ok(coworker_.start_demonstration(plant_.state().plate_b.R)) ||
            !ok(controller_.start_demonstration())) {
          fail("could not start the demonstration");
          return false;
        }
        coworker_active_ = true;
        enter(Phase::kDemonstrating);
      }
      break;
    case Phase::kDemonstrating: {
      const bool still = cw_out_.finished && plant_.state().plate_v_b.norm() < kStillSpeed_mps;
      still_ticks_ = still ? still_ticks_ + 1 : 0;
      if (still_ticks_ >= kStillTicks) {
        if (!ok(controller_.stop_demonstration())) {
          fail("stop_demonstration refused");
          return false;
        }
        enter(Phase::kEncoding);
      }
      break;
    }
    case Phase::kEncoding:
      if (cs != ControllerState::kEncoding) {
        coworker_.end_repetition();
        coworker_active_ = false;
        if (cs != ControllerState::kReady || !ok(controller_.start_return())) {
          fail("encoding the demonstration failed");
          return false;
        }
        enter(Phase::kReturning);
      }
      break;
    case Phase::kReturning:
      if (cs != ControllerState::kReturning) enter(Phase::kSettling);
      break;
    case Phase::kSettling:
      if (phase_ticks_ >= kSettleTicks) {
        if (!ok(coworker_.start_repetition(repetition_, plant_.state().plate_b.R)) ||
            !ok(controller_.start_repetition())) {
          fail("could not start the repetition");
          return false;
        }
        ++repetition_;
        coworker_active_ = true;
        enter(Phase::kCooperating);
      }
      break;
    case Phase::kCooperating:
      if (cs == ControllerState::kReady) {
        if (controller_.last_error() != Status::kOk) {
          fail("adaptation failed");
          return false;
        }
        enter(Phase::kDwell);
      }
      break;
    case Phase::kDwell:
      if (phase_ticks_ >= kDwellTicks) {
        coworker_.end_repetition();
        coworker_active_ = false;
        if (repetition_ >= kRepetitions) {
          enter(Phase::kDone);
          return false;
        }
        if (!ok(controller_.start_return())) {
          fail("start_return refused");
          return false;
        }
        enter(Phase::kReturning);
      }
      break;
    case Phase::kDone:
    case Phase::kFailed:
      return false;
  }
  return phase_ != Phase::kFailed;
}

bool Scenario::finish() noexcept {
  if (phase_ != Phase::kDone) return false;
  const Skill& skill = controller_.skill();
  Text<256> line;
  line << "skill repetitions " << static_cast<unsigned long>(skill.repetitions) << '\n';
  line.flush();
  put_dmp("absolute", skill.absolute);
  put_dmp("relative", skill.relative);
  {
    Text<1024> l;
    for (Eigen::Index k = 0; k < skill.position_covariance.weights.rows(); ++k) {
      l << "skill covariance " << int(k);
      put_values(l, skill.position_covariance.weights.row(k));
      l << '\n';
      l.flush();
    }
  }
  // the skill store: save to a blob, load it back, it must be the same skill
  std::size_t written = 0;
  if (!ok(save_skill(skill, g_blob, sizeof g_blob, written)) || !ok(load_skill(g_blob, written, g_reloaded)) ||
      !(g_reloaded.absolute.w_p == skill.absolute.w_p) || !(g_reloaded.absolute.v == skill.absolute.v) ||
      !(g_reloaded.position_covariance.weights == skill.position_covariance.weights)) {
    fail("skill store round trip");
    return false;
  }
  line << "skill store: " << static_cast<unsigned long>(written) << " bytes saved and reloaded identically\n";
  line.flush();
  return true;
}

}  // namespace coop::board
