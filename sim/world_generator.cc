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

namespace mrsim::sim {

EngagementDef EngagementWorldOptions::DefaultEngagement() {
  EngagementDef e;  // Tables 2.1, 2.2 and the cooldowns of Table 2.3
  e.ugv_types[0].attack_range_m = 0.5;
  e.ugv_types[1].attack_range_m = 0.65;
  e.ugv_types[2].attack_range_m = 0.8;
  e.threat_types[0].attack_range_m = 0.45;
  e.threat_types[1].attack_range_m = 0.6;
  e.threat_types[2].attack_range_m = 0.75;
  return e;
}

WorldDef GenerateEngagementWorld(const EngagementWorldOptions& o, planners::Rng& rng) {
  auto bad = [](const std::string& m) { throw SimError("world generate --mission engagement: " + m); };
  if (!(o.width_m >= 1.0 && o.width_m <= 100 && o.height_m >= 1.0 && o.height_m <= 100))
    bad("size must be between 1 and 100 m per side");
  if (o.ugv_types.empty() || o.ugv_types.size() > 64) bad("1 to 64 UGVs");
  for (int k : o.ugv_types)
    if (k < 1 || k > 3) bad("UGV types must be 1..3");
  if (o.threats < 0 || o.threats > 500 || o.obstacles < 0 || o.obstacles > 500 || o.uavs < 0 || o.uavs > 8)
    bad("at most 500 threats, 500 obstacles and 8 UAVs");
  if (!(o.mission_time_s > 0 && o.mission_time_s <= 1e5)) bad("mission time must be in (0, 1e5] s");
  if (!(o.start_strip_m > 0.1 && o.start_strip_m < o.height_m / 2)) bad("start strip must be in (0.1, height / 2) m");
  if (!(o.mesh_fraction >= 0 && o.mesh_fraction <= 1)) bad("mesh fraction must be in [0, 1]");
  if (o.ugv_urdf_path.empty() || (o.uavs > 0 && o.uav_urdf_path.empty())) bad("needs the UGV and UAV URDFs");

  WorldDef def;
  def.name = "engagement_generated";
  def.arena_min_m = Eigen::Vector2d(-o.width_m / 2, -o.height_m / 2);
  def.arena_max_m = -def.arena_min_m;
  const Eigen::Vector2d lo = def.arena_min_m, hi = def.arena_max_m;
  // Obstacles: discs of clearance around random centres in the middle band
  // (north of the start strip); the footprint's circumradius keeps the gap.
  struct Disc {
    Eigen::Vector2d c;
    double r;
  };
  std::vector<Disc> discs;
  auto free_of = [&](const Eigen::Vector2d& p, double r) {
    for (const Disc& d : discs)
      if ((d.c - p).norm() < d.r + r) return false;
    return true;
  };
  const double edge = 0.15;  // obstacles keep off the arena edge
  // Random sequential placement; an obstacle that finds no room in 2000
  // draws starts the whole layout again (at most 200 layouts), so a crowded
  // draw does not fail the seed.
  for (int layout = 0;; ++layout) {
    if (layout == 200) bad("cannot fit " + std::to_string(o.obstacles) + " obstacles in this arena");
    discs.clear();
    def.obstacles.clear();
    bool full = false;
    for (int n = 0; n < o.obstacles && !full; ++n) {
      ObstacleDef b;
      for (int attempt = 0;; ++attempt) {
        if (attempt == 2000) {
          full = true;
          break;
        }
        const Eigen::Vector2d fp(rng.Uniform(0.12, 0.3), rng.Uniform(0.12, 0.3));
        const double r = 0.5 * fp.norm();
        const Eigen::Vector2d p(rng.Uniform(lo.x() + edge + r, hi.x() - edge - r),
                                rng.Uniform(lo.y() + o.start_strip_m + 0.15 + r, hi.y() - o.goal_margin_m - 0.1 - r));
        if (!free_of(p, r + o.obstacle_gap_m)) continue;
        const double h = rng.Uniform(0.15, 0.5);
        const double u = rng.Uniform();
        const double yaw = rng.Uniform(0, std::numbers::pi / 2);
        const bool mesh = !o.mesh_paths.empty() && (n < 2 || u < o.mesh_fraction);
        b.X_WS = Eigen::Translation3d(p.x(), p.y(), 0) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
        if (mesh) {
          b.shape = ShapeKind::kMesh;
          b.mesh_path = o.mesh_paths[rng.UniformInt(o.mesh_paths.size())];
          b.mesh_scale = Eigen::Vector3d(fp.x(), fp.y(), h);
        } else if (u < o.mesh_fraction + 0.3 * (1 - o.mesh_fraction)) {
          b.shape = ShapeKind::kCylinder;
          b.radius_m = 0.5 * fp.maxCoeff();
          b.length_m = h;
          b.X_WS.translation().z() = h / 2;
        } else {
          b.shape = ShapeKind::kBox;
          b.box_size_m = Eigen::Vector3d(fp.x(), fp.y(), h);
          b.X_WS.translation().z() = h / 2;
        }
        discs.push_back({p, r});
        break;
      }
      if (full) break;
      char name[32];
      std::snprintf(name, sizeof name, "obstacle_%02d", n + 1);
      b.name = name;
      const double grey = rng.Uniform(0.45, 0.75);
      b.rgba = Eigen::Vector4d(grey, grey, grey * 0.95, 1.0);
      def.obstacles.push_back(b);
    }
    if (!full) break;
  }
  // UGVs in the start strip, facing north, at least 0.15 m apart.
  std::vector<Eigen::Vector2d> starts;
  for (size_t i = 0; i < o.ugv_types.size(); ++i) {
    Eigen::Vector2d p;
    for (int attempt = 0;; ++attempt) {
      if (attempt > 20000) bad("cannot fit the UGVs in the start strip");
      p = Eigen::Vector2d(rng.Uniform(lo.x() + 0.15, hi.x() - 0.15), rng.Uniform(lo.y() + 0.1, lo.y() + o.start_strip_m));
      bool ok = true;
      for (const auto& q : starts) ok = ok && (q - p).norm() >= 0.15;
      if (ok) break;
    }
    starts.push_back(p);
    UgvDef u;
    u.name = "ugv" + std::to_string(i + 1);
    u.type = o.ugv_types[i];
    u.urdf_path = o.ugv_urdf_path;
    u.pose.xyz_m = Eigen::Vector3d(p.x(), p.y(), 0);
    u.pose.rpy_rad.z() = std::numbers::pi / 2 + rng.Uniform(-0.3, 0.3);
    def.ugvs.push_back(u);
  }
  // Threats north of the start strip, off the obstacles, none with a robot
  // inside its attack range at t = 0.
  for (int j = 0; j < o.threats; ++j) {
    ThreatDef t;
    t.type = 1 + static_cast<int>(rng.UniformInt(3));
    const double range = o.engagement.threat_types[t.type - 1].attack_range_m;
    Eigen::Vector2d p;
    for (int attempt = 0;; ++attempt) {
      if (attempt > 20000) bad("cannot place " + std::to_string(o.threats) + " threats");
      p = Eigen::Vector2d(rng.Uniform(lo.x() + 0.1, hi.x() - 0.1), rng.Uniform(lo.y() + o.start_strip_m, hi.y() - 0.1));
      bool ok = free_of(p, 0.08);
      for (const auto& q : starts) ok = ok && (q - p).norm() > range + 0.05;
      for (const ThreatDef& other : def.threats) ok = ok && (other.position_m.head<2>() - p).norm() >= 0.1;
      if (ok) break;
    }
    char name[32];
    std::snprintf(name, sizeof name, "threat_%02d", j + 1);
    t.name = name;
    t.position_m = Eigen::Vector3d(p.x(), p.y(), 0.05);
    def.threats.push_back(t);
  }
  // UAVs: each flies a rectangular loop over its share of the arena (west to east).
  for (int a = 0; a < o.uavs; ++a) {
    UavDef u;
    u.name = "uav" + std::to_string(a + 1);
    u.type = 1;
    u.urdf_path = o.uav_urdf_path;
    u.altitude_m = 1.2;
    u.speed_mps = 0.35;
    const double x0 = lo.x() + (hi.x() - lo.x()) * a / o.uavs, x1 = lo.x() + (hi.x() - lo.x()) * (a + 1) / o.uavs;
    const double xa = x0 + 0.25 * (x1 - x0), xb = x0 + 0.75 * (x1 - x0);
    const double ys = lo.y() + 0.4, yn = hi.y() - 0.4;
    u.waypoints_m = {{xa, yn}, {xb, yn}, {xb, ys}, {xa, ys}};
    u.loop = true;
    u.pose.xyz_m = Eigen::Vector3d(xa, ys, 1.2);
    u.pose.rpy_rad.z() = std::numbers::pi / 2;
    u.camera.fov_x_rad = 1.0;
    u.camera.range_m = 3.0;
    u.camera.position_sigma_m = 0.01;
    u.camera.miss_probability = 0.1;
    u.camera.false_alarm_probability = 0.01;
    def.uavs.push_back(u);
  }
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& s : starts) c += s;
  def.mission.start_m = c / static_cast<double>(starts.size());
  def.mission.goal_m = Eigen::Vector2d(0.5 * (lo.x() + hi.x()), hi.y() - o.goal_margin_m);
  def.mission.duration_s = o.mission_time_s;
  def.mission.engagement = o.engagement;
  return def;
}

}  // namespace mrsim::sim
