// Reference implementation of the full 14-joint control tick (model + task space + law (23)-(27)) with
// Orocos KDL solvers and dynamic-size Eigen, written the straightforward way: explicit H_e^-1 (14 x 14),
// explicit M_e through an always-on Jacobi-scaled eigenvalue floor, explicit Jbar_e and N, the paper's
// H_e N theta_0 term as printed. It exists to check coop's tick (tests/control/test_kdl_reference.cpp)
// and to be the peer of the benchmark (tools/benchmarks/bench_control.cpp). Not part of the core: it
// allocates. Header-only so that both users compile it without another library target.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <string>

#include "coop/control/impedance.hpp"
#include "coop/model/bimanual_model.hpp"
#include "../../support/kdl_chain.hpp"

namespace coop::reference {

using kdl::to_kdl;
/// The KDL chain of one arm of a coop model (same parameters: DH rows, links, TCP with the payload).
inline KDL::Chain kdl_chain(const ArmModel& m) { return kdl::chain(m); }

struct KdlArm {
  KDL::Chain chain;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::ChainJntToJacDotSolver jacdot;
  KDL::ChainDynParam dyn;
  KDL::JntArray q{7}, qd{7}, cor{7}, grav{7};
  KDL::JntArrayVel qv{7};
  KDL::Frame F;
  KDL::Jacobian J{7};
  KDL::Twist jdqd;
  KDL::JntSpaceInertiaMatrix H{7};
  explicit KdlArm(const ArmModel& m)
      : chain(kdl_chain(m)), fk(chain), jac(chain), jacdot(chain),
        dyn(chain, KDL::Vector(m.gravity_b.x(), m.gravity_b.y(), m.gravity_b.z())) {}
};

class KdlControlReference {
 public:
  explicit KdlControlReference(const BimanualModel& model) : arm_{KdlArm(model.arm[0]), KdlArm(model.arm[1])} {
    for (std::size_t a = 0; a < 2; ++a)
      for (std::size_t j = 0; j < 7; ++j) tau_max_[7 * a + j] = model.arm[a].limits[j].tau_max;
  }

