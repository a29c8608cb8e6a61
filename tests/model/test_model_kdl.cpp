// The model against Orocos KDL 1.5 (ChainFkSolverPos_recursive, ChainJntToJacSolver, ChainJntToJacDotSolver,
// ChainDynParam) built from the same ArmModel. The KDL chain: a fixed segment placing link frame 0 in tau_b,
// seven RotZ segments with Frame::DH (standard DH: Rz(theta) Tz(d) Tx(a) Rx(alpha)), whose tip frame is
// link frame i, so KDL's tip-frame inertia is the link inertia as given (COM in link frame i), and a fixed
// segment to the TCP carrying the payload (given in the TCP frame = that segment's tip frame).
#include <CppUTest/TestHarness.h>

#include <cstdio>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "model_test_support.hpp"

using namespace coop;

namespace {

KDL::Frame to_kdl(const Pose& X) {
  return KDL::Frame(KDL::Rotation(X.R(0, 0), X.R(0, 1), X.R(0, 2), X.R(1, 0), X.R(1, 1), X.R(1, 2), X.R(2, 0),
                                  X.R(2, 1), X.R(2, 2)),
                    KDL::Vector(X.p.x(), X.p.y(), X.p.z()));
}
KDL::RigidBodyInertia to_kdl(const RigidBodyInertia& b) {
  const Mat3& I = b.inertia_com;
  return KDL::RigidBodyInertia(b.mass, KDL::Vector(b.com.x(), b.com.y(), b.com.z()),
                               KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
}

KDL::Chain make_chain(const ArmModel& m) {
  KDL::Chain chain;
  chain.addSegment(KDL::Segment("base", KDL::Joint(KDL::Joint::None), to_kdl(m.base_b)));
  for (std::size_t i = 0; i < 7; ++i) {
    const DhJoint& j = m.dh[i];
    chain.addSegment(KDL::Segment("link" + std::to_string(i + 1), KDL::Joint(KDL::Joint::RotZ),
                                  KDL::Frame::DH(j.a, j.alpha, j.d, j.theta_offset), to_kdl(m.link[i])));
  }
  chain.addSegment(KDL::Segment("tcp", KDL::Joint(KDL::Joint::None), to_kdl(m.link7_to_tcp), to_kdl(m.payload)));
  return chain;
}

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
