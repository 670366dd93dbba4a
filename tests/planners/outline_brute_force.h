#pragma once
// The independent answer the outline visibility (planners/outline_visibility.h)
// is checked against, by its tests and its fuzz target: each cell's segment
// to the vantage point tested against every shape of the outline with
// orientation predicates and point-segment distances.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "planners/outline_visibility.h"

namespace mrsim::planners::test {

inline double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

inline double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

/// 1 = the segment p-v is clear of the outline, 0 = blocked, -1 = some shape
/// comes within `tie` of touching it (too close to call).
inline int BruteForceVisible(const PlanarOutline& o, const Eigen::Vector2d& p, const Eigen::Vector2d& v,
                             double tie = 1e-9) {
  bool blocked = false, near = false;
  for (const PlanarOutline::Segment& s : o.segments) {
    const double d1 = Cross(s.b - s.a, p - s.a), d2 = Cross(s.b - s.a, v - s.a);
    const double d3 = Cross(v - p, s.a - p), d4 = Cross(v - p, s.b - p);
    if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) blocked = true;
    const double m = std::min({PointSegmentDistance(p, s.a, s.b), PointSegmentDistance(v, s.a, s.b),
                               PointSegmentDistance(s.a, p, v), PointSegmentDistance(s.b, p, v)});
    if (m < tie) near = true;
  }
  for (const PlanarOutline::Disc& c : o.discs) {
    const double d = PointSegmentDistance(c.center, p, v) - c.radius_m;
    if (std::abs(d) < tie) near = true;
    if (d < 0) blocked = true;
  }
  if (near) return -1;
  return blocked ? 0 : 1;
}

}  // namespace mrsim::planners::test
