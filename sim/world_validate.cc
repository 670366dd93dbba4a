#include "sim/world_validate.h"

#include "sim/assets.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <string>

#include "sim/geometry.h"
#include "sim/parse.h"
#include "sim/urdf_model.h"

namespace mrsim::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}
// Built by appending: GCC 12 warns falsely (-Wrestrict) on "(" + temporary.
std::string Pt(const Eigen::Vector2d& p) {
  std::string s(1, '(');
  s += Fmt(p.x());
  s += ", ";
  s += Fmt(p.y());
  s += ')';
  return s;
}
std::string Q(const std::string& name) {
  std::string s(1, '"');
  s += Excerpt(name, 60);
  s += '"';
  return s;
}

// Shortest paths on a grid over the arena: 8-connected, a cell free when the
// signed distance at its centre exceeds a threshold.
class PathGrid {
 public:
  PathGrid(planners::SdfGrid sdf) : sdf_(std::move(sdf)) {}

  /// Length [m] of the shortest 16-connected path between the cells of a
  /// and b through cells with distance > threshold (a and b's own cells
  /// always count as free); +infinity if none.
  double ShortestPath(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double threshold) const {
    const int nx = sdf_.nx(), ny = sdf_.ny();
    const double h = sdf_.cell();
    auto cell = [&](const Eigen::Vector2d& p) {
      const int i = std::clamp(static_cast<int>(std::floor((p.x() - sdf_.origin().x()) / h)), 0, nx - 1);
      const int j = std::clamp(static_cast<int>(std::floor((p.y() - sdf_.origin().y()) / h)), 0, ny - 1);
      return j * nx + i;
    };
    const int s = cell(a), g = cell(b);
    const auto& v = sdf_.values();
    std::vector<double> dist(v.size(), kInf);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
    // A*: the straight-line distance to the goal cell never overestimates.
    const int gi = g % nx, gj = g / nx;
    auto heuristic = [&](int c) { return h * std::hypot(c % nx - gi, c / nx - gj); };
    dist[s] = 0;
    open.push({heuristic(s), s});
    // 16 moves: the 8 neighbours and the 8 knight moves, each with the cells
    // it passes through; the octile metric would overestimate lengths by up
    // to 8.2 %, this one by at most 2.75 % (1 / cos(13.3 deg)).
    struct Move {
      int di, dj;
      double len;
    };
    static const std::vector<Move> kMoves = [] {
      std::vector<Move> m;
      for (int dj = -2; dj <= 2; ++dj)
        for (int di = -2; di <= 2; ++di) {
          const int a = std::abs(di), b = std::abs(dj);
          if ((a <= 1 && b <= 1 && (a || b)) || (a + b == 3 && a && b)) m.push_back({di, dj, std::hypot(di, dj)});
        }
      return m;
    }();
    auto free = [&](int i, int j) { return i >= 0 && j >= 0 && i < nx && j < ny && (j * nx + i == g || v[j * nx + i] > threshold); };
    while (!open.empty()) {
      const auto [f, c] = open.top();
      open.pop();
      const double d = dist[c];
      if (f > d + heuristic(c) + 1e-12) continue;  // A stale entry.
      if (c == g) return d;
      const int ci = c % nx, cj = c / nx;
      for (const Move& m : kMoves) {
        const int ni = ci + m.di, nj = cj + m.dj;
        if (!free(ni, nj)) continue;
        // The cells the segment crosses must be free too (no corner cutting).
        bool ok = true;
        if (std::abs(m.di) == 2) ok = free(ci + m.di / 2, cj) && free(ci + m.di / 2, nj);
        else if (std::abs(m.dj) == 2) ok = free(ci, cj + m.dj / 2) && free(ni, cj + m.dj / 2);
        else if (m.di && m.dj) ok = free(ni, cj) && free(ci, nj);
        if (!ok) continue;
        const int n = nj * nx + ni;
        const double nd = d + m.len * h;
        if (nd < dist[n]) {
          dist[n] = nd;
          open.push({nd + heuristic(n), n});
        }
      }
    }
    return kInf;
  }
  double cell() const { return sdf_.cell(); }