  /// tau of the full tick (no rate limit; saturation to the model's limits).
  Eigen::VectorXd tick(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const BimanualReference& ref,
                       const ImpedanceGains& g, const ControlParams& params) {
    using Eigen::MatrixXd;
    using Eigen::VectorXd;
    MatrixXd H = MatrixXd::Zero(14, 14);
    VectorXd h(14), grav(14);
    std::array<Eigen::Matrix3d, 2> R;
    std::array<Eigen::Vector3d, 2> p;
    std::array<MatrixXd, 2> J;
    std::array<VectorXd, 2> a;
    for (int i = 0; i < 2; ++i) {
      KdlArm& k = arm_[std::size_t(i)];
      k.q.data = q.segment(7 * i, 7);
      k.qd.data = qd.segment(7 * i, 7);
      k.qv.q.data = k.q.data;
      k.qv.qdot.data = k.qd.data;
      k.fk.JntToCart(k.q, k.F);
      k.jac.JntToJac(k.q, k.J);
      k.jacdot.JntToJacDot(k.qv, k.jdqd);
      k.dyn.JntToMass(k.q, k.H);
      k.dyn.JntToCoriolis(k.q, k.qd, k.cor);
      k.dyn.JntToGravity(k.q, k.grav);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R[std::size_t(i)](r, c) = k.F.M(r, c);
      p[std::size_t(i)] = Eigen::Vector3d(k.F.p.x(), k.F.p.y(), k.F.p.z());
      J[std::size_t(i)] = k.J.data;
      a[std::size_t(i)] = VectorXd(6);
      a[std::size_t(i)] << k.jdqd.vel.x(), k.jdqd.vel.y(), k.jdqd.vel.z(), k.jdqd.rot.x(), k.jdqd.rot.y(),
          k.jdqd.rot.z();
      H.block(7 * i, 7 * i, 7, 7) = k.H.data;
      h.segment(7 * i, 7) = k.cor.data + k.grav.data;
    }
    // task coordinates (11)-(17), rotation-matrix form
    const Eigen::Matrix3d R_r = R[0].transpose() * R[1];
    const Eigen::Matrix3d C = ref_nominal(params);
    const Eigen::AngleAxisd aa(R_r * C.transpose());
    const Eigen::Matrix3d R_a = R[0] * Eigen::AngleAxisd(0.5 * aa.angle(), aa.axis()).toRotationMatrix();
    const Eigen::Vector3d p_a = 0.5 * (p[0] + p[1]), d = p[1] - p[0], p_r = R[0].transpose() * d;
    const Eigen::Vector3d u = R[0] * (std::tan(0.25 * aa.angle()) * aa.axis());
    // J_e (19 exact rows), (22)
    MatrixXd Je = MatrixXd::Zero(12, 14);
    const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();
    Je.block(0, 0, 3, 7) = 0.5 * J[0].topRows(3);
    Je.block(0, 7, 3, 7) = 0.5 * J[1].topRows(3);
    Je.block(3, 0, 3, 7) = 0.5 * (I3 + skew(u)) * J[0].bottomRows(3);
    Je.block(3, 7, 3, 7) = 0.5 * (I3 - skew(u)) * J[1].bottomRows(3);
    Je.block(6, 0, 3, 7) = R[0].transpose() * (skew(d) * J[0].bottomRows(3) - J[0].topRows(3));
    Je.block(6, 7, 3, 7) = R[0].transpose() * J[1].topRows(3);
    Je.block(9, 0, 3, 7) = -R[0].transpose() * J[0].bottomRows(3);
    Je.block(9, 7, 3, 7) = R[0].transpose() * J[1].bottomRows(3);
    const VectorXd xdot = Je * qd;
    // J_e' theta' (same derivation as the core, docs/control.md)
    const VectorXd t1 = J[0] * qd.head(7), t2 = J[1] * qd.tail(7);
    const Eigen::Vector3d v1 = t1.head(3), w1 = t1.tail(3), v2 = t2.head(3), w2 = t2.tail(3);
    const Eigen::Vector3d a1p = a[0].head(3), a1w = a[0].tail(3), a2p = a[1].head(3), a2w = a[1].tail(3);
    const Eigen::Quaterniond q_al(Eigen::AngleAxisd(aa.angle(), aa.axis()));
    const Eigen::Vector3d w_r = R[0].transpose() * (w2 - w1), vr(q_al.x(), q_al.y(), q_al.z());
    const double wr = q_al.w(), wr_dot = -0.5 * w_r.dot(vr);
    const Eigen::Vector3d vr_dot = 0.5 * (wr * w_r + w_r.cross(vr));
    const Eigen::Vector3d m_dot = vr_dot / (1 + wr) - vr * (wr_dot / ((1 + wr) * (1 + wr)));
    const Eigen::Vector3d u_dot = w1.cross(u) + R[0] * m_dot;
    VectorXd bias(12);
    bias.segment(0, 3) = 0.5 * (a1p + a2p);
    bias.segment(3, 3) = 0.5 * (a1w + a2w) - 0.5 * u.cross(a2w - a1w) + 0.5 * (w2 - w1).cross(u_dot);
    bias.segment(6, 3) = R[0].transpose() * ((a2p - a1p) - a1w.cross(d) - 2 * w1.cross(v2 - v1) + w1.cross(w1.cross(d)));
    bias.segment(9, 3) = R[0].transpose() * ((a2w - a1w) - w1.cross(w2));
    // errors and commands (24)-(27)
    const Eigen::Quaterniond qa(R_a), qr(R_r);
    VectorXd xc(12);
    xc.segment(0, 3) = ref.absolute.a + g.D_ap * (ref.absolute.v - xdot.segment(0, 3)) + g.K_ap * (ref.absolute.p - p_a);
    xc.segment(3, 3) = ref.absolute.w_dot + g.D_aq.cwiseProduct(ref.absolute.w - xdot.segment(3, 3)) +
                       g.K_aq.cwiseProduct(rotvec(ref.absolute.q * qa.conjugate()));
    xc.segment(6, 3) = ref.relative.a + g.D_rp.cwiseProduct(ref.relative.v - xdot.segment(6, 3)) +
                       g.K_rp.cwiseProduct(ref.relative.p - p_r);
    xc.segment(9, 3) = ref.relative.w_dot + g.D_rq.cwiseProduct(ref.relative.w - xdot.segment(9, 3)) +
                       g.K_rq.cwiseProduct(rotvec(ref.relative.q * qr.conjugate()));
    // (23) with explicit inverses
    const MatrixXd Hinv = H.inverse();
    const MatrixXd Minv = Je * Hinv * Je.transpose();
    const VectorXd s = Minv.diagonal().cwiseSqrt().cwiseInverse();
    const MatrixXd A = s.asDiagonal() * Minv * s.asDiagonal();
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(A);
    const VectorXd lam = es.eigenvalues().cwiseMax(params.lambda_floor);
    const MatrixXd M = s.asDiagonal() * (es.eigenvectors() * lam.cwiseInverse().asDiagonal() *
                                         es.eigenvectors().transpose()) * s.asDiagonal();
    const MatrixXd Jbar = Hinv * Je.transpose() * M;
    const MatrixXd N = MatrixXd::Identity(14, 14) - Jbar * Je;
    const VectorXd theta0 = H.llt().solve(VectorXd(g.null_space_torque)) - g.K_n.cwiseProduct(qd);
    VectorXd tau = Je.transpose() * (M * (xc - bias)) + H * (N * theta0) + h;
    for (int i = 0; i < 14; ++i) tau[i] = std::max(-tau_max_[i], std::min(tau_max_[i], tau[i]));
    return tau;
  }

 private:
  static Eigen::Matrix3d skew(const Eigen::Vector3d& x) {
    Eigen::Matrix3d S;
    S << 0, -x.z(), x.y(), x.z(), 0, -x.x(), -x.y(), x.x(), 0;
    return S;
  }
  static Eigen::Vector3d rotvec(const Eigen::Quaterniond& q) {
    const Eigen::AngleAxisd e(q.normalized());
    double ang = e.angle();
    Eigen::Vector3d axis = e.axis();
    if (ang > M_PI) ang -= 2 * M_PI;
    return ang * axis;
  }
  static Eigen::Matrix3d ref_nominal(const ControlParams& p) { return p.q_r_nominal.normalized().toRotationMatrix(); }

  std::array<KdlArm, 2> arm_;
  Eigen::Matrix<double, 14, 1> tau_max_;
};

}  // namespace coop::reference
