// Kinematics and dynamics of one arm (coop/model/algorithms.hpp). World-frame spatial algebra with
// 3-vectors: every spatial quantity is kept in tau_b axes about the arm's base origin, so the recursions
// need no frame changes (the composite inertias of the CRBA are plain sums) and no 6x6 products.
// Spatial motion (w, v): angular velocity and linear velocity of the body point at the base origin.
// Spatial force (n, f): moment about the base origin and force. Spatial inertia (m, h = m c, I_o),
// I_o the rotational inertia about the base origin; I (w, v) = (I_o w + h x v, m v - h x w).
#include "coop/model/algorithms.hpp"

#include <cmath>

namespace coop {
namespace {

constexpr std::size_t kN = ArmModel::kJoints;

bool all_finite(const Vec7& x) noexcept { return x.allFinite(); }

/// Forward kinematics, standard DH: R_i = R_{i-1} Rz(theta_i) Rx(alpha_i), p_i = p_{i-1} + d_i z_{i-1} + a_i x_i.
void kinematics_pass(const ArmModel& model, ArmData& d, const Vec7& q) noexcept {
  const Vec3& p_base = model.base_b.p;
  Vec3 x = model.base_b.R.col(0), y = model.base_b.R.col(1), z = model.base_b.R.col(2);
  Vec3 p = Vec3::Zero();
  d.frame_b[0].R = model.base_b.R;
  d.frame_b[0].p = p_base;
  d.p_r[0] = p;
  for (std::size_t i = 0; i < kN; ++i) {
    d.axis[i] = z;
    d.axis_moment[i] = p.cross(z);
    const DhJoint& dh = model.dh[i];
    const Scalar theta = q[Eigen::Index(i)] + dh.theta_offset;
    const Scalar c = std::cos(theta), s = std::sin(theta);
    const Vec3 x1 = c * x + s * y;  // Rz(theta)
    const Vec3 y1 = c * y - s * x;
    const Scalar ca = model.cos_alpha[i], sa = model.sin_alpha[i];
    p += dh.d * z + dh.a * x1;
    x = x1;
    y = ca * y1 + sa * z;  // Rx(alpha)
    z = ca * z - sa * y1;
    Pose& F = d.frame_b[i + 1];
    F.R.col(0) = x;
    F.R.col(1) = y;
    F.R.col(2) = z;
    F.p = p + p_base;
    d.p_r[i + 1] = p;
  }
  const Mat3& R7 = d.frame_b[kN].R;
  d.tcp_r = p + R7 * model.link7_to_tcp.p;
  d.tcp_b.R = R7 * model.link7_to_tcp.R;
  d.tcp_b.p = d.tcp_r + p_base;
}

/// Geometric Jacobian J_i = [z_{i-1} x (p_tcp - p_{i-1}); z_{i-1}].
void jacobian_pass(const ArmData& d, Mat67& J) noexcept {
  for (std::size_t i = 0; i < kN; ++i) {
    const Vec3& z = d.axis[i];
    const Eigen::Index c = Eigen::Index(i);
    J.template block<3, 1>(0, c) = z.cross(d.tcp_r - d.p_r[i]);
    J.template block<3, 1>(3, c) = z;
  }
}

/// Link inertias in tau_b axes about the base origin, and the composite inertias of links i..7.
void inertia_pass(const ArmModel& model, ArmData& d) noexcept {
  for (std::size_t k = kN; k-- > 0;) {
    const RigidBodyInertia& body = model.link_total[k];
    const Mat3& R = d.frame_b[k + 1].R;
    const Vec3 c = d.p_r[k + 1] + R * body.com;
    const Vec3 h = body.mass * c;
    // I_o = R I_com R^T + m (|c|^2 1 - c c^T)
    Mat3 I = R * body.inertia_com * R.transpose() - c * h.transpose();
    I.diagonal().array() += c.dot(h);
    d.link_first_moment[k] = h;
    d.link_rot_inertia[k] = I;
    if (k + 1 < kN) {
      d.sub_mass[k] = body.mass + d.sub_mass[k + 1];
      d.sub_first_moment[k] = h + d.sub_first_moment[k + 1];
      d.sub_rot_inertia[k] = I + d.sub_rot_inertia[k + 1];
    } else {
      d.sub_mass[k] = body.mass;
      d.sub_first_moment[k] = h;
      d.sub_rot_inertia[k] = I;
    }
  }
}

/// CRBA (Featherstone alg. 6.2, world frame): F_i = I^c_i S_i, H_ji = S_j^T F_i for j <= i.
void crba_pass(const ArmData& d, Mat7& H) noexcept {
  for (std::size_t i = kN; i-- > 0;) {
    const Vec3& z = d.axis[i];
    const Vec3& pz = d.axis_moment[i];
    const Vec3& hc = d.sub_first_moment[i];
    const Vec3 n = d.sub_rot_inertia[i] * z + hc.cross(pz);
    const Vec3 f = d.sub_mass[i] * pz - hc.cross(z);
    const Eigen::Index ci = Eigen::Index(i);
    for (std::size_t j = 0; j <= i; ++j) {
      const Scalar Hji = d.axis[j].dot(n) + d.axis_moment[j].dot(f);
      H(Eigen::Index(j), ci) = Hji;
      H(ci, Eigen::Index(j)) = Hji;
    }
  }
}

/// Gravity torques from the composite inertias: g_i = S_i^T I^c_i (0, -gravity)
///   = z_{i-1} . ((m c)^c_i - m^c_i p_{i-1}) x (-gravity).
void gravity_pass(const ArmModel& model, const ArmData& d, Vec7& g) noexcept {
  const Vec3 u = -model.gravity_b;
  for (std::size_t i = 0; i < kN; ++i) {
    const Vec3 moment_arm = d.sub_first_moment[i] - d.sub_mass[i] * d.p_r[i];
    g[Eigen::Index(i)] = d.axis[i].dot(moment_arm.cross(u));
  }
}

/// Velocity / acceleration recursion and RNEA (Featherstone alg. 5.3, world frame):
///   v_i = v_{i-1} + S_i q'_i,  a_i = a_{i-1} + S_i q''_i + v_{i-1} x S_i q'_i  (a_0 = (0, acc0_lin)),
///   f_i = I_i a_i + v_i x* I_i v_i,  tau_i = S_i^T sum_{k >= i} f_k.
/// With qdd == nullptr, q'' = 0 (bias accelerations: the acc_ arrays then give J' q').
void velocity_force_pass(const ArmModel& model, ArmData& d, const Vec7& qd, const Vec7* qdd, const Vec3& acc0_lin,
                         Vec7& tau) noexcept {
  Vec3 w = Vec3::Zero(), v = Vec3::Zero(), aw = Vec3::Zero(), ao = acc0_lin;
  for (std::size_t i = 0; i < kN; ++i) {
    const Eigen::Index ci = Eigen::Index(i);
    const Vec3& z = d.axis[i];
    const Vec3& pz = d.axis_moment[i];
    const Vec3 sw = z * qd[ci];
    const Vec3 sv = pz * qd[ci];
    aw += w.cross(sw);
    ao += w.cross(sv) + v.cross(sw);
    if (qdd != nullptr) {
      aw += z * (*qdd)[ci];
      ao += pz * (*qdd)[ci];
    }
    w += sw;
    v += sv;
    d.omega[i] = w;
    d.vel_o[i] = v;
    d.acc_w[i] = aw;
    d.acc_o[i] = ao;
    const Mat3& I = d.link_rot_inertia[i];
    const Vec3& h = d.link_first_moment[i];
    const Scalar m = model.link_total[i].mass;
    const Vec3 Iv_n = I * w + h.cross(v);
    const Vec3 Iv_f = m * v - h.cross(w);
    d.force_n[i] = I * aw + h.cross(ao) + w.cross(Iv_n) + v.cross(Iv_f);
    d.force_f[i] = m * ao - h.cross(aw) + w.cross(Iv_f);
  }
  Vec3 n = Vec3::Zero(), f = Vec3::Zero();
  for (std::size_t i = kN; i-- > 0;) {
    n += d.force_n[i];
    f += d.force_f[i];
    d.force_n[i] = n;
    d.force_f[i] = f;
    tau[Eigen::Index(i)] = d.axis[i].dot(n) + d.axis_moment[i].dot(f);
  }
}

/// J' q' of the TCP from the bias acceleration of link 7 (gravity-free recursion):
/// classical TCP acceleration a_o + alpha x p_tcp + omega x (v_o + omega x p_tcp), then alpha.
void tcp_bias_acceleration(const ArmData& d, Vec6& Jdot_qdot) noexcept {
  const Vec3& w = d.omega[kN - 1];
  const Vec3 v_tcp = d.vel_o[kN - 1] + w.cross(d.tcp_r);
  Jdot_qdot.head<3>() = d.acc_o[kN - 1] + d.acc_w[kN - 1].cross(d.tcp_r) + w.cross(v_tcp);
  Jdot_qdot.tail<3>() = d.acc_w[kN - 1];
}

/// Velocity / bias-acceleration recursion only (no forces).
void velocity_pass(ArmData& d, const Vec7& qd) noexcept {
  Vec3 w = Vec3::Zero(), v = Vec3::Zero(), aw = Vec3::Zero(), ao = Vec3::Zero();
  for (std::size_t i = 0; i < kN; ++i) {
    const Vec3 sw = d.axis[i] * qd[Eigen::Index(i)];
    const Vec3 sv = d.axis_moment[i] * qd[Eigen::Index(i)];
    aw += w.cross(sw);
    ao += w.cross(sv) + v.cross(sw);
    w += sw;
    v += sv;
    d.omega[i] = w;
    d.vel_o[i] = v;
    d.acc_w[i] = aw;
    d.acc_o[i] = ao;
  }
}

}  // namespace

Status forward_kinematics(const ArmModel& model, ArmData& data, const Vec7& q) noexcept {
  if (!model.finalized) return Status::kWrongState;
  if (!all_finite(q)) return Status::kNonFinite;
  kinematics_pass(model, data, q);
  return Status::kOk;
}

Status geometric_jacobian(const ArmModel& model, ArmData& data, const Vec7& q, Mat67& J) noexcept {
  if (!model.finalized) return Status::kWrongState;
  if (!all_finite(q)) return Status::kNonFinite;
  kinematics_pass(model, data, q);
  jacobian_pass(data, J);
  return Status::kOk;
}

Status bias_acceleration(const ArmModel& model, ArmData& data, const Vec7& q, const Vec7& qd,
                         Vec6& Jdot_qdot) noexcept {
  if (!model.finalized) return Status::kWrongState;
  if (!all_finite(q) || !all_finite(qd)) return Status::kNonFinite;
  kinematics_pass(model, data, q);
  velocity_pass(data, qd);
  tcp_bias_acceleration(data, Jdot_qdot);
  return Status::kOk;
}

Status crba(const ArmModel& model, ArmData& data, const Vec7& q, Mat7& H) noexcept {
  if (!model.finalized) return Status::kWrongState;
  if (!all_finite(q)) return Status::kNonFinite;
  kinematics_pass(model, data, q);
  inertia_pass(model, data);
  crba_pass(data, H);
  return Status::kOk;
}

Status rnea(const ArmModel& model, ArmData& data, const Vec7& q, const Vec7& qd, const Vec7& qdd,
            Vec7& tau) noexcept {
  if (!model.finalized) return Status::kWrongState;
  if (!all_finite(q) || !all_finite(qd) || !all_finite(qdd)) return Status::kNonFinite;
  kinematics_pass(model, data, q);
  inertia_pass(model, data);
  // Gravity as a fictitious base acceleration a_0 = -g (Featherstone 5.3).
  velocity_force_pass(model, data, qd, &qdd, -model.gravity_b, tau);
  return Status::kOk;
}

Status nonlinear_effects(const ArmModel& model, ArmData& data, const Vec7& q, const Vec7& qd, Vec7& h) noexcept {
  if (!model.finalized) return Status::kWrongState;
  if (!all_finite(q) || !all_finite(qd)) return Status::kNonFinite;
  kinematics_pass(model, data, q);
  inertia_pass(model, data);
  velocity_force_pass(model, data, qd, nullptr, -model.gravity_b, h);
  return Status::kOk;
}

Status gravity_torques(const ArmModel& model, ArmData& data, const Vec7& q, Vec7& g) noexcept {
  if (!model.finalized) return Status::kWrongState;
  if (!all_finite(q)) return Status::kNonFinite;
  kinematics_pass(model, data, q);
  inertia_pass(model, data);
  gravity_pass(model, data, g);
  return Status::kOk;
}

Status compute_arm_tick(const ArmModel& model, ArmData& data, const Vec7& q, const Vec7& qd,
                        ArmKinDyn& out) noexcept {
  if (!model.finalized) return Status::kWrongState;
  if (!all_finite(q) || !all_finite(qd)) return Status::kNonFinite;
  kinematics_pass(model, data, q);
  out.tcp = data.tcp_b;
  jacobian_pass(data, out.J);
  inertia_pass(model, data);
  crba_pass(data, out.H);
  gravity_pass(model, data, out.g);
  Vec7 coriolis;
  velocity_force_pass(model, data, qd, nullptr, Vec3::Zero(), coriolis);  // C(q, q') q', gravity-free
  out.h = coriolis + out.g;
  tcp_bias_acceleration(data, out.Jdot_qdot);
  return Status::kOk;
}

}  // namespace coop
