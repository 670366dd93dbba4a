#include "experiments/planner_support.h"

#include <chrono>

#include "experiments/plan_problem.h"
#include "planners/error.h"
#include "planners_ompl/ompl_planners.h"

namespace mrsim::experiments {

planners::PlannerRegistry DefaultPlannerRegistry() {
  planners::PlannerRegistry r;
  planners::RegisterBuiltinPlanners(&r);
  planners_ompl::RegisterOmplPlanners(&r);
  return r;
}

std::unique_ptr<planners::TrajectoryPlanner> MakePlanner(const planners::PlannerRegistry& registry,
                                                         const std::string& name, const std::string& flag) {
  try {
    return registry.Make(name);
  } catch (const planners::PlannerError& e) {
    throw InputError(flag + ": " + e.what());
  }
}

planners::TrajectoryRequest MakeTrajectoryRequest(const sim::Model& model, const sim::UgvModel& ugv,
                                                  const planners::Pose2& start, const Eigen::Vector2d& goal,
                                                  std::optional<double> arrival_time_s,
                                                  std::optional<double> arrival_heading_rad, std::uint64_t seed) {
  planners::TrajectoryRequest r;
  r.start = start;
  r.goal = goal;
  r.arrival_time_s = arrival_time_s;
  r.arrival_heading_rad = arrival_heading_rad;
  r.limits = {ugv.def.v_max_mps, ugv.def.w_max_radps};
  r.obstacles = &model.planner_sdf();
  r.bounds_min = model.def().arena_min_m;
  r.bounds_max = model.def().arena_max_m;
  r.body_tolerance_m = model.options().sdf_safe_distance_m - kEpuckBodyRadiusM;
  r.seed = seed;
  return r;
}

TimedPlan PlanTimed(planners::TrajectoryPlanner& planner, const planners::TrajectoryRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  TimedPlan out;
  out.plan = planners::PlanAndCheck(planner, request);
  out.plan_time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace mrsim::experiments
