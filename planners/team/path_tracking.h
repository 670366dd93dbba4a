#pragma once
/// @file
/// A team that drives fixed time-stamped paths (planners/trajectory_planner.h)
/// with the Kanayama controller, as the rendezvous team drives its VMCPSO
/// plans: each robot tracks its path's reference at the mission time and
/// stops for good once its centre is within the arrival radius of its target.
/// A robot that comes to a stop after its path's end without having arrived
/// (Kanayama's law with the reference at rest cannot remove a sideways
/// error) drives to the path's end point: it turns towards it first, and
/// backs up when the point is behind it.
/// No re-planning: what a planner returned is what is driven.

#include <Eigen/Core>
#include <vector>

#include "planners/team/policy.h"
#include "planners/trajectory_planner.h"

namespace mrsim::planners::team {

struct TrackedRobot {
  TimedPath path;
  Eigen::Vector2d target{0, 0};  ///< arrival is measured against this point
  PlannerLimits limits;
};

class PathTrackingTeam final : public TeamPolicy {
 public:
  /// Throws PlannerError on an empty team, an empty path or a radius <= 0.
  PathTrackingTeam(std::vector<TrackedRobot> robots, double arrival_radius_m, KanayamaGains gains = {});
  /// One command per UGV of obs (as many as robots expected).
  Commands Act(const Observation& obs) override;
  /// The reference robot i tracks at time t (its path's end at rest once arrived).
  DesiredState Desired(int i, double t_s) const;
  bool arrived(int i) const { return arrived_[i]; }
  const TrackedRobot& robot(int i) const { return robots_[i]; }
  int size() const { return static_cast<int>(robots_.size()); }

 private:
  std::vector<TrackedRobot> robots_;
  double arrival_radius_m_;
  KanayamaGains gains_;
  std::vector<bool> arrived_;
  std::vector<bool> approach_;  ///< driving to the path's end point
};

}  // namespace mrsim::planners::team
