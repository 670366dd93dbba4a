#include "sim/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "planners/rng.h"
#include "sim/world_file.h"

namespace mrsim::sim {
namespace {

using planners::Rng;

Eigen::Isometry3d RandomPose(Rng& rng, double spread) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(rng.Uniform(-spread, spread), rng.Uniform(-spread, spread), rng.Uniform(-spread, spread));
  Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
  X.linear() = q.normalized().toRotationMatrix();
  return X;
}

// Analytic signed distances in the shape frame.
double BoxSdf(const Eigen::Vector3d& p, const Eigen::Vector3d& half) {
  const Eigen::Vector3d q = p.cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}
double CylinderSdf(const Eigen::Vector3d& p, double r, double len) {
  const double dr = p.head<2>().norm() - r, dz = std::abs(p.z()) - 0.5 * len;
  return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0)) + std::min(std::max(dr, dz), 0.0);
}

struct Case {
  ObstacleDef def;
  double Sdf(const Eigen::Vector3d& p_W) const {
    const Eigen::Vector3d p = def.X_WS.inverse() * p_W;
    switch (def.shape) {
      case ShapeKind::kBox: return BoxSdf(p, 0.5 * def.box_size_m);
      case ShapeKind::kCylinder: return CylinderSdf(p, def.radius_m, def.length_m);
      default: return p.norm() - def.radius_m;
    }
  }
};

Case RandomShape(Rng& rng, ShapeKind kind) {
  Case c;
  c.def.name = ShapeKindName(kind);
  c.def.shape = kind;
  c.def.X_WS = RandomPose(rng, 0.5);
  c.def.box_size_m = Eigen::Vector3d(rng.Uniform(0.1, 1), rng.Uniform(0.1, 1), rng.Uniform(0.1, 1));
  c.def.radius_m = rng.Uniform(0.05, 0.5);
  c.def.length_m = rng.Uniform(0.1, 1);
  return c;
}

class GeometryVsAnalytic : public ::testing::TestWithParam<ShapeKind> {};

TEST_P(GeometryVsAnalytic, SignedDistanceMatchesOnRandomPoses) {
  Rng rng = Rng::Derive(11, {static_cast<std::uint64_t>(GetParam())});
  int inside = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Case c = RandomShape(rng, GetParam());
    WorldDef w;
    w.obstacles = {c.def};
    const Geometry g(w);
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3d p = c.def.X_WS * Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
      const double want = c.Sdf(p);
      inside += want < 0;
      EXPECT_NEAR(g.SignedDistance(p), want, 2e-5) << ShapeKindName(GetParam()) << " trial " << trial;
      EXPECT_NEAR(g.Clearance(p), std::max(want, 0.0), 2e-5);
    }
  }
  EXPECT_GT(inside, 5);  // the sample covered the inside too
}

TEST_P(GeometryVsAnalytic, LineOfSightMatchesOnRandomSegments) {
  Rng rng = Rng::Derive(12, {static_cast<std::uint64_t>(GetParam())});
  int blocked = 0, visible = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Case c = RandomShape(rng, GetParam());
    WorldDef w;
    w.obstacles = {c.def};
    const Geometry g(w);
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3d a = c.def.X_WS.translation() + Eigen::Vector3d(rng.Uniform(-1.5, 1.5), rng.Uniform(-1.5, 1.5), rng.Uniform(-1.5, 1.5));
      const Eigen::Vector3d b = c.def.X_WS.translation() + Eigen::Vector3d(rng.Uniform(-1.5, 1.5), rng.Uniform(-1.5, 1.5), rng.Uniform(-1.5, 1.5));
      // Minimum of the analytic SDF along the segment (dense sampling, error < 1e-3).
      double dmin = 1e9;
      for (int i = 0; i <= 4000; ++i) dmin = std::min(dmin, c.Sdf(a + (b - a) * (i / 4000.0)));
      if (std::abs(dmin) < 2e-3) continue;  // grazing: too close to call
      const bool want = dmin > 0;
      (want ? visible : blocked)++;
      EXPECT_EQ(g.LineOfSight(a, b), want) << ShapeKindName(GetParam()) << " trial " << trial << " dmin " << dmin;
    }
  }
  EXPECT_GT(blocked, 50);
  EXPECT_GT(visible, 50);
}

