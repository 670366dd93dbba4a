#pragma once
/// @file
/// The integrated engagement team of thesis Ch. 5 (Sect. 5.1, 5.5;
/// docs/engagement.md): every planning period (0.5 s) the live robots
/// auction the live threats the C2 vehicle knows with CBBA (L_t = 3, the
/// scoring matrix M), each robot whose option has terminated gets a new one
/// from a BehaviourPolicy, the robots with somewhere to go plan with
/// Dec-VMCPSO's minimum-time cost (4.30) (N = 10 LGL nodes, 10 particles,
/// 150 iterations; Algorithm 8, each robot's risk against the robots planned
/// before it) and then track their paths with the Kanayama controller every
/// control period. A robot in Engagement may fire at its first task; in the
/// other options it holds fire.
///
/// The C2 side of the team keeps one visibility map (2.12)–(2.14) per known
/// threat on a sampled signed-distance grid and the common map (2.15) of the
/// live ones, from which Concealment takes its hiding places.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "planners/cbba.h"
#include "planners/clearance.h"
#include "planners/team/behaviours.h"
#include "planners/team/policy.h"
#include "planners/tracking.h"
#include "planners/visibility.h"
#include "planners/vmcpso.h"

namespace mrsim::planners::team {

/// The visibility maps of the known threats (the C2's, Sect. 2.4).
class ThreatVisibility {
 public:
  /// Samples `obstacles` (borrowed only here) at cell_m over [lo, hi].
  ThreatVisibility(const SdfGrid& obstacles, Eigen::Vector2d lo, Eigen::Vector2d hi, double cell_m);
  /// Brings the maps up to date with the known threats (a map per id,
  /// computed once; recomputed if its threat's estimate moved by more than a
  /// cell) and rebuilds the common map of the live ones. `jobs` threads
  /// compute new maps (the maps do not depend on the count).
  void Update(const std::vector<ThreatObservation>& known, int jobs = 1);
  /// (2.15): 1 where a live known threat sees the cell, 0 where none does.
  const std::vector<std::uint8_t>& common() const { return common_; }
  const SdfGrid& grid() const { return sdf_; }
  /// Threat `id`'s map, or null if it has none.
  const VisibilityMap* map(int id) const;
  /// Whether the cell containing p, and every cell within margin_m of it,
  /// is hidden from every live known threat.
  bool Hidden(const Eigen::Vector2d& p_m, double margin_m = 0) const;
  /// Whether known threat `id` sees p (its map; false without one).
  bool Sees(int id, const Eigen::Vector2d& p_m) const;
  /// The centre of the free cell (signed distance >= clearance_m) nearest
  /// to p that is Hidden with margin_m; nullopt if none.
  std::optional<Eigen::Vector2d> NearestHidden(const Eigen::Vector2d& p_m, double clearance_m,
                                               double margin_m = 0) const;

 private:
  // Whether every cell within k cells of (i, j) is hidden.
  bool HiddenAround(int i, int j, int k) const;
  int MarginCells(double margin_m) const;

