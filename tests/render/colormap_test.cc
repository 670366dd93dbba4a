#include "render/colormap.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mrsim::render {
namespace {

TEST(ColorMap, EndpointsClampAndNan) {
  const Rgba black = MapColor(ColorMapKind::kGray, 0), white = MapColor(ColorMapKind::kGray, 1);
  EXPECT_FLOAT_EQ(black.r, 0);
  EXPECT_FLOAT_EQ(white.g, 1);
  EXPECT_FLOAT_EQ(MapColor(ColorMapKind::kGray, -5).r, 0);
  EXPECT_FLOAT_EQ(MapColor(ColorMapKind::kGray, 7).b, 1);
  EXPECT_FLOAT_EQ(MapColor(ColorMapKind::kGray, 0.25).r, 0.25f);
  EXPECT_FLOAT_EQ(MapColor(ColorMapKind::kHeat, std::nan("")).a, 0);
}

TEST(ColorMap, HeatGetsBrighterMonotonically) {
  float last = -1;
  for (int i = 0; i <= 100; ++i) {
    const Rgba c = MapColor(ColorMapKind::kHeat, i / 100.0);
    const float lum = 0.3f * c.r + 0.59f * c.g + 0.11f * c.b;
    EXPECT_GE(lum, last) << i;
    last = lum;
  }
}

}  // namespace
}  // namespace mrsim::render
