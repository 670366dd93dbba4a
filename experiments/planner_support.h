#pragma once
/// @file
/// What `mrsim run --planner` and `mrsim exp planner-arena` share around the
/// TrajectoryPlanner interface (planners/trajectory_planner.h,
/// docs/planners.md): the registry of the `mrsim` program, a request for one
/// UGV of a compiled world, and a timed, checked plan.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "planners/trajectory_planner.h"
#include "sim/model.h"

namespace mrsim::experiments {

/// The e-puck's body radius [m]: a path point closer than this to a building
/// surface puts the body into it (TrajectoryRequest::body_tolerance_m is the
/// model's safe distance minus this).
inline constexpr double kEpuckBodyRadiusM = 0.035;

/// The planners of the `mrsim` program: vmcpso, straight-line (built in),
/// ompl-rrtstar, ompl-bitstar (planners_ompl/).
planners::PlannerRegistry DefaultPlannerRegistry();

/// registry.Make(name); an unknown name is an InputError naming `flag` and
/// the registered planners (exit 2).
std::unique_ptr<planners::TrajectoryPlanner> MakePlanner(const planners::PlannerRegistry& registry,
                                                         const std::string& name, const std::string& flag);

/// The request of UGV `ugv` of `model` from `start` (at t = 0) to `goal`:
/// the UGV's limits, the model's planner obstacle field (sim/model.h), the
/// arena as bounds and the body tolerance from the model's safe distance.
planners::TrajectoryRequest MakeTrajectoryRequest(const sim::Model& model, const sim::UgvModel& ugv,
                                                  const planners::Pose2& start, const Eigen::Vector2d& goal,
                                                  std::optional<double> arrival_time_s,
                                                  std::optional<double> arrival_heading_rad, std::uint64_t seed);

/// planners::PlanAndCheck with its wall-clock time.
struct TimedPlan {
  planners::TrajectoryPlan plan;
  double plan_time_ms = 0;
};
TimedPlan PlanTimed(planners::TrajectoryPlanner& planner, const planners::TrajectoryRequest& request);

}  // namespace mrsim::experiments
