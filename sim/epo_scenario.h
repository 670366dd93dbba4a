#pragma once
/// @file
/// The EPO engagement scenario of thesis Sect. 3.3: a 30 km x 30 km
/// battlefield, N_u = 5 UGVs of types (1, 2, 2, 3, 3) and N_t = 20 stationary
/// threats with uniformly random positions and types, run on the one episode
/// loop (sim/episode.h, docs/architecture.md): a World with point robots
/// (sim/point_physics.h) and the engagement (sim/engagement.h), and the
/// drive-and-engage team planners::team::EpoTeam (planners/team/epo_team.h:
/// CBBA with the scoring matrix M, re-auctioned after every loss; straight to
/// the stand-off point of the first task, else to the goal). The episode ends
/// when one side is gone, at the mission time, or when nothing can change any
/// more (no robot moving and no shot for longer than the longest cooldown).
/// Return (3.8): R = N_s / N_u.
///
/// Order within a step of dt: at t the engagement (kills), then the team's
/// commands, then the move to t + dt; the end conditions are checked at every
/// t before its engagement. The World engages after its move, so the
/// engagement at t = 0 is the World's EngageNow() before the loop, and the end
/// conditions are an observer that judges the state before the latest
/// engagement (sim/epo_scenario.cc).
///
/// Parameters and the reasons for their defaults: docs/epo.md, "The scenario".

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "planners/rng.h"
#include "planners/team/epo_team.h"
#include "sim/engagement.h"
#include "sim/geometry.h"
#include "sim/world.h"
#include "sim/world_def.h"

namespace mrsim::sim {

/// Everything an EPO episode is built from (SI units).
struct EpoScenarioParams {
  Eigen::Vector2d arena_min_m{0.0, 0.0};
  Eigen::Vector2d arena_max_m{30000.0, 30000.0};
  std::vector<int> robot_types{1, 2, 2, 3, 3};
  /// Start positions, one per robot: a column abreast on the south edge.
  std::vector<Eigen::Vector2d> robot_starts_m{{13000, 1000}, {14000, 1000}, {15000, 1000}, {16000, 1000}, {17000, 1000}};
  Eigen::Vector2d goal_m{15000.0, 29000.0};  ///< where robots without a task go
  int threat_count = 20;                     ///< N_t
  /// No threat is placed closer than this to a robot's start [m], so that no
  /// one is under fire at t = 0.
  double start_clearance_m = 5000.0;
  double robot_speed_mps = 10.0;   ///< ground speed of every UGV
  double dt_s = 1.0;               ///< fixed integration / engagement step
  double mission_time_s = 3600.0;  ///< T_m
  /// A robot stops when its target is this fraction of its own attack range away.
  double standoff_fraction = 0.97;
  int max_tasks = 3;               ///< L_t
  /// Robots engage only their CBBA target (Sect. 3.3: "move to and engage
  /// their targets"); false: any threat they can hurt inside their range.
  bool robots_engage_only_target = true;
  /// A robot without a task drives to goal_m (true) or holds its position.
  bool idle_to_goal = true;
  double weapon_height_m = 1.0;    ///< z of weapons and sensors for line of sight
  /// Tables 2.1–2.3 (defaults of EngagementDef) with the battlefield's attack ranges.
  EngagementDef engagement = DefaultEpoEngagement();

  /// Tables 2.1–2.3 and the scenario's attack ranges [m]: UGVs 6 / 9 / 12 km,
  /// threats 5.5 / 8.5 / 11.5 km for types 1 / 2 / 3.
  static EngagementDef DefaultEpoEngagement();
};

/// Throws SimError naming the parameter if the scenario is inconsistent.
void ValidateEpoScenario(const EpoScenarioParams& params);

/// The random part of an episode: threat types and positions, uniformly
/// drawn (positions rejected within start_clearance_m of a start).
struct EpoInitialCondition {
  std::vector<int> threat_types;
  std::vector<Eigen::Vector2d> threat_positions_m;
};
EpoInitialCondition SampleEpoInitialCondition(const EpoScenarioParams& params, planners::Rng& rng);

/// Why an episode ended.
enum class EpoEndReason { kRobotsGone, kThreatsGone, kMissionTime, kQuiescent };
const char* EpoEndReasonName(EpoEndReason r);

struct EpoEpisodeResult {
  int survivors = 0;            ///< N_s
  double survivability = 0.0;   ///< (3.8) N_s / N_u
  int threats_destroyed = 0;
  std::vector<bool> robot_alive;  ///< per robot at the end
  double end_time_s = 0.0;
  EpoEndReason end_reason = EpoEndReason::kMissionTime;
  int cbba_runs = 0;
  long steps = 0;
  std::vector<EngagementEvent> events;  ///< filled if asked for
};

/// The battlefield as a WorldDef: robots "ugv0000", "ugv0001", ... (canonical
/// order = robot index) at their starts, point robots without URDF with
/// v_max = robot_speed_mps; the threats of `ic` at z = 0 in index order; the
/// arena, dt_s and params.engagement. No obstacles.
WorldDef EpoWorldDef(const EpoScenarioParams& params, const EpoInitialCondition& ic);
/// World options for it: point physics, no UAVs or C2, every threat observed,
/// engagement (robots fire only at their target if robots_engage_only_target)
/// until mission_time_s, at weapon_height_m.
WorldOptions EpoWorldOptions(const EpoScenarioParams& params);
/// The drive-and-engage team's options for M, with the robots' attack ranges of `engagement`.
planners::team::EpoTeamOptions EpoTeamOptionsFor(const EpoScenarioParams& params, const Eigen::Matrix3d& scoring,
                                                 const Engagement& engagement);

/// Runs one episode with scoring matrix M: EpoWorldDef on EpoWorldOptions
/// whose engagement rules are `engagement` (built from params.engagement on a
/// Geometry of the battlefield's obstacles) and whose kills draw from `rng`
/// (the episode's own stream), the EpoTeam, sim::RunEpisode. Deterministic
/// given its inputs.
EpoEpisodeResult RunEpoEpisode(const EpoScenarioParams& params, const EpoInitialCondition& ic,
                               const Eigen::Matrix3d& scoring, const Engagement& engagement, planners::Rng& rng,
                               bool log_events = false);

/// Owns the (obstacle-free) battlefield Geometry and the Engagement rules
/// for one thread, and evaluates episodes with common random numbers:
/// episode n always uses the initial condition and kill stream derived from
/// (seed, stream, n).
class EpoEpisodeRunner {
 public:
  EpoEpisodeRunner(EpoScenarioParams params, std::uint64_t seed);
  /// The initial condition of episode n of `stream` (0: training, 1: held out).
  EpoInitialCondition InitialCondition(std::uint64_t stream, int n) const;
  /// Runs episode n of `stream` with M.
  EpoEpisodeResult Run(const Eigen::Matrix3d& scoring, std::uint64_t stream, int n, bool log_events = false) const;
  const EpoScenarioParams& params() const { return params_; }
  const Engagement& engagement() const { return *engagement_; }

 private:
  EpoScenarioParams params_;
  std::uint64_t seed_;
  std::unique_ptr<Geometry> geometry_;
  std::unique_ptr<Engagement> engagement_;
};

}  // namespace mrsim::sim
