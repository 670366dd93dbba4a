#include "planners/team/policy.h"

#include <cmath>

#include "planners/error.h"

namespace mrsim::planners::team {

Commands CombinedPolicy::Act(const Observation& obs) {
  Commands out;
  if (ugv_) out.ugvs = ugv_->Act(obs).ugvs;
  if (uav_) out.uavs = uav_->Act(obs).uavs;
  return out;
}

UavPatrol::UavPatrol(const std::vector<Route>& routes, double dt_s, const LimitCycleOptions& options) : dt_(dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0)) throw PlannerError("UavPatrol: dt_s must be > 0");
  for (const Route& r : routes) {
    nav_.emplace_back(r.waypoints_m, r.loop, options);
    nav_.back().SetStart(Eigen::Vector2d(r.start.x_m, r.start.y_m));
    state_.push_back(r.start);
  }
}

UavTrajectoryState UavPatrol::DesiredAt(int i, double t_s) const {
  LimitCycleNavigator nav = nav_[i];
  UavTrajectoryState s = state_[i];
  for (long k = steps_, target = std::lround(t_s / dt_); k < target; ++k) nav.Step(&s, dt_);
  return s;
}

Commands UavPatrol::Act(const Observation& obs) {
  // (2.1) advanced in whole physics steps: the same arithmetic whatever the
  // control period.
  const long target = std::lround(obs.t_s / dt_);
  for (; steps_ < target; ++steps_)
    for (size_t i = 0; i < nav_.size(); ++i) nav_[i].Step(&state_[i], dt_);
  Commands out;
  out.uavs.resize(nav_.size());
  for (size_t i = 0; i < nav_.size(); ++i) out.uavs[i] = {state_[i], nav_[i].HeadingRate(state_[i])};
  return out;
}

}  // namespace mrsim::planners::team
