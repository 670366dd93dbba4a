#include "planners/team/moving_target.h"

#include <algorithm>

#include "planners/error.h"

namespace mrsim::planners::team {

MovingTargetTeam::MovingTargetTeam(const MovingTargetTeamOptions& options, std::vector<MovingTargetGoal> goals,
                                   std::vector<KanayamaGains> gains, std::uint64_t seed)
    : options_(options), planner_(options.planner, options.base, goals, seed), gains_(std::move(gains)) {
  const size_t n = goals.size();
  if (gains_.size() != n) throw PlannerError("MovingTargetTeam: one set of gains per robot");
  if (!(options.planning_period_s > 0)) throw PlannerError("MovingTargetTeam: planning period must be > 0");
  active_.assign(n, true);
  plans_.resize(n);
  first_global_.resize(n);
  refs_.resize(n);
  replans_.assign(n, 0);
  last_replan_t_.assign(n, 0.0);
}

bool MovingTargetTeam::any_active() const { return std::count(active_.begin(), active_.end(), true) > 0; }

Commands MovingTargetTeam::Act(const Observation& obs) {
  const int n = static_cast<int>(active_.size());
  if (static_cast<int>(obs.ugvs.size()) != n) throw PlannerError("MovingTargetTeam: one observed robot per goal");
  if (options_.target < 0 || options_.target >= static_cast<int>(obs.targets.size()))
    throw PlannerError("MovingTargetTeam: the observation has no rendezvous target " + std::to_string(options_.target));
  const double t = obs.t_s;
  std::vector<Pose2> poses(n);
  for (int i = 0; i < n; ++i) poses[i] = obs.ugvs[i].pose;
  if (t + 1e-9 >= next_plan_t_ && any_active()) {
    const TargetObservation& target = obs.targets[options_.target];
    const TargetState ts{target.p_m, target.v_mps};
    const std::vector<bool> act = active_;
    const std::vector<GppLppPlan> step = planner_.Step(t, poses, ts, &act);
    for (int i = 0; i < n; ++i) {
      if (!step[i].planned) continue;
      if (!plans_[i].planned) first_global_[i] = step[i].global;
      plans_[i] = step[i];
      if (step[i].replanned) {  // a kept plan keeps its reference
        ++replans_[i];
        last_replan_t_[i] = t;
        refs_[i].emplace(plans_[i].local.info);
      }
    }
    ++steps_;
    next_plan_t_ += options_.planning_period_s;
  }
  Commands out;
  out.ugvs.assign(n, {});
  for (int i = 0; i < n; ++i) {
    if (!active_[i] || !refs_[i]) continue;  // arrived robots stop
    const Eigen::Vector2d u = KanayamaControl(poses[i], refs_[i]->At(t), gains_[i]);
    out.ugvs[i] = {u(0), u(1)};
  }
  return out;
}

}  // namespace mrsim::planners::team
