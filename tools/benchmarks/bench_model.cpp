// Benchmarks of core/.../model. One LWR-4 arm with a payload, 256 precomputed random states
// within the limits, one state per iteration. Comparisons (README.md):
//  - model-tick: everything one control tick needs (TCP pose, J, J'q', H, h; coop also gives g):
//      coop    compute_arm_tick
//      kdl     ChainFkSolverPos_recursive + ChainJntToJacSolver + ChainJntToJacDotSolver (J'q' twist) +
//              ChainDynParam JntToMass + JntToCoriolis + JntToGravity (h = Coriolis + gravity)
//      mujoco  mj_kinematics + mj_comPos + mj_crb + mj_fullM (dense H) + mj_comVel + mj_rne (h) +
//              mj_jacSite + mj_rnePostConstraint/mj_objectAcceleration with q'' = 0 (J'q'); no g alone
//  - mass-matrix (crba / JntToMass / kinematics+comPos+crb+fullM), bias-forces (h: nonlinear_effects /
//    JntToCoriolis+JntToGravity / kinematics+comPos+comVel+rne), jacobian, jdot-qdot, inverse-dynamics
//    (rnea / ChainIdSolver_RNE).
// The MuJoCo model comes from the MJCF writer (coop::hal_mjcf, hal/sim/mjcf_writer.cpp).
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <random>
#include <string>

#include "../../tests/support/kdl_chain.hpp"
#include "coop/hal/sim/mjcf_writer.hpp"
#include "coop/model/algorithms.hpp"
#include "coop/model/bimanual_model.hpp"
#include "coop/model/lwr4.hpp"

