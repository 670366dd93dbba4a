#pragma once
/// @file
/// `mrsim exp planner-arena` (docs/planners.md): generated urban worlds, one
/// single-robot problem (start pose, goal, t_d, gamma_d) per world and seed,
/// every planner plans it, the plan is checked and then driven in Bullet (or
/// kinematic) physics through the Kanayama controller; one results row per
/// planner and problem.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>

#include "planners/trajectory_planner.h"
#include "sim/model.h"
#include "sim/physics.h"

namespace mrsim::experiments {

/// One arena problem: a world with its e-puck at the start pose.
struct ArenaProblem {
  std::uint64_t world_seed = 0;
  int seed = 0;
  std::shared_ptr<const sim::Model> model;  ///< shared: read by every planner's run
  planners::Pose2 start;
  Eigen::Vector2d goal{0, 0};
  double arrival_time_s = 0;     ///< t_d
  double arrival_heading_rad = 0;  ///< gamma_d
  std::uint64_t planner_seed = 0;  ///< the same for every planner
};

/// The generator (docs/planners.md "Planner arena"). World `world_seed`:
/// sim::GenerateUrbanWorld on a 2 m x 2 m arena with 6..13 buildings (boxes
/// and cylinders), drawn from Rng::Derive(world_seed, {0}). Problem `seed` of
/// that world, from Rng::Derive(world_seed, {1, seed}): start and goal
/// uniform over the arena less 0.15 m at each border, each at least 4 cm
/// beyond the planners' safe distance from every building (rejection
/// sampling), at least 1 m apart; start heading and gamma_d uniform in
/// [-pi, pi); t_d = U(1.5, 2.2) |goal - start| / v_max. Throws SimError if
/// no such points are found in 100 000 draws.
ArenaProblem GenerateArenaProblem(std::uint64_t world_seed, int seed, const std::string& models_dir);

/// One planner on one problem.
struct ArenaResult {
  bool plan_ok = false;
  std::string failure;  ///< why the plan failed (PlanAndCheck), empty when ok
  double plan_time_ms = 0;
  double planned_length_m = 0;
  bool planned_arrival = false, executed_arrival = false;
  double planned_t_err_abs_s = 0, executed_t_err_abs_s = 0;
  double planned_heading_err_deg = 0, executed_heading_err_deg = 0;
  int collisions = 0;
  double min_clearance_m = 0;
  /// A checked plan that was driven to the goal without a collision.
  bool success() const { return plan_ok && executed_arrival && collisions == 0; }
};

/// Plans `problem` with `planner` (timed, PlanAndCheck) and, when the plan
/// passes, drives it. Arrival is measured as `mrsim run` measures it: the
/// goal is the stand-off point standoff_m before a virtual target on
/// gamma_d (target = goal + standoff_m (cos gamma_d, sin gamma_d)), and the
/// robot has arrived when its centre comes within standoff_m + 3 mm of that
/// target (run_support.h's rule, on the plan and on the execution), and stops.
ArenaResult RunArenaProblem(const ArenaProblem& problem, planners::TrajectoryPlanner& planner,
                            sim::PhysicsBackend physics, double standoff_m = 0.15);

}  // namespace mrsim::experiments