// Whether p is inside the outline: an odd number of segments crossed by the
// ray from p along +x (closed cuts of solids), or inside a disc.
bool InsideOutline(const planners::PlanarOutline& o, const Eigen::Vector2d& p) {
  int crossings = 0;
  for (const auto& s : o.segments) {
    if ((s.a.y() > p.y()) == (s.b.y() > p.y())) continue;
    const double x = s.a.x() + (p.y() - s.a.y()) / (s.b.y() - s.a.y()) * (s.b.x() - s.a.x());
    crossings += x > p.x();
  }
  if (crossings % 2 == 1) return true;
  for (const auto& d : o.discs)
    if ((p - d.center).norm() < d.radius_m) return true;
  return false;
}

TEST_P(GeometryVsAnalytic, OutlineIsTheCrossSectionOnRandomPoses) {
  // Every cut point lies on the surface, and a point of the plane is inside
  // the outline iff the analytic signed distance is negative (points within
  // 1e-4 m of the surface not judged; a tilted cylinder's prism deviates
  // from it by up to 1e-5 m).
  Rng rng = Rng::Derive(13, {static_cast<std::uint64_t>(GetParam())});
  int inside = 0, cut = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Case c = RandomShape(rng, GetParam());
    WorldDef w;
    w.obstacles = {c.def};
    const Geometry g(w);
    const double z = c.def.X_WS.translation().z() + rng.Uniform(-0.3, 0.3);
    const planners::PlanarOutline o = g.Outline(z);
    const double surface_tol = GetParam() == ShapeKind::kCylinder ? 2e-5 : 1e-9;
    for (const auto& s : o.segments) {
      EXPECT_NEAR(c.Sdf(Eigen::Vector3d(s.a.x(), s.a.y(), z)), 0, surface_tol);
      EXPECT_NEAR(c.Sdf(Eigen::Vector3d(s.b.x(), s.b.y(), z)), 0, surface_tol);
    }
    cut += !o.segments.empty() || !o.discs.empty();
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector2d p = c.def.X_WS.translation().head<2>() + Eigen::Vector2d(rng.Uniform(-1, 1), rng.Uniform(-1, 1));
      const double sdf = c.Sdf(Eigen::Vector3d(p.x(), p.y(), z));
      if (std::abs(sdf) < 1e-4) continue;
      inside += sdf < 0;
      EXPECT_EQ(InsideOutline(o, p), sdf < 0) << ShapeKindName(GetParam()) << " trial " << trial << " sdf " << sdf;
    }
  }
  EXPECT_GT(cut, 10);
  EXPECT_GT(inside, 100);
}

INSTANTIATE_TEST_SUITE_P(Shapes, GeometryVsAnalytic,
                         ::testing::Values(ShapeKind::kBox, ShapeKind::kCylinder, ShapeKind::kSphere),
                         [](const auto& info) { return std::string(ShapeKindName(info.param)); });

TEST(Geometry, OutlineOfUprightCylindersSpheresAndMeshes) {
  WorldDef w;
  ObstacleDef cyl;
  cyl.name = "cyl";
  cyl.shape = ShapeKind::kCylinder;
  cyl.radius_m = 0.2;
  cyl.length_m = 0.4;
  cyl.X_WS.translation() = Eigen::Vector3d(1, 2, 0.2);
  ObstacleDef ball;
  ball.name = "ball";
  ball.shape = ShapeKind::kSphere;
  ball.radius_m = 0.5;
  ball.X_WS.translation() = Eigen::Vector3d(-1, 0, 0.3);
  ObstacleDef high = cyl;  // the plane passes below it
  high.X_WS.translation() = Eigen::Vector3d(3, 3, 1.0);
  ObstacleDef tower;
  tower.name = "tower";
  tower.shape = ShapeKind::kMesh;
  tower.mesh_path = std::string(MRSIM_SOURCE_DIR) + "/models/meshes/building_tower.obj";
  tower.mesh_scale = Eigen::Vector3d(0.3, 0.4, 0.5);
  tower.X_WS.translation() = Eigen::Vector3d(0, -2, 0);
  w.obstacles = {cyl, ball, high, tower};
  const Geometry g(w);
  const planners::PlanarOutline o = g.Outline(0.1);
  ASSERT_EQ(o.discs.size(), 2u);
  EXPECT_EQ(o.discs[0].center, Eigen::Vector2d(1, 2));
  EXPECT_DOUBLE_EQ(o.discs[0].radius_m, 0.2);
  EXPECT_EQ(o.discs[1].center, Eigen::Vector2d(-1, 0));
  EXPECT_NEAR(o.discs[1].radius_m, std::sqrt(0.25 - 0.04), 1e-12);  // the sphere cut 0.2 m below its centre
  // The tower's cut is closed: every end point is shared by an even number of segments.
  ASSERT_GE(o.segments.size(), 4u);
  for (const auto& s : o.segments) {
    int shared = 0;
    for (const auto& t : o.segments) shared += (t.a - s.a).norm() < 1e-12 || (t.b - s.a).norm() < 1e-12;
    EXPECT_EQ(shared % 2, 0) << s.a.transpose();
    // On the surface (FCL's distance probe is a 1e-6 m sphere).
    EXPECT_LE(std::abs(g.SignedDistance(Eigen::Vector3d(s.a.x(), s.a.y(), 0.1))), 2e-6);
  }
  EXPECT_TRUE(g.Outline(5.0).segments.empty());
  EXPECT_TRUE(g.Outline(5.0).discs.empty());
  EXPECT_THROW(g.Outline(std::nan("")), SimError);
}

