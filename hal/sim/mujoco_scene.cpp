// MJCF writer of the simulated scene (docs/simulation.md). Every number comes from SceneParams; printed
// with 17 significant digits so the MuJoCo model holds exactly the core's doubles.
#include "coop/hal/sim/mujoco_scene.hpp"

#include <cmath>
#include <cstdio>

#include "coop/math/quaternion.hpp"
#include "coop/model/lwr4.hpp"

namespace coop::hal::sim {
namespace {

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}
std::string vec(const Vec3& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }
std::string quat(const Mat3& R) {
  const Quat q = to_quaternion(R);
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}
std::string pose_attr(const Pose& X) { return "pos=\"" + vec(X.p) + "\" quat=\"" + quat(X.R) + "\""; }

Mat3 rot_x(double a) {
  Mat3 R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Mat3 rot_z(double a) {
  Mat3 R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

/// Constant part of DH row i: Tz(d) Tx(a) Rx(alpha), from the joint body's frame to link frame i.
Pose dh_constant(const DhJoint& j) {
  Pose X;
  X.p = Vec3(j.a, 0.0, j.d);
  X.R = rot_x(j.alpha);
  return X;
}

std::string inertial(const RigidBodyInertia& body, const Pose& X_frame_link) {
  // Body given in link frame; placed in the MJCF body frame by X_frame_link (orientation kept as quat so
  // the full inertia is in link axes).
  const Mat3& I = body.inertia_com;
  return "<inertial pos=\"" + vec(X_frame_link.p + X_frame_link.R * body.com) + "\" quat=\"" + quat(X_frame_link.R) +
         "\" mass=\"" + num(body.mass) + "\" fullinertia=\"" + num(I(0, 0)) + " " + num(I(1, 1)) + " " +
         num(I(2, 2)) + " " + num(I(0, 1)) + " " + num(I(0, 2)) + " " + num(I(1, 2)) + "\"/>";
}

void write_arm(std::string& x, const SceneParams& scene, const MujocoSceneOptions& opt, std::size_t a) {
  const ArmModel& arm = scene.model.arm[a];
  const std::string pre = "arm" + std::to_string(a + 1) + "_";
  const JointExtras& e = scene.extras;
  x += "    <body name=\"" + pre + "base\" " + pose_attr(arm.base_b) + ">\n";
  x += "      <geom type=\"cylinder\" size=\"0.07 0.05\" pos=\"0 0 0.05\" contype=\"0\" conaffinity=\"0\" rgba=\"0.6 0.6 0.6 1\"/>\n";
  std::string indent = "      ";
  Pose parent_to_joint;  // where the next joint body sits in the current body
  for (std::size_t i = 0; i < ArmModel::kJoints; ++i) {
    const DhJoint& dh = arm.dh[i];
    Pose X = parent_to_joint;
    X.R = X.R * rot_z(dh.theta_offset);
    x += indent + "<body name=\"" + pre + "link" + std::to_string(i + 1) + "\" " + pose_attr(X) + ">\n";
    const std::string in = indent + "  ";
    const JointLimits& lim = arm.limits[i];
    x += in + "<joint name=\"" + pre + "joint" + std::to_string(i + 1) +
         "\" type=\"hinge\" axis=\"0 0 1\" limited=\"true\" range=\"" + num(lim.q_min) + " " + num(lim.q_max) + "\"";
    if (opt.with_extras) {
      const lwr4::JointFriction fr = lwr4::friction(i);
      x += " damping=\"" + num(e.viscous ? e.friction_scale * fr.viscous_Nms : 0.0) + "\"";
      x += " frictionloss=\"" + num(e.coulomb ? e.friction_scale * fr.coulomb_Nm : 0.0) + "\"";
      x += " armature=\"" + num(e.use_armature ? e.armature(Eigen::Index(i)) : 0.0) + "\"";
    }
    x += "/>\n";
    const Pose link = dh_constant(dh);
    x += in + inertial(arm.link[i], link) + "\n";
    x += in + "<geom type=\"sphere\" size=\"0.06\" pos=\"" + vec(link.p) +
         "\" contype=\"0\" conaffinity=\"0\" rgba=\"1 0.5 0 1\"/>\n";
    parent_to_joint = link;
    indent = in;
  }
  // TCP and flange in link frame 7.
  const Pose X7 = parent_to_joint;
  x += indent + "<site name=\"" + pre + "flange\" " + pose_attr(compose(X7, arm.link7_to_flange)) + " size=\"0.01\"/>\n";
  x += indent + "<site name=\"" + pre + "tcp\" " + pose_attr(compose(X7, arm.link7_to_tcp)) + " size=\"0.01\"/>\n";
  for (std::size_t i = 0; i < ArmModel::kJoints; ++i) {
    indent.resize(indent.size() - 2);
    x += indent + "</body>\n";
  }
  x += "    </body>\n";
}

void write_plate(std::string& x, const SceneParams& scene) {
  const PlateGeometry& g = scene.plate;
  const RigidBodyInertia body = plate_inertia(g);
  const std::string contact = scene.contacts ? "contype=\"1\" conaffinity=\"1\"" : "contype=\"0\" conaffinity=\"0\"";
  x += "    <body name=\"plate\">\n      <freejoint name=\"plate_free\"/>\n";
  x += "      " + inertial(body, Pose{}) + "\n";
  // Four boxes around a square opening of side 2 r at the hole (visual; contacts when enabled).
  const double sx = g.size_m.x(), sy = g.size_m.y(), sz = g.size_m.z();
  const double hx = g.hole_center_plate.x(), hy = g.hole_center_plate.y(), r = g.hole_radius_m;
  auto box = [&](double x0, double x1, double y0, double y1) {
    if (x1 - x0 <= 1e-6 || y1 - y0 <= 1e-6) return;
    x += "      <geom type=\"box\" " + contact + " pos=\"" + vec(Vec3(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0)) +
         "\" size=\"" + vec(Vec3(0.5 * (x1 - x0), 0.5 * (y1 - y0), 0.5 * sz)) + "\" rgba=\"0.3 0.5 0.9 1\"/>\n";
  };
  box(-0.5 * sx, hx - r, -0.5 * sy, 0.5 * sy);
  box(hx + r, 0.5 * sx, -0.5 * sy, 0.5 * sy);
  box(hx - r, hx + r, -0.5 * sy, hy - r);
  box(hx - r, hx + r, hy + r, 0.5 * sy);
  x += "      <site name=\"plate_hole\" pos=\"" + vec(g.hole_center_plate) + "\" size=\"0.005\"/>\n";
  x += "      <site name=\"plate_grip\" pos=\"" + vec(g.grip_point_plate) + "\" size=\"0.01\"/>\n";
  x += "    </body>\n";
}

}  // namespace

std::string make_scene_mjcf(const SceneParams& scene, const MujocoSceneOptions& options) {
  const double dt = config::kControlPeriod_s / double(scene.mujoco_substeps);
  const Vec3 gravity = scene.model.arm[0].gravity_b;
  std::string x;
  x.reserve(16384);
  x += "<mujoco model=\"coop-bimanual-plate\">\n";
  x += "  <!-- generated by coop hal/sim/mujoco_scene.cpp from the core's parameters; do not edit -->\n";
  x += "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
  x += "  <option timestep=\"" + num(dt) + "\" gravity=\"" + vec(gravity) +
       "\" integrator=\"Euler\" solver=\"Newton\" iterations=\"100\" tolerance=\"1e-12\" jacobian=\"dense\" cone=\"pyramidal\">\n";
  x += std::string("    <flag contact=\"") + (scene.contacts ? "enable" : "disable") + "\" warmstart=\"enable\"/>\n";
  x += "  </option>\n";
  x += "  <size njmax=\"200\" nconmax=\"50\"/>\n";
  x += "  <worldbody>\n";
  x += "    <geom name=\"table\" type=\"plane\" size=\"1.5 1.5 0.1\" contype=\"0\" conaffinity=\"0\" rgba=\"0.8 0.8 0.8 1\"/>\n";
  const std::string contact = scene.contacts ? "contype=\"1\" conaffinity=\"1\"" : "contype=\"0\" conaffinity=\"0\"";
  x += "    <geom name=\"rod\" type=\"cylinder\" " + contact + " pos=\"" +
       vec(scene.rod.base_b + Vec3(0.0, 0.0, 0.5 * scene.rod.height_m)) + "\" size=\"" + num(scene.rod.radius_m) + " " +
       num(0.5 * scene.rod.height_m) + "\" rgba=\"0.2 0.8 0.2 1\"/>\n";
  x += "    <geom name=\"obstacle\" type=\"box\" " + contact + " pos=\"" + vec(scene.obstacle.center_b) + "\" size=\"" +
       vec(0.5 * scene.obstacle.size_m) + "\" rgba=\"0.8 0.2 0.2 1\"/>\n";
  for (std::size_t a = 0; a < 2; ++a) write_arm(x, scene, options, a);
  if (options.with_plate) write_plate(x, scene);
  x += "  </worldbody>\n";
  if (options.with_plate) {
    x += "  <equality>\n";
    for (std::size_t a = 0; a < 2; ++a) {
      // body1 = link 7, body2 = plate; relpose = the plate in link frame 7 when held; anchor = the grasp
      // point (the TCP) in the plate frame.
      const ArmModel& arm = scene.model.arm[a];
      const Pose X7_plate = compose(compose(dh_constant(arm.dh[6]), arm.link7_to_tcp), scene.model.object_in_tcp[a]);
      const Pose plate_tcp = inverse(scene.model.object_in_tcp[a]);
      x += "    <weld name=\"grasp" + std::to_string(a + 1) + "\" body1=\"arm" + std::to_string(a + 1) +
           "_link7\" body2=\"plate\" relpose=\"" + vec(X7_plate.p) + " " + quat(X7_plate.R) + "\" anchor=\"" +
           vec(plate_tcp.p) + "\" solref=\"" + num(scene.weld_timeconst_s) + " 1\" solimp=\"0.99 0.999 0.001 0.5 2\"/>\n";
    }
    x += "  </equality>\n";
  }
  x += "</mujoco>\n";
  return x;
}

}  // namespace coop::hal::sim
