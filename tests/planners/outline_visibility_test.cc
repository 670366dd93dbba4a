// Exact planar visibility from outlines (planners/outline_visibility.h)
// against independent answers: closed-form shadows, and a brute-force test of
// every cell's segment against every shape (tests/planners/outline_brute_force.h;
// cells within 1e-9 m of a tie are skipped).
#include "planners/outline_visibility.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "planners/error.h"
#include "planners/rng.h"
#include "tests/planners/outline_brute_force.h"

namespace mrsim::planners {
namespace {

using Eigen::Vector2d;
using Segment = PlanarOutline::Segment;
using Disc = PlanarOutline::Disc;

// 1 = clear, 0 = blocked, -1 = within 1e-9 m of touching (not judged).
int BruteForce(const PlanarOutline& o, const Vector2d& p, const Vector2d& v) { return test::BruteForceVisible(o, p, v); }

Vector2d Centre(const MapLayout& l, int i, int j) {
  return l.origin_m + l.cell_m * Vector2d(i + 0.5, j + 0.5);
}

// Every judged cell agrees with the brute force; returns the judged count.
long ExpectMatchesBruteForce(const PlanarOutline& o, const MapLayout& l, const Vector2d& v) {
  const VisibilityMap m = ComputeOutlineVisibility(o, l, v);
  EXPECT_EQ(m.nx, l.nx);
  EXPECT_EQ(m.ny, l.ny);
  EXPECT_EQ(m.visible.size(), static_cast<size_t>(l.nx) * l.ny);
  long judged = 0, wrong = 0;
  for (int j = 0; j < l.ny; ++j)
    for (int i = 0; i < l.nx; ++i) {
      const int want = BruteForce(o, Centre(l, i, j), v);
      if (want < 0) continue;
      ++judged;
      if (m.Visible(i, j) != (want == 1)) {
        if (++wrong <= 5)
          ADD_FAILURE() << "cell (" << i << ", " << j << ") at " << Centre(l, i, j).transpose() << " from "
                        << v.transpose() << ": expected " << (want ? "visible" : "hidden");
      }
    }
  EXPECT_EQ(wrong, 0);
  return judged;
}

TEST(OutlineVisibility, ShadowOfOneSegmentIsTheClosedFormWedge) {
  // Segment y = 1, |x| <= 1 seen from the origin: hidden iff y >= 1 and |x| <= y.
  PlanarOutline o;
  o.segments.push_back({Vector2d(-1, 1), Vector2d(1, 1)});
  const MapLayout l{Vector2d(-4, -4), 0.05, 160, 160};
  const VisibilityMap m = ComputeOutlineVisibility(o, l, Vector2d(0, 0));
  long hidden = 0;
  for (int j = 0; j < l.ny; ++j)
    for (int i = 0; i < l.nx; ++i) {
      const Vector2d p = Centre(l, i, j);
      if (std::abs(p.y() - 1) < 1e-9 || std::abs(std::abs(p.x()) - p.y()) < 1e-9) continue;
      const bool want_hidden = p.y() > 1 && std::abs(p.x()) < p.y();
      EXPECT_EQ(m.Visible(i, j), !want_hidden) << p.transpose();
      hidden += want_hidden;
    }
  EXPECT_GT(hidden, 1000);
}

TEST(OutlineVisibility, ShadowOfADiscIsTheClosedFormCone) {
  // Disc at (2, 0.5), r = 1, vantage at the origin: hidden iff inside the
  // disc, or within the tangent half-angle asin(r / d) of the centre's
  // direction and beyond the tangent points' chord (|p| cos(angle) >= L cos(alpha)).
  const Vector2d c(2, 0.5);
  const double r = 1, d = c.norm(), alpha = std::asin(r / d), L = std::sqrt(d * d - r * r);
  PlanarOutline o;
  o.discs.push_back({c, r});
  const MapLayout l{Vector2d(-5, -5), 0.04, 250, 250};
  const VisibilityMap m = ComputeOutlineVisibility(o, l, Vector2d(0, 0));
  long hidden = 0, judged = 0;
  for (int j = 0; j < l.ny; ++j)
    for (int i = 0; i < l.nx; ++i) {
      const Vector2d p = Centre(l, i, j);
      const double ang = std::acos(std::clamp(p.dot(c) / (p.norm() * d), -1.0, 1.0));
      const double along = p.norm() * std::cos(ang);  // beyond the chord of the tangent points
      const bool in_disc = (p - c).norm() <= r;
      const bool in_cone = ang <= alpha && along >= L * std::cos(alpha);
      if (std::abs((p - c).norm() - r) < 1e-6 || std::abs(ang - alpha) < 1e-6) continue;
      const bool want_hidden = in_disc || in_cone;
      EXPECT_EQ(m.Visible(i, j), !want_hidden) << p.transpose();
      hidden += want_hidden;
      ++judged;
    }
  EXPECT_GT(hidden, 2000);
  EXPECT_GT(judged, 60000);
}

TEST(OutlineVisibility, RandomSegmentsAndDiscsMatchBruteForce) {
  Rng rng(20261218);
  long judged = 0;
  for (int trial = 0; trial < 40; ++trial) {
    PlanarOutline o;
    const int ns = static_cast<int>(rng.Uniform(0, 12)), nd = static_cast<int>(rng.Uniform(0, 4));
    for (int k = 0; k < ns; ++k) {
      const Vector2d a(rng.Uniform(-1, 1), rng.Uniform(-1, 1));
      const double len = rng.Uniform(0.02, 0.8), ang = rng.Uniform(0, 2 * M_PI);
      o.segments.push_back({a, a + len * Vector2d(std::cos(ang), std::sin(ang))});
    }
    // Some segments axis-parallel, as building walls are.
    if (ns > 2) o.segments[0].b.y() = o.segments[0].a.y();
    if (ns > 3) o.segments[1].b.x() = o.segments[1].a.x();
    const Vector2d v(rng.Uniform(-0.9, 0.9), rng.Uniform(-0.9, 0.9));
    for (int k = 0; k < nd; ++k) {
      Vector2d c(rng.Uniform(-1, 1), rng.Uniform(-1, 1));
      const double r = rng.Uniform(0.02, 0.25);
      if ((c - v).norm() <= r + 0.01) continue;
      o.discs.push_back({c, r});
    }
    const double h = rng.Uniform(0.02, 0.05);
    const MapLayout l{Vector2d(-1.2, -1.1), h, static_cast<int>(2.4 / h), static_cast<int>(2.2 / h)};
    judged += ExpectMatchesBruteForce(o, l, v);
  }
  EXPECT_GT(judged, 40 * 1500);
}

TEST(OutlineVisibility, VantageOnACellRowAndOnSegmentLines) {
  // v on the line of cell centres of row 10 (all values binary-exact) and on
  // the lines of two walls: the row through v is handled on its own.
  PlanarOutline o;
  o.segments.push_back({Vector2d(0.8, 0.3125), Vector2d(1.2, 0.3125)});  // collinear with v, to the right
  o.segments.push_back({Vector2d(-0.5, -0.3), Vector2d(-0.5, 0.4)});     // crosses v's row to the left
  o.segments.push_back({Vector2d(0.375, 0.6), Vector2d(0.375, 1.5)});    // on v's column, above
  o.discs.push_back({Vector2d(0.4, -0.6), 0.15});
  const MapLayout l{Vector2d(-1.5, -1.0), 0.125, 24, 25};
  const Vector2d v(0.375, 0.3125);  // row 10: y = -1 + 10.5 * 0.125
  ExpectMatchesBruteForce(o, l, v);
  const VisibilityMap m = ComputeOutlineVisibility(o, l, v);
  // Cell i of the row is at x = -1.5 + (i + 0.5) 0.125: beyond x = 0.8
  // hidden by the collinear wall, beyond x = -0.5 by the crossing one.
  EXPECT_TRUE(m.Visible(16, 10));   // x = 0.5625
  EXPECT_FALSE(m.Visible(19, 10));  // x = 0.9375
  EXPECT_FALSE(m.Visible(22, 10));  // x = 1.3125
  EXPECT_TRUE(m.Visible(8, 10));    // x = -0.4375
  EXPECT_FALSE(m.Visible(6, 10));   // x = -0.6875
}

TEST(OutlineVisibility, ClosedOutlineHidesItsInteriorAndVantageInsideADiscHidesAll) {
  PlanarOutline o;
  const Vector2d c[4] = {{0.2, 0.2}, {0.6, 0.2}, {0.6, 0.5}, {0.2, 0.5}};
  for (int k = 0; k < 4; ++k) o.segments.push_back({c[k], c[(k + 1) % 4]});
  const MapLayout l{Vector2d(-1, -1), 0.02, 100, 100};
  const VisibilityMap m = ComputeOutlineVisibility(o, l, Vector2d(-0.5, -0.3));
  for (int j = 0; j < l.ny; ++j)
    for (int i = 0; i < l.nx; ++i) {
      const Vector2d p = Centre(l, i, j);
      if (p.x() > 0.2 + 1e-9 && p.x() < 0.6 - 1e-9 && p.y() > 0.2 + 1e-9 && p.y() < 0.5 - 1e-9) {
        EXPECT_FALSE(m.Visible(i, j)) << p.transpose();
      }
    }
  EXPECT_TRUE(m.Visible(10, 10));
  PlanarOutline d;
  d.discs.push_back({Vector2d(0, 0), 0.3});
  const VisibilityMap inside = ComputeOutlineVisibility(d, l, Vector2d(0.1, -0.1));
  EXPECT_EQ(std::count(inside.visible.begin(), inside.visible.end(), 1), 0);
  // No shapes: everything visible; rho and refined are left empty.
  const VisibilityMap open = ComputeOutlineVisibility(PlanarOutline{}, l, Vector2d(0, 0));
  EXPECT_EQ(std::count(open.visible.begin(), open.visible.end(), 1), 100 * 100);
  EXPECT_TRUE(open.rho_m.empty());
  EXPECT_TRUE(open.refined.empty());
}

TEST(OutlineVisibility, ReusedBufferGivesTheSameMap) {
  PlanarOutline o;
  o.segments.push_back({Vector2d(-0.3, 0.4), Vector2d(0.5, 0.1)});
  o.discs.push_back({Vector2d(-0.4, -0.5), 0.2});
  const MapLayout big{Vector2d(-1, -1), 0.01, 200, 200}, small{Vector2d(-1, -1), 0.05, 40, 40};
  VisibilityMap m;
  ComputeOutlineVisibility(o, big, Vector2d(0.1, 0.05), &m);
  ComputeOutlineVisibility(o, small, Vector2d(0.3, -0.2), &m);
  const VisibilityMap fresh = ComputeOutlineVisibility(o, small, Vector2d(0.3, -0.2));
  EXPECT_EQ(m.visible, fresh.visible);
  EXPECT_EQ(m.nx, 40);
}

TEST(OutlineVisibility, RejectsBadInput) {
  const MapLayout l{Vector2d(0, 0), 0.1, 10, 10};
  PlanarOutline o;
  const double nan = std::nan("");
  EXPECT_THROW(ComputeOutlineVisibility(o, l, Vector2d(nan, 0)), PlannerError);
  EXPECT_THROW(ComputeOutlineVisibility(o, MapLayout{Vector2d(0, 0), 0, 10, 10}, Vector2d(0, 0)), PlannerError);
  EXPECT_THROW(ComputeOutlineVisibility(o, MapLayout{Vector2d(0, 0), 0.1, 0, 10}, Vector2d(0, 0)), PlannerError);
  o.segments.push_back({Vector2d(0, 0), Vector2d(nan, 1)});
  EXPECT_THROW(ComputeOutlineVisibility(o, l, Vector2d(0.5, 0.5)), PlannerError);
  o.segments.clear();
  o.discs.push_back({Vector2d(0, 0), -1});
  EXPECT_THROW(ComputeOutlineVisibility(o, l, Vector2d(0.5, 0.5)), PlannerError);
  o.discs = {{Vector2d(nan, 0), 0.1}};
  EXPECT_THROW(ComputeOutlineVisibility(o, l, Vector2d(0.5, 0.5)), PlannerError);
  o.discs.clear();
  const double inf = std::numeric_limits<double>::infinity();
  for (const double cell : {inf, 1e-310, -0.1})
    EXPECT_THROW(ComputeOutlineVisibility(o, MapLayout{Vector2d(0, 0), cell, 10, 10}, Vector2d(0, 0)), PlannerError)
        << cell;
  EXPECT_THROW(ComputeOutlineVisibility(o, MapLayout{Vector2d(0, 0), 0.1, -3, 10}, Vector2d(0, 0)), PlannerError);
  // Coordinates beyond 1e9 m (where relative coordinates could overflow).
  EXPECT_THROW(ComputeOutlineVisibility(o, l, Vector2d(2e9, 0)), PlannerError);
  EXPECT_THROW(ComputeOutlineVisibility(o, MapLayout{Vector2d(-1e300, 0), 0.1, 10, 10}, Vector2d(0, 0)), PlannerError);
  o.segments.push_back({Vector2d(0, 0), Vector2d(1e308, 1)});
  EXPECT_THROW(ComputeOutlineVisibility(o, l, Vector2d(0.5, 0.5)), PlannerError);
}

TEST(OutlineVisibility, VantageOnASegmentHidesEverything) {
  // As FCL's line of sight: every ray from a point on a wall touches the wall.
  PlanarOutline o;
  o.segments.push_back({Vector2d(-0.5, 0.1), Vector2d(0.5, 0.1)});
  const MapLayout l{Vector2d(-1, -1), 0.1, 20, 20};
  const VisibilityMap m = ComputeOutlineVisibility(o, l, Vector2d(0.2, 0.1));
  EXPECT_EQ(std::count(m.visible.begin(), m.visible.end(), 1), 0);
  // 1 mm off the wall, the half-plane on v's side is seen.
  const VisibilityMap off = ComputeOutlineVisibility(o, l, Vector2d(0.2, 0.099));
  EXPECT_TRUE(off.Visible(10, 5));
  EXPECT_FALSE(off.Visible(10, 15));
}

}  // namespace
}  // namespace mrsim::planners
