#pragma once
/// @file
/// The `mrsim plan` problem format (JSON, documented in docs/plan.md) and its
/// result, between files and the planning library.

#include <nlohmann/json.hpp>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "planners/clearance.h"
#include "planners/error.h"
#include "planners/vmcpso.h"

namespace mrsim::experiments {

/// Bad input: the message names the file and the field; the CLI exits 2.
class InputError : public Error {
 public:
  explicit InputError(const std::string& what) : Error(what) {}
};

/// Documented maxima of a plan problem (docs/plan.md, "Limits"): larger
/// values are refused as bad input, so that no problem file can plan for
/// hours or exhaust memory.
struct PlanLimits {
  int max_nodes = 100;          ///< N (the thesis uses 24).
  int max_particles = 10000;    ///< S (Table 4.1: 200).
  int max_iterations = 10000;   ///< iter_max (Table 4.1: 150).
  int max_harmonics = 50;       ///< M (Table 4.1: 4).
  int max_restarts = 100;
  int max_polish_iterations = 10000;
  double max_amplitude = 100;   ///< A (Table 4.1: 1).
  /// restarts x (particles x iterations + polish_iterations x (3 nodes + 12))
  /// x (nodes + 1): about a minute of planning
  /// (Table 4.1's 200 x 150 x 25 = 7.5e5 takes about 0.1 s).
  double max_work = 5e8;
  int max_obstacles = 10000;
  int max_teammates = 100;
  int max_teammate_nodes = 100000;  ///< Summed over all teammates.
  double max_speed_mps = 100;       ///< v_max.
  double max_turn_deg_s = 36000;    ///< w_max_deg.
  double max_weight = 1e12;         ///< Any cost weight.
};

/// `mrsim plan`'s optimiser settings where a problem gives none and they
/// differ from the thesis's Algorithm 5 with Table 4.1 (docs/planner_reliability.md):
/// S = 160 instead of 200, 30 polish steps of gBest, the grid-path guess
/// in the initial swarm, and (4.31)'s terminal conditions met by
/// construction (VmcpsoOptions::exact_terminal) with up to 8 pinned
/// searches, then 4 full swarms and a local swarm of 300 iterations when
/// none meets them, and every polish slid along the safe radii it touches
/// (VmcpsoOptions::slide_polish). The thesis's
/// algorithm: "particles": 200, "polish_iterations": 0, "path_guess": false,
/// "exact_terminal": false.
struct PlanDefaults {
  int particles = 160;
  int restarts = 1;
  int polish_iterations = 30;
  bool path_guess = true;
  bool dense_obstacles = false;
  bool exact_terminal = true;
  double stop_cost = 1e-9;
  int pinned_attempts = 8;
  int fallback_restarts = 4;
  int local_iterations = 300;
  bool slide_polish = true;
};
inline constexpr PlanDefaults kPlanDefaults{};

/// A parsed planning problem. `problem.cost.obstacles` points into `obstacles`.
struct PlanProblem {
  planners::VmcpsoProblem problem;
  planners::VmcpsoOptions options;
  std::unique_ptr<planners::SafeRadiusObstacles> obstacles;
};

/// Parses a problem from JSON text; `source` names it in messages. Checks
/// every field (type, finite, range) and that start and goal are outside every
/// obstacle's safe radius. Throws InputError.
PlanProblem ParsePlanProblem(const std::string& text, const std::string& source);

/// Reads and parses a problem file. Throws InputError.
PlanProblem LoadPlanProblem(const std::string& path);

/// Smallest margin [m] between a straight segment joining consecutive nodes of
/// `path` and an obstacle's safe radius (negative: a segment enters it);
/// +infinity without obstacles. The planner checks nodes only; `mrsim plan`
/// reports a path feasible only when its segments are clear as well.
double SegmentMargin(const planners::VmcPath& path, const planners::SafeRadiusObstacles& obstacles);

/// The result JSON of `mrsim plan`.
nlohmann::json PlanResultToJson(const planners::PlanResult& r, double plan_time_ms);

/// Plans `pp` with VMCPSO from Rng(seed) and returns what `mrsim plan`
/// prints: PlanResultToJson with the segment check in `violations` and
/// `feasible`, and `seed`. Throws std::runtime_error naming `source` when the
/// cost or a node comes out non-finite (a failed plan, exit 1).
nlohmann::json SolvePlanProblem(const PlanProblem& pp, std::uint64_t seed, const std::string& source);

}  // namespace mrsim::experiments
