#include "coop/hal/sim/scene.hpp"

#include <cmath>

namespace coop::hal::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

RigidBodyInertia plate_inertia(const PlateGeometry& plate) noexcept {
  const Vec3& s = plate.size_m;
  const double rho = plate.density_kgpm3;
  const double m_box = rho * s.x() * s.y() * s.z();
  const double r = plate.hole_radius_m;
  const double m_hole = rho * kPi * r * r * s.z();
  // Box about its centre (the plate origin).
  Mat3 I_box = Mat3::Zero();
  I_box(0, 0) = m_box * (s.y() * s.y() + s.z() * s.z()) / 12.0;
  I_box(1, 1) = m_box * (s.x() * s.x() + s.z() * s.z()) / 12.0;
  I_box(2, 2) = m_box * (s.x() * s.x() + s.y() * s.y()) / 12.0;
  // The hole: a cylinder along z through the thickness, about the plate origin (parallel axes).
  const Vec3 d = plate.hole_center_plate;
  Mat3 I_hole = Mat3::Zero();
  I_hole(0, 0) = m_hole * (3.0 * r * r + s.z() * s.z()) / 12.0;
  I_hole(1, 1) = I_hole(0, 0);
  I_hole(2, 2) = m_hole * r * r / 2.0;
  I_hole += m_hole * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  RigidBodyInertia out;
  out.mass = m_box - m_hole;
  out.com = -(m_hole / out.mass) * d;
  const Mat3 I_origin = I_box - I_hole;
  out.inertia_com = I_origin - out.mass * (out.com.squaredNorm() * Mat3::Identity() - out.com * out.com.transpose());
  return out;
}

SceneParams default_scene() noexcept {
  SceneParams scene;
  scene.model = make_default_bimanual_model();
  return scene;
}

Pose plate_from_tcp1(const SceneParams& scene, const Pose& tcp1_b) noexcept {
  return compose(tcp1_b, scene.model.object_in_tcp[0]);
}

Vec3 goal_hole_position(const SceneParams& scene) noexcept {
  return scene.rod.base_b + Vec3(0.0, 0.0, scene.rod.height_m - scene.insertion_depth_m);
}

CoWorkerConfig default_coworker(const SceneParams& scene, const Vec3& hole_start_b) noexcept {
  CoWorkerConfig c;
  const Vec3 S = hole_start_b;
  const Vec3 G = goal_hole_position(scene);
  const Vec3 pre = G + Vec3(0.0, 0.0, scene.insertion_depth_m + 0.05);  // 5 cm above the rod top
  const double over_z = scene.obstacle.center_b.z() + 0.5 * scene.obstacle.size_m.z() + 0.06;
  Vec3 delta = G - S;
  delta.z() = 0.0;
  auto at = [&](double f, double z) { return Vec3(S + f * delta + Vec3(0.0, 0.0, z - S.z())); };
  c.waypoints_b[0] = S;
  c.waypoints_b[1] = at(0.22, S.z() + 0.7 * (over_z - S.z()));
  c.waypoints_b[2] = at(0.50, over_z);
  c.waypoints_b[3] = at(0.75, 0.5 * (over_z + pre.z()) + 0.01);
  c.waypoints_b[4] = pre;
  c.waypoints_b[5] = G;
  c.waypoint_count = 6;
  c.goal_waypoints = 2;
  c.segments[0] = CoWorkerSegment{1, SegmentKind::kFree, 0.03, false, "lift"};
  c.segments[1] = CoWorkerSegment{3, SegmentKind::kPrecision, 0.004, false, "over obstacle"};
  c.segments[2] = CoWorkerSegment{4, SegmentKind::kFree, 0.03, false, "transfer"};
  c.segments[3] = CoWorkerSegment{5, SegmentKind::kPrecision, 0.003, true, "approach"};
  c.segment_count = 4;
  c.reference_point_plate = scene.plate.hole_center_plate;
  c.grip_point_plate = scene.plate.grip_point_plate;
  return c;
}

}  // namespace coop::hal::sim
