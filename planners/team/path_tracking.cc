#include "planners/team/path_tracking.h"

#include <cmath>

#include "planners/error.h"

namespace mrsim::planners::team {

PathTrackingTeam::PathTrackingTeam(std::vector<TrackedRobot> robots, double arrival_radius_m, KanayamaGains gains)
    : robots_(std::move(robots)), arrival_radius_m_(arrival_radius_m), gains_(gains), arrived_(robots_.size(), false) {
  if (robots_.empty()) throw PlannerError("path tracking: no robots");
  if (!(arrival_radius_m > 0) || !std::isfinite(arrival_radius_m))
    throw PlannerError("path tracking: the arrival radius must be > 0");
  for (const TrackedRobot& r : robots_)
    if (r.path.empty()) throw PlannerError("path tracking: a robot has an empty path");
}

DesiredState PathTrackingTeam::Desired(int i, double t) const {
  const TimedPath& p = robots_[i].path;
  return arrived_[i] ? p.At(p.tf() + 1.0) : p.At(t);
}

Commands PathTrackingTeam::Act(const Observation& obs) {
  if (obs.ugvs.size() != robots_.size()) throw PlannerError("path tracking: one UGV per robot expected");
  Commands out;
  out.ugvs.resize(robots_.size());
  for (size_t i = 0; i < robots_.size(); ++i) {
    const Pose2& pose = obs.ugvs[i].pose;
    if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta))
      throw PlannerError("path tracking: non-finite pose of robot " + std::to_string(i));
    if (!arrived_[i] && std::hypot(pose.x - robots_[i].target.x(), pose.y - robots_[i].target.y()) < arrival_radius_m_)
      arrived_[i] = true;
    if (arrived_[i]) continue;  // stop at the target
    KanayamaGains g = gains_;
    g.v_max_mps = robots_[i].limits.v_max_mps;
    g.w_max_radps = robots_[i].limits.w_max_radps;
    const Eigen::Vector2d u = KanayamaControl(pose, robots_[i].path.At(obs.t_s), g);
    out.ugvs[i] = {u(0), u(1)};
  }
  return out;
}

}  // namespace mrsim::planners::team
