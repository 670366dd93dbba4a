#include "planners/team/path_tracking.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "planners/error.h"

namespace mrsim::planners::team {
namespace {

constexpr double kApproachGain = 1.0;      // [1/s]: speed per metre of distance to the end point
constexpr double kApproachTurnGain = 4.0;  // [1/s]: turn rate per radian of bearing error
constexpr double kApproachDoneM = 0.001;   // closer than this to the end point: hold still
constexpr double kStalledMps = 0.002;      // Kanayama's speed below this after the path's end: stalled

}  // namespace

PathTrackingTeam::PathTrackingTeam(std::vector<TrackedRobot> robots, double arrival_radius_m, KanayamaGains gains)
    : robots_(std::move(robots)), arrival_radius_m_(arrival_radius_m), gains_(gains), arrived_(robots_.size(), false), approach_(robots_.size(), false) {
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
    const TimedPath& path = robots_[i].path;
    // Past the path's end the reference is at rest, and Kanayama's law then
    // only drives along the robot's heading: a sideways error stays. A robot
    // that has come to a stop there without arriving drives to the end
    // point instead (turn towards it, a speed that falls with the distance
    // and with the bearing error, backwards if the point is behind).
    if (!approach_[i]) {
      const Eigen::Vector2d u = KanayamaControl(pose, path.At(obs.t_s), g);
      if (!(obs.t_s >= path.tf() && std::abs(u(0)) < kStalledMps)) {
        out.ugvs[i] = {u(0), u(1)};
        continue;
      }
      approach_[i] = true;
    }
    const TimedState& end = path.states().back();
    const double dx = end.x_m - pose.x, dy = end.y_m - pose.y;
    const double dist = std::hypot(dx, dy);
    double bearing = WrapAngle(std::atan2(dy, dx) - pose.theta);
    double dir = 1.0;
    if (std::abs(bearing) > std::numbers::pi / 2) {  // behind: back up towards it
      bearing = WrapAngle(bearing + std::numbers::pi);
      dir = -1.0;
    }
    const double v = dir * std::min(g.v_max_mps, kApproachGain * dist) * std::max(0.0, std::cos(bearing));
    const double w = std::clamp(kApproachTurnGain * bearing, -g.w_max_radps, g.w_max_radps);
    out.ugvs[i] = {dist > kApproachDoneM ? v : 0.0, dist > kApproachDoneM ? w : 0.0};
  }
  return out;
}

}  // namespace mrsim::planners::team
