#include "planners/threat_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "planners/error.h"

namespace mrsim::planners {
namespace {

// A 2 x 4 map over [0, 4] x [0, 2]: unit cells, centres x = 0.5 .. 3.5 (columns)
// and y = 0.5, 1.5 (rows). Row 0 is observed, row 1 is not.
constexpr int kRows = 2, kCols = 4;

CellMask RowZeroObserved() {
  CellMask m = CellMask::Constant(kRows, kCols, false);
  m.row(0).setConstant(true);
  return m;
}

// (2.10) at a cell centre, written out for the two threats used below:
// T_a at (1, 0.5) with sigma 1, T_b at (2, 0.5) with sigma 0.5, both on row 0.
double TwoThreatSum(double xc, double yc) {
  const double a = std::exp(-((xc - 1) * (xc - 1) + (yc - 0.5) * (yc - 0.5)) / (2 * 1.0 * 1.0));
  const double b = std::exp(-((xc - 2) * (xc - 2) + (yc - 0.5) * (yc - 0.5)) / (2 * 0.5 * 0.5));
  return a + b;
}

const std::vector<ThreatEstimate> kTwoThreats = {{{1.0, 0.5}, 1.0}, {{2.0, 0.5}, 0.5}};

TEST(ThreatMap, ObservedCellsTakeTheSumOfOverlappingThreatsThenTheGridIsNormalised) {
  ThreatMap map({0, 0}, {4, 2}, kRows, kCols);  // prior level 0.1
  map.Update(RowZeroObserved(), kTwoThreats);
  // Hand values at the observed centres (sigma_a = 1, sigma_b = 0.5):
  //   x = 0.5: e^-0.125 + e^-4.5, 1.5: e^-0.125 + e^-0.5, 2.5: e^-1.125 + e^-0.5,
  //   3.5: e^-3.125 + e^-4.5. The threats overlap at 1.5 and 2.5.
  const double level[kCols] = {std::exp(-0.125) + std::exp(-4.5), std::exp(-0.125) + std::exp(-0.5),
                               std::exp(-1.125) + std::exp(-0.5), std::exp(-3.125) + std::exp(-4.5)};
  for (int c = 0; c < kCols; ++c) EXPECT_NEAR(level[c], TwoThreatSum(0.5 + c, 0.5), 1e-15);
  const double total = level[0] + level[1] + level[2] + level[3] + 4 * 0.1;  // unobserved keep 0.1 (2.11)
  for (int c = 0; c < kCols; ++c) {
    EXPECT_NEAR(map.p()(0, c), level[c] / total, 1e-14) << c;
    EXPECT_NEAR(map.p()(1, c), 0.1 / total, 1e-14) << c;
  }
  EXPECT_NEAR(map.p().sum(), 1.0, 1e-14);
  EXPECT_EQ(map.update_count(), 1);
}

TEST(ThreatMap, UnobservedCellsKeepTheirLevelAcrossUpdates) {
  ThreatMap map({0, 0}, {4, 2}, kRows, kCols);
  map.Update(RowZeroObserved(), kTwoThreats);
  // Second update: row 1 observed, nothing detected: its cells drop to 0, row 0 keeps its sums.
  CellMask row1 = CellMask::Constant(kRows, kCols, false);
  row1.row(1).setConstant(true);
  map.Update(row1, {});
  double total = 0;
  for (int c = 0; c < kCols; ++c) total += TwoThreatSum(0.5 + c, 0.5);
  for (int c = 0; c < kCols; ++c) {
    EXPECT_NEAR(map.p()(0, c), TwoThreatSum(0.5 + c, 0.5) / total, 1e-14);
    EXPECT_EQ(map.p()(1, c), 0.0);
  }
}

TEST(ThreatMap, LiteralModeAppliesEq210ToTheNormalisedMap) {
  ThreatMapOptions lit;
  lit.literal = true;
  ThreatMap map({0, 0}, {4, 2}, kRows, kCols, lit);
  map.Update(RowZeroObserved(), kTwoThreats);
  // Unobserved cells keep the uniform 1/8 of the start, observed take the sums.
  double total = 4 * (1.0 / 8);
  for (int c = 0; c < kCols; ++c) total += TwoThreatSum(0.5 + c, 0.5);
  for (int c = 0; c < kCols; ++c) {
    EXPECT_NEAR(map.p()(0, c), TwoThreatSum(0.5 + c, 0.5) / total, 1e-14);
    EXPECT_NEAR(map.p()(1, c), (1.0 / 8) / total, 1e-14);
  }
}

TEST(ThreatMap, AllObservedAndNothingDetectedReturnsToUniform) {
  ThreatMap map({0, 0}, {4, 2}, kRows, kCols);
  map.Update(RowZeroObserved(), kTwoThreats);
  map.Update(CellMask::Constant(kRows, kCols, true), {});
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kCols; ++c) EXPECT_EQ(map.p()(r, c), 1.0 / 8);
}

TEST(ThreatMap, CellGeometry) {
  const ThreatMap map({0, 0}, {4, 2}, kRows, kCols);
  EXPECT_EQ(map.CellCenter(1, 2), Eigen::Vector2d(2.5, 1.5));
  EXPECT_EQ(map.CellOf({2.7, 0.2}), Eigen::Vector2i(0, 2));
  EXPECT_EQ(map.CellOf({-5, 9}), Eigen::Vector2i(1, 0));  // clamped
  EXPECT_EQ(map.cell_size_m(), Eigen::Vector2d(1, 1));
}

TEST(ThreatMap, RejectsBadInput) {
  EXPECT_THROW(ThreatMap({0, 0}, {0, 1}, 2, 2), PlannerError);
  ThreatMapOptions bad;
  bad.prior_level = 0;
  EXPECT_THROW(ThreatMap({0, 0}, {1, 1}, 2, 2, bad), PlannerError);
  ThreatMap map({0, 0}, {4, 2}, kRows, kCols);
  EXPECT_THROW(map.Update(CellMask::Constant(3, 3, true), {}), PlannerError);
  const std::vector<ThreatEstimate> zero_sigma = {{{1, 1}, 0.0}};
  EXPECT_THROW(map.Update(RowZeroObserved(), zero_sigma), PlannerError);
}

}  // namespace
}  // namespace mrsim::planners
