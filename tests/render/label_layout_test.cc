#include "render/internal/label_layout.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mrsim::render::internal {
namespace {

bool Disjoint(const LabelBox& a, const LabelBox& b) { return a.x1 <= b.x0 || b.x1 <= a.x0 || a.y1 <= b.y0 || b.y1 <= a.y0; }

// The box and the disc share no point (the disc's closest point to the box
// centre's clamp lies outside the box).
bool Clear(const LabelBox& a, const KeepClear& d) {
  const float cx = std::clamp(d.c.x(), a.x0, a.x1), cy = std::clamp(d.c.y(), a.y0, a.y1);
  return std::hypot(cx - d.c.x(), cy - d.c.y()) >= d.r - 1e-4f;
}

const LabelBox kView{0, 0, 1280, 720};

// Alone, a label goes to the first candidate: north-east, its lower-left
// corner gap beyond the anchor's radius along the diagonal.
TEST(LabelLayout, AloneTakesTheNorthEastCorner) {
  const LabelBox b = PlaceLabel({400, 300}, 10, 60, 20, 4, std::nullopt, {}, {}, kView);
  const float d = (10 + 4) * std::sqrt(0.5f);
  EXPECT_NEAR(b.x0, 400 + d, 1e-3);
  EXPECT_NEAR(b.y1, 300 - d, 1e-3);
  EXPECT_NEAR(b.x1 - b.x0, 60, 1e-3);
  EXPECT_NEAR(b.y1 - b.y0, 20, 1e-3);
}

// Ten robots in a tight cluster (discs 22 px apart, radius 10): every label
// covers no robot and no other label.
TEST(LabelLayout, ClusterOfTenLabelsCoverNeitherRobotsNorEachOther) {
  std::vector<KeepClear> discs;
  for (int i = 0; i < 10; ++i) discs.push_back({Eigen::Vector2f(500 + 22.0f * (i % 4), 300 + 22.0f * (i / 4)), 10});
  std::vector<LabelBox> placed;
  for (const KeepClear& d : discs) placed.push_back(PlaceLabel(d.c, d.r, 48, 18, 4, std::nullopt, discs, placed, kView));
  for (size_t i = 0; i < placed.size(); ++i) {
    for (const KeepClear& d : discs) EXPECT_TRUE(Clear(placed[i], d)) << "label " << i;
    for (size_t j = 0; j < i; ++j) EXPECT_TRUE(Disjoint(placed[i], placed[j])) << i << " " << j;
  }
}

// A label asked for at a free place stays there; at the view's edge it moves inside.
TEST(LabelLayout, AskedPlaceIsKeptWhenFreeAndLabelsStayInTheView) {
  const LabelBox a = PlaceLabel({100, 100}, 5, 40, 16, 3, Eigen::Vector2f(150, 150), {}, {}, kView);
  EXPECT_FLOAT_EQ(a.x0, 150);
  EXPECT_FLOAT_EQ(a.y0, 150);
  const LabelBox e = PlaceLabel({1278, 2}, 5, 40, 16, 3, std::nullopt, {}, {}, kView);
  EXPECT_GE(e.x0, 0);
  EXPECT_LE(e.x1, 1280);
  EXPECT_GE(e.y0, 0);
  EXPECT_LE(e.y1, 720);
}

TEST(LabelLayout, OverlapMeasures) {
  EXPECT_FLOAT_EQ(Overlap(LabelBox{0, 0, 10, 10}, LabelBox{5, 5, 20, 20}), 25);
  EXPECT_FLOAT_EQ(Overlap(LabelBox{0, 0, 10, 10}, LabelBox{10, 0, 20, 10}), 0);
  EXPECT_EQ(Overlap(LabelBox{0, 0, 10, 10}, KeepClear{Eigen::Vector2f(15, 15), 5}), 0);  // corner 7.07 away
  EXPECT_GE(Overlap(LabelBox{0, 0, 10, 10}, KeepClear{Eigen::Vector2f(12, 5), 3}), 1);
}

}  // namespace
}  // namespace mrsim::render::internal
