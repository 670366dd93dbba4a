#pragma once
/// @file
/// The single-robot trajectory planner interface (docs/planners.md): a
/// request (start pose, goal, optional terminal time t_d and heading gamma_d,
/// the robot's limits and the obstacle field) in, a time-stamped path out;
/// a registry of planners by name; the check every returned path passes
/// before a robot drives it; the time scaling shared by planners that
/// produce a geometric path. VMCPSO (thesis Algorithm 5) and a straight-line
/// baseline are the built-in planners; outside libraries (planners_ompl/,
/// examples/custom_planner/) add their own to a registry.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "planners/clearance.h"
#include "planners/tracking.h"
#include "planners/vmcpso.h"

namespace mrsim::planners {

/// A unicycle's limits: |v| <= v_max, |w| <= w_max.
struct PlannerLimits {
  double v_max_mps = 0.13;
  double w_max_radps = 2.356194490192345;  ///< 135 deg/s
};

/// One planning problem. Times are absolute (mission clock).
struct TrajectoryRequest {
  Pose2 start;              ///< measured pose at t0_s
  double t0_s = 0.0;
  Eigen::Vector2d goal{0, 0};
  std::optional<double> arrival_time_s;       ///< t_d; absent: as early as possible
  std::optional<double> arrival_heading_rad;  ///< gamma_d; absent: any heading
  PlannerLimits limits;
  /// Borrowed; null: no obstacles. Margin(x, y) >= 0 respects the safe distance.
  const ClearanceField* obstacles = nullptr;
  /// Workspace rectangle (sampling planners draw states in it).
  Eigen::Vector2d bounds_min{-1, -1}, bounds_max{1, 1};
  /// A path point whose Margin is below -body_tolerance_m puts the robot's
  /// body into an obstacle (the field's safe distance minus the body radius):
  /// CheckTrajectory rejects such a path.
  double body_tolerance_m = 0.025;
  std::uint64_t seed = 1;  ///< for stochastic planners
};

/// One sample of a time-stamped path.
struct TimedState {
  double t_s = 0, x_m = 0, y_m = 0, theta_rad = 0;
  double v_mps = 0, w_radps = 0;  ///< feed-forward speed and turn rate from this sample on
};

/// A time-stamped path, samples in increasing time. At(t) interpolates
/// linearly (the heading along the shorter arc); before the first sample it
/// is the start at rest, after the last the end at rest.
class TimedPath {
 public:
  TimedPath() = default;
  explicit TimedPath(std::vector<TimedState> states) : states_(std::move(states)) {}
  const std::vector<TimedState>& states() const { return states_; }
  bool empty() const { return states_.empty(); }
  double t0() const { return states_.front().t_s; }
  double tf() const { return states_.back().t_s; }
  DesiredState At(double t_s) const;
  double Length() const;  ///< sum of the straight segments between samples [m]

 private:
  std::vector<TimedState> states_;
};

/// What a planner returns. A planner that finds nothing returns ok = false
/// and says why; it throws only on a malformed request.
struct TrajectoryPlan {
  bool ok = false;
  std::string failure;  ///< why not, when !ok
  TimedPath path;
};

class TrajectoryPlanner {
 public:
  virtual ~TrajectoryPlanner() = default;
  virtual TrajectoryPlan Plan(const TrajectoryRequest& request) = 0;
};

/// Planners by name. Factories make a fresh planner per use.
class PlannerRegistry {
 public:
  using Factory = std::function<std::unique_ptr<TrajectoryPlanner>()>;
  /// Throws PlannerError on an empty or duplicate name or an empty factory.
  void Add(const std::string& name, const std::string& description, Factory factory);
  bool Has(const std::string& name) const { return entries_.count(name) > 0; }
  /// Throws PlannerError naming the registered planners when `name` is unknown.
  std::unique_ptr<TrajectoryPlanner> Make(const std::string& name) const;
  std::vector<std::string> Names() const;  ///< sorted
  const std::string& Description(const std::string& name) const;

