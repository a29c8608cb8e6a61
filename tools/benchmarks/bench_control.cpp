// Benchmark of the full 14-joint control tick: both arms' model (TCP pose, J, J'q', H, h, g),
// task space J_e and J_e' theta', M_e with the damping check, null space and the law (23)-(27), saturation.
//   compare/control-tick/coop           control_tick(model, ...) from (q, q')
//   compare/control-tick/kdl-reference  the same law with KDL solvers and dynamic-size Eigen
//                                       (tests/control/reference/kdl_control_reference.hpp; explicit 14x14
//                                       inverse, always-on eigen-decomposition for the floor, explicit N)
// 256 precomputed states around the grasp configuration, one per iteration.
#include <benchmark/benchmark.h>

#include <array>
#include <random>

#include "../../tests/control/reference/kdl_control_reference.hpp"
#include "coop/control/impedance.hpp"
#include "coop/math/quaternion.hpp"

namespace {

constexpr std::size_t kControlStates = 256;

struct ControlBench {
  coop::BimanualModel model = coop::make_default_bimanual_model();
  std::array<coop::Vec14, kControlStates> q, qd;
  std::array<coop::BimanualReference, kControlStates> ref;
  coop::ImpedanceGains gains;
  coop::ControlParams params;
  ControlBench() {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    coop::Vec14 q0;
    q0 << model.q_home[0], model.q_home[1];
    coop::BimanualData md;
    std::array<coop::ArmKinDyn, 2> a;
    coop::TaskCoordinates x;
    if (coop::compute_bimanual_tick(model, md, q0, coop::Vec14::Zero(), a) == coop::Status::kOk &&
        coop::compute_task_coordinates(a[0].tcp, a[1].tcp, x) == coop::Status::kOk) {
      params.q_r_nominal = x.q_r;
    }
    params.tau_rate_max = 0;  // the reference has no rate limit
    for (std::size_t k = 0; k < kControlStates; ++k) {
      for (int i = 0; i < 14; ++i) q[k][i] = q0[i] + 0.3 * u(rng), qd[k][i] = 0.5 * u(rng);
      ref[k].absolute.p = x.p_a + 0.05 * coop::Vec3(u(rng), u(rng), u(rng));
      ref[k].absolute.v = 0.1 * coop::Vec3(u(rng), u(rng), u(rng));
      ref[k].absolute.q = coop::quat_from_rotation_vector(0.1 * coop::Vec3(u(rng), u(rng), u(rng))) * x.q_a;
      ref[k].relative.p = x.p_r + 0.01 * coop::Vec3(u(rng), u(rng), u(rng));
      ref[k].relative.q = x.q_r;
    }
  }
};

const ControlBench& control_bench() {
  static const ControlBench b;
  return b;
}

void control_tick_coop(benchmark::State& state) {
  const ControlBench& b = control_bench();
  coop::BimanualData md;
  coop::ControlData data;
  coop::ControlOutput out;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kControlStates;
    benchmark::DoNotOptimize(coop::control_tick(b.model, md, b.q[i], b.qd[i], b.ref[i], b.gains, b.params, data, out));
    benchmark::DoNotOptimize(out.tau.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(control_tick_coop)->Name("compare/control-tick/coop");

void control_tick_kdl_reference(benchmark::State& state) {
  const ControlBench& b = control_bench();
  coop::reference::KdlControlReference ref_impl(b.model);
  std::size_t k = 0;
  Eigen::VectorXd q(14), qd(14);
  for (auto _ : state) {
    const std::size_t i = k++ % kControlStates;
    q = b.q[i];
    qd = b.qd[i];
    Eigen::VectorXd tau = ref_impl.tick(q, qd, b.ref[i], b.gains, b.params);
    benchmark::DoNotOptimize(tau.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(control_tick_kdl_reference)->Name("compare/control-tick/kdl-reference");

}  // namespace
