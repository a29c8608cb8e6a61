// Shared helpers of the model suites: random states within the limits, a reference arm.
#pragma once

#include "coop/model/algorithms.hpp"
#include "coop/model/bimanual_model.hpp"
#include "coop/model/lwr4.hpp"
#include "test_helpers.hpp"

namespace coop::test {

inline Vec7 random_q(Rng& rng, const ArmModel& model) {
  Vec7 q;
  for (int i = 0; i < 7; ++i) q[i] = rng.uniform(model.limits[std::size_t(i)].q_min, model.limits[std::size_t(i)].q_max);
  return q;
}
inline Vec7 random_qd(Rng& rng, const ArmModel& model) {
  Vec7 qd;
  for (int i = 0; i < 7; ++i) qd[i] = rng.uniform(-1, 1) * model.limits[std::size_t(i)].qd_max;
  return qd;
}
inline Vec7 random_qdd(Rng& rng) {
  Vec7 qdd;
  for (int i = 0; i < 7; ++i) qdd[i] = rng.uniform(-10, 10);
  return qdd;
}

/// An arm that exercises every term: base rotated and shifted in tau_b, a TCP offset, a payload with a
/// full inertia tensor off the TCP axis.
inline ArmModel test_arm_model() {
  ArmModel m = lwr4::make_arm_model();
  m.base_b.R = Eigen::AngleAxisd(0.4, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  m.base_b.p = Vec3(0.1, -0.35, 0.7);
  m.flange_to_tcp.R = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  m.flange_to_tcp.p = Vec3(0.01, -0.02, 0.12);
  RigidBodyInertia pay;
  pay.mass = 0.8;
  pay.com = Vec3(0.05, 0.02, 0.1);
  pay.inertia_com << 0.004, 0.0005, -0.0003, 0.0005, 0.006, 0.0002, -0.0003, 0.0002, 0.008;
  m.payload = pay;
  if (!ok(finalize_arm_model(m))) FAIL("test_arm_model: finalize failed");
  return m;
}

/// max|a - b| / max|b| (relative error of a whole vector/matrix).
template <typename A, typename B>
double relative_error(const A& a, const B& b) {
  const double scale = b.cwiseAbs().maxCoeff();
  return (a - b).cwiseAbs().maxCoeff() / (scale > 0 ? scale : 1.0);
}

}  // namespace coop::test

#define COOP_CHECK_OK(expr) CHECK_EQUAL_TEXT(int(coop::Status::kOk), int(expr), #expr)