TEST(Geometry, LineOfSightIgnoresNamedBodies) {
  WorldDef w;
  ObstacleDef b;
  b.name = "wall";
  b.box_size_m = Eigen::Vector3d(0.1, 1, 1);
  w.obstacles = {b};
  const Geometry g(w);
  const Eigen::Vector3d a(-1, 0, 0), c(1, 0, 0);
  EXPECT_FALSE(g.LineOfSight(a, c));
  const std::string ignore[] = {"wall"};
  EXPECT_TRUE(g.LineOfSight(a, c, ignore));
}

TEST(Geometry, RobotCollisionMatchesTheFootprintDistance) {
  Rng rng(5);
  WorldDef w;
  ObstacleDef b;
  b.name = "b";
  b.box_size_m = Eigen::Vector3d(0.4, 0.2, 0.3);
  b.X_WS.translation() = Eigen::Vector3d(0, 0, 0.15);
  b.X_WS.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  w.obstacles = {b};
  const Geometry g(w);
  const RobotShape robot;  // r = 0.035, h = 0.05
  for (int k = 0; k < 300; ++k) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5), 0);
    X.linear() = Eigen::AngleAxisd(rng.Uniform(-3, 3), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    // 2-D: distance from the robot's axis to the rotated rectangle minus r.
    Eigen::Vector3d p = b.X_WS.inverse() * X.translation();
    p.z() = 0;
    const double d = BoxSdf(p, Eigen::Vector3d(0.2, 0.1, 1.0)) - robot.radius_m;
    if (std::abs(d) < 1e-5) continue;
    EXPECT_EQ(g.RobotCollides(X, robot), d < 0) << "d = " << d;
    EXPECT_NEAR(g.RobotClearance(X, robot), std::max(d, 0.0), 1e-4);
  }
}

TEST(Geometry, RobotsCollideWhenTheirCirclesOverlap) {
  const RobotShape s;
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity(), B = Eigen::Isometry3d::Identity();
  B.translation().x() = 0.069;
  EXPECT_TRUE(Geometry::RobotsCollide(A, s, B, s));
  B.translation().x() = 0.071;
  EXPECT_FALSE(Geometry::RobotsCollide(A, s, B, s));
}

