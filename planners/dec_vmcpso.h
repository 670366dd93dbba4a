#pragma once
/// @file
/// Decentralised VMCPSO (docs/decisions.md, thesis Algorithms 7–8): a team of robots
/// planning in a fixed order for a stationary target, and the global/local
/// path planning (GPP/LPP) loop for a moving target.

#include <Eigen/Dense>
#include <cstdint>
#include <numbers>
#include <optional>
#include <vector>

#include "planners/tracking.h"
#include "planners/vmcpso.h"

namespace mrsim::planners {

/// One robot of Algorithm 8's first sweep: `robot` at `position` in the
/// planning order plans against the paths `earlier` rebuilt from the
/// broadcasts of the robots before it, from Rng::Derive(seed, {position}).
/// PlanDecVmcpso's first sweep is this for positions 0, 1, ...; callers that
/// compare planning orders can reuse the plans of a common prefix.
PlanResult PlanDecVmcpsoRobot(const VmcpsoProblem& robot, const std::vector<TeammatePath>& earlier, size_t position,
                              const VmcpsoOptions& options, const Lgl& lgl, std::uint64_t seed);

/// Algorithm 8, stationary target: robot i (in vector order) plans with
/// VMCPSO, including the collision risk (4.29) against the paths it rebuilds
/// from the information P_j = (lambda*, x_p, x_r, t_f) broadcast by every robot
/// j < i, then broadcasts its own. Robot i draws from Rng::Derive(seed, {i}).
/// sweeps > 1 (mrsim extension): further rounds in the same order in which
/// robot i re-plans against the latest paths of all other robots, warm
/// started from its current decision, so that an earlier robot can also
/// give way; round r draws from Rng::Derive(seed, {i, r}).
std::vector<PlanResult> PlanDecVmcpso(const std::vector<VmcpsoProblem>& robots, const VmcpsoOptions& options,
                                      std::uint64_t seed,
                                      int sweeps = 1);

/// Joint refinement of conflicting pairs after Dec-VMCPSO (mrsim extension,
/// RefineConflictingPairs). Sequential planning makes the later robot of a
/// pair whose ideal paths share space-time give way alone: it trails the
/// earlier one by about the separation and arrives late by its time.
struct PairRefinementOptions {
  /// Pairs whose plans come closer than trigger_factor * separation_m at the
  /// same time are candidates...
  double trigger_factor = 1.5;
  /// ...when the later robot of the pair pays at least min_cost of (4.31)'s
  /// time term I_T |t_err| plus its risk term (default 0.1: 0.1 s late).
  double min_cost = 0.1;
  int max_pairs = 1;  ///< candidates refined, closest first
  /// Re-plans of the later robot on reference points that make it pass the
  /// conflict point this much after it does now, on time at the end.
  std::vector<double> retime_delays_s = {0.0, 0.1, 0.2, 0.3};
  /// Least distance of those reference points from the prey line, in prey
  /// lengths (HeadingReferencePoint's min_distance_factor; its own default
  /// is 0.5).
  double min_reference_distance = 0.15;
  /// Further warm starts of the joint swarm: the best pair with either
  /// robot's final time moved by each of these (one further ahead).
  std::vector<double> time_shifts_s = {-0.8, -0.4, 0.4, 0.8};
  /// Joint swarm size and iterations (0: those of the VmcpsoOptions).
  int particles = 0;
  int iterations = 0;
  /// Re-plans carry the start heading term I_S towards the start direction
  /// of the plans at hand (unless the problem has a start heading).
  bool keep_start_direction = true;
  /// Swarms of each re-plan of the later robot (0: the options' restarts).
  int retime_restarts = 8;
};

/// mrsim extension to Algorithm 8: `plans` are PlanDecVmcpso's for `robots`
/// (in planning order). Candidate pairs (a planned before b): see
/// PairRefinementOptions. In VMC (4.16) a robot's position at time t lies on
/// the ray from its reference point x_r through the prey x_p(t), so the time
/// it passes a point is fixed by x_r and t_f: with the reference point of
/// HeadingReferencePoint, b can trail a only by arriving late. So b is first
/// re-planned (against a and all others) on reference points of other
/// arrival-speed ratios, chosen so that a path ending at t_d passes the
/// conflict point (b's position at the pair's closest approach) as late as b
/// does now plus each of retime_delays_s: b behind early, on time at the
/// end. From the best of these and the plans at hand (team total J),
/// PlanVmcpsoPair optimises both robots together on those reference points,
/// warm-started from that pair and its time-shifted copies. The pair's new
/// plans are kept when the team's total J, scored as Dec-VMCPSO scores it
/// (each robot's risk against the robots planned before it), drops; every
/// returned plan is scored so. Draws from Rng::Derive(seed, {a, b, 7}).
std::vector<PlanResult> RefineConflictingPairs(const std::vector<VmcpsoProblem>& robots, std::vector<PlanResult> plans,
                                               const VmcpsoOptions& options, std::uint64_t seed,
                                               const PairRefinementOptions& pair = {});

/// Dec-VMCPSO's total J of `plans`: robot i's cost with the risk against
/// the (rebuilt) plans of robots j < i. Needs plans whose paths carry their
/// dense samples when the risk model is kSeparation (else nodes are used).
double DecVmcpsoTotalCost(const std::vector<VmcpsoProblem>& robots, const std::vector<PlanResult>& plans);

/// Algorithm 7's reachable set and boundary-point rule.
struct BoundaryOptions {
  double w_h_m = 0.10;  ///< radial step of the candidate grid
  int m_h = 10;         ///< angular divisions (m_h + 1 angles)
  int n_h = 20;         ///< radial divisions (n_h + 1 radii)
  double alpha_min_rad = -std::numbers::pi / 4;
  double alpha_max_rad = std::numbers::pi / 4;
  /// Decision (the thesis only says "closeness to the global path"): J_h is
  /// the distance, in the cost's length unit, from x_h to the point of the
  /// global path this far (arc length) ahead of the robot, plus the (4.28)
  /// obstacle penalty of x_h; candidates inside a safe radius rank last.
  double lookahead_m = 0.5;
};

/// Candidate terminal points x_h = x + w_h n (cos(alpha + theta), sin(alpha + theta)),
/// n = 1..n_h+1, alpha from alpha_min to alpha_max in m_h steps; returns the
/// one of least J_h (first on ties, loop order of Algorithm 7).
Eigen::Vector2d SetBoundaryPoint(const Pose2& pose, const Eigen::Vector2d& lookahead_point, const CostSpec& spec,
                                 const BoundaryOptions& options);

/// True when p lies in the reachable set of Algorithm 7 (the sector swept by
/// its candidate points).
bool InReachableSet(const Pose2& pose, const Eigen::Vector2d& p, const BoundaryOptions& options);

/// Point at arc length s along a planned path (dense sampling of its
/// continuous reference); the goal if the path is shorter.
Eigen::Vector2d PointAtArcLength(const PathReference& ref, double s_m);

/// Settings of the moving-target loop (thesis Sect. 4.3.2: N = 9, M = 2,
/// S = 50, iter_max = 100 for both plans).
struct MovingTargetOptions {
  VmcpsoOptions gpp{9, 50, 100, 2, 1.0};
  VmcpsoOptions lpp{9, 50, 100, 2, 1.0};
  BoundaryOptions boundary;
  /// Aim GPP at the target's predicted position at the desired arrival
  /// time (constant velocity) instead of its current position.
  bool predict_target = true;
  /// Let GPP see the obstacles. Decision: off. With N = 9 nodes over the
  /// whole distance the global plan cannot thread between buildings anyway
  /// (the thesis: "GPP cannot consider the small obstacle"), and its penalty
  /// then pushes it onto long detours that ruin the arrival time; LPP, whose
  /// nodes are dense, avoids the obstacles.
  bool gpp_obstacles = false;
  /// Within this time of t_d (or after it) the plans drop the terminal-time
  /// term and arrive as soon as possible with the terminal heading.
  double late_margin_s = 0.5;
  /// mrsim extension: at the first step the team agrees on one arrival
  /// time, the latest of the robots' t_d and of their first global plans'
  /// terminal times, so that a robot whose heading needs a longer way round
  /// does not arrive alone after the others; later, a robot whose plan to
  /// the target ends more than agreement_tolerance_s after the agreed time,
  /// and is otherwise good (all its cost but commit_cost_margin is the
  /// lateness), raises it for everyone. Off: each robot keeps its t_d.
  bool common_arrival_time = false;
  double agreement_tolerance_s = 0.25;
  /// mrsim extension (0 = off, the thesis's form: every robot follows its
  /// newest plan): a robot whose local plan already ends at the target is
  /// committed to it while it is within this distance of the plan's
  /// reference, the predicted aim point is within it of the plan's end point
  /// and the plan has not ended. A committed robot still plans every step but
  /// keeps its plan unless the new one's cost is lower by commit_cost_margin
  /// (never when late: a minimum-time cost does not compare). Following the
  /// newest of many equally good plans only adds the swarm's randomness.
  double commit_drift_m = 0.0;
  double commit_cost_margin = 0.5;  ///< in units of the (4.31) cost
  /// mrsim extension: once the target is in reach, LPP's (4.31) also
  /// carries the risk term against every teammate's latest local plan (the
  /// thesis's (4.31) has none, and robots converging on one target collide).
  bool risk_in_reach = false;
};

/// One robot's mission for the moving target.
struct MovingTargetGoal {
  double arrival_time_s = 20.0;     ///< absolute t_d
  double arrival_heading_rad = 0.0;  ///< gamma_d
  /// mrsim extension: aim at the stand-off point target - standoff_m
  /// (cos gamma_d, sin gamma_d) instead of the target itself, so that robots
  /// meeting at one point stop short of it on their arrival headings (robots
  /// cannot share the point). 0: the thesis's rule, the target itself.
  double standoff_m = 0.0;
};

/// Target state as observed at planning time.
struct TargetState {
  Eigen::Vector2d position{0, 0};
  Eigen::Vector2d velocity{0, 0};
};

/// One robot's global and local plans of one step.
struct GppLppPlan {
  bool planned = false;          ///< false for robots left out of this step
  bool replanned = true;         ///< false: the robot kept its committed plan (commit_drift_m)
  PlanResult global;
  PlanResult local;              ///< the plan the robot tracks
  bool target_in_reach = false;  ///< LPP used GPP's objective (4.31) to the target
  Eigen::Vector2d boundary_point{0, 0};
};

/// Algorithm 8 for a moving target: every call is one planning step at time
/// t for all robots. First every robot's GPP, cost (4.31) to the target with
/// t_d <- t_d - t (no risk term: (4.31) has none); then, in index order, its
/// LPP, cost (4.30) to the boundary point of Algorithm 7 with the risk
/// against the local plans of robots j < i, or, once the target (its observed
/// position) is in the reachable set, GPP's objective (4.31) to the target
/// (with the obstacles). Each plan is warm-started from the robot's previous
/// one. Random streams derive from (seed, step, robot, plan). The options'
/// mrsim extensions (common_arrival_time, commit_drift_m, risk_in_reach) are
/// off by default.
class MovingTargetPlanner {
 public:
  /// `base` carries limits, weights and the (borrowed) obstacle field.
  MovingTargetPlanner(MovingTargetOptions options, CostSpec base, std::vector<MovingTargetGoal> goals,
                      std::uint64_t seed);
  /// `active` (optional, one flag per robot) leaves robots out of the step,
  /// e.g. those that have arrived: they get no plan and broadcast none.
  std::vector<GppLppPlan> Step(double t_s, const std::vector<Pose2>& robots, const TargetState& target,
                               const std::vector<bool>* active = nullptr);
  const MovingTargetOptions& options() const { return options_; }
  /// The goals as planned (arrival times after any agreement).
  const std::vector<MovingTargetGoal>& goals() const { return goals_; }

 private:
  MovingTargetOptions options_;
  CostSpec base_;
  std::vector<MovingTargetGoal> goals_;
  std::uint64_t seed_;
  std::uint64_t step_ = 0;
  Lgl lgl_gpp_, lgl_lpp_;
  // Each robot's previous global and local decisions: warm starts.
  std::vector<Eigen::VectorXd> last_global_, last_local_;
  std::vector<GppLppPlan> last_plan_;  // each robot's latest plans
};

}  // namespace mrsim::planners
