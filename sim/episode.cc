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

void Measure(const World& world, EpisodeFrame* frame) {
  frame->t_s = world.time_s();
  frame->ugvs.resize(world.ugv_count());
  for (int i = 0; i < world.ugv_count(); ++i) frame->ugvs[i] = world.state(world.ugv(i));
}

}  // namespace

void MetricsObserver::Observe(const World& world, const EpisodeFrame& frame) {
  if (!world.physics()) return;  // UGVs not simulated: nothing moves
  const std::vector<UgvState>& s = frame.ugvs;
  const int n = static_cast<int>(s.size());
  if (robots_.empty()) {
    robots_.resize(n);
    in_contact_.assign(n, false);
  } else {
    for (int i = 0; i < n; ++i) robots_[i].path_length_m += (Eigen::Vector2d(s[i].pose.x, s[i].pose.y) - last_[i]).norm();
  }
  last_.resize(n);
  for (int i = 0; i < n; ++i) last_[i] = {s[i].pose.x, s[i].pose.y};
  if (anchor_.size() != static_cast<size_t>(n)) {
    anchor_.assign(n, Eigen::Vector2d::Zero());
    anchor_clearance_.assign(n, -1.0);
  }
  for (int i = 0; i < n; ++i) {
    RobotMetrics& m = robots_[i];
    // Clearance is 1-Lipschitz in the position: a robot d from where its
    // clearance was c0 has at least c0 - d, and while that exceeds both 0
    // and the minimum so far the query cannot change either; it is skipped.
    const Eigen::Vector2d p(s[i].pose.x, s[i].pose.y);
    const double bound = anchor_clearance_[i] - (p - anchor_[i]).norm();
    bool contact = false;
    if (!(bound > 0.0 && bound >= m.min_clearance_m)) {
      const double c = world.geometry().RobotClearance(BasePose(s[i]), shape_);
      m.min_clearance_m = std::min(m.min_clearance_m, c);
      contact = c <= 0.0;
      anchor_[i] = p;
      anchor_clearance_[i] = c;
    }
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const double d = std::hypot(s[i].pose.x - s[j].pose.x, s[i].pose.y - s[j].pose.y);
      m.min_robot_distance_m = std::min(m.min_robot_distance_m, d);
      if (d < 2.0 * shape_.radius_m) contact = true;
    }
    if (contact && !in_contact_[i]) ++m.collisions;
    in_contact_[i] = contact;
  }
}

EpisodeResult RunEpisode(World& world, planners::team::TeamPolicy& policy, const EpisodeOptions& options,
                         std::span<EpisodeObserver* const> observers) {
  const double dt = world.dt_s();
  const double ratio = options.control_dt_s / dt;
  const int substeps = static_cast<int>(std::lround(ratio));
  if (!(options.control_dt_s > 0) || substeps < 1 || std::abs(ratio - substeps) > 1e-6) {
    throw SimError("episode: control period " + std::to_string(options.control_dt_s) +
                   " s must be a positive multiple of the physics step " + std::to_string(dt) + " s");
  }
  if (!(options.duration_s > 0) || !std::isfinite(options.duration_s)) throw SimError("episode: duration must be > 0");
  if (options.metrics && !options.measure) throw SimError("episode: the metrics need the measured frames");
  MetricsObserver metrics(options.robot_shape);
  std::vector<EpisodeObserver*> all;
  if (options.metrics) all.push_back(&metrics);
  all.insert(all.end(), observers.begin(), observers.end());

  EpisodeFrame frame;
  frame.commands.ugvs.assign(world.ugv_count(), {});
  Measure(world, &frame);
  for (EpisodeObserver* o : all) o->Observe(world, frame);
  EpisodeResult r;
  const long max_steps = static_cast<long>(std::ceil(options.duration_s / dt - 1e-9));
  while (r.physics_steps < max_steps) {
    bool done = false;
    for (EpisodeObserver* o : all) done = o->Done(world, frame) || done;
    if (done) break;
    if (!options.act_if || options.act_if(world)) {
      frame.commands = policy.Act(world.Observe());
      world.Apply(frame.commands);
    }
    for (int k = 0; k < substeps && r.physics_steps < max_steps; ++k) {
      world.Step();
      ++r.physics_steps;
      for (EpisodeObserver* o : all) o->ObserveStep(world);
    }
    if (options.measure) {
      Measure(world, &frame);
    } else {
      frame.t_s = world.time_s();
      frame.ugvs.clear();
    }
    for (EpisodeObserver* o : all) o->Observe(world, frame);
  }
  if (options.metrics) {
    r.robots = metrics.robots();
    r.robots.resize(world.ugv_count());
  }
  r.end_time_s = world.time_s();
  return r;
}

}  // namespace mrsim::sim