TEST(Geometry, RejectsNanBeforeFcl) {
  WorldDef w;
  w.obstacles.push_back(ObstacleDef{});
  const Geometry g(w);
  const double nan = std::nan("");
  try {
    g.LineOfSight(Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::Zero());
    FAIL() << "no exception";
  } catch (const SimError& e) {
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
  EXPECT_THROW(g.SignedDistance(Eigen::Vector3d(0, nan, 0)), SimError);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation().x() = nan;
  EXPECT_THROW(g.RobotCollides(X, RobotShape{}), SimError);
  EXPECT_THROW(Geometry::RobotsCollide(X, RobotShape{}, Eigen::Isometry3d::Identity(), RobotShape{}), SimError);
  WorldDef bad;
  ObstacleDef o;
  o.X_WS.translation().y() = INFINITY;
  bad.obstacles.push_back(o);
  EXPECT_THROW(Geometry{bad}, SimError);
}

TEST(Geometry, MeshSignedDistanceHasTheRightSign) {
  WorldDef w;
  ObstacleDef m;
  m.name = "block";
  m.shape = ShapeKind::kMesh;
  m.mesh_path = MRSIM_SOURCE_DIR "/models/meshes/building_block.obj";  // unit block, z in [0, 1]
  m.mesh_scale = Eigen::Vector3d(0.4, 0.2, 0.5);
  w.obstacles = {m};
  const Geometry g(w);
  // Same block as an analytic box: centre (0, 0, 0.25), half sizes (0.2, 0.1, 0.25).
  Rng rng(3);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5), rng.Uniform(-0.2, 0.8));
    const double want = BoxSdf(p - Eigen::Vector3d(0, 0, 0.25), Eigen::Vector3d(0.2, 0.1, 0.25));
    EXPECT_NEAR(g.SignedDistance(p), want, 2e-5);
  }
}

TEST(Geometry, SdfGridSamplesTheSignedDistance) {
  WorldDef w;
  ObstacleDef b;
  b.box_size_m = Eigen::Vector3d(0.2, 0.2, 0.3);
  b.X_WS.translation() = Eigen::Vector3d(0.1, -0.1, 0.15);
  w.obstacles = {b};
  const Geometry g(w);
  const planners::SdfGrid grid = g.SampleSdf2d({-1, -1}, {1, 1}, 0.05, 0.1, 0.16);
  EXPECT_EQ(grid.nx(), 40);
  EXPECT_EQ(grid.ny(), 40);
  for (int j = 0; j < grid.ny(); j += 7)
    for (int i = 0; i < grid.nx(); i += 5) {
      const double x = -1 + (i + 0.5) * 0.05, y = -1 + (j + 0.5) * 0.05;
      const double want = BoxSdf(Eigen::Vector3d(x - 0.1, y + 0.1, 0.1 - 0.15), Eigen::Vector3d(0.1, 0.1, 0.15));
      EXPECT_NEAR(grid.Distance(x, y), want, 2e-5);
    }
}

// The exact segment–triangle path for meshes and FCL's capsule–BVH path give
// the same answers: random segments across the mesh town, plus short ones
// starting next to building surfaces (where grazing contacts happen).
TEST(Geometry, MeshLineOfSightFastPathAgreesWithFcl) {
  const WorldDef def = LoadWorldFile(MRSIM_SOURCE_DIR "/worlds/urban_mesh.world");
  const Geometry fast(def);
  Geometry::Options o;
  o.los_fcl_meshes = true;
  const Geometry ref(def, o);
  Rng rng(11);
  int visible = 0, blocked = 0;
  for (int trial = 0; trial < 6000; ++trial) {
    Eigen::Vector3d a, b;
    if (trial % 2 == 0) {
      a = Eigen::Vector3d(rng.Uniform(-1.5, 1.5), rng.Uniform(-1.5, 1.5), rng.Uniform(0.02, 1.5));
      b = Eigen::Vector3d(rng.Uniform(-1.5, 1.5), rng.Uniform(-1.5, 1.5), rng.Uniform(0.02, 1.5));
    } else {
      // A short segment from just outside an obstacle's bounds towards it.
      const Eigen::AlignedBox3d box = ObstacleBounds(def.obstacles[rng.UniformInt(def.obstacles.size())]);
      const Eigen::Vector3d c = box.center();
      const Eigen::Vector3d h = 0.5 * box.sizes();
      a = c + Eigen::Vector3d(rng.Uniform(-1.2, 1.2) * h.x(), rng.Uniform(-1.2, 1.2) * h.y(), rng.Uniform(-1.2, 1.2) * h.z());
      b = a + Eigen::Vector3d(rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1));
    }
    const bool want = ref.LineOfSight(a, b);
    EXPECT_EQ(fast.LineOfSight(a, b), want) << "trial " << trial;
    (want ? visible : blocked)++;
  }
  // Both answers occur often: the comparison is not vacuous.
  EXPECT_GT(visible, 1000);
  EXPECT_GT(blocked, 1000);
}

}  // namespace
}  // namespace mrsim::sim
