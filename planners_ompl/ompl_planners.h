#pragma once
/// @file
/// OMPL's RRT* and BIT* behind mrsim's TrajectoryPlanner interface
/// (docs/planners.md). A separate library (mrsim_planners_ompl) so that the
/// core planners stay on Eigen alone. Both plan on OMPL's Dubins state space
/// with the turning radius v_max / w_max, so a path that turns at that radius
/// at full speed meets the turn-rate limit and the goal heading gamma_d is
/// met exactly; the shortest path found is then time-scaled
/// (planners::TimeScalePath) to end at t_d when t_d is reachable at v_max,
/// else as early as possible.

#include <string>

#include "planners/trajectory_planner.h"

namespace mrsim::planners_ompl {

enum class OmplAlgorithm { kRrtStar, kBitStar };

/// The planning budget. The search stops at whichever comes first: the
/// iteration count (which keeps a run reproducible for a given seed order)
/// or the wall-clock cap. What is returned is the best exact solution then.
struct OmplBudget {
  unsigned iterations = 0;       ///< 0: the algorithm's default (OmplDefaultBudget)
  double time_cap_s = 5.0;       ///< wall-clock cap [s]
  double goal_tolerance_m = 0.005;  ///< Dubins distance at which the goal counts as reached
  /// Collision probes along a motion, as a distance [m].
  double check_resolution_m = 0.005;
};

/// The default budgets: RRT* 500 iterations, BIT* 1000 (each a call of the
/// termination condition: RRT* checks it once per sample, BIT* once per
/// iteration of its search); a 5 s wall-clock cap. On the rendezvous world
/// these take about 2 s (RRT*) and 1 s (BIT*) on one core (docs/planners.md).
OmplBudget OmplDefaultBudget(OmplAlgorithm algorithm);

class OmplTrajectoryPlanner final : public planners::TrajectoryPlanner {
 public:
  explicit OmplTrajectoryPlanner(OmplAlgorithm algorithm, OmplBudget budget);
  explicit OmplTrajectoryPlanner(OmplAlgorithm algorithm) : OmplTrajectoryPlanner(algorithm, OmplDefaultBudget(algorithm)) {}
  planners::TrajectoryPlan Plan(const planners::TrajectoryRequest& request) override;
  /// Cost (Dubins length) of the last solution and the iterations it used.
  double last_length_m() const { return last_length_m_; }
  unsigned last_iterations() const { return last_iterations_; }

 private:
  OmplAlgorithm algorithm_;
  OmplBudget budget_;
  double last_length_m_ = 0;
  unsigned last_iterations_ = 0;
};

/// Adds "ompl-rrtstar" and "ompl-bitstar" with the default budgets.
void RegisterOmplPlanners(planners::PlannerRegistry* registry);

/// OMPL's version string (for `mrsim --version`).
std::string OmplVersion();

}  // namespace mrsim::planners_ompl
