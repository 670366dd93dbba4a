#include "sim/episode.h"

#include <cmath>

#include "sim/error.h"

namespace mrsim::sim {
namespace {

Eigen::Isometry3d BasePose(const UgvState& s) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(s.pose.x, s.pose.y, 0.0);
  X.linear() = Eigen::AngleAxisd(s.pose.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

}  // namespace

EpisodeResult RunEpisode(Physics& physics, const Geometry& geometry, const EpisodeOptions& options,
                         const TeamControllerFn& controller, const EpisodeObserverFn& observer,
                         const EpisodeDoneFn& done) {
  const double dt = physics.dt_s();
  const double ratio = options.control_dt_s / dt;
  const int substeps = static_cast<int>(std::lround(ratio));
  if (!(options.control_dt_s > 0) || substeps < 1 || std::abs(ratio - substeps) > 1e-6) {
    throw SimError("episode: control period " + std::to_string(options.control_dt_s) +
                   " s must be a positive multiple of the physics step " + std::to_string(dt) + " s");
  }
  if (!(options.duration_s > 0) || !std::isfinite(options.duration_s)) throw SimError("episode: duration must be > 0");
  const int n = physics.ugv_count();
  EpisodeResult r;
  r.robots.resize(n);
  std::vector<bool> in_contact(n, false);
  std::vector<UgvState> states(n);
  auto measure = [&]() {
    for (int i = 0; i < n; ++i) states[i] = physics.ugv_state(physics.ugv(i));
    for (int i = 0; i < n; ++i) {
      const double c = geometry.RobotClearance(BasePose(states[i]), options.robot_shape);
      RobotMetrics& m = r.robots[i];
      m.min_clearance_m = std::min(m.min_clearance_m, c);
      bool contact = c <= 0.0;
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const double d = std::hypot(states[i].pose.x - states[j].pose.x, states[i].pose.y - states[j].pose.y);
        m.min_robot_distance_m = std::min(m.min_robot_distance_m, d);
        if (d < 2.0 * options.robot_shape.radius_m) contact = true;
      }
      if (contact && !in_contact[i]) ++m.collisions;
      in_contact[i] = contact;
    }
  };
  measure();
  UgvCommands cmd(n, {0.0, 0.0});
  if (observer) observer(physics.time_s(), states, cmd);
  const long max_steps = static_cast<long>(std::ceil(options.duration_s / dt - 1e-9));
  while (r.physics_steps < max_steps) {
    const double t = physics.time_s();
    if (done && done(t, states)) break;
    cmd = controller(t, states);
    if (static_cast<int>(cmd.size()) != n) throw SimError("episode: the controller must return one command per UGV");
    for (int i = 0; i < n; ++i) physics.SetCommand(physics.ugv(i), cmd[i].first, cmd[i].second);
    std::vector<Eigen::Vector2d> before(n);
    for (int i = 0; i < n; ++i) before[i] = {states[i].pose.x, states[i].pose.y};
    for (int k = 0; k < substeps && r.physics_steps < max_steps; ++k) {
      physics.Step();
      ++r.physics_steps;
    }
    measure();
    for (int i = 0; i < n; ++i) r.robots[i].path_length_m += (Eigen::Vector2d(states[i].pose.x, states[i].pose.y) - before[i]).norm();
    if (observer) observer(physics.time_s(), states, cmd);
  }
  r.end_time_s = physics.time_s();
  return r;
}

}  // namespace mrsim::sim
