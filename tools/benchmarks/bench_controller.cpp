// The whole controller's tick (Algorithm 1): Cooperating (model of both arms, task space, SS-DMPs, path
// frame, stiffness, speed, law, phase sample) and Adapting (the same plus one re-encoding slice).
// Not a timed test: numbers for the closing note. The robot is held still (fixed measurement), which costs
// the same as a moving one: no branch of the tick depends on the motion's size.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "coop/controller/controller.hpp"
#include "coop/model/bimanual_model.hpp"

using namespace coop;

namespace {

struct ControllerRig {
  BimanualModel model = make_default_bimanual_model();
  Controller controller;
  ControllerInput in;
  ControllerOutput out;

  /// The learning's background unit (the simulation's schedule: one before each tick); `work` = its samples.
  std::size_t background() {
    std::size_t work = 0;
    if (controller.learning_pending()) (void)controller.background_step(config::kEncodeSamplesPerSlice, work);
    return work;
  }

  ControllerRig() {
    in.q << model.q_home[0], model.q_home[1];
    in.qd.setZero();
    if (!ok(controller.init(model, ControllerParams{}))) std::abort();
    (void)controller.tick(in, out);
    // a synthetic demonstration: the measured pose moves 0.2 m sideways over 3 s
    if (!ok(controller.start_demonstration())) std::abort();
    std::array<ArmKinDyn, 2> arms;
    BimanualData data;
    const Vec14 q0 = in.q;
    for (int i = 0; i < 3500; ++i) {
      const double s = std::min(1.0, i / 3000.0);
      const double u = s * s * s * (10 - 15 * s + 6 * s * s);
      // move both arms' first joints: a smooth absolute motion with the grip unchanged
      in.q = q0;
      in.q(0) += 0.25 * u;
      in.q(7) += 0.25 * u;
      (void)controller.tick(in, out);
    }
    (void)arms;
    (void)data;
    if (!ok(controller.stop_demonstration())) std::abort();
    while (controller.state() == ControllerState::kEncoding) {
      (void)background();
      (void)controller.tick(in, out);
    }
    if (controller.state() != ControllerState::kReady) std::abort();
    in.q = q0;
  }
  /// Tick until the controller is in `wanted` (starting a repetition from Ready when needed).
  void reach(ControllerState wanted) {
    for (long i = 0; i < 200000 && controller.state() != wanted; ++i) {
      if (controller.state() == ControllerState::kReady) (void)controller.start_repetition();
      (void)background();
      (void)controller.tick(in, out);
    }
    if (controller.state() != wanted) std::abort();
  }
};

ControllerRig& rig() {
  static std::unique_ptr<ControllerRig> r(new ControllerRig);
  return *r;
}

void run_state(benchmark::State& state, ControllerState wanted) {
  ControllerRig& r = rig();
  r.reach(wanted);
  double worst_ns = 0;
  std::size_t worst_work = 0;
  for (auto _ : state) {
    if (r.controller.learning_pending()) {  // the background's work is not the tick's: not timed
      state.PauseTiming();
      worst_work = std::max(worst_work, r.background());
      state.ResumeTiming();
    }
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r.controller.tick(r.in, r.out));
    const auto t1 = std::chrono::steady_clock::now();
    worst_ns = std::max(worst_ns, std::chrono::duration<double, std::nano>(t1 - t0).count());
    if (r.controller.state() != wanted) {
      state.PauseTiming();
      r.reach(wanted);
      state.ResumeTiming();
    }
  }
  state.counters["worst_tick_ns"] = worst_ns;
  state.counters["worst_background_unit_samples"] = double(worst_work);
  state.counters["controller_bytes"] = double(sizeof(Controller));
}

/// The tick while the re-encoding after a repetition is pending, with the background unit outside the timed
/// region (coop: the tick as it runs now) or inside it (in-tick-slice: what the tick cost when it carried the
/// unit itself). A fresh repetition is run whenever the re-encoding has finished.
void run_reencoding(benchmark::State& state, bool unit_in_tick) {
  ControllerRig& r = rig();
  auto ready_to_measure = [&] {
    return r.controller.state() == ControllerState::kAdapting && r.controller.learning_pending();
  };
  auto reach = [&] {
    for (long i = 0; i < 400000 && !ready_to_measure(); ++i) {
      if (r.controller.state() == ControllerState::kReady) (void)r.controller.start_repetition();
      (void)r.background();
      (void)r.controller.tick(r.in, r.out);
    }
    if (!ready_to_measure()) std::abort();
  };
  reach();  // before the loop: not timed
  for (auto _ : state) {
    if (unit_in_tick) {
      state.PauseTiming();  // the same pause/resume as the other side, so its overhead cancels
      state.ResumeTiming();
      benchmark::DoNotOptimize(r.background());
    } else {
      state.PauseTiming();
      (void)r.background();
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(r.controller.tick(r.in, r.out));
    if (!ready_to_measure()) {
      state.PauseTiming();
      reach();
      state.ResumeTiming();
    }
  }
}

void BM_ControllerCooperatingTick(benchmark::State& state) { run_state(state, ControllerState::kCooperating); }
void BM_ReencodingSplitTick(benchmark::State& state) { run_reencoding(state, false); }
void BM_ReencodingTickWithSlice(benchmark::State& state) { run_reencoding(state, true); }
void BM_ControllerAdaptingTick(benchmark::State& state) { run_state(state, ControllerState::kAdapting); }

}  // namespace

BENCHMARK(BM_ControllerCooperatingTick)->Name("controller/cooperating-tick");
BENCHMARK(BM_ControllerAdaptingTick)->Name("controller/adapting-tick");
// Both with the same pause/resume pattern per iteration, so its overhead is the same on both sides.
BENCHMARK(BM_ReencodingSplitTick)->Name("compare/controller-tick-adapting/coop");
BENCHMARK(BM_ReencodingTickWithSlice)->Name("compare/controller-tick-adapting/in-tick-slice");
