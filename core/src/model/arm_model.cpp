#include "coop/model/arm_model.hpp"

#include <cmath>

namespace coop {
namespace {

bool finite(const Pose& X) noexcept { return X.R.allFinite() && X.p.allFinite(); }

bool is_rotation(const Mat3& R) noexcept {
  const Scalar tol = Scalar(1e-9);
  return ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() <= tol) &&
         (std::abs(R.determinant() - Scalar(1)) <= tol);
}

}  // namespace

Status validate_inertia(const RigidBodyInertia& body) noexcept {
  if (!std::isfinite(body.mass) || !body.com.allFinite() || !body.inertia_com.allFinite()) return Status::kNonFinite;
  if (body.mass < Scalar(0)) return Status::kInvalidArgument;
  const Mat3& I = body.inertia_com;
  const Scalar scale = I.cwiseAbs().maxCoeff() + Scalar(1e-300);
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > Scalar(1e-12) * scale) return Status::kInvalidArgument;
  // Principal moments: PSD and the triangle inequality (physical inertia).
  const Scalar tol = Scalar(1e-12) * scale;
  const Scalar tr = I.trace();
  // Eigenvalues of a symmetric 3x3 matrix in closed form (bounded time).
  const Scalar q = tr / Scalar(3);
  const Mat3 B = I - q * Mat3::Identity();
  const Scalar p2 = (B * B).trace() / Scalar(6);
  Scalar e1 = q, e2 = q, e3 = q;
  if (p2 > Scalar(0)) {
    const Scalar p = std::sqrt(p2);
    Scalar r = (B / p).determinant() / Scalar(2);
    r = r < Scalar(-1) ? Scalar(-1) : (r > Scalar(1) ? Scalar(1) : r);
    const Scalar phi = std::acos(r) / Scalar(3);
    const Scalar two_pi_3 = Scalar(2.0943951023931954923);
    e1 = q + Scalar(2) * p * std::cos(phi);
    e3 = q + Scalar(2) * p * std::cos(phi + two_pi_3);
    e2 = Scalar(3) * q - e1 - e3;
  }
  if (e1 < -tol || e2 < -tol || e3 < -tol) return Status::kInvalidArgument;
  if (e1 > e2 + e3 + tol || e2 > e1 + e3 + tol || e3 > e1 + e2 + tol) return Status::kInvalidArgument;
  return Status::kOk;
}

RigidBodyInertia combine_inertia(const RigidBodyInertia& a, const RigidBodyInertia& b) noexcept {
  RigidBodyInertia out;
  out.mass = a.mass + b.mass;
  if (out.mass <= Scalar(0)) {
    out.com = Vec3::Zero();
    out.inertia_com = a.inertia_com + b.inertia_com;
    return out;
  }
  out.com = (a.mass * a.com + b.mass * b.com) / out.mass;
  const Vec3 da = a.com - out.com;
  const Vec3 db = b.com - out.com;
  // Parallel-axis theorem: I_c = I + m (|d|^2 1 - d d^T).
  out.inertia_com = a.inertia_com + b.inertia_com +
                    a.mass * (da.squaredNorm() * Mat3::Identity() - da * da.transpose()) +
                    b.mass * (db.squaredNorm() * Mat3::Identity() - db * db.transpose());
  return out;
}

RigidBodyInertia transform_inertia(const Pose& X_pc, const RigidBodyInertia& body_c) noexcept {
  RigidBodyInertia out;
  out.mass = body_c.mass;
  out.com = X_pc.p + X_pc.R * body_c.com;
  out.inertia_com = X_pc.R * body_c.inertia_com * X_pc.R.transpose();
  return out;
}

RigidBodyInertia scale_inertia(const RigidBodyInertia& body, Scalar share) noexcept {
  RigidBodyInertia out = body;
  out.mass *= share;
  out.inertia_com *= share;
  return out;
}

Mat3 box_inertia(Scalar mass, const Vec3& size) noexcept {
  const Vec3 s2 = size.cwiseProduct(size);
  const Scalar k = mass / Scalar(12);
  return Vec3(k * (s2.y() + s2.z()), k * (s2.x() + s2.z()), k * (s2.x() + s2.y())).asDiagonal();
}

Status finalize_arm_model(ArmModel& model) noexcept {
  model.finalized = false;
  for (std::size_t i = 0; i < ArmModel::kJoints; ++i) {
    const DhJoint& j = model.dh[i];
    if (!std::isfinite(j.d) || !std::isfinite(j.a) || !std::isfinite(j.alpha) || !std::isfinite(j.theta_offset))
      return Status::kNonFinite;
    const Status s = validate_inertia(model.link[i]);
    if (!ok(s)) return s;
    const JointLimits& l = model.limits[i];
    if (!std::isfinite(l.q_min) || !std::isfinite(l.q_max) || !std::isfinite(l.qd_max) || !std::isfinite(l.tau_max))
      return Status::kNonFinite;
    if (!(l.q_min < l.q_max) || !(l.qd_max > Scalar(0)) || !(l.tau_max > Scalar(0))) return Status::kInvalidArgument;
    const JointFriction& f = model.friction[i];
    if (!std::isfinite(f.coulomb_Nm) || !std::isfinite(f.viscous_Nms)) return Status::kNonFinite;
    if (!(f.coulomb_Nm >= Scalar(0)) || !(f.viscous_Nms >= Scalar(0))) return Status::kInvalidArgument;
  }
  if (!finite(model.base_b) || !finite(model.link7_to_flange) || !finite(model.flange_to_tcp) ||
      !model.gravity_b.allFinite())
    return Status::kNonFinite;
  if (!is_rotation(model.base_b.R) || !is_rotation(model.link7_to_flange.R) || !is_rotation(model.flange_to_tcp.R))
    return Status::kInvalidArgument;
  const Status sp = validate_inertia(model.payload);
  if (!ok(sp)) return sp;

  for (std::size_t i = 0; i < ArmModel::kJoints; ++i) {
    model.cos_alpha[i] = std::cos(model.dh[i].alpha);
    model.sin_alpha[i] = std::sin(model.dh[i].alpha);
  }
  model.link7_to_tcp = compose(model.link7_to_flange, model.flange_to_tcp);
  model.link_total = model.link;
  model.link_total[ArmModel::kJoints - 1] =
      combine_inertia(model.link[ArmModel::kJoints - 1], transform_inertia(model.link7_to_tcp, model.payload));
  model.finalized = true;
  return Status::kOk;
}

Status set_payload(ArmModel& model, const RigidBodyInertia& payload_tcp) noexcept {
  if (!model.finalized) return Status::kWrongState;
  const Status s = validate_inertia(payload_tcp);
  if (!ok(s)) return s;
  model.payload = payload_tcp;
  model.link_total[ArmModel::kJoints - 1] =
      combine_inertia(model.link[ArmModel::kJoints - 1], transform_inertia(model.link7_to_tcp, model.payload));
  return Status::kOk;
}

}  // namespace coop