 private:
  planners::SdfGrid sdf_;
};

class Validator {
 public:
  Validator(const WorldDef& def, std::vector<Diagnostic>* errors, std::vector<Diagnostic>* warnings,
            const WorldCheckOptions& o, const Assets* assets)
      : def_(def), errs_(errors), warns_(warnings), opt_(o), assets_(assets) {}

  void Run() {
    const int robots = static_cast<int>(def_.ugvs.size() + def_.uavs.size());
    if (robots > opt_.max_robots) {
      Err({def_.source_file, 0}, "", "more than " + std::to_string(opt_.max_robots) + " robots (" +
                                         std::to_string(robots) + "); the limit is " + std::to_string(opt_.max_robots));
      return;
    }
    try {
      if (assets_) geo_.emplace(def_, *assets_, Geometry::Options{});
      else geo_.emplace(def_);
    } catch (const FileError& e) {
      for (const auto& d : e.diagnostics()) errs_->push_back(d);
      return;
    } catch (const std::exception& e) {
      Err({def_.source_file, 0}, "", std::string("obstacles: ") + e.what());
      return;
    }
    for (const auto& u : def_.ugvs) shapes_.push_back(ShapeOf(u));
    CheckUgvs();
    CheckUavs();
    CheckThreats();
    CheckTargets();
    CheckArrivalTimes();
  }

 private:
  // ------------------------------------------------------------ helpers
  void Err(const SourceLocation& at, const std::string& element, const std::string& msg) {
    errs_->push_back({at.file.empty() ? def_.source_file : at.file, at.line, element, msg});
  }
  void Warn(const SourceLocation& at, const std::string& element, const std::string& msg) {
    if (warns_) warns_->push_back({at.file.empty() ? def_.source_file : at.file, at.line, element, "warning: " + msg});
  }

  RobotShape ShapeOf(const UgvDef& u) {
    RobotShape s;  // The e-puck's when the URDF says nothing better.
    if (u.urdf_path.empty()) return s;
    auto it = urdf_shapes_.find(u.urdf_path);
    if (it == urdf_shapes_.end()) {
      std::optional<RobotShape> shape;
      try {
        const std::shared_ptr<const UrdfModel> known = assets_ ? assets_->FindUrdf(u.urdf_path) : nullptr;
        const DiffDriveModel dd = ExtractDiffDrive(known ? *known : LoadUrdf(u.urdf_path));
        if (dd.body_radius_m > 0 && dd.body_height_m > 0) shape = RobotShape{dd.body_radius_m, dd.body_height_m};
      } catch (const std::exception&) {
        // Reported by the loader already.
      }
      it = urdf_shapes_.emplace(u.urdf_path, shape).first;
    }
    return it->second.value_or(s);
  }

  bool Inside(const Eigen::Vector2d& p, double margin = 0) const {
    return (p.array() - margin >= def_.arena_min_m.array()).all() &&
           (p.array() + margin <= def_.arena_max_m.array()).all();
  }
  std::string Arena() const { return "the arena " + Pt(def_.arena_min_m) + " to " + Pt(def_.arena_max_m); }

  // The name of an obstacle whose bounds (grown by `margin`) hold p, for messages.
  std::string ObstacleAt(const Eigen::Vector3d& p, double margin) const {
    for (const auto& o : def_.obstacles) {
      try {
        Eigen::AlignedBox3d b = ObstacleBounds(o);
        b.min().array() -= margin;
        b.max().array() += margin;
        if (b.contains(p)) return "obstacle " + Q(o.name);
      } catch (const std::exception&) {
      }
    }
    return "an obstacle";
  }

