#pragma once
/// @file
/// The moving-target rendezvous team (thesis Sect. 4.2 and 4.3.2, Algorithm 8
/// with GPP/LPP and Algorithm 7): every planning period the robots that have
/// not arrived plan a global path (4.31) to the target's predicted position
/// and a local path (4.30) to Algorithm 7's boundary point (or (4.31) once
/// the target is in reach) with planners::MovingTargetPlanner; between plans
/// each robot tracks its local plan's exact reference with the Kanayama
/// controller. The mission marks robots arrived (MarkArrived); arrived
/// robots stop and leave the planning.

#include <cstdint>
#include <optional>
#include <vector>

#include "planners/dec_vmcpso.h"
#include "planners/team/policy.h"
#include "planners/tracking.h"

namespace mrsim::planners::team {

struct MovingTargetTeamOptions {
  MovingTargetOptions planner;  ///< The loop's options (Algorithm 8 as printed by default).
  CostSpec base;                ///< Limits, weights and the borrowed obstacle field.
  double planning_period_s = 0.5;
  int target = 0;               ///< Index of the rendezvous target in Observation::targets.
};

class MovingTargetTeam final : public TeamPolicy {
 public:
  /// One goal and one (v_max, w_max) pair per robot. Throws PlannerError on
  /// mismatched sizes or a period <= 0.
  MovingTargetTeam(const MovingTargetTeamOptions& options, std::vector<MovingTargetGoal> goals,
                   std::vector<KanayamaGains> gains, std::uint64_t seed);
  Commands Act(const Observation& obs) override;

  /// Robot i has arrived: it stops and plans no more.
  void MarkArrived(int i) { active_[i] = false; }
  bool active(int i) const { return active_[i]; }
  bool any_active() const;
  /// The latest plans of robot i (planned == false before its first).
  const GppLppPlan& plan(int i) const { return plans_[i]; }
  /// The global plan of robot i's first planning step (what it set out with).
  const PlanResult& first_global(int i) const { return first_global_[i]; }
  /// The reference robot i tracks (none before its first plan).
  const std::optional<PathReference>& reference(int i) const { return refs_[i]; }
  int replans(int i) const { return replans_[i]; }
  double last_replan_time_s(int i) const { return last_replan_t_[i]; }
  /// Planning steps taken so far.
  int planning_steps() const { return steps_; }
  const MovingTargetPlanner& planner() const { return planner_; }

 private:
  MovingTargetTeamOptions options_;
  MovingTargetPlanner planner_;
  std::vector<KanayamaGains> gains_;
  std::vector<bool> active_;
  std::vector<GppLppPlan> plans_;
  std::vector<PlanResult> first_global_;
  std::vector<std::optional<PathReference>> refs_;
  std::vector<int> replans_;
  std::vector<double> last_replan_t_;
  double next_plan_t_ = 0;
  int steps_ = 0;
};

}  // namespace mrsim::planners::team
