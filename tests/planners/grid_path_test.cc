#include "planners/grid_path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "planners/clearance.h"
#include "planners/error.h"

namespace mrsim::planners {
namespace {

// Around one disc of radius R from (-d, 0) to (d, 0): two tangents of
// sqrt(d^2 - R^2) and the arc between the tangent points,
// R (pi - 2 acos(R / d)).
double AroundDisc(double R, double d) { return 2 * std::sqrt(d * d - R * R) + R * (std::numbers::pi - 2 * std::acos(R / d)); }

TEST(GridShortestPath, AroundOneDiscMatchesTheTangentArcTangentLength) {
  SafeRadiusObstacles disc;
  disc.Add({0, 0}, 0.3);
  const Eigen::Vector2d a(-0.8, 0), b(0.8, 0), lo(-1, -1), hi(1, 1);
  const double exact = AroundDisc(0.3, 0.8);
  const GridPath raw = GridShortestPath(disc, a, b, lo, hi, 0.005);
  ASSERT_TRUE(raw.found());
  // 16-connected moves are at most 1 / cos(atan(1/2) / 2) - 1 = 2.7 % longer
  // than the straight line between their ends; the grid keeps off the disc.
  EXPECT_GT(raw.length_m, exact * 0.998);
  EXPECT_LT(raw.length_m, exact * 1.03);
  const GridPath pulled = GridShortestPath(disc, a, b, lo, hi, 0.005, 0.0, /*shortcut=*/true);
  ASSERT_TRUE(pulled.found());
  EXPECT_NEAR(pulled.length_m, exact, 0.01 * exact);
  EXPECT_LE(pulled.length_m, raw.length_m + 1e-12);
  EXPECT_LT(pulled.points.size(), raw.points.size());
  for (const Eigen::Vector2d& p : pulled.points) EXPECT_GE(disc.Margin(p.x(), p.y()), 0.0);
  EXPECT_EQ(pulled.points.front(), a);
  EXPECT_EQ(pulled.points.back(), b);
  // A margin widens the disc: the path around it is longer.
  EXPECT_GT(GridShortestPath(disc, a, b, lo, hi, 0.005, 0.05, true).length_m, AroundDisc(0.35, 0.8) * 0.99);
}

TEST(GridShortestPath, WithoutObstaclesIsTheStraightSegment) {
  SafeRadiusObstacles none;
  const GridPath p = GridShortestPath(none, {-0.5, -0.2}, {0.7, 0.4}, {-1, -1}, {1, 1}, 0.01, 0.0, true);
  ASSERT_TRUE(p.found());
  EXPECT_NEAR(p.length_m, std::hypot(1.2, 0.6), 1e-9);
}

TEST(GridShortestPath, FindsNoPathIntoAnEnclosureOrFromInsideAnObstacle) {
  SafeRadiusObstacles ring;
  for (int k = 0; k < 12; ++k) {
    const double a = 2 * std::numbers::pi * k / 12;
    ring.Add({0.5 * std::cos(a), 0.5 * std::sin(a)}, 0.15);  // neighbours 0.26 m apart: closed
  }
  const Eigen::Vector2d lo(-1.5, -1.5), hi(1.5, 1.5);
  EXPECT_FALSE(GridShortestPath(ring, {-1.2, 0}, {0, 0}, lo, hi, 0.01).found());
  EXPECT_TRUE(GridShortestPath(ring, {-1.2, 0}, {1.2, 0.3}, lo, hi, 0.01).found());
  EXPECT_FALSE(GridShortestPath(ring, {0.5, 0}, {1.2, 0.3}, lo, hi, 0.01).found());  // start in a disc
  EXPECT_FALSE(GridShortestPath(ring, {-2, 0}, {1.2, 0.3}, lo, hi, 0.01).found());   // outside the box
  EXPECT_THROW(GridShortestPath(ring, {-1.2, 0}, {1.2, 0.3}, lo, hi, 0.0), PlannerError);
  EXPECT_THROW(GridShortestPath(ring, {NAN, 0}, {1.2, 0.3}, lo, hi, 0.01), PlannerError);
}

}  // namespace
}  // namespace mrsim::planners
