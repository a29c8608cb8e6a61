// A synthetic 7-joint revolute chain for the control tests: forward kinematics, geometric Jacobian
// and the bias acceleration J' q' in closed form, independent of the core's model. Each joint j sits
// after a fixed offset (translation + rotation) of the previous link and turns about a fixed local axis.
#pragma once

#include <array>

#include "coop/math/types.hpp"
#include "coop/model/arm_state.hpp"

namespace coop::test {

struct TestChain {
  Pose base;                         ///< chain base in tau_b
  std::array<Pose, 7> offset;        ///< link j-1 -> joint j frame (before its rotation)
  std::array<Vec3, 7> axis;          ///< unit joint axis in the joint frame
  Pose tool;                         ///< last link -> TCP

  /// An LWR-like chain (axes z, y, z, y, z, y, z; links 0.31, 0.4, 0.39, 0.078 m) mounted at `base`,
  /// with small deterministic skews so that no structure hides an error.
  static TestChain lwr_like(const Pose& base_pose) {
    TestChain c;
    c.base = base_pose;
    const double len[7] = {0.11, 0.20, 0.20, 0.20, 0.20, 0.19, 0.078};
    for (int j = 0; j < 7; ++j) {
      c.offset[j].p = Vec3(0.003 * j, -0.002 * j, len[j]);
      c.offset[j].R = Eigen::AngleAxisd(0.01 * (j + 1), Vec3(1, 1, 0).normalized()).toRotationMatrix();
      c.axis[j] = (j % 2 == 0) ? Vec3(0, 0, 1) : Vec3(0, (j % 4 == 1) ? -1.0 : 1.0, 0);
    }
    c.tool.p = Vec3(0.01, 0.0, 0.12);
    c.tool.R = Eigen::AngleAxisd(0.3, Vec3(0, 1, 0)).toRotationMatrix();
    return c;
  }

  struct Kin {
    Pose tcp;
    std::array<Vec3, 7> z;  ///< joint axes in tau_b
    std::array<Vec3, 7> o;  ///< joint origins in tau_b
  };

  Kin forward(const Vec7& q) const {
    Kin k;
    Mat3 R = base.R;
    Vec3 p = base.p;
    for (int j = 0; j < 7; ++j) {
      p = p + R * offset[j].p;
      R = R * offset[j].R;
      k.z[j] = R * axis[j];
      k.o[j] = p;
      R = R * Eigen::AngleAxisd(q[j], axis[j]).toRotationMatrix();
    }
    k.tcp.p = p + R * tool.p;
    k.tcp.R = R * tool.R;
    return k;
  }

  Mat67 jacobian(const Kin& k) const {
    Mat67 J;
    for (int j = 0; j < 7; ++j) {
      J.col(j).head<3>() = k.z[j].cross(k.tcp.p - k.o[j]);
      J.col(j).tail<3>() = k.z[j];
    }
    return J;
  }

  /// J' q' in closed form: z_j' = Omega_j x z_j, o_j' = sum_{k<j} z_k x (o_j - o_k) q_k'.
  Vec6 jdot_qdot(const Kin& k, const Vec7& qd) const {
    Vec3 v_p = Vec3::Zero();
    for (int j = 0; j < 7; ++j) v_p += k.z[j].cross(k.tcp.p - k.o[j]) * qd[j];
    Vec6 out = Vec6::Zero();
    Vec3 Omega = Vec3::Zero();
    for (int j = 0; j < 7; ++j) {
      Vec3 o_dot = Vec3::Zero();
      for (int i = 0; i < j; ++i) o_dot += k.z[i].cross(k.o[j] - k.o[i]) * qd[i];
      const Vec3 z_dot = Omega.cross(k.z[j]);
      out.head<3>() += (z_dot.cross(k.tcp.p - k.o[j]) + k.z[j].cross(v_p - o_dot)) * qd[j];
      out.tail<3>() += z_dot * qd[j];
      Omega += k.z[j] * qd[j];
    }
    return out;
  }

  /// ArmKinDyn with kinematics only (H = I, h = g = 0).
  ArmKinDyn kin_dyn(const Vec7& q, const Vec7& qd) const {
    ArmKinDyn a;
    const Kin k = forward(q);
    a.tcp = k.tcp;
    a.J = jacobian(k);
    a.Jdot_qdot = jdot_qdot(k, qd);
    return a;
  }
};

/// Two LWR-like chains side by side (arm 2 0.8 m along y of arm 1, both turned inward).
inline std::array<TestChain, 2> bimanual_test_chains() {
  Pose b1, b2;
  b1.p = Vec3(0, -0.4, 0.0);
  b1.R = Eigen::AngleAxisd(-0.4, Vec3(1, 0, 0)).toRotationMatrix();
  b2.p = Vec3(0, 0.4, 0.0);
  b2.R = Eigen::AngleAxisd(0.4, Vec3(1, 0, 0)).toRotationMatrix();
  return {TestChain::lwr_like(b1), TestChain::lwr_like(b2)};
}

}  // namespace coop::test
