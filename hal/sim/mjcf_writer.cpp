#include "coop/hal/sim/mjcf_writer.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "coop/model/lwr4.hpp"

namespace coop::mjcf {
namespace {

std::string num(double x) {
  // Shortest of 15..17 significant digits that reads back as the same double (exact, and readable).
  if (x == 0.0) x = 0.0;  // no "-0"
  char buf[40];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}
std::string vec(const Vec3& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }
std::string quat(const Mat3& R) {
  Quat q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}
std::string pad(int n) { return std::string(std::size_t(n > 0 ? n : 0), ' '); }

Mat3 rot_x(double a) {
  Mat3 R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}

/// Tz(d) Tx(a) Rx(alpha): the fixed part of DH row i.
Pose dh_fixed(const DhJoint& j) {
  Pose X;
  X.R = rot_x(j.alpha);
  X.p = Vec3(j.a, 0, j.d);
  return X;
}

/// <inertial> of a body given in the frame where the element is written (principal axes by Eigen's
/// self-adjoint solver, so MuJoCo does not re-diagonalise).
std::string inertial(const RigidBodyInertia& b, int indent) {
  Eigen::SelfAdjointEigenSolver<Mat3> es(Scalar(0.5) * (b.inertia_com + b.inertia_com.transpose()));
  Mat3 V = es.eigenvectors();
  if (V.determinant() < 0) V.col(2) = -V.col(2);
  Vec3 d = es.eigenvalues().cwiseMax(0.0);
  std::ostringstream o;
  o << pad(indent) << "<inertial pos=\"" << vec(b.com) << "\" quat=\"" << quat(V) << "\" mass=\"" << num(b.mass)
    << "\" diaginertia=\"" << vec(d) << "\"/>\n";
  return o.str();
}

}  // namespace

std::string arm_bodies(const ArmModel& model, const ArmOptions& opt, int indent) {
  std::ostringstream o;
  const std::string& P = opt.prefix;
  o << pad(indent) << "<body name=\"" << P << "base\" pos=\"" << vec(model.base_b.p) << "\" quat=\""
    << quat(model.base_b.R) << "\">\n";
  if (opt.include_visuals)
    o << pad(indent + 2) << "<geom type=\"cylinder\" size=\"0.07 0.05\" pos=\"0 0 0.05\" rgba=\"0.4 0.4 0.4 1\"/>\n";
  int ind = indent + 2;
  Pose X_prev;  // placement of body link<i> in its parent: identity for link1 (frame 0)
  for (std::size_t i = 0; i < ArmModel::kJoints; ++i) {
    const DhJoint& j = model.dh[i];
    const JointLimits& l = model.limits[i];
    o << pad(ind) << "<body name=\"" << P << "link" << (i + 1) << "\" pos=\"" << vec(X_prev.p) << "\" quat=\""
      << quat(X_prev.R) << "\">\n";
    o << pad(ind + 2) << "<joint name=\"" << P << "j" << (i + 1)
      << "\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 0 1\" limited=\"true\" range=\"" << num(l.q_min) << " "
      << num(l.q_max) << "\"";
    if (j.theta_offset != 0) o << " ref=\"" << num(-j.theta_offset) << "\"";
    if (opt.include_friction) {
      const lwr4::JointFriction f = lwr4::friction(i);
      o << " damping=\"" << num(f.viscous_Nms) << "\" frictionloss=\"" << num(f.coulomb_Nm) << "\"";
    } else {
      o << " damping=\"0\" frictionloss=\"0\" armature=\"0\" stiffness=\"0\"";
    }
    o << "/>\n";
    const Pose D = dh_fixed(j);  // link frame i+1 in this body
    o << inertial(transform_inertia(D, model.link[i]), ind + 2);
    if (opt.include_visuals && D.p.norm() > 1e-9)
      o << pad(ind + 2) << "<geom type=\"capsule\" size=\"0.06\" fromto=\"0 0 0 " << vec(D.p)
        << "\" rgba=\"1 0.5 0 1\"/>\n";
    if (i + 1 == ArmModel::kJoints) {
      const Pose X_tcp = compose(D, model.link7_to_tcp);
      o << pad(ind + 2) << "<body name=\"" << P << "tcp\" pos=\"" << vec(X_tcp.p) << "\" quat=\"" << quat(X_tcp.R)
        << "\">\n";
      if (opt.include_payload && model.payload.mass > 0) o << inertial(model.payload, ind + 4);
      o << pad(ind + 4) << "<site name=\"" << P << "tcp\" size=\"0.01\"/>\n";
      if (opt.include_visuals) {
        const Pose X_flange_in_tcp = inverse(model.flange_to_tcp);
        o << pad(ind + 4) << "<geom type=\"cylinder\" size=\"0.04 0.005\" pos=\"" << vec(X_flange_in_tcp.p)
          << "\" quat=\"" << quat(X_flange_in_tcp.R) << "\" rgba=\"0.2 0.2 0.2 1\"/>\n";
      }
      o << pad(ind + 2) << "</body>\n";
    }
    X_prev = D;
    ind += 2;
  }
  for (std::size_t i = 0; i < ArmModel::kJoints; ++i) {
    ind -= 2;
    o << pad(ind) << "</body>\n";
  }
  o << pad(indent) << "</body>\n";
  return o.str();
}

std::string arm_motors(const ArmModel& model, const ArmOptions& opt, int indent) {
  if (!opt.include_actuators) return {};
  std::ostringstream o;
  for (std::size_t i = 0; i < ArmModel::kJoints; ++i) {
    const double t = model.limits[i].tau_max;
    o << pad(indent) << "<motor name=\"" << opt.prefix << "m" << (i + 1) << "\" joint=\"" << opt.prefix << "j"
      << (i + 1) << "\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\"" << num(-t) << " " << num(t) << "\"/>\n";
  }
  return o.str();
}

namespace {

std::string header(const std::string& name, const Vec3& gravity, const SceneOptions& scene) {
  std::ostringstream o;
  o << "<mujoco model=\"" << name << "\">\n"
    << "  <!-- generated by coop-mjcf from the core's parameters (coop/model/lwr4.hpp); do not edit -->\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option timestep=\"" << num(scene.timestep_s) << "\" gravity=\"" << vec(gravity) << "\" integrator=\""
    << scene.integrator << "\"/>\n"
    << "  <default>\n"
    << "    <geom contype=\"0\" conaffinity=\"0\"/>\n"
    << "  </default>\n";
  return o.str();
}

}  // namespace

std::string arm_mjcf(const ArmModel& model, const ArmOptions& arm_options, const SceneOptions& scene) {
  std::ostringstream o;
  o << header(scene.model_name, model.gravity_b, scene);
  o << "  <worldbody>\n" << arm_bodies(model, arm_options, 4) << scene.extra_worldbody << "  </worldbody>\n";
  if (arm_options.include_actuators) o << "  <actuator>\n" << arm_motors(model, arm_options, 4) << "  </actuator>\n";
  o << scene.extra_sections << "</mujoco>\n";
  return o.str();
}

std::string bimanual_mjcf(const BimanualModel& model, bool include_payload, const SceneOptions& scene,
                          bool include_friction) {
  ArmOptions a1, a2;
  a1.prefix = "arm1_";
  a2.prefix = "arm2_";
  a1.include_payload = a2.include_payload = include_payload;
  a1.include_friction = a2.include_friction = include_friction;
  std::ostringstream o;
  o << header(scene.model_name, model.arm[0].gravity_b, scene);
  o << "  <worldbody>\n"
    << "    <geom name=\"table\" type=\"box\" size=\"0.6 0.7 0.01\" pos=\"0.3 0 -0.01\" rgba=\"0.8 0.8 0.7 1\"/>\n"
    << arm_bodies(model.arm[0], a1, 4) << arm_bodies(model.arm[1], a2, 4) << scene.extra_worldbody
    << "  </worldbody>\n";
  o << "  <actuator>\n" << arm_motors(model.arm[0], a1, 4) << arm_motors(model.arm[1], a2, 4) << "  </actuator>\n";
  if (scene.extra_worldbody.empty()) {  // with extra bodies the scene's author owns the keyframes (nq differs)
    o << "  <keyframe>\n    <key name=\"home\" qpos=\"";
    for (std::size_t a = 0; a < config::kArms; ++a)
      for (int i = 0; i < int(config::kJointsPerArm); ++i) o << (a + std::size_t(i) == 0 ? "" : " ") << num(model.q_home[a][i]);
    o << "\"/>\n  </keyframe>\n";
  }
  o << scene.extra_sections << "</mujoco>\n";
  return o.str();
}

}  // namespace coop::mjcf
