#include "render/scene.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>

namespace mrsim::render {
namespace {

// CIELAB (D65) of an sRGB colour, from the published formulas.
std::array<double, 3> Lab(const Rgba& c) {
  auto lin = [](double u) { return u <= 0.04045 ? u / 12.92 : std::pow((u + 0.055) / 1.055, 2.4); };
  const double r = lin(c.r), g = lin(c.g), b = lin(c.b);
  const double X = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
  const double Y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
  const double Z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
  auto f = [](double t) { return t > 216.0 / 24389 ? std::cbrt(t) : t * 841.0 / 108 + 4.0 / 29; };
  return {116 * f(Y) - 16, 500 * (f(X) - f(Y)), 200 * (f(Y) - f(Z))};
}

double DeltaE(const Rgba& a, const Rgba& b) {
  const auto p = Lab(a), q = Lab(b);
  return std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
}

// Ten robots get ten colours at least 25 CIELAB units apart (two colours
// 2.3 apart are just distinguishable side by side), and every one stands
// out from the arena floor (0.86, 0.87, 0.84).
TEST(Scene, TenRobotColoursAreDistinct) {
  double worst = 1e9;
  for (int i = 0; i < 10; ++i)
    for (int j = i + 1; j < 10; ++j) worst = std::min(worst, DeltaE(RobotColor(i), RobotColor(j)));
  EXPECT_GT(worst, 25.0);
  for (int i = 0; i < 10; ++i) EXPECT_GT(DeltaE(RobotColor(i), Rgba{0.86f, 0.87f, 0.84f, 1}), 25.0) << i;
  // The palette repeats after kRobotPaletteSize, never before.
  EXPECT_GT(DeltaE(RobotColor(0), RobotColor(kRobotPaletteSize - 1)), 25.0);
  EXPECT_EQ(DeltaE(RobotColor(0), RobotColor(kRobotPaletteSize)), 0.0);
  EXPECT_EQ(DeltaE(RobotColor(-1), RobotColor(kRobotPaletteSize - 1)), 0.0);
}

TEST(Scene, TypesHaveTheirOwnOutlines) {
  const std::set<MarkerShape> shapes = {RobotTypeShape(1), RobotTypeShape(2), RobotTypeShape(3), RobotTypeShape(4)};
  EXPECT_EQ(shapes.size(), 4u);
  EXPECT_EQ(RobotTypeShape(1), MarkerShape::kDisc);
}

}  // namespace
}  // namespace mrsim::render
