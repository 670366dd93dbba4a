#pragma once
/// @file
/// Rendezvous team behaviour (thesis Sect. 4.3–4.4, Algorithm 8, stationary
/// target): the robots plan with Dec-VMCPSO in index order, then each tracks
/// its path with the exact reference of Algorithm 6's conditions and the
/// Kanayama controller; the team re-plans from the measured poses when a
/// robot drifts beyond a tolerance. Sees plain poses, returns (v, w).

#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "planners/dec_vmcpso.h"
#include "planners/team/policy.h"
#include "planners/tracking.h"

namespace mrsim::planners::team {

/// One robot's mission.
struct RendezvousRobot {
  Eigen::Vector2d target{0, 0};
  std::optional<double> arrival_time_s;       ///< absolute t_d; absent: minimum time
  std::optional<double> arrival_heading_rad;  ///< gamma_d
  double v_max_mps = 0.13;
  double w_max_radps = 2.356194490192345;
};

/// The largest team whose planning orders RendezvousOptions::search_planning_order
/// tries (4! = 24 orders, each a Dec-VMCPSO round).
inline constexpr std::size_t kMaxOrderSearchRobots = 4;

struct RendezvousOptions {
  VmcpsoOptions vmcpso;       ///< Table 4.1 by default
  CostWeights weights;        ///< (4.31) weights; C0 = 0: (4.31) has no risk term
  KanayamaGains gains;        ///< v_max, w_max are taken per robot
  double replan_tolerance_m = 0.05;  ///< re-plan when a robot is this far from its reference
  /// Robots with an arrival heading aim at the stand-off point
  /// target - standoff_m (cos gamma_d, sin gamma_d): they come in along
  /// gamma_d and stop short of the common point, which three 7 cm robots
  /// cannot share (docs/rendezvous.md). 0: the target itself.
  double standoff_m = 0.0;
  /// A robot this close to the target has arrived and stops. Keep it a few
  /// millimetres above standoff_m so that the stand-off point counts.
  double arrival_radius_m = 0.10;
  /// Dec-VMCPSO plans in a fixed order, and a later robot must give way to
  /// the earlier ones. With this set, the first planning round tries every
  /// order (teams of up to kMaxOrderSearchRobots robots; larger teams keep
  /// index order) and keeps the one with the least total J (ties: the
  /// lexicographically first); re-plans keep that order.
  bool search_planning_order = false;
  /// Threads for the planning: each plan's swarms (VmcpsoOptions::restarts,
  /// and the pair refinement's) run in parallel; the plans do not depend on
  /// the count. With one swarm per plan this gains nothing.
  int jobs = 1;
  int sweeps = 1;  ///< Dec-VMCPSO rounds (PlanDecVmcpso)
  /// mrsim extension, off by default (Algorithm 8 as printed): after each
  /// planning round (after the order search), RefineConflictingPairs
  /// re-plans pairs of robots whose plans conflict with one joint swarm.
  bool refine_pairs = false;
  PairRefinementOptions pair_refinement;
  double min_replan_interval_s = 1.0;
  double freeze_replan_s = 2.0;  ///< no re-plan in the last seconds before t_d
};

class RendezvousTeam final : public TeamPolicy {
 public:
  /// `obstacles` is borrowed (may be null).
  RendezvousTeam(std::vector<RendezvousRobot> robots, const ClearanceField* obstacles, RendezvousOptions options,
                 std::uint64_t seed);
  /// Commands for the measured poses at time t (one per robot).
  std::vector<Command> Act(double t_s, const std::vector<Pose2>& poses);
  /// TeamPolicy: Act(obs.t_s, the UGVs' poses).
  Commands Act(const Observation& obs) override;
  /// The reference robot i tracks at time t (its target at rest once arrived).
  DesiredState Desired(int i, double t_s) const;
  bool arrived(int i) const { return arrived_[i]; }
  /// Where robot i's path ends: its stand-off point (or the target).
  Eigen::Vector2d goal(int i) const;
  const std::vector<PlanResult>& plans() const { return plans_; }
  /// Plans of the first planning round (what the robots set out with).
  const std::vector<PlanResult>& first_plans() const { return first_plans_; }
  int replans() const { return replans_; }
  /// Planning order used (robot indices, first planned first).
  const std::vector<int>& planning_order() const { return order_; }

 private:
  void Plan(double t, const std::vector<Pose2>& poses);
  std::vector<RendezvousRobot> robots_;
  const ClearanceField* obstacles_;
  RendezvousOptions options_;
  std::uint64_t seed_;
  std::vector<PlanResult> plans_, first_plans_;
  std::vector<PathReference> refs_;
  std::vector<bool> arrived_;
  std::vector<int> order_;
  double last_plan_t_ = -1e9;
  int replans_ = -1;
};

}  // namespace mrsim::planners::team
