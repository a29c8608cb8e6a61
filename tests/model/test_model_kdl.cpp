// The model against Orocos KDL 1.5 (ChainFkSolverPos_recursive, ChainJntToJacSolver, ChainJntToJacDotSolver,
// ChainDynParam) built from the same ArmModel (the chain: tests/support/kdl_chain.hpp).
#include <CppUTest/TestHarness.h>

#include <cstdio>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "kdl_chain.hpp"
#include "model_test_support.hpp"

using namespace coop;

namespace {

using kdl::to_kdl;

KDL::Chain make_chain(const ArmModel& m) { return kdl::chain(m); }

KDL::JntArray to_kdl(const Vec7& x) {
  KDL::JntArray a(7);
  a.data = x;
  return a;
}

}  // namespace

TEST_GROUP(ModelVsKdl){};

TEST(ModelVsKdl, KinematicsEqualKdl) {
  const ArmModel m = test::test_arm_model();
  const KDL::Chain chain = make_chain(m);
  CHECK_EQUAL(7u, chain.getNrOfJoints());
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::ChainJntToJacDotSolver jacdot(chain);
  jacdot.setRepresentation(KDL::ChainJntToJacDotSolver::HYBRID);
  test::Rng rng(41);
  double e_fk = 0, e_j = 0, e_jd = 0;
  for (int n = 0; n < 1000; ++n) {
    const Vec7 q = test::random_q(rng, m), qd = test::random_qd(rng, m);
    ArmData d;
    ArmKinDyn out;
    COOP_CHECK_OK(compute_arm_tick(m, d, q, qd, out));
    KDL::Frame F;
    CHECK(fk.JntToCart(to_kdl(q), F) >= 0);
    KDL::Jacobian J(7);
    CHECK(jac.JntToJac(to_kdl(q), J) >= 0);
    KDL::Twist jdqd;
    CHECK(jacdot.JntToJacDot(KDL::JntArrayVel(to_kdl(q), to_kdl(qd)), jdqd) >= 0);
    Mat3 R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = F.M(r, c);
    e_fk = std::max({e_fk, (R - out.tcp.R).cwiseAbs().maxCoeff(),
                     (Vec3(F.p.x(), F.p.y(), F.p.z()) - out.tcp.p).cwiseAbs().maxCoeff()});
    e_j = std::max(e_j, (J.data - out.J).cwiseAbs().maxCoeff());
    Vec6 kd;
    kd << jdqd.vel.x(), jdqd.vel.y(), jdqd.vel.z(), jdqd.rot.x(), jdqd.rot.y(), jdqd.rot.z();
    e_jd = std::max(e_jd, test::relative_error(out.Jdot_qdot, kd));
  }
  std::printf("\n  vs KDL: FK %.1e, J %.1e (abs), J'q' %.1e (rel)\n", e_fk, e_j, e_jd);
  CHECK(e_fk <= 1e-13);
  CHECK(e_j <= 1e-13);
  CHECK(e_jd <= 1e-11);
}

TEST(ModelVsKdl, MassMatrixBiasAndGravityEqualChainDynParam) {
  const ArmModel m = test::test_arm_model();
  const KDL::Chain chain = make_chain(m);
  KDL::ChainDynParam dyn(chain, KDL::Vector(m.gravity_b.x(), m.gravity_b.y(), m.gravity_b.z()));
  test::Rng rng(42);
  double e_H = 0, e_h = 0, e_g = 0;
  for (int n = 0; n < 1000; ++n) {
    const Vec7 q = test::random_q(rng, m), qd = test::random_qd(rng, m);
    ArmData d;
    ArmKinDyn out;
    COOP_CHECK_OK(compute_arm_tick(m, d, q, qd, out));
    KDL::JntSpaceInertiaMatrix H(7);
    KDL::JntArray cor(7), grav(7);
    CHECK(dyn.JntToMass(to_kdl(q), H) >= 0);
    CHECK(dyn.JntToCoriolis(to_kdl(q), to_kdl(qd), cor) >= 0);
    CHECK(dyn.JntToGravity(to_kdl(q), grav) >= 0);
    e_H = std::max(e_H, test::relative_error(out.H, H.data));
    e_h = std::max(e_h, test::relative_error(out.h, (cor.data + grav.data).eval()));
    e_g = std::max(e_g, test::relative_error(out.g, grav.data));
  }
  std::printf("\n  vs KDL ChainDynParam (relative): H %.1e, h %.1e, g %.1e\n", e_H, e_h, e_g);
  CHECK(e_H <= 1e-9);
  CHECK(e_h <= 1e-9);
  CHECK(e_g <= 1e-9);
}

TEST(ModelVsKdl, DefaultLwr4WithoutPayloadEqualsKdl) {
  const ArmModel m = lwr4::make_arm_model();
  const KDL::Chain chain = make_chain(m);
  KDL::ChainDynParam dyn(chain, KDL::Vector(0, 0, -9.81));
  test::Rng rng(43);
  for (int n = 0; n < 200; ++n) {
    const Vec7 q = test::random_q(rng, m), qd = test::random_qd(rng, m);
    ArmData d;
    ArmKinDyn out;
    COOP_CHECK_OK(compute_arm_tick(m, d, q, qd, out));
    KDL::JntSpaceInertiaMatrix H(7);
    KDL::JntArray cor(7), grav(7);
    CHECK(dyn.JntToMass(to_kdl(q), H) >= 0);
    CHECK(dyn.JntToCoriolis(to_kdl(q), to_kdl(qd), cor) >= 0);
    CHECK(dyn.JntToGravity(to_kdl(q), grav) >= 0);
    CHECK(test::relative_error(out.H, H.data) <= 1e-9);
    CHECK(test::relative_error(out.h, (cor.data + grav.data).eval()) <= 1e-9);
    CHECK(test::relative_error(out.g, grav.data) <= 1e-9);
  }
}
