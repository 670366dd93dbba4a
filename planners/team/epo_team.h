#pragma once
/// @file
/// The drive-and-engage team of the EPO battlefield (thesis Sect. 3.3): the
/// live robots auction the live threats with CBBA (planners/team/assignment.h,
/// score (3.6) with the scoring matrix M), again whenever a robot or a threat
/// has been lost since the last call; each robot drives straight to the
/// stand-off point of the first task of its path — standoff_fraction x its
/// own attack range short of the threat — and prefers that threat as its
/// engagement target. A robot without a task drives to the goal (or holds).
///
/// Commands are go-to commands for point robots (Command::goal_m, stop_m,
/// v_mps; sim/point_physics.h) and fire_at. Threat ids must be the
/// world's threat indices (a world that observes every threat).

#include <Eigen/Core>
#include <array>
#include <vector>

#include "planners/cbba.h"
#include "planners/team/policy.h"

namespace mrsim::planners::team {

struct EpoTeamOptions {
  CbbaSettings cbba;              ///< scoring M and max_tasks L_t
  /// Attack range of robot types 1..3 [m].
  std::array<double, 3> attack_range_m{6000.0, 9000.0, 12000.0};
  double standoff_fraction = 0.97;  ///< stop this fraction of the own attack range from the target
  double speed_mps = 10.0;          ///< commanded ground speed
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();  ///< where robots without a task go
  bool idle_to_goal = true;         ///< false: a robot without a task holds its position
};

class EpoTeam final : public TeamPolicy {
 public:
  /// Throws PlannerError on a non-finite or negative range, speed or goal,
  /// or a stand-off fraction outside (0, 1].
  explicit EpoTeam(EpoTeamOptions options);
  /// Auctions on the first call and after every loss; then one go-to command per robot.
  Commands Act(const Observation& obs) override;
  /// The CBBA paths for `obs`: per robot the ids of its threats in path order.
  std::vector<std::vector<int>> Assign(const Observation& obs) const;
  /// CBBA runs so far.
  int auctions() const { return auctions_; }
  /// Each robot's current first task (threat id, -1 none).
  const std::vector<int>& targets() const { return targets_; }

 private:
  EpoTeamOptions options_;
  int auctions_ = 0;
  std::vector<int> targets_;
  std::vector<bool> robot_alive_, threat_alive_;  // at the last auction check
  Commands commands_;
};

}  // namespace mrsim::planners::team
