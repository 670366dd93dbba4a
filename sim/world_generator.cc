#include "sim/world_generator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "sim/error.h"

namespace mrsim::sim {

namespace {

struct Lot {
  Eigen::Vector2d lo, hi;
};

}  // namespace

WorldDef GenerateUrbanWorld(const UrbanWorldOptions& o, planners::Rng& rng) {
  auto bad = [](const std::string& m) { throw SimError("world generate: " + m); };
  if (!(o.width_m >= 0.5 && o.width_m <= 1e4 && o.height_m >= 0.5 && o.height_m <= 1e4))
    bad("size must be between 0.5 and 10000 m per side");
  if (o.buildings < 0 || o.buildings > 100000) bad("buildings must be in [0, 100000]");
  if (!(o.mesh_fraction >= 0 && o.mesh_fraction <= 1)) bad("mesh fraction must be in [0, 1]");
  if (o.mesh_fraction > 0 && o.mesh_paths.empty()) bad("mesh fraction > 0 needs building meshes");
  if (!(o.street_width_m > 0 && o.block_pitch_m > o.street_width_m)) bad("street width must be in (0, block pitch)");
  if (!(o.min_height_m > 0 && o.max_height_m >= o.min_height_m)) bad("heights must satisfy 0 < min <= max");

  WorldDef def;
  def.name = "urban_generated";
  def.arena_min_m = Eigen::Vector2d(-o.width_m / 2, -o.height_m / 2);
  def.arena_max_m = -def.arena_min_m;
  const double s = o.street_width_m;
  // Blocks between streets; the outer ring is a street too.
  const int nbx = std::max(1, static_cast<int>(std::lround((o.width_m - s) / o.block_pitch_m)));
  const int nby = std::max(1, static_cast<int>(std::lround((o.height_m - s) / o.block_pitch_m)));
  const double bw = (o.width_m - (nbx + 1) * s) / nbx;
  const double bh = (o.height_m - (nby + 1) * s) / nby;
  if (!(bw > 0.05 && bh > 0.05)) bad("streets leave no room for blocks");
  // Split blocks into k x k lots, k the smallest that gives enough lots.
  int k = 1;
  while (static_cast<long long>(nbx) * nby * k * k < o.buildings) {
    ++k;
    if (bw / k < 0.05 || bh / k < 0.05) bad("cannot fit " + std::to_string(o.buildings) + " buildings in this arena");
  }
  std::vector<Lot> lots;
  for (int bx = 0; bx < nbx; ++bx)
    for (int by = 0; by < nby; ++by) {
      const Eigen::Vector2d b0 = def.arena_min_m + Eigen::Vector2d(s + bx * (bw + s), s + by * (bh + s));
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
          const Eigen::Vector2d lo = b0 + Eigen::Vector2d(i * bw / k, j * bh / k);
          lots.push_back({lo, lo + Eigen::Vector2d(bw / k, bh / k)});
        }
    }
  // Fisher–Yates with the explicit generator.
  for (size_t i = lots.size(); i > 1; --i) std::swap(lots[i - 1], lots[rng.UniformInt(i)]);
  lots.resize(static_cast<size_t>(o.buildings));
  // Canonical order: sorted by lot position, so names follow the layout.
  std::sort(lots.begin(), lots.end(), [](const Lot& a, const Lot& b) {
    return a.lo.y() != b.lo.y() ? a.lo.y() < b.lo.y() : a.lo.x() < b.lo.x();
  });
  int index = 0;
  for (const Lot& lot : lots) {
    const Eigen::Vector2d size = lot.hi - lot.lo;
    const Eigen::Vector2d c = 0.5 * (lot.lo + lot.hi);
    // Footprint 55–90 % of the lot per axis, centre jittered inside the lot.
    const Eigen::Vector2d fp(size.x() * rng.Uniform(0.55, 0.9), size.y() * rng.Uniform(0.55, 0.9));
    const Eigen::Vector2d jitter((size.x() - fp.x()) * rng.Uniform(-0.5, 0.5), (size.y() - fp.y()) * rng.Uniform(-0.5, 0.5));
    const double h = rng.Uniform(o.min_height_m, o.max_height_m);
    const double u = rng.Uniform();
    ObstacleDef b;
    char name[32];
    std::snprintf(name, sizeof name, "building_%04d", index++);
    b.name = name;
    const Eigen::Vector2d p = c + jitter;
    const double grey = rng.Uniform(0.45, 0.8);
    b.rgba = Eigen::Vector4d(grey, grey, grey * 0.95, 1.0);
    if (u < o.mesh_fraction) {
      b.shape = ShapeKind::kMesh;
      b.mesh_path = o.mesh_paths[rng.UniformInt(o.mesh_paths.size())];
      b.mesh_scale = Eigen::Vector3d(fp.x(), fp.y(), h);
      b.X_WS.translation() = Eigen::Vector3d(p.x(), p.y(), 0);
    } else if (u < o.mesh_fraction + 0.15 * (1 - o.mesh_fraction)) {
      b.shape = ShapeKind::kCylinder;
      b.radius_m = 0.5 * fp.minCoeff();
      b.length_m = h;
      b.X_WS.translation() = Eigen::Vector3d(p.x(), p.y(), h / 2);
    } else {
      b.shape = ShapeKind::kBox;
      b.box_size_m = Eigen::Vector3d(fp.x(), fp.y(), h);
      b.X_WS.translation() = Eigen::Vector3d(p.x(), p.y(), h / 2);
    }
    def.obstacles.push_back(b);
  }
  const Eigen::Vector2d start = def.arena_min_m + Eigen::Vector2d(s / 2, s / 2);
  const Eigen::Vector2d goal = def.arena_max_m - Eigen::Vector2d(s / 2, s / 2);
  def.mission.start_m = start;
  def.mission.goal_m = goal;
  if (!o.ugv_urdf_path.empty()) {
    UgvDef u;
    u.name = "ugv1";
    u.urdf_path = o.ugv_urdf_path;
    u.pose.xyz_m = Eigen::Vector3d(start.x(), start.y(), 0);
    u.pose.rpy_rad.z() = std::atan2(goal.y() - start.y(), goal.x() - start.x());
    def.ugvs.push_back(u);
  }
  return def;
}

}  // namespace mrsim::sim
