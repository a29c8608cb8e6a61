// coop-sim's deviation from the skill's path (tools/coop-sim/path_distance.hpp) against closed forms on a
// circle: the distance of a point from a traced arc, and why the tracking error across the path is not it.
#include <CppUTest/TestHarness.h>

#include <cmath>

#include "path_distance.hpp"

using coop::Vec3;
using coop::experiment::TracedPath;

namespace {

constexpr double kRadius_m = 0.2;
constexpr double kPi = 3.14159265358979323846;

Vec3 on_circle(double angle_rad, double radius_m = kRadius_m) {
  return Vec3(radius_m * std::cos(angle_rad), radius_m * std::sin(angle_rad), 0.3);
}

/// Half a circle traced at 0.1 m/s in 1 ms steps, as a reference p_d would trace it.
TracedPath half_circle() {
  TracedPath path;
  const int steps = int(std::ceil(kPi * kRadius_m / (0.1 * 0.001)));
  for (int i = 0; i <= steps; ++i) path.add(on_circle(kPi * double(i) / double(steps)));
  path.close();
  return path;
}

}  // namespace

TEST_GROUP(TracedPath){};

TEST(TracedPath, TheDistanceFromATracedArcIsTheRadialOffsetWithinTheChordsSag) {
  const TracedPath path = half_circle();
  // 0.2 m radius, 2 mm chords: the sag is kappa h^2 / 8 = 2.5e-6 m
  CHECK(path.vertex_count() > 300);
  CHECK(path.vertex_count() < 330);
  for (double a : {0.3, 1.0, 1.7, 2.9}) {
    DOUBLES_EQUAL(0.015, path.distance(on_circle(a, kRadius_m + 0.015)), 3e-6);
    DOUBLES_EQUAL(0.008, path.distance(on_circle(a, kRadius_m - 0.008)), 3e-6);
    DOUBLES_EQUAL(0.0, path.distance(on_circle(a)), 3e-6);
  }
  // beyond the traced end: the distance from the end point (close() keeps the trace's last point)
  const Vec3 end = on_circle(kPi);
  DOUBLES_EQUAL(0.05, path.distance(end + Vec3(0.0, -0.05, 0.0)), 1e-9);
  DOUBLES_EQUAL(0.04, path.distance(on_circle(0.0) + Vec3(0.0, 0.0, 0.04)), 1e-9);
}

TEST(TracedPath, ThePathsDistanceIgnoresWhereAlongThePathThePlateIsWhileTheTrackingErrorAcrossHoldsTheLagsChord) {
  const TracedPath path = half_circle();
  // the plate exactly on the path, 6 cm of arc ahead of the command at angle 1.0 rad
  const double lag_m = 0.06;
  const double a_command = 1.0;
  const Vec3 p_d = on_circle(a_command);
  const Vec3 p_a = on_circle(a_command + lag_m / kRadius_m);
  const Vec3 tangent(-std::sin(a_command), std::cos(a_command), 0.0);
  const Vec3 e = p_a - p_d;
  const double across = (e - e.dot(tangent) * tangent).norm();
  // the chord's part across the tangent at p_d: R (1 - cos(L / R)) ~ L^2 / (2 R) = 9 mm
  DOUBLES_EQUAL(kRadius_m * (1.0 - std::cos(lag_m / kRadius_m)), across, 1e-12);
  CHECK(across > 0.008);
  DOUBLES_EQUAL(0.0, path.distance(p_a), 3e-6);
}

TEST(TracedPath, AnEmptyTraceIsInfinitelyFarAndASinglePointIsItsOwnPath) {
  TracedPath path;
  CHECK(std::isinf(path.distance(Vec3::Zero())));
  path.add(Vec3(1.0, 2.0, 3.0));
  path.close();
  LONGS_EQUAL(1, path.vertex_count());
  DOUBLES_EQUAL(5.0, path.distance(Vec3(1.0, 2.0, 8.0)), 1e-12);
}
