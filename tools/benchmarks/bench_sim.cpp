// Simulation HAL: simulated seconds per wall-clock second of the closed loop
//   SimRobotPort::read -> co-worker step -> controller -> SimRobotPort::write (one control period)
// for the MuJoCo plant and the model-based plant (counter sim_s_per_wall_s; goal >= 20).
// Controller in the loop: gravity compensation from the core's model (its default plate split) plus
// joint damping, not the full controller (bench_controller.cpp measures that): the plant's step dominates
// either way (the controller is a few microseconds).
#include <benchmark/benchmark.h>

#include <memory>

#include "coop/hal/sim/coworker.hpp"
#include "coop/hal/sim/model_plant.hpp"
#include "coop/hal/sim/mujoco_plant.hpp"
#include "coop/hal/sim/scene.hpp"
#include "coop/hal/sim/sim_robot_port.hpp"
#include "coop/model/algorithms.hpp"

namespace {

using namespace coop;
using namespace coop::hal;
using namespace coop::hal::sim;

struct Loop {
  SceneParams scene = default_scene();
  Plant* plant = nullptr;
  std::unique_ptr<SimRobotPort> port;
  CoWorker coworker;
  ArmData data[2];
  Vec14 q0;
  std::uint32_t repetition = 0;

  void start() {
    (void)plant->reset(q0);
    port->restart();
    const PlantState& s = plant->state();
    (void)coworker.start_repetition(repetition++, s.plate_b.R);
  }
  void init(Plant& p) {
    plant = &p;
    q0 << scene.model.q_home[0], scene.model.q_home[1];
    port = std::make_unique<SimRobotPort>(p, SimPortConfig{});
    (void)p.reset(q0);
    const PlantState& s = p.state();
    const Vec3 hole = s.plate_b.R * scene.plate.hole_center_plate + s.plate_b.p;
    (void)coworker.configure(default_coworker(scene, hole));
    start();
  }
  void tick() {
    RobotState state;
    (void)port->read(state);
    const PlantState& s = plant->state();
    CoWorkerOutput out;
    (void)coworker.step(config::kControlPeriod_s, s.plate_b, s.plate_v_b, s.plate_omega_b, out);
    (void)plant->set_plate_force(PlateForce{out.force_b, out.point_plate});
    RobotCommand command;
    for (std::size_t a = 0; a < 2; ++a) {
      Vec7 g;
      (void)gravity_torques(scene.model.arm[a], data[a], state.arm[a].q, g);
      command.tau.segment<7>(Eigen::Index(7 * a)) = g - 2.0 * state.arm[a].qd;
    }
    (void)port->write(command);
    if (out.finished) {
      coworker.end_repetition();
      start();
    }
  }
};

void run(benchmark::State& bench, Loop& loop) {
  for (auto _ : bench) loop.tick();
  bench.counters["sim_s_per_wall_s"] =
      benchmark::Counter(double(bench.iterations()) * config::kControlPeriod_s, benchmark::Counter::kIsRate);
}

void BM_SimLoopMujoco(benchmark::State& bench) {
  static MujocoPlant plant;
  static Loop loop;
  static bool ready = false;
  if (!ready) {
    if (!ok(plant.create(loop.scene))) {
      bench.SkipWithError(plant.error().c_str());
      return;
    }
    loop.init(plant);
    ready = true;
  }
  run(bench, loop);
}

void BM_SimLoopModel(benchmark::State& bench) {
  static ModelPlant plant;
  static Loop loop;
  static bool ready = false;
  if (!ready) {
    (void)plant.configure(loop.scene);
    loop.init(plant);
    ready = true;
  }
  run(bench, loop);
}

}  // namespace

BENCHMARK(BM_SimLoopMujoco)->Name("sim/loop_mujoco_plant")->MinTime(2.0);
BENCHMARK(BM_SimLoopModel)->Name("sim/loop_model_plant")->MinTime(2.0);