 private:
  struct Entry {
    std::string description;
    Factory factory;
  };
  std::map<std::string, Entry> entries_;
};

/// Adds "vmcpso" (VmcpsoTrajectoryPlanner with the rendezvous mission's
/// settings) and "straight-line" (StraightLinePlanner).
void RegisterBuiltinPlanners(PlannerRegistry* registry);

/// Empty when `path` is drivable for `request`, else one sentence saying what
/// is wrong and where: fewer than 2 samples, a non-finite value, times not
/// increasing, a first sample not at the start or before t0, a last sample
/// not at the goal, or a point (checked every 5 mm along the path) with the
/// robot's body inside an obstacle (request.body_tolerance_m).
std::string CheckTrajectory(const TrajectoryRequest& request, const TimedPath& path);

/// planner.Plan(request), then CheckTrajectory; an exception other than a
/// PlannerError (a plug-in's own failure) and a failed check become
/// ok = false with the reason. A PlannerError (bad request) propagates.
TrajectoryPlan PlanAndCheck(TrajectoryPlanner& planner, const TrajectoryRequest& request);

/// Closest approach [m] of the two robots' centres when each drives its
/// path (at rest at its first sample before it starts and at its last after
/// it ends). Exact for the linear interpolation of TimedPath::At: between
/// consecutive sample times of either path both move on straight lines, and
/// the minimum distance on each such piece is found in closed form.
/// Infinity if either path is empty.
double ClosestApproach(const TimedPath& a, const TimedPath& b);

/// A plan kept clear of teammates that planned before (prioritised planning).
struct SeparatedPlan {
  TrajectoryPlan plan;
  double closest_m = 0;  ///< closest approach to any teammate (infinity without teammates)
  int attempts = 0;      ///< planner calls made
};
/// Plans `request` with PlanAndCheck until its path keeps `separation_m`
/// (centre to centre) from every path of `teammates`: attempt 1 uses
/// request.seed, attempt k > 1 the seed Rng::Derive(request.seed, {k}), so a
/// stochastic planner proposes another path. Returns the first clear plan;
/// after `attempts` calls, the checked plan that came closest to clear
/// (largest closest approach); a plan that is not ok only if no attempt
/// gave a drivable path. A planner that returns the same path for another
/// seed (a deterministic one) is not asked again.
SeparatedPlan PlanClearOfTeammates(TrajectoryPlanner& planner, const TrajectoryRequest& request,
                                   const std::vector<TimedPath>& teammates, double separation_m, int attempts);

/// Time scaling of a geometric path (poses in order, headings included):
/// segment k lasts max(|ds_k| / v, |dtheta_k| / w_max), so turning on the
/// spot is allowed; v = v_max when arrival_time_s is absent or not reachable
/// (then the path arrives as early as it can), else the speed in (0, v_max]
/// at which the path ends at arrival_time_s (bisection, 1e-9 relative).
/// Throws PlannerError on fewer than 2 poses, non-finite values or limits <= 0.
TimedPath TimeScalePath(const std::vector<Pose2>& poses, const PlannerLimits& limits, double t0_s,
                        std::optional<double> arrival_time_s);

/// VMCPSO (Algorithm 5) behind the interface: one swarm run per restart,
/// the start heading as (the mrsim extension's) I_S term; the exact path
/// reference sampled every sample_dt_s. When gamma_d is given and the single
/// VMC path misses it by more than 10 deg (a VMC path cannot turn back much
/// beyond 90 deg from its prey line), routes through a via point w = goal -
/// rho (cos gamma_d, sin gamma_d), rho = 5 and 8 turning radii (v_max /
/// w_max), are planned too: VMCPSO start -> w keeping 0.6 rho from the goal,
/// a turn on the spot at w, the straight line to the goal, time-scaled to
/// t_d. The route of least I_T |t_err| + I_A |gamma_err| (4.31) that passes
/// CheckTrajectory wins (docs/planners.md).
class VmcpsoTrajectoryPlanner final : public TrajectoryPlanner {
 public:
  VmcpsoTrajectoryPlanner(VmcpsoOptions options, CostWeights weights, double sample_dt_s = 0.01);
  TrajectoryPlan Plan(const TrajectoryRequest& request) override;
  /// The VMCPSO result of the last Plan's single path (for reports).
  const PlanResult& last() const { return last_; }

 private:
  // One VMCPSO path start -> goal (obstacles may be null).
  TrajectoryPlan PlanLeg(const Pose2& start, double t0_s, const Eigen::Vector2d& goal,
                         std::optional<double> arrival_time_s, std::optional<double> arrival_heading_rad,
                         const PlannerLimits& limits, const ClearanceField* obstacles, std::uint64_t seed);
  // start -> via (VMCPSO, any heading, clear of the goal), a turn on the
  // spot to face the goal, then the straight line (straight: via lies on
  // gamma_d's line) or a second VMCPSO path that arrives on gamma_d.
  TrajectoryPlan PlanVia(const TrajectoryRequest& r, const Eigen::Vector2d& via, bool straight, std::uint64_t seed);
  VmcpsoOptions options_;
  CostWeights weights_;
  double sample_dt_s_;
  PlanResult last_;
};

/// Baseline: turn on the spot to face the goal, drive the straight line,
/// time-scaled to arrive at t_d when that is feasible. Ignores obstacles
/// and gamma_d (CheckTrajectory rejects its path when the line is blocked).
class StraightLinePlanner final : public TrajectoryPlanner {
 public:
  TrajectoryPlan Plan(const TrajectoryRequest& request) override;
};

}  // namespace mrsim::planners
