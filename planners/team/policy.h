#pragma once
/// @file
/// The one interface every mission's behaviour implements (docs/architecture.md):
/// a TeamPolicy receives plain observations — its robots' poses, the UAVs,
/// the threats the C2 vehicle knows, the maps, the mission clock — and
/// returns one command per robot, held until the next call. It never sees a
/// simulator object (the way OMPL's planners see only a StateValidityChecker);
/// sim::RunEpisode (sim/episode.h) calls it every control period.

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "planners/limit_cycle.h"
#include "planners/threat_map.h"
#include "planners/tracking.h"

namespace mrsim::planners::team {

/// A ground robot (UGV) as the team sees it, in canonical (name) order.
struct UgvObservation {
  Pose2 pose;             ///< Measured base pose.
  double v_mps = 0;       ///< Forward speed.
  double w_radps = 0;     ///< Yaw rate.
  int type = 1;           ///< k_i.
  bool alive = true;      ///< S_i.
  /// Attack status (2.6) of the robot's own weapon and sensors (all false
  /// without an engagement): W cooling down, A an enemy in range and in
  /// line of sight, V seen by an enemy.
  bool W = false, A = false, V = false;
  /// Threats this robot has destroyed so far in the episode (the attacker
  /// reports its kills to the C2, Sect. 2.2.1).
  int kills = 0;
};

/// A UAV as the team sees it.
struct UavObservation {
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();  ///< Base position.
  double yaw_rad = 0;
};

/// A threat known to the C2 vehicle (Sect. 2.2.1): only what the UAVs reported.
struct ThreatObservation {
  int id = 0;  ///< Index in the C2's list of known threats (stable over an episode).
  Eigen::Vector2d p_m = Eigen::Vector2d::Zero();
  int type = 1;
  bool alive = true;
};

/// A rendezvous target of the mission (Sect. 4.3), as observed now.
struct TargetObservation {
  Eigen::Vector2d p_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d v_mps = Eigen::Vector2d::Zero();
};

/// Everything a team may base its commands on at one instant.
struct Observation {
  double t_s = 0;  ///< Mission time.
  std::vector<UgvObservation> ugvs;
  std::vector<UavObservation> uavs;
  std::vector<ThreatObservation> known_threats;
  std::vector<TargetObservation> targets;  ///< The mission's rendezvous targets, in world-file order.
  /// The C2 vehicle's threat map (2.10)–(2.11), or null without a C2.
  const ThreatMap* threat_map = nullptr;
};

/// A UGV's command: forward speed and yaw rate (saturated by the robot).
struct Command {
  double v_mps = 0, w_radps = 0;
  /// Fire control: the threat the robot may fire at (ThreatObservation::id),
  /// kHoldFire: none, kKeepFire (default, for teams without fire control):
  /// whatever the robot was told before. The world decides whether a ready
  /// weapon can hit.
  static constexpr int kHoldFire = -1, kKeepFire = -2;
  int fire_at = kKeepFire;
  /// Point robots (sim/point_physics.h) only: drive toward goal_m at v_mps
  /// and halt stop_m short of it; a non-finite goal: hold the position.
  Eigen::Vector2d goal_m = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  double stop_m = 0;
};

/// A UAV's command: the desired state of (2.1) and its heading rate u, which
/// the UAV's low-level controller tracks (sim/uav.h).
struct UavCommand {
  UavTrajectoryState s;
  double u_radps = 0;
};

/// One command per robot; an empty list leaves that kind of robot as it is
/// (UGVs keep their last command, UAVs their last reference).
struct Commands {
  std::vector<Command> ugvs;
  std::vector<UavCommand> uavs;
};

class TeamPolicy {
 public:
  virtual ~TeamPolicy() = default;
  /// Commands for the situation `obs` (called every control period, in time order).
  virtual Commands Act(const Observation& obs) = 0;
};

/// A policy from a callable: for an experiment's own controller (e.g. one
/// robot tracking one planned path).
class FunctionPolicy final : public TeamPolicy {
 public:
  explicit FunctionPolicy(std::function<Commands(const Observation&)> act) : act_(std::move(act)) {}
  Commands Act(const Observation& obs) override { return act_(obs); }

 private:
  std::function<Commands(const Observation&)> act_;
};

/// UGV commands from one policy, UAV commands from another (either may be
/// null); both are called on every Act, the UGV policy first.
class CombinedPolicy final : public TeamPolicy {
 public:
  CombinedPolicy(TeamPolicy* ugv_policy, TeamPolicy* uav_policy) : ugv_(ugv_policy), uav_(uav_policy) {}
  Commands Act(const Observation& obs) override;

 private:
  TeamPolicy* ugv_;
  TeamPolicy* uav_;
};

/// The UAVs' patrol (thesis (2.1) with limit-cycle navigation along each
/// UAV's waypoints, planners/limit_cycle.h): the desired trajectory advances
/// by one exact step of dt_s per physics step elapsed since the last call,
/// so the policy may be called at any multiple of dt_s. UGVs get no commands.
class UavPatrol final : public TeamPolicy {
 public:
  /// One UAV's route and initial desired state.
  struct Route {
    std::vector<Eigen::Vector2d> waypoints_m;
    bool loop = true;
    UavTrajectoryState start;  ///< Position, heading, speed and altitude at t = 0.
  };
  /// Throws PlannerError on an empty route, non-finite input or dt_s <= 0.
  UavPatrol(const std::vector<Route>& routes, double dt_s, const LimitCycleOptions& options = {});
  Commands Act(const Observation& obs) override;
  const LimitCycleNavigator& navigator(int i) const { return nav_[i]; }
  /// UAV i's desired state at time t_s >= the last call's (the patrol itself
  /// does not advance).
  UavTrajectoryState DesiredAt(int i, double t_s) const;
  const UavTrajectoryState& desired(int i) const { return state_[i]; }

 private:
  std::vector<LimitCycleNavigator> nav_;
  std::vector<UavTrajectoryState> state_;
  double dt_;
  long steps_ = 0;
};

}  // namespace mrsim::planners::team