  SdfGrid sdf_;
  std::vector<VisibilityMap> maps_;  // by known-threat id
  std::vector<Eigen::Vector2d> at_;  // the vantage each map was computed from
  std::vector<std::uint8_t> has_, alive_;
  std::vector<std::uint8_t> common_;
};

struct EngagementTeamOptions {
  double planning_period_s = 0.5;  ///< CBBA and Dec-VMCPSO period (Sect. 5.5).
  /// Sect. 5.5: N = 10 LGL nodes, 10 candidate PCP vectors, 150 iterations.
  VmcpsoOptions vmcpso{10, 10, 150, 2, 1.0};
  CostWeights weights;
  KanayamaGains gains;
  int max_tasks = 3;                                  ///< L_t
  Eigen::Matrix3d scoring = Eigen::Matrix3d::Ones();  ///< M
  EngagementRules rules;
  std::optional<Eigen::Vector2d> goal_m;  ///< x_goal; without it Move to the goal stays.
  /// Engagement drives at this fraction of v_max (Sect. 5.1: one tenth).
  double engagement_speed_fraction = 0.1;
  /// Engagement and Move to the target aim at the point this fraction of
  /// the robot's attack range short of the threat, on the line to it.
  double standoff_fraction = 0.5;
  double arrive_radius_m = 0.02;  ///< Closer than this to its aim a robot stops.
  double visibility_cell_m = 0.02;
  /// Concealment looks for cells with at least this clearance to obstacles.
  double hide_clearance_m = 0.06;
  /// ...and every cell within this distance hidden too (a robot stopping a
  /// little off the cell stays out of sight).
  double hide_margin_m = 0.05;
  int max_option_steps = 20;  ///< (5.45)
  /// mrsim decision (docs/engagement.md): at a planning step a robot whose
  /// aim and speed limit are unchanged, whose plan has not ended and which
  /// is within this distance of its reference keeps its plan (the others
  /// plan against it); 0: every robot re-plans every period, as Sect. 5.5
  /// prints it.
  double keep_plan_drift_m = 0.02;
  int jobs = 1;               ///< Threads for new visibility maps.
};

/// One decision: at t_s robot `robot` started `option`.
struct OptionDecision {
  double t_s = 0;
  int robot = 0;
  Option option = Option::kStandby;
};

class EngagementTeam final : public TeamPolicy {
 public:
  /// `obstacles` (borrowed, must outlive the team) is the planners' signed
  /// distance field over the arena [lo, hi]; `behaviour` (borrowed) chooses
  /// the options; robot i's v_max, w_max are `v_max[i]`, `w_max[i]`.
  /// Throws PlannerError on bad options.
  EngagementTeam(const SdfGrid* obstacles, Eigen::Vector2d lo, Eigen::Vector2d hi, EngagementTeamOptions options,
                 BehaviourPolicy* behaviour, std::vector<double> v_max, std::vector<double> w_max, std::uint64_t seed);
  Commands Act(const Observation& obs) override;
  /// The episode is over: one last SMDP step report (SmdpStep::final) to
  /// the behaviour policy for every robot alive at the last planning step,
  /// with the first tasks of the last auction, then EndStep. Changes nothing
  /// the team does.
  void FinalStep(const Observation& obs);

  const EngagementTeamOptions& options() const { return options_; }
  /// Robot i's current option (Standby before the first decision).
  Option option(int i) const { return option_[i]; }
  /// Robot i's CBBA path (known-threat ids, path order) of the last auction.
  const std::vector<int>& cbba_path(int i) const { return paths_[i]; }
  /// Robot i's current plan (null if it is holding).
  const PlanResult* plan(int i) const { return has_plan_[i] ? &plans_[i] : nullptr; }
  /// Where robot i is heading (its aim), if anywhere.
  const std::optional<Eigen::Vector2d>& aim(int i) const { return aim_[i]; }
  /// Every decision so far, in time order.
  const std::vector<OptionDecision>& decisions() const { return decisions_; }
  /// Features of robot i at the last planning step.
  const RobotFeatures& features(int i) const { return features_[i]; }
  const ThreatVisibility& visibility() const { return visibility_; }
  int planning_steps() const { return planning_steps_; }

 private:
  void PlanningStep(const Observation& obs);
  RobotFeatures Features(const Observation& obs, int i, int first) const;
  // The SmdpStep report of robot i (first task target_id) at obs.
  SmdpStep Report(const Observation& obs, int i, int target_id) const;

  const SdfGrid* obstacles_;
  Eigen::Vector2d lo_, hi_;
  EngagementTeamOptions options_;
  BehaviourPolicy* behaviour_;
  std::vector<double> v_max_, w_max_;
  std::uint64_t seed_;
  ThreatVisibility visibility_;
  double next_plan_t_ = 0;
  int planning_steps_ = 0;
  std::vector<Option> option_;
  std::vector<OptionClock> clocks_;
  std::vector<RobotFeatures> features_;
  std::vector<std::vector<int>> paths_;
  std::vector<std::optional<Eigen::Vector2d>> aim_;
  std::vector<PlanResult> plans_;
  std::vector<std::uint8_t> has_plan_;
  std::vector<std::unique_ptr<PathReference>> refs_;
  std::vector<OptionDecision> decisions_;
  std::vector<int> fire_at_;
  std::vector<double> plan_v_max_;
  // Each robot's last aim and what it was for (a known-threat id, -2 a
  // hiding place, -1 other), so that a fixed aim keeps its plan.
  std::vector<std::optional<Eigen::Vector2d>> last_aim_;
  std::vector<int> last_target_;
  std::vector<Eigen::Vector2d> last_target_p_;
  // For the behaviour's Step reports: alive at the last step, its first task.
  std::vector<std::uint8_t> reported_alive_;
  std::vector<int> reported_first_;
  std::vector<int> reported_kills_;  // UgvObservation::kills at the last report
};

}  // namespace mrsim::planners::team
