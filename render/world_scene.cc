#include "render/world_scene.h"

#include <algorithm>
#include <cmath>

namespace mrsim::render {
namespace {

// (2.10)-(2.11)'s map on a log scale: never-observed cells (the prior) show
// as a low level, observed cells far from every known threat (p ~ 0) as
// black, known threats as bright peaks.
ScalarGrid ThreatMapGrid(const planners::ThreatMap& map) {
  ScalarGrid g;
  g.min_m = map.min_m();
  g.max_m = map.max_m();
  g.nx = map.cols();
  g.ny = map.rows();
  g.values.resize(static_cast<size_t>(g.nx) * g.ny);
  const double top = std::log10(map.p().maxCoeff());
  for (int r = 0; r < g.ny; ++r)
    for (int c = 0; c < g.nx; ++c)
      g.values[static_cast<size_t>(r) * g.nx + c] = std::max(std::log10(std::max(map.p()(r, c), 1e-300)), top - 3);
  g.lo = top - 3;
  g.hi = top;
  g.colormap = ColorMapKind::kHeat;
  g.alpha = 0.65f;
  g.title = "log10 p";
  return g;
}

}  // namespace

RobotPose ScenePose(const std::string& name, const sim::UgvState& state) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = state.p_WB;
  X.linear() = state.R_WB.toRotationMatrix();
  return {name, X, true, {}};
}

RobotPose ScenePose(const sim::UgvModel& model, const sim::UgvState& state) {
  RobotPose p = ScenePose(model.def.name, state);
  if (model.urdf && model.drive.left_joint >= 0 && model.drive.right_joint >= 0) {
    p.joints_rad.emplace_back(model.urdf->joints[model.drive.left_joint].name, state.wheel_angles_rad[0]);
    p.joints_rad.emplace_back(model.urdf->joints[model.drive.right_joint].name, state.wheel_angles_rad[1]);
  }
  return p;
}

RobotPose ScenePose(const std::string& name, const sim::UavState& state) {
  return {name, state.X_WB, true, {{"gimbal_roll", state.gimbal_roll_rad}, {"gimbal_tilt", state.gimbal_tilt_rad}}};
}

SceneState SceneFromWorld(const sim::World& world, const WorldSceneOptions& options) {
  SceneState s;
  s.time_s = world.time_s();
  if (options.threat_map && world.c2()) s.grids.push_back(ThreatMapGrid(world.c2()->threat_map()));
  if (options.ugvs)
    for (int i = 0; i < world.ugv_count(); ++i) {
      const sim::RobotId id = world.ugv(i);
      const auto& models = world.model().ugvs();
      const bool same = i < static_cast<int>(models.size()) && models[i].def.name == world.name(id);
      RobotPose p = same ? ScenePose(models[i], world.state(id)) : ScenePose(world.name(id), world.state(id));
      p.alive = world.status(id).S;
      s.robots.push_back(p);
      if (!p.alive) s.destroyed.push_back(p.name);
    }
  for (int i = 0; i < world.uav_count(); ++i) {
    const sim::UavId id = world.uav(i);
    if (options.uavs) s.robots.push_back(ScenePose(world.name(id), world.state(id)));
    if (options.footprints) {
      Polyline fp;  // the footprint now (the C2 pass uses the one of its own time)
      for (const auto& p : world.camera(id).GroundFootprint(world.camera_pose(id))) fp.points_m.emplace_back(p.x(), p.y(), 0.004);
      fp.closed = true;
      fp.color = UavColor(i);
      fp.width_px = 2.5f;
      if (fp.points_m.size() >= 3) s.polylines.push_back(fp);
    }
  }
  for (int j = 0; j < world.threat_count(); ++j)
    if (!world.status(world.threat(j)).S) s.destroyed.push_back(world.def(world.threat(j)).name);
  if (options.known_threats && world.c2())
    for (const sim::KnownThreat& k : world.c2()->known_threats()) {
      if (k.dismissed) continue;
      Marker m;
      m.p_m = Eigen::Vector3d(k.p_m.x(), k.p_m.y(), 0.005);
      m.shape = MarkerShape::kCross;
      m.size_px = 12;
      m.color = k.truth >= 0 ? Rgba{0.05f, 0.05f, 0.05f, 1} : Rgba{0.9f, 0.0f, 0.9f, 1};
      s.markers.push_back(m);
    }
  return s;
}

}  // namespace mrsim::render
