#pragma once
/// @file
/// `mrsim exp planner-reliability` (docs/planner_reliability.md): held-out
/// single-robot trajectory problems in the `mrsim plan` format (docs/plan.md),
/// drawn by a documented generator, planned by VMCPSO presets over several
/// swarm seeds, each run compared with the best cost found for its problem.

#include <nlohmann/json.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "experiments/plan_problem.h"

namespace mrsim::experiments {

/// One generated problem and what the generator knows of it.
struct ReliabilityProblem {
  std::uint64_t seed = 0;  ///< the generator's seed
  int index = 0;           ///< problem number under that seed
  nlohmann::json json;     ///< the problem file (docs/plan.md format)
  double arena_side_m = 0;
  double shortest_path_m = 0;  ///< grid shortest path around the safe radii
};

/// The generator (docs/planner_reliability.md, "The problems"). Problem
/// `index` of `seed` from Rng::Derive(seed, {index}): a square urban arena of
/// side U(1.5, 3) m centred at the origin; round(U(2.5, 4.5) side^2)
/// buildings, each a safe circle of radius U(0.10, 0.20) m whose centre is
/// uniform over the arena less 0.1 m at each border; start and goal uniform
/// over the arena less 0.1 m, each at least 5 cm beyond every safe radius,
/// at least side/2 apart, the goal reachable (a shortest path exists on a
/// 1 cm grid, 16-connected, around the safe circles); e-puck limits v_max =
/// 0.13 m/s, w_max = 135 deg/s (Table 4.1); t_d = U(1.2, 2) x the shortest
/// path's length / v_max (so that t_d is feasible with margin);
/// gamma_d within 90 deg of the start-to-goal bearing, the last 15 cm of a
/// straight approach along it 2 cm clear; every optimiser setting left at its
/// default. Draws are repeated until a problem passes (at most 1000 times,
/// then SimError-like std::runtime_error).
ReliabilityProblem GenerateReliabilityProblem(std::uint64_t seed, int index);

/// A planner preset of the experiment: a name and what it changes in the
/// problem's optimiser options.
struct ReliabilityPlanner {
  std::string name;
  /// "thesis": Algorithm 5 as printed (one swarm, no polish, the problem's
  /// S and iterations); "default": the options `mrsim plan` uses;
  /// "previous": those without exact terminal conditions (mrsim plan's
  /// defaults before them);
  /// "swarm:S:I:R:P:G": S particles, I iterations, R swarms, P polish steps,
  /// G = 1 to seed the first swarm with the grid-path guess; "exact:A:F":
  /// the default with A pinned attempts and F swarms of the full search.
  static bool Known(const std::string& name);
  void Apply(planners::VmcpsoOptions* options) const;
};

/// One (problem, planner, seed) run.
struct ReliabilityRun {
  int problem = 0;
  int planner = 0;
  std::uint64_t seed = 0;
  double cost = 0;
  double t_err_s = 0;
  bool feasible = false;  ///< nodes and segments clear, limits met (as `mrsim plan` reports)
  double plan_time_ms = 0;
  long evaluations = 0;
};

/// Shares of the runs of one planner against the per-problem reference
/// (the best J over every seed and planner of that problem).
struct ReliabilitySummary {
  std::string planner;
  int runs = 0;
  double within_cost = 0;   ///< share with J <= (1 + rel_tol) J_ref
  double within_cost_abs = 0;  ///< share with J <= (1 + rel_tol) J_ref + abs_tol
  double within_time = 0;   ///< share with |t_err| <= time_tol
  double feasible = 0;      ///< share reported feasible
  double median_plan_ms = 0;
  double median_cost_ratio = 0;  ///< median of J / J_ref
  double worst_cost_ratio = 0;
  double median_evaluations = 0;
};

/// Reference J per problem and the summary per planner. `runs` may be in
/// any order; `planners` names the planner indices.
std::vector<ReliabilitySummary> SummariseReliability(const std::vector<ReliabilityRun>& runs,
                                                      const std::vector<std::string>& planners, int problems,
                                                      double rel_tol, double time_tol_s, double abs_tol,
                                                      std::vector<double>* reference = nullptr);

}  // namespace mrsim::experiments
