// Test rigs for the FRI port: the emulated KRC over the model plant, linked lock-step (deterministic)
// or over loopback UDP, and the short cooperative scenario shared with the in-process simulation.
#pragma once

#include <CppUTest/TestHarness.h>

#include <array>
#include <atomic>
#include <memory>

#include "coop/controller/controller.hpp"
#include "coop/hal/control_cycle.hpp"
#include "coop/hal/fri/fri_robot_port.hpp"
#include "coop/hal/sim/model_plant.hpp"
#include "coop/hal/sim/scene.hpp"
#include "hold_law.hpp"
#include "krc_emulator.hpp"
#include "lockstep_transport.hpp"

namespace coop::test {

/// The person of the scenario: a spring-damper on the plate's centre toward a point moving along the
/// demonstration path (0.05 m forward, 0.15 m to the side, over a 8 cm hump) as `u` goes 0 -> 1.
struct Guide {
  std::atomic<double> u{0.0};
  std::atomic<bool> on{false};
  Vec3 start = Vec3::Zero();
  static Vec3 path(const Vec3& start, double s) {
    const double w = s * s * s * (10 - 15 * s + 6 * s * s);
    return start + Vec3(0.05 * w, -0.15 * w, 0.08 * std::sin(3.14159265358979 * w));
  }
  void apply(hal::sim::Plant& plant) const {
    hal::sim::PlateForce f;
    if (on.load()) {
      const auto& ps = plant.state();
      Vec3 F = 400.0 * (path(start, u.load()) - ps.plate_b.p) - 40.0 * ps.plate_v_b;
      if (F.norm() > 60.0) F *= 60.0 / F.norm();
      f.force_b = F;
    }
    (void)plant.set_plate_force(f);
  }
  static void hook(void* user, hal::sim::Plant& plant, std::uint64_t) { static_cast<Guide*>(user)->apply(plant); }
};

inline Vec14 home_q(const BimanualModel& m) {
  Vec14 q;
  q << m.q_home[0], m.q_home[1];
  return q;
}

/// KRC emulator + model plant + lock-step link + FRI port.
struct LockstepRig {
  hal::sim::SceneParams scene = hal::sim::default_scene();
  hal::sim::ModelPlant plant;
  fri_sim::KrcEmulator krc;
  std::unique_ptr<fri_sim::LockstepTransport> link;
  std::unique_ptr<hal::fri::FriRobotPort> port;
  Guide guide;

  explicit LockstepRig(const fri_sim::KrcEmulatorConfig& kc = {}, const hal::fri::FriPortConfig& pc = {}) {
    CHECK(ok(plant.configure(scene)));
    CHECK(ok(krc.configure(plant, scene.model, kc)));
    CHECK(ok(krc.reset(home_q(scene.model))));
    guide.start = plant.state().plate_b.p;
    krc.set_step_hook(&Guide::hook, &guide);
    link.reset(new fri_sim::LockstepTransport(krc));
    port.reset(new hal::fri::FriRobotPort(*link, pc));
  }
};

struct ScenarioResult {
  bool reached_commanding = false;
  bool completed = false;        ///< the repetition ran to Ready
  ControllerState final_state = ControllerState::kIdle;
  Vec3 final_p_a = Vec3::Zero();  ///< absolute position at the end [m]
  Vec3 goal = Vec3::Zero();      ///< the skill's goal g_p
  double final_goal_error = 0;   ///< |p_a - g_p| at the end [m]
  double max_rel_error = 0;      ///< max |e_rp| during the repetition [m]
  int ticks = 0;
};

/// The short scenario: settle, a 2 s guided demonstration, encoding, return, one repetition with nobody
/// pushing, settle. `pre_write(user)` runs before every write (the in-process plant needs the person's
/// force there; the emulator applies it itself).
template <class Port>
ScenarioResult run_scenario(Port& port, Controller& c, Guide& guide, void (*pre_write)(void*) = nullptr,
                            void* user = nullptr) {
  ScenarioResult r;
  hal::ControlCycle cycle(hal::BackgroundSchedule::kBeforeEachTick);
  const hal::RobotState& s = cycle.state();
  auto tick = [&]() {
    (void)cycle.read(port);
    (void)cycle.control(c);
    if (pre_write) pre_write(user);
    (void)cycle.write(port);
    ++r.ticks;
    return s.commanding();
  };
  for (int i = 0; i < 3000 && !tick(); ++i) {
  }
  r.reached_commanding = s.commanding();
  if (!r.reached_commanding) return r;
  for (int i = 0; i < 200; ++i) tick();
  if (!ok(c.start_demonstration())) return r;
  guide.on = true;
  for (int i = 0; i < 2000; ++i) {
    guide.u = double(i) / 1999.0;
    tick();
  }
  for (int i = 0; i < 300; ++i) tick();
  guide.on = false;
  if (!ok(c.stop_demonstration())) return r;
  for (int i = 0; i < 20000 && c.state() == ControllerState::kEncoding; ++i) tick();
  if (!ok(c.start_return())) return r;
  for (int i = 0; i < 10000 && c.state() == ControllerState::kReturning; ++i) tick();
  for (int i = 0; i < 300; ++i) tick();
  if (!ok(c.start_repetition())) return r;
  for (int i = 0; i < 20000 && c.state() != ControllerState::kReady && c.state() != ControllerState::kFaulted; ++i) {
    tick();
    r.max_rel_error = std::max(r.max_rel_error, cycle.output().task.e_rp.norm());
  }
  r.completed = c.state() == ControllerState::kReady;
  for (int i = 0; i < 200; ++i) tick();
  r.final_state = c.state();
  r.final_p_a = cycle.output().task.p_a;
  r.goal = c.skill().absolute.g_p;
  r.final_goal_error = (r.final_p_a - r.goal).norm();
  return r;
}

inline std::unique_ptr<Controller> make_controller(const BimanualModel& model) {
  std::unique_ptr<Controller> c(new Controller);
  CHECK(ok(c->init(model, ControllerParams{})));
  return c;
}

}  // namespace coop::test
