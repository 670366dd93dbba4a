#include "planners/clearance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "planners/error.h"
#include "planners/rng.h"

namespace mrsim::planners {
namespace {

TEST(SafeRadiusObstacles, PenaltyMatchesHandComputation) {
  SafeRadiusObstacles o;
  o.Add({0, 0}, 0.16);
  o.Add({1, 0}, 0.2);
  // (0.08, 0): 1/0.08 - 1/0.16 = 6.25 from the first, outside the second.
  // (0.9, 0): 1/0.1 - 1/0.2 = 5 from the second.  (0.5, 0): nothing.
  const double x[] = {0.08, 0.9, 0.5}, y[] = {0, 0, 0};
  EXPECT_NEAR(o.InversePenalty(x, y, 1), 6.25, 1e-12);
  EXPECT_NEAR(o.InversePenalty(x + 1, y + 1, 1), 5.0, 1e-12);
  EXPECT_EQ(o.InversePenalty(x + 2, y + 2, 1), 0.0);
  EXPECT_NEAR(o.InversePenalty(x, y, 3), 11.25, 1e-12);
  EXPECT_NEAR(o.Margin(0.08, 0), 0.08 - 0.16, 1e-12);
  EXPECT_NEAR(o.Margin(0.5, 0), std::min(0.5 - 0.16, 0.5 - 0.2), 1e-12);
}

TEST(SafeRadiusObstacles, BroadphaseAgreesWithBruteForce) {
  Rng rng(42);
  SafeRadiusObstacles o;
  std::vector<Eigen::Vector3d> obs;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d c(rng.Uniform(-3, 3), rng.Uniform(-2, 2), rng.Uniform(0.05, 0.4));
    obs.push_back(c);
    o.Add(c.head<2>(), c.z());
  }
  for (int t = 0; t < 20000; ++t) {
    const double x = rng.Uniform(-4, 4), y = rng.Uniform(-3, 3);
    double brute = 0;
    for (const auto& c : obs) {
      const double d = std::hypot(x - c.x(), y - c.y());
      if (d < c.z()) brute += 1 / d - 1 / c.z();
    }
    ASSERT_NEAR(o.InversePenalty(&x, &y, 1), brute, 1e-9 * (1 + brute)) << x << " " << y;
  }
}

// InversePenaltyEach adds each point's own InversePenalty, in both models
// and the interface's default, for points on and off the grids (and NaN for
// the circles, which no safe circle holds).
class PerPointOnly final : public ClearanceField {
 public:
  double InversePenalty(const double* x, const double* y, int n) const override {
    double p = 0;
    for (int k = 0; k < n; ++k) p += std::max(0.0, 1.0 / std::max(std::hypot(x[k], y[k]), 1e-3) - 2.0);
    return p;
  }
  double Margin(double x, double y) const override { return std::hypot(x, y) - 0.5; }
};

TEST(ClearanceField, PenaltyEachIsThePerPointPenalty) {
  Rng rng(5);
  SafeRadiusObstacles circles;
  for (int i = 0; i < 30; ++i) circles.Add({rng.Uniform(-1, 1), rng.Uniform(-1, 1)}, rng.Uniform(0.05, 0.3));
  const SdfGrid sdf = SdfGrid::Sample([](double x, double y) { return std::hypot(x, y) - 0.4; }, {-1, -1}, {1, 1},
                                      0.02, 0.15);
  const PerPointOnly plain;
  std::vector<double> x, y;
  for (int k = 0; k < 3001; ++k) {
    x.push_back(rng.Uniform(-1.5, 1.5));
    y.push_back(rng.Uniform(-1.5, 1.5));
  }
  std::vector<double> xc = x, yc = y;
  xc[17] = std::numeric_limits<double>::quiet_NaN();
  const int n = static_cast<int>(x.size());
  for (const ClearanceField* f : {static_cast<const ClearanceField*>(&circles), static_cast<const ClearanceField*>(&sdf),
                                  static_cast<const ClearanceField*>(&plain)}) {
    const bool nan_ok = f == &circles;
    const std::vector<double>& px = nan_ok ? xc : x;
    const std::vector<double>& py = nan_ok ? yc : y;
    std::vector<double> pen(x.size(), 0.0);
    f->InversePenaltyEach(px.data(), py.data(), n, pen.data());
    int positive = 0;
    for (int k = 0; k < n; ++k) {
      const double want = f->InversePenalty(&px[k], &py[k], 1);
      ASSERT_EQ(pen[static_cast<size_t>(k)], want) << k;
      positive += want > 0.0;
    }
    EXPECT_GT(positive, 100);
    f->InversePenaltyEach(px.data(), py.data(), n, pen.data());  // adds to what is there
    for (int k = 0; k < n; ++k) ASSERT_NEAR(pen[static_cast<size_t>(k)], 2.0 * f->InversePenalty(&px[k], &py[k], 1), 1e-12 * (1 + pen[static_cast<size_t>(k)])) << k;
  }
}

TEST(SafeRadiusObstacles, RejectsBadObstacles) {
  SafeRadiusObstacles o;
  EXPECT_THROW(o.Add({std::nan(""), 0}, 0.1), PlannerError);
  EXPECT_THROW(o.Add({0, 0}, 0.0), PlannerError);
  EXPECT_THROW(o.Add({0, 0}, -1.0), PlannerError);
  EXPECT_THROW(o.Add({0, 0}, INFINITY), PlannerError);
  EXPECT_EQ(o.size(), 0);
}

TEST(SdfGrid, BilinearIsExactOnAffineFields) {
  const auto f = [](double x, double y) { return 0.3 * x - 0.7 * y + 0.2; };
  const SdfGrid g = SdfGrid::Sample(f, {-1, -1}, {1, 1}, 0.05, 0.1);
  EXPECT_EQ(g.nx(), 40);
  EXPECT_EQ(g.ny(), 40);
  Rng rng(1);
  for (int t = 0; t < 1000; ++t) {
    // Inside the hull of the sample centres, bilinear interpolation of an affine field is exact.
    const double x = rng.Uniform(-0.975, 0.975), y = rng.Uniform(-0.975, 0.975);
    ASSERT_NEAR(g.Distance(x, y), f(x, y), 1e-12);
  }
}

TEST(SdfGrid, DiscDistanceAndPenalty) {
  const double R = 0.3;
  const auto disc = [R](double x, double y) { return std::hypot(x, y) - R; };
  const SdfGrid g = SdfGrid::Sample(disc, {-1, -1}, {1, 1}, 0.01, 0.1);
  Rng rng(2);
  for (int t = 0; t < 1000; ++t) {
    const double x = rng.Uniform(-0.9, 0.9), y = rng.Uniform(-0.9, 0.9);
    if (std::hypot(x, y) < 0.05) continue;  // the cone tip is not smooth
    ASSERT_NEAR(g.Distance(x, y), disc(x, y), 2e-4);
  }
  // Point 0.05 m outside the surface, safe distance 0.1: 1/0.05 - 1/0.1 = 10.
  const double x = R + 0.05, y = 0.0;
  EXPECT_NEAR(g.InversePenalty(&x, &y, 1), 10.0, 0.05);
  EXPECT_NEAR(g.Margin(x, y), -0.05, 1e-4);
  // Deeper inside costs more.
  const double xi = 0.2, xj = 0.1;
  EXPECT_GT(g.InversePenalty(&xj, &y, 1), g.InversePenalty(&xi, &y, 1));
}

// The penalty's shortcuts (cells whose corners are all beyond the safe
// distance, found with and without a division) leave the sum as the
// per-point formula on Distance() gives it, bit for bit.
TEST(SdfGrid, PenaltyEqualsThePerPointSumOfDistances) {
  const auto field = [](double x, double y) {
    return std::min(std::hypot(x - 0.2, y + 0.1) - 0.25, std::max(std::abs(x + 0.5) - 0.1, std::abs(y - 0.4) - 0.3));
  };
  const SdfGrid g = SdfGrid::Sample(field, {-1, -1}, {1, 1}, 0.01, 0.06);
  Rng rng(7);
  std::vector<double> x, y;
  for (int t = 0; t < 20000; ++t) {
    // Random points, a quarter of them on cell centres and edges, some off the grid.
    double px = rng.Uniform(-1.2, 1.2), py = rng.Uniform(-1.2, 1.2);
    if (t % 4 == 0) px = std::round(px / 0.005) * 0.005, py = std::round(py / 0.005) * 0.005;
    x.push_back(px);
    y.push_back(py);
  }
  const double ir = 1.0 / 0.06, f = 1e-3;
  double expected = 0.0;
  int near = 0;
  for (size_t k = 0; k < x.size(); ++k) {
    const double d = g.Distance(x[k], y[k]);
    if (d >= 0.06) continue;
    ++near;
    expected += d > f ? 1.0 / d - ir : 1.0 / f - ir + (f - d) / (f * f);
  }
  EXPECT_GT(near, 1000);
  EXPECT_EQ(g.InversePenalty(x.data(), y.data(), static_cast<int>(x.size())), expected);
}

TEST(SdfGrid, RejectsBadInput) {
  EXPECT_THROW(SdfGrid({0, 0}, 0.0, 2, 2, std::vector<double>(4, 1.0), 0.1), PlannerError);
  EXPECT_THROW(SdfGrid({0, 0}, 0.1, 2, 2, std::vector<double>(3, 1.0), 0.1), PlannerError);
  EXPECT_THROW(SdfGrid({0, 0}, 0.1, 2, 2, {1, 1, std::nan(""), 1}, 0.1), PlannerError);
  EXPECT_THROW(SdfGrid({0, 0}, 0.1, 2, 2, std::vector<double>(4, 1.0), -0.1), PlannerError);
}

TEST(CoveringLayout, CoversTheBoundsAsSampleDoes) {
  // 2 m / 0.3 m = 6.67 -> 7 cells; 1 m / 0.25 m = 4 exactly (no extra cell from rounding).
  const MapLayout l = CoveringLayout({-1, 0}, {1, 1}, 0.3);
  EXPECT_EQ(l.nx, 7);
  EXPECT_EQ(l.origin_m, Eigen::Vector2d(-1, 0));
  EXPECT_EQ(CoveringLayout({0, 0}, {1, 1}, 0.25).nx, 4);
  EXPECT_EQ(CoveringLayout({0, 0}, {0, 0}, 0.25).nx, 1);  // at least one cell
  const SdfGrid g = SdfGrid::Sample([](double, double) { return 1.0; }, {-1, 0}, {1, 1}, 0.3, 0.1);
  const MapLayout s = LayoutOf(g);
  EXPECT_EQ(s.nx, l.nx);
  EXPECT_EQ(s.ny, l.ny);
  EXPECT_EQ(s.origin_m, l.origin_m);
  EXPECT_EQ(s.cell_m, l.cell_m);
  EXPECT_THROW(CoveringLayout({0, 0}, {1, 1}, 0), PlannerError);
  EXPECT_THROW(CoveringLayout({0, 0}, {1, std::nan("")}, 0.1), PlannerError);
  EXPECT_THROW(CoveringLayout({0, 0}, {1e3, 1}, 1e-3), PlannerError);  // 1e6 cells along x
}

}  // namespace
}  // namespace mrsim::planners