namespace {

using coop::Vec7;
constexpr std::size_t kStates = 256;

struct States {
  std::array<Vec7, kStates> q, qd, qdd;
};

/// The arm of the benchmarks: arm 1 of the default bimanual layout (base off the origin, half the plate).
const coop::ArmModel& arm() {
  static const coop::ArmModel model = coop::make_default_bimanual_model().arm[0];
  return model;
}

const States& states() {
  static const States s = [] {
    States out;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const coop::ArmModel& m = arm();
    for (std::size_t k = 0; k < kStates; ++k)
      for (int i = 0; i < 7; ++i) {
        const auto& l = m.limits[std::size_t(i)];
        out.q[k][i] = 0.5 * (l.q_min + l.q_max) + 0.5 * (l.q_max - l.q_min) * u(rng);
        out.qd[k][i] = l.qd_max * u(rng);
        out.qdd[k][i] = 10 * u(rng);
      }
    return out;
  }();
  return s;
}

// ---- KDL chain from the same parameters (tests/support/kdl_chain.hpp) ----
KDL::Chain kdl_chain() { return coop::kdl::chain(arm()); }

struct Kdl {
  KDL::Chain chain = kdl_chain();
  KDL::ChainFkSolverPos_recursive fk{chain};
  KDL::ChainJntToJacSolver jac{chain};
  KDL::ChainJntToJacDotSolver jacdot{chain};
  KDL::ChainDynParam dyn{chain, KDL::Vector(0, 0, -9.81)};
  KDL::ChainIdSolver_RNE id{chain, KDL::Vector(0, 0, -9.81)};
  KDL::JntArray q{7}, qd{7}, qdd{7}, cor{7}, grav{7}, tau{7};
  KDL::JntArrayVel qv{7};
  KDL::Frame F;
  KDL::Jacobian J{7};
  KDL::Twist jdqd;
  KDL::JntSpaceInertiaMatrix H{7};
  KDL::Wrenches f_ext;
  Kdl() { f_ext.assign(chain.getNrOfSegments(), KDL::Wrench::Zero()); }
  void set(const Vec7& q_in, const Vec7& qd_in) {
    q.data = q_in;
    qd.data = qd_in;
    qv.q.data = q_in;
    qv.qdot.data = qd_in;
  }
};

// ---- MuJoCo model from the generator ----
struct Mujoco {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int site = -1;
  Eigen::Matrix<double, 7, 7, Eigen::RowMajor> H;
  Eigen::Matrix<double, 3, 7, Eigen::RowMajor> jp, jr;
  double acc[6] = {};
  Mujoco() {
    coop::mjcf::ArmOptions opt;
    opt.include_visuals = false;
    const std::string xml = coop::mjcf::arm_mjcf(arm(), opt);
    char path[] = "/tmp/coop_bench_mjcf_XXXXXX";
    const int fd = mkstemp(path);
    if (fd >= 0) {
      const bool written = write(fd, xml.data(), xml.size()) == ssize_t(xml.size());
      close(fd);
      char err[500] = "";
      if (written) m = mj_loadXML(path, nullptr, err, sizeof err);
      unlink(path);
      if (m == nullptr) std::fprintf(stderr, "bench_model: mj_loadXML failed: %s\n", err);
    }
    if (m != nullptr) {
      d = mj_makeData(m);
      site = mj_name2id(m, mjOBJ_SITE, "arm1_tcp");
    }
  }
  ~Mujoco() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
  void set(const Vec7& q, const Vec7& qd) {
    for (int i = 0; i < 7; ++i) {
      d->qpos[i] = q[i];
      d->qvel[i] = qd[i];
      d->qacc[i] = 0;
    }
  }
};

// ================================ model-tick ================================
void tick_coop(benchmark::State& state) {
  const States& s = states();
  coop::ArmData data;
  coop::ArmKinDyn out;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kStates;
    benchmark::DoNotOptimize(coop::compute_arm_tick(arm(), data, s.q[i], s.qd[i], out));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(tick_coop)->Name("compare/model-tick/coop");

void tick_kdl(benchmark::State& state) {
  const States& s = states();
  Kdl kdl;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kStates;
    kdl.set(s.q[i], s.qd[i]);
    kdl.fk.JntToCart(kdl.q, kdl.F);
    kdl.jac.JntToJac(kdl.q, kdl.J);
    kdl.jacdot.JntToJacDot(kdl.qv, kdl.jdqd);
    kdl.dyn.JntToMass(kdl.q, kdl.H);
    kdl.dyn.JntToCoriolis(kdl.q, kdl.qd, kdl.cor);
    kdl.dyn.JntToGravity(kdl.q, kdl.grav);
    kdl.cor.data += kdl.grav.data;  // h
    benchmark::ClobberMemory();
  }
}
BENCHMARK(tick_kdl)->Name("compare/model-tick/kdl");

void tick_mujoco(benchmark::State& state) {
  const States& s = states();
  Mujoco mj;
  if (mj.m == nullptr) {
    state.SkipWithError("MuJoCo model did not load");
    return;
  }
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kStates;
    mj.set(s.q[i], s.qd[i]);
    mj_kinematics(mj.m, mj.d);
    mj_comPos(mj.m, mj.d);
    mj_crb(mj.m, mj.d);
    mj_fullM(mj.m, mj.H.data(), mj.d->qM);
    mj_comVel(mj.m, mj.d);
    mj_rne(mj.m, mj.d, 0, mj.d->qfrc_bias);
    mj_jacSite(mj.m, mj.d, mj.jp.data(), mj.jr.data(), mj.site);
    mj_rnePostConstraint(mj.m, mj.d);
    mj_objectAcceleration(mj.m, mj.d, mjOBJ_SITE, mj.site, mj.acc, 0);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(tick_mujoco)->Name("compare/model-tick/mujoco");

// ================================ pieces ================================
void mass_coop(benchmark::State& state) {
  const States& s = states();
  coop::ArmData data;
  coop::Mat7 H;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(coop::crba(arm(), data, s.q[k++ % kStates], H));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(mass_coop)->Name("compare/mass-matrix/coop");

void mass_kdl(benchmark::State& state) {
  const States& s = states();
  Kdl kdl;
  std::size_t k = 0;
  for (auto _ : state) {
    kdl.q.data = s.q[k++ % kStates];
    kdl.dyn.JntToMass(kdl.q, kdl.H);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(mass_kdl)->Name("compare/mass-matrix/kdl");

void mass_mujoco(benchmark::State& state) {
  const States& s = states();
  Mujoco mj;
  if (mj.m == nullptr) {
    state.SkipWithError("MuJoCo model did not load");
    return;
  }
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kStates;
    mj.set(s.q[i], s.qd[i]);
    mj_kinematics(mj.m, mj.d);
    mj_comPos(mj.m, mj.d);
    mj_crb(mj.m, mj.d);
    mj_fullM(mj.m, mj.H.data(), mj.d->qM);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(mass_mujoco)->Name("compare/mass-matrix/mujoco");

void bias_coop(benchmark::State& state) {
  const States& s = states();
  coop::ArmData data;
  Vec7 h;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kStates;
    benchmark::DoNotOptimize(coop::nonlinear_effects(arm(), data, s.q[i], s.qd[i], h));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(bias_coop)->Name("compare/bias-forces/coop");

void bias_kdl(benchmark::State& state) {
  const States& s = states();
  Kdl kdl;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kStates;
    kdl.set(s.q[i], s.qd[i]);
    kdl.dyn.JntToCoriolis(kdl.q, kdl.qd, kdl.cor);
    kdl.dyn.JntToGravity(kdl.q, kdl.grav);
    kdl.cor.data += kdl.grav.data;
    benchmark::ClobberMemory();
  }
}
BENCHMARK(bias_kdl)->Name("compare/bias-forces/kdl");

void bias_mujoco(benchmark::State& state) {
  const States& s = states();
  Mujoco mj;
  if (mj.m == nullptr) {
    state.SkipWithError("MuJoCo model did not load");
    return;
  }
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kStates;
    mj.set(s.q[i], s.qd[i]);
    mj_kinematics(mj.m, mj.d);
    mj_comPos(mj.m, mj.d);
    mj_comVel(mj.m, mj.d);
    mj_rne(mj.m, mj.d, 0, mj.d->qfrc_bias);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(bias_mujoco)->Name("compare/bias-forces/mujoco");

void jac_coop(benchmark::State& state) {
  const States& s = states();
  coop::ArmData data;
  coop::Mat67 J;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(coop::geometric_jacobian(arm(), data, s.q[k++ % kStates], J));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(jac_coop)->Name("compare/jacobian/coop");

void jac_kdl(benchmark::State& state) {
  const States& s = states();
  Kdl kdl;
  std::size_t k = 0;
  for (auto _ : state) {
    kdl.q.data = s.q[k++ % kStates];
    kdl.jac.JntToJac(kdl.q, kdl.J);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(jac_kdl)->Name("compare/jacobian/kdl");

void jdot_coop(benchmark::State& state) {
  const States& s = states();
  coop::ArmData data;
  coop::Vec6 a;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kStates;
    benchmark::DoNotOptimize(coop::bias_acceleration(arm(), data, s.q[i], s.qd[i], a));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(jdot_coop)->Name("compare/jdot-qdot/coop");

void jdot_kdl(benchmark::State& state) {
  const States& s = states();
  Kdl kdl;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kStates;
    kdl.set(s.q[i], s.qd[i]);
    kdl.jacdot.JntToJacDot(kdl.qv, kdl.jdqd);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(jdot_kdl)->Name("compare/jdot-qdot/kdl");

void id_coop(benchmark::State& state) {
  const States& s = states();
  coop::ArmData data;
  Vec7 tau;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kStates;
    benchmark::DoNotOptimize(coop::rnea(arm(), data, s.q[i], s.qd[i], s.qdd[i], tau));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(id_coop)->Name("compare/inverse-dynamics/coop");

void id_kdl(benchmark::State& state) {
  const States& s = states();
  Kdl kdl;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kStates;
    kdl.q.data = s.q[i];
    kdl.qd.data = s.qd[i];
    kdl.qdd.data = s.qdd[i];
    kdl.id.CartToJnt(kdl.q, kdl.qd, kdl.qdd, kdl.f_ext, kdl.tau);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(id_kdl)->Name("compare/inverse-dynamics/kdl");

void id_mujoco(benchmark::State& state) {
  const States& s = states();
  Mujoco mj;
  if (mj.m == nullptr) {
    state.SkipWithError("MuJoCo model did not load");
    return;
  }
  std::size_t k = 0;
  double tau[7];
  for (auto _ : state) {
    const std::size_t i = k++ % kStates;
    mj.set(s.q[i], s.qd[i]);
    for (int j = 0; j < 7; ++j) mj.d->qacc[j] = s.qdd[i][j];
    mj_kinematics(mj.m, mj.d);
    mj_comPos(mj.m, mj.d);
    mj_comVel(mj.m, mj.d);
    mj_rne(mj.m, mj.d, 1, tau);
    benchmark::DoNotOptimize(tau);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(id_mujoco)->Name("compare/inverse-dynamics/mujoco");

void fk_coop(benchmark::State& state) {
  const States& s = states();
  coop::ArmData data;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(coop::forward_kinematics(arm(), data, s.q[k++ % kStates]));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(fk_coop)->Name("compare/fk/coop");

void fk_kdl(benchmark::State& state) {
  const States& s = states();
  Kdl kdl;
  std::size_t k = 0;
  for (auto _ : state) {
    kdl.q.data = s.q[k++ % kStates];
    kdl.fk.JntToCart(kdl.q, kdl.F);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(fk_kdl)->Name("compare/fk/kdl");

void bimanual_tick(benchmark::State& state) {
  static const coop::BimanualModel model = coop::make_default_bimanual_model();
  const States& s = states();
  coop::BimanualData data;
  std::array<coop::ArmKinDyn, 2> out;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % kStates, j = (i + 1) % kStates;
    coop::Vec14 q, qd;
    q << s.q[i], s.q[j];
    qd << s.qd[i], s.qd[j];
    benchmark::DoNotOptimize(coop::compute_bimanual_tick(model, data, q, qd, out));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(bimanual_tick)->Name("model/bimanual-tick");

}  // namespace