  static Eigen::Isometry3d Planar(const Eigen::Vector2d& p, double yaw = 0, double z = 0) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(p.x(), p.y(), z);
    X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return X;
  }

  bool Collides(const Eigen::Isometry3d& X, const RobotShape& s) const {
    try {
      return geo_->RobotCollides(X, s);
    } catch (const std::exception&) {
      return false;  // FCL could not answer; the other checks still run.
    }
  }
  double Sdf(const Eigen::Vector3d& p) const {
    try {
      return geo_->SignedDistance(p);
    } catch (const std::exception&) {
      return kInf;
    }
  }

  int UgvIndex(const std::string& name) const {
    for (size_t i = 0; i < def_.ugvs.size(); ++i)
      if (def_.ugvs[i].name == name) return static_cast<int>(i);
    return -1;
  }
  const RendezvousDef* Target(const std::string& name) const {
    for (const auto& r : def_.mission.rendezvous)
      if (r.name == name) return &r;
    return nullptr;
  }
  // UGVs sent to target `name` by an <mrsim:arrival>; all UGVs if none is.
  std::vector<int> RobotsFor(const std::string& name) const {
    std::vector<int> out;
    for (const auto& a : def_.mission.arrivals)
      if (a.target == name)
        if (int i = UgvIndex(a.robot); i >= 0 && std::find(out.begin(), out.end(), i) == out.end()) out.push_back(i);
    if (out.empty())
      for (size_t i = 0; i < def_.ugvs.size(); ++i) out.push_back(static_cast<int>(i));
    return out;
  }
  // How long the mission needs a target: its latest arrival time t_d, or
  // the mission duration when no arrival at it has a time.
  std::optional<double> MissionTime(const std::string& target) const {
    std::optional<double> t;
    for (const auto& a : def_.mission.arrivals)
      if (a.target == target && a.time_s) t = std::max(t.value_or(0), *a.time_s);
    return t ? t : def_.mission.duration_s;
  }

  // ------------------------------------------------------------ checks
  void CheckUgvs() {
    const auto& ugvs = def_.ugvs;
    for (size_t i = 0; i < ugvs.size(); ++i) {
      const UgvDef& u = ugvs[i];
      const RobotShape& s = shapes_[i];
      const Eigen::Vector2d p = u.pose.xyz_m.head<2>();
      if (!Inside(p)) {
        Err(u.source, "<include>", "UGV " + Q(u.name) + " starts outside the arena: " + Pt(p) + " is not in " + Arena());
        continue;
      }
      if (!Inside(p, s.radius_m)) {
        Err(u.source, "<include>", "UGV " + Q(u.name) + " at " + Pt(p) + " sticks out of " + Arena() +
                                       " (body radius " + Fmt(s.radius_m) + " m)");
        continue;
      }
      if (Collides(ToIsometry(u.pose), s)) {
        Err(u.source, "<include>",
            "UGV " + Q(u.name) + " starts inside " +
                ObstacleAt(Eigen::Vector3d(p.x(), p.y(), s.height_m / 2), s.radius_m) + ": its body (radius " +
                Fmt(s.radius_m) + " m) at " + Pt(p) + " touches it");
      }
    }
    int reported = 0;
    for (size_t i = 0; i < ugvs.size() && reported < 20; ++i)
      for (size_t j = 0; j < i && reported < 20; ++j) {
        const double d = (ugvs[i].pose.xyz_m.head<2>() - ugvs[j].pose.xyz_m.head<2>()).norm();
        const double need = shapes_[i].radius_m + shapes_[j].radius_m;
        if (d < need) {
          ++reported;
          Err(ugvs[i].source, "<include>",
              "UGV " + Q(ugvs[i].name) + " starts " + Fmt(d) + " m from UGV " + Q(ugvs[j].name) +
                  ": their bodies overlap (centres must be at least " + Fmt(need) + " m apart)");
        }
      }
  }

  void CheckUavs() {
    for (const auto& u : def_.uavs) {
      const Eigen::Vector3d p = u.pose.xyz_m;
      if (!Inside(p.head<2>())) {
        Err(u.source, "<include>", "UAV " + Q(u.name) + " starts outside the arena: " + Pt(p.head<2>()) +
                                       " is not in " + Arena());
      } else if (Sdf(Eigen::Vector3d(p.x(), p.y(), std::max(p.z(), 0.01))) < 0) {
        Err(u.source, "<include>", "UAV " + Q(u.name) + " starts inside " + ObstacleAt(p, 0) + " at " + Pt(p.head<2>()));
      }
      for (size_t k = 0; k < u.waypoints_m.size(); ++k) {
        const Eigen::Vector2d& w = u.waypoints_m[k];
        if (!Inside(w)) {
          Err(u.source, "<mrsim:uav>", "waypoint " + std::to_string(k + 1) + " of UAV " + Q(u.name) + " " + Pt(w) +
                                           " is outside " + Arena());
          break;
        }
        const Eigen::Vector3d q(w.x(), w.y(), u.altitude_m);
        if (Sdf(q) < 0) {
          Err(u.source, "<mrsim:uav>", "waypoint " + std::to_string(k + 1) + " of UAV " + Q(u.name) + " " + Pt(w) +
                                           " at altitude " + Fmt(u.altitude_m) + " m is inside " + ObstacleAt(q, 0));
          break;
        }
      }
    }
  }

  void CheckThreats() {
    for (const auto& t : def_.threats) {
      const Eigen::Vector3d p = t.position_m;
      if (!Inside(p.head<2>())) {
        Err(t.source, "<mrsim:threat>",
            "threat " + Q(t.name) + " outside the arena: " + Pt(p.head<2>()) + " is not in " + Arena());
      } else if (Sdf(Eigen::Vector3d(p.x(), p.y(), std::max(p.z(), 0.01))) < 0) {
        Err(t.source, "<mrsim:threat>", "threat " + Q(t.name) + " at " + Pt(p.head<2>()) + " is inside " + ObstacleAt(p, 0));
      }
    }
  }

  void CheckTargets() {
    for (const auto& r : def_.mission.rendezvous) {
      const std::vector<int> robots = RobotsFor(r.name);
      const bool moving = r.velocity_mps.norm() > 0;
      if (!Inside(r.position_m)) {
        Err(r.source, "<mrsim:rendezvous>", "target " + Q(r.name) + " at " + Pt(r.position_m) + " is outside " + Arena());
        continue;
      }
      CheckTargetClear(r, r.position_m, robots, moving ? " at time 0" : "");
      if (!moving) continue;
      const double speed = r.velocity_mps.norm();
      for (int i : robots) {
        if (speed >= def_.ugvs[i].v_max_mps) {
          Err(r.source, "<mrsim:velocity>", "target " + Q(r.name) + " moves at " + Fmt(speed) +
                                                " m/s, not slower than UGV " + Q(def_.ugvs[i].name) + " (v_max " +
                                                Fmt(def_.ugvs[i].v_max_mps) + " m/s): it cannot be caught");
          break;
        }
      }
      if (const auto T = MissionTime(r.name)) {
        const Eigen::Vector2d end = r.position_m + *T * r.velocity_mps;
        if (!Inside(end)) {
          // The straight motion leaves the (convex) arena once: when?
          double lo = 0, hi = *T;
          for (int k = 0; k < 60; ++k) {
            const double mid = 0.5 * (lo + hi);
            (Inside(r.position_m + mid * r.velocity_mps) ? lo : hi) = mid;
          }
          Err(r.source, "<mrsim:velocity>", "moving target " + Q(r.name) + " leaves the arena at t = " + Fmt(hi) +
                                                " s, before the mission needs it (t = " + Fmt(*T) + " s, at " + Pt(end) + ")");
        }
      }
    }
  }

  void CheckTargetClear(const RendezvousDef& r, const Eigen::Vector2d& p, const std::vector<int>& robots,
                        const std::string& when) {
    // The widest robot sent there must fit.
    int widest = -1;
    for (int i : robots)
      if (widest < 0 || shapes_[i].radius_m > shapes_[widest].radius_m) widest = i;
    const RobotShape s = widest >= 0 ? shapes_[widest] : RobotShape{};
    if (Collides(Planar(p), s)) {
      Err(r.source, "<mrsim:rendezvous>",
          "target " + Q(r.name) + " at " + Pt(p) + when + " is inside or within " + Fmt(s.radius_m) + " m of " +
              ObstacleAt(Eigen::Vector3d(p.x(), p.y(), s.height_m / 2), s.radius_m) + ": a robot cannot stand there");
    }
  }

  void CheckArrivalTimes() {
    const auto& arrivals = def_.mission.arrivals;
    int checked = 0;
    for (const auto& a : arrivals) {
      const int i = UgvIndex(a.robot);
      const RendezvousDef* r = Target(a.target);
      if (i < 0 || !r || !a.time_s) continue;  // Unknown names are the loader's errors.
      if (!Inside(r->position_m)) continue;
      const UgvDef& u = def_.ugvs[i];
      const RobotShape& s = shapes_[i];
      const double td = *a.time_s;
      const Eigen::Vector2d start = u.pose.xyz_m.head<2>();
      const Eigen::Vector2d goal = r->position_m + td * r->velocity_mps;  // Where the target is at t_d.
      if (!Inside(goal)) continue;  // Reported with the target.
      const double v = u.v_max_mps;
      const std::string who = "UGV " + Q(u.name) + " to target " + Q(a.target);
      const double straight = (goal - start).norm();
      if (straight / v > td) {
        Err(a.source, "<mrsim:arrival>",
            who + ": t_d = " + Fmt(td) + " s is impossible: even the straight line (" + Fmt(straight) + " m) takes " +
                Fmt(straight / v) + " s at v_max = " + Fmt(v) + " m/s");
        continue;
      }
      if (++checked > opt_.max_grid_searches) continue;  // Beyond: the straight-line check only.
      const PathGrid& grid = GridFor(s);
      const double h = grid.cell();
      // Relaxed grid: free within half a cell diagonal of free space.
      const double relaxed = grid.ShortestPath(start, goal, s.radius_m - h * std::sqrt(0.5));
      if (!std::isfinite(relaxed)) {
        Err(a.source, "<mrsim:arrival>",
            who + ": no collision-free path from " + Pt(start) + " to " + Pt(goal) + " for a body of radius " +
                Fmt(s.radius_m) + " m (the target is enclosed by obstacles or the arena edge)");
        continue;
      }
      const double lower = std::max(straight, relaxed / 1.0275 - 2 * h);
      if (lower / v > td) {
        Err(a.source, "<mrsim:arrival>",
            who + ": t_d = " + Fmt(td) + " s is impossible: the shortest collision-free path is at least " +
                Fmt(lower) + " m, " + Fmt(lower / v) + " s at v_max = " + Fmt(v) + " m/s");
        continue;
      }
      const double path = grid.ShortestPath(start, goal, s.radius_m);
      const double need = (std::isfinite(path) ? path : relaxed) / v;
      if (td < (1 + opt_.td_warning_margin) * need) {
        Warn(a.source, "<mrsim:arrival>",
             who + ": t_d = " + Fmt(td) + " s leaves little margin: the shortest collision-free path (about " +
                 Fmt(need * v) + " m) takes " + Fmt(need) + " s at v_max = " + Fmt(v) + " m/s");
      }
    }
  }

  const PathGrid& GridFor(const RobotShape& s) {
    if (!grid_) {
      // One signed-distance sample serves every robot: cells of half the
      // smallest radius, capped in number.
      double r = kInf;
      for (const auto& sh : shapes_) r = std::min(r, sh.radius_m);
      if (!std::isfinite(r)) r = s.radius_m;
      const Eigen::Vector2d ext = def_.arena_max_m - def_.arena_min_m;
      const double cell = std::max(r / 2, ext.maxCoeff() / opt_.max_grid_cells_per_axis);
      grid_.emplace(geo_->SampleSdf2d(def_.arena_min_m, def_.arena_max_m, cell, s.height_m / 2, s.radius_m));
    }
    return *grid_;
  }

  const WorldDef& def_;
  std::vector<Diagnostic>* errs_;
  std::vector<Diagnostic>* warns_;
  WorldCheckOptions opt_;
  std::optional<Geometry> geo_;
  const Assets* assets_;
  std::vector<RobotShape> shapes_;
  std::map<std::string, std::optional<RobotShape>> urdf_shapes_;
  std::optional<PathGrid> grid_;
};

}  // namespace

void ValidateWorld(const WorldDef& def, std::vector<Diagnostic>* errors, std::vector<Diagnostic>* warnings,
                   const WorldCheckOptions& options, const Assets* assets) {
  std::vector<Diagnostic> local;
  Validator(def, errors ? errors : &local, warnings, options, assets).Run();
}

}  // namespace mrsim::sim
