// The distance of a point from a path given as the points a reference traced (coop-sim's metrics,
// docs/experiment.md "Metrics"): the plate's deviation from the skill's path, wherever along the path the
// plate is. The tracking error p_a - p_d measured across the path at the command's point is a different
// thing: where the command lags or leads the plate along a curved path, its across part contains the chord
// of that lag, not a deviation from the path.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "coop/math/types.hpp"

namespace coop::experiment {

/// A polyline through the traced points, a new vertex once the trace has moved `spacing_m` from the last
/// (a smooth path of curvature kappa is then within kappa spacing^2 / 8 of its chords).
class TracedPath {
 public:
  explicit TracedPath(double spacing_m = 0.002) : spacing_m_(spacing_m) {}

  void add(const Vec3& p_b) {
    last_ = p_b;
    if (vertices_.empty() || (p_b - vertices_.back()).norm() >= spacing_m_) vertices_.push_back(p_b);
  }
  /// The trace's last point becomes the path's end (call once the trace is complete).
  void close() {
    if (!vertices_.empty() && (last_ - vertices_.back()).norm() > 0.0) vertices_.push_back(last_);
  }
  [[nodiscard]] std::size_t vertex_count() const { return vertices_.size(); }

  /// The smallest distance from x to the polyline [m]; infinity when it has no vertex.
  [[nodiscard]] double distance(const Vec3& x) const {
    if (vertices_.empty()) return std::numeric_limits<double>::infinity();
    double best = (x - vertices_.front()).norm();
    for (std::size_t i = 1; i < vertices_.size(); ++i) {
      const Vec3& a = vertices_[i - 1];
      const Vec3 ab = vertices_[i] - a;
      const double l2 = ab.squaredNorm();
      const double u = l2 > 0.0 ? std::clamp((x - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
      best = std::min(best, (a + u * ab - x).norm());
    }
    return best;
  }

 private:
  double spacing_m_;
  std::vector<Vec3> vertices_;
  Vec3 last_ = Vec3::Zero();  // the trace's last point (a vertex exists once one was added)
};

}  // namespace coop::experiment
