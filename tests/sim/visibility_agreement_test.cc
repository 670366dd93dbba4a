// The visibility sweep (planners/visibility.h) against exact FCL ray casting
// (sim/visibility_reference.h) on the project's worlds (docs/decisions.md):
// at the default grid >= 99 % of the cells agree and the disagreeing cells
// lie on shadow boundaries of the exact map; the figures at half the cell
// size are recorded as test properties and printed.
//
// With the edge refinement (VisibilityOptions::refine_edges) both worlds
// meet the agreement criterion of docs/visibility.md at both cell sizes: every map >= 99 %, every
// disagreeing cell next to a visible/hidden transition of the exact map.
// Plain Algorithm 1 does not on urban13 (docs/visibility.md).
#include "sim/visibility_reference.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "planners/outline_visibility.h"
#include "planners/visibility.h"
#include "sim/world_file.h"

namespace mrsim::sim {
namespace {

constexpr double kDefaultCell = 0.01;  // [m], as `mrsim exp visibility`
constexpr double kSliceZ = 0.025;      // [m], mid-height of an e-puck

std::vector<Eigen::Vector2d> Vantages(const WorldDef& def, const std::string& threats_json) {
  std::vector<Eigen::Vector2d> v;
  for (const auto& t : def.threats) v.push_back(t.position_m.head<2>());
  if (!threats_json.empty()) {
    std::ifstream in(threats_json);
    const auto j = nlohmann::json::parse(in);
    for (const auto& t : j.at("threats")) v.emplace_back(t.at("position")[0].get<double>(), t.at("position")[1].get<double>());
  }
  return v;
}

struct Bounds {
  double min_fraction_per_vantage;  // every single map
  double max_off_boundary_fraction;  // all maps together
  int max_distance_cells;            // from a disagreeing cell to the exact boundary
};

VisibilityAgreement Agreement(const WorldDef& def, const std::vector<Eigen::Vector2d>& vantages, double cell_m,
                              const Bounds& bounds) {
  const Geometry g(def);
  const planners::SdfGrid sdf = g.SampleSdf2d(def.arena_min_m, def.arena_max_m, cell_m, kSliceZ, 0.06);
  VisibilityAgreement total;
  planners::VisibilityMap m;
  for (const auto& v : vantages) {
    planners::ComputeVisibility(sdf, v, &m);
    const auto exact = ExactVisibility(g, sdf, v, kSliceZ);
    const VisibilityAgreement a = CompareVisibility(exact, m.visible, m.nx, m.ny);
    long hidden = 0;
    for (auto e : exact) hidden += e == 0;
    EXPECT_GT(hidden, a.cells / 100) << "no real shadow from " << v.transpose();
    EXPECT_GE(a.fraction(), bounds.min_fraction_per_vantage) << "vantage " << v.transpose() << " cell " << cell_m;
    EXPECT_LE(a.max_boundary_distance, bounds.max_distance_cells) << "vantage " << v.transpose() << " cell " << cell_m;
    total += a;
  }
  EXPECT_LE(static_cast<double>(total.off_boundary), bounds.max_off_boundary_fraction * static_cast<double>(total.cells))
      << "cell " << cell_m;
  return total;
}

void Check(const std::string& world, const std::string& threats_json, const std::string& tag, const Bounds& bounds) {
  const WorldDef def = LoadWorldFile(std::string(MRSIM_SOURCE_DIR) + "/worlds/" + world);
  const auto vantages = Vantages(def, threats_json.empty() ? "" : std::string(MRSIM_SOURCE_DIR) + "/" + threats_json);
  ASSERT_GE(vantages.size(), 3u);
  const VisibilityAgreement a = Agreement(def, vantages, kDefaultCell, bounds);
  EXPECT_GE(a.fraction(), 0.99);
  const VisibilityAgreement half = Agreement(def, vantages, kDefaultCell / 2, bounds);
  // First order: halving h makes the disagreeing fraction smaller.
  EXPECT_GT(half.fraction(), a.fraction());
  ::testing::Test::RecordProperty(tag + "_agreement_default", std::to_string(a.fraction()));
  ::testing::Test::RecordProperty(tag + "_agreement_half", std::to_string(half.fraction()));
  for (const auto& [h, r] : {std::pair{kDefaultCell, a}, std::pair{kDefaultCell / 2, half}})
    std::printf("%s: %zu vantages, h = %.4g m: %ld / %ld cells agree (%.3f %%), %ld disagree (%ld called visible "
                "by the sweep), %ld of them more than one cell from a shadow boundary (at most %d cells)\n",
                tag.c_str(), vantages.size(), h, r.agree, r.cells, 100 * r.fraction(), r.disagree, r.false_visible,
                r.off_boundary, r.max_boundary_distance);
}

// The agreement criterion (docs/visibility.md): >= 99 % per map, no disagreeing cell more than one
// cell from a shadow boundary.
constexpr Bounds kCriterion{0.99, 0.0, 1};

TEST(VisibilityAgreement, Urban13SweepMatchesFclRayCasting) {
  Check("urban13.world", "experiments/problems/urban13_threats.json", "urban13", kCriterion);
}

TEST(VisibilityAgreement, UrbanMeshSweepMatchesFclRayCasting) { Check("urban_mesh.world", "", "urban_mesh", kCriterion); }

// The outline method (planners/outline_visibility.h, the obstacles cut by the
// plane by Geometry::Outline) against FCL ray casting. `los_radius_m` is the
// reference's capsule radius: FCL calls a ray blocked within it of an
// obstacle, the outline's shadows have none. `criterion`: assert the
// agreement criterion (docs/visibility.md) map by map.
VisibilityAgreement OutlineAgreement(const std::string& world, const std::string& threats_json, double cell_m,
                                     double los_radius_m, bool criterion,
                                     std::vector<Eigen::Vector2d> vantages = {}) {
  const WorldDef def = LoadWorldFile(std::string(MRSIM_SOURCE_DIR) + "/worlds/" + world);
  if (vantages.empty()) {
    vantages = Vantages(def, threats_json.empty() ? "" : std::string(MRSIM_SOURCE_DIR) + "/" + threats_json);
    EXPECT_GE(vantages.size(), 3u);
  }
  Geometry::Options go;
  go.los_radius_m = los_radius_m;
  const Geometry g(def, go);
  const planners::SdfGrid layout = g.SampleSdf2d(def.arena_min_m, def.arena_max_m, cell_m, kSliceZ, 0.06);
  const planners::PlanarOutline outline = g.Outline(kSliceZ);
  VisibilityAgreement total;
  planners::VisibilityMap m;
  for (const auto& v : vantages) {
    planners::ComputeOutlineVisibility(outline, planners::LayoutOf(layout), v, &m);
    const auto exact = ExactVisibility(g, layout, v, kSliceZ);
    const VisibilityAgreement a = CompareVisibility(exact, m.visible, m.nx, m.ny);
    long hidden = 0;
    for (auto e : exact) hidden += e == 0;
    EXPECT_GT(hidden, a.cells / 100) << "no real shadow from " << v.transpose();
    if (criterion) {
      EXPECT_GE(a.fraction(), 0.99) << world << " vantage " << v.transpose() << " cell " << cell_m;
      EXPECT_LE(a.max_boundary_distance, 1) << world << " vantage " << v.transpose() << " cell " << cell_m;
    }
    total += a;
  }
  std::printf("outline %s: h = %.4g m, FCL capsule %.0e m: %ld / %ld cells agree (%.4f %%), %ld disagree (%ld called "
              "visible), at most %d cell from a shadow boundary\n",
              world.c_str(), cell_m, los_radius_m, total.agree, total.cells, 100 * total.fraction(), total.disagree,
              total.false_visible, total.max_boundary_distance);
  return total;
}

constexpr double kFclCapsule = 1e-4;  // Geometry::Options::los_radius_m's default
constexpr double kThinCapsule = 1e-8;

TEST(VisibilityAgreement, OutlineMapsMeetTheCriterionOnUrban13AndUrbanMesh) {
  for (const auto& [world, threats] : {std::pair<std::string, std::string>{"urban13.world",
                                                                           "experiments/problems/urban13_threats.json"},
                                       {"urban_mesh.world", ""}})
    for (const double h : {kDefaultCell, kDefaultCell / 2}) {
      const VisibilityAgreement a = OutlineAgreement(world, threats, h, kFclCapsule, true);
      EXPECT_EQ(a.off_boundary, 0) << world << " cell " << h;
      // Every disagreement is a ray FCL's capsule blocks and the exact shadows do not.
      EXPECT_EQ(a.false_visible, a.disagree) << world << " cell " << h;
    }
}

TEST(VisibilityAgreement, OutlineMapsAreFclRayCastingWithoutItsCapsule) {
  // With a 1e-8 m capsule FCL answers the outline's question; the maps then
  // agree on every cell but exact ties (none on these worlds). engagement.world
  // has cylinders (discs), meshes and boxes. With the default 1e-4 m capsule
  // it misses the criterion: FCL then also blocks rays passing within 1e-4 m
  // of an obstacle, and some cells it hides that way lie 2 cells (h = 0.01 m)
  // from any cell it sees.
  for (const auto& [world, threats] : {std::pair<std::string, std::string>{"urban13.world",
                                                                           "experiments/problems/urban13_threats.json"},
                                       {"urban_mesh.world", ""},
                                       {"engagement.world", ""}}) {
    const VisibilityAgreement thin = OutlineAgreement(world, threats, kDefaultCell, kThinCapsule, true);
    EXPECT_EQ(thin.disagree, 0) << world;
  }
}

TEST(VisibilityAgreement, OutlineMapsFromVantagePointsOnDecimalRowsOfCells) {
  // Vantage points on a row of cell centres written in decimals, so that the
  // row's y relative to them is 0 only up to rounding (y = -1.5 + 40.5 * 0.01
  // = -1.095 on urban_mesh; -1 + 29.5 * 0.02 = -0.41 on urban13): the row
  // through the vantage point must still be cut by the walls crossing it.
  for (const auto& [world, cell, v] :
       {std::tuple{"urban_mesh.world", 0.01, Eigen::Vector2d(0.24, -1.095)},
        std::tuple{"urban_mesh.world", 0.01, Eigen::Vector2d(-0.415, 0.305)},
        std::tuple{"urban13.world", 0.02, Eigen::Vector2d(0.6, -0.41)},
        std::tuple{"urban13.world", 0.01, Eigen::Vector2d(-0.035, 0.305)}}) {
    const VisibilityAgreement thin = OutlineAgreement(world, "", cell, kThinCapsule, true, {v});
    EXPECT_EQ(thin.off_boundary, 0) << world << " from " << v.transpose();
    EXPECT_LE(thin.disagree, 2) << world << " from " << v.transpose();
  }
}

TEST(VisibilityAgreement, CompareCountsBoundaryAndOffBoundaryCells) {
  // Exact: left half visible. Approx: one error on the edge, one far away.
  const int nx = 8, ny = 4;
  std::vector<std::uint8_t> exact(nx * ny), approx;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) exact[j * nx + i] = i < 4;
  approx = exact;
  approx[1 * nx + 4] = 1;  // next to the transition
  approx[2 * nx + 7] = 1;  // three cells from it
  const VisibilityAgreement a = CompareVisibility(exact, approx, nx, ny);
  EXPECT_EQ(a.cells, 32);
  EXPECT_EQ(a.agree, 30);
  EXPECT_EQ(a.disagree, 2);
  EXPECT_EQ(a.off_boundary, 1);
  EXPECT_EQ(a.false_visible, 2);
  EXPECT_THROW(CompareVisibility(exact, approx, nx, ny + 1), SimError);
}

TEST(VisibilityAgreement, ExactMapSeesThroughStreetsOnly) {
  // One box between the vantage point and a cell: hidden; a cell beside it: visible.
  WorldDef def;
  ObstacleDef box;
  box.name = "box";
  box.box_size_m = Eigen::Vector3d(0.2, 0.2, 0.3);
  box.X_WS.translation() = Eigen::Vector3d(0, 0, 0.15);
  def.obstacles.push_back(box);
  const Geometry g(def);
  const planners::SdfGrid layout(Eigen::Vector2d(-1, -1), 0.5, 4, 4, std::vector<double>(16, 1.0), 0.06);
  const auto v = ExactVisibility(g, layout, Eigen::Vector2d(-0.75, -0.75), kSliceZ);
  EXPECT_EQ(v[0], 1);           // the vantage cell
  EXPECT_EQ(v[3 * 4 + 3], 0);   // (0.75, 0.75): behind the box on the diagonal
  EXPECT_EQ(v[0 * 4 + 3], 1);   // (0.75, -0.75): along the bottom street
}

}  // namespace
}  // namespace mrsim::sim
