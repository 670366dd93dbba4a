#pragma once
/// @file
/// The integrated engagement mission (thesis Sect. 5.1, 5.5; docs/engagement.md):
/// the UAVs patrol and report threats to the C2 vehicle, the ground team
/// (planners/team/engagement.h) assigns the known threats with CBBA, chooses
/// each robot's behaviour and plans with Dec-VMCPSO, the robots drive in
/// Bullet (or kinematic) physics, and the World's engagement decides the
/// attacks by FCL line of sight. `mrsim run` on an engagement world and
/// `mrsim exp engagement-baselines` run it.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "experiments/film.h"
#include "planners/team/behaviours.h"
#include "planners/team/engagement.h"
#include "planners/team/policy.h"
#include "sim/episode.h"
#include "sim/model.h"
#include "sim/world.h"
#include "sim/world_generator.h"

namespace mrsim::experiments {

/// The default scoring matrix M: the M* that `mrsim exp epo` found (seed 1,
/// docs/epo.md), rows robot type, columns threat type.
Eigen::Matrix3d DefaultEngagementScoring();

/// True when a world describes an engagement mission: UGVs and threats, a
/// goal and a mission time, and no rendezvous targets.
bool IsEngagementWorld(const sim::WorldDef& def);

/// How one engagement episode runs.
struct EngagementSettings {
  std::uint64_t seed = 1;
  sim::PhysicsBackend physics = sim::PhysicsBackend::kBullet;
  std::string policy = "rule";           ///< rule | fixed:N | random | a weights FILE.json of exp marl
  /// When set (borrowed, must outlive the episode), chooses the options
  /// instead of `policy` (a learner, `mrsim exp marl`).
  planners::team::BehaviourPolicy* behaviour = nullptr;
  /// When set, called once with the policy the episode resolved (`behaviour`
  /// or the one `policy` names); the episode then uses the policy it returns
  /// (borrowed), e.g. a wrapper that traces or measures the inner one.
  std::function<planners::team::BehaviourPolicy*(planners::team::BehaviourPolicy*)> wrap_behaviour;
  /// Overrides the world's mission time T_m (> 0).
  std::optional<double> mission_time_s;
  std::optional<Eigen::Matrix3d> scoring;  ///< Overrides the world's (or the default) M.
  int jobs = 1;                           ///< Threads for visibility maps; results do not depend on it.
  double control_dt_s = 0.05;             ///< Tracking-controller period.
};

struct EngagementRobotResult {
  std::string name;
  int type = 1;
  bool alive = true;
  double destroyed_at_s = -1;  ///< -1 if alive
  int kills = 0;
  std::array<double, planners::team::kOptionCount> option_seconds{};
  double path_length_m = 0;
  int collisions = 0;
};

struct EngagementThreatResult {
  std::string name;
  int type = 1;
  double detected_at_s = -1;  ///< First time the C2 knew it; -1 never.
  bool destroyed = false;
  double destroyed_at_s = -1;
};

struct EngagementResult {
  double survival_rate = 0;     ///< N_s / N_u
  double destruction_rate = 0;  ///< N_d / N_t
  std::vector<EngagementRobotResult> robots;
  std::vector<EngagementThreatResult> threats;
  std::vector<sim::EngagementEvent> events;
  std::vector<planners::team::OptionDecision> decisions;
  double end_time_s = 0;
  long physics_steps = 0;
  int planning_steps = 0;
  double wall_time_s = 0;
  double planning_wall_s = 0;  ///< In the team's Act calls (CBBA, decisions, Dec-VMCPSO, tracking).
};

/// One engagement episode: the World, the UAV patrol, the behaviour policy
/// and the ground team, run by sim::RunEpisode with the given observers.
class EngagementEpisode {
 public:
  /// Throws InputError on an unknown policy or a world that is not an
  /// engagement world.
  EngagementEpisode(std::shared_ptr<const sim::Model> model, const EngagementSettings& settings);
  ~EngagementEpisode();
  /// Runs until T_m or one side is gone; callable once.
  EngagementResult Run(std::span<sim::EpisodeObserver* const> observers = {});

  const sim::World& world() const { return *world_; }
  const planners::team::EngagementTeam& team() const { return *team_; }
  const EngagementSettings& settings() const { return settings_; }
  double mission_time_s() const { return mission_time_s_; }
  /// The features' scaling: the arena diagonal and T_m.
  double arena_diagonal_m() const;
  const Eigen::Matrix3d& scoring() const { return scoring_; }

 private:
  std::shared_ptr<const sim::Model> model_;
  EngagementSettings settings_;
  double mission_time_s_ = 0;
  Eigen::Matrix3d scoring_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<planners::team::BehaviourPolicy> behaviour_;
  planners::team::BehaviourPolicy* chooser_ = nullptr;
  std::unique_ptr<planners::team::EngagementTeam> team_;
  std::unique_ptr<planners::team::UavPatrol> patrol_;
};

/// `mrsim run` on an engagement world.
struct EngagementRun {
  std::string world;
  std::string out = "out/engagement";
  std::string video;
  FilmSettings film;  ///< View, size, rate and speed of the video and snapshots.
  std::vector<double> snapshots;
  EngagementSettings settings;
};
/// Writes summary.json, events.csv, options.csv, trajectory.csv and the
/// video and snapshots asked for. Returns 0.
int RunEngagementMission(const std::shared_ptr<const sim::Model>& model, const EngagementRun& run);

/// Scenario `seed` of the engagement generator (sim/world_generator.h)
/// with the repository's e-puck, quadrotor and building meshes: what
/// `mrsim world generate --mission engagement` writes.
sim::WorldDef GenerateEngagementScenario(std::uint64_t seed, sim::EngagementWorldOptions options = {});

/// Model::Compile of GenerateEngagementScenario(seed); a failure is a
/// SimError that starts with `what` and the seed (e.g. "held-out 3").
std::shared_ptr<const sim::Model> CompileEngagementScenario(std::uint64_t seed, const std::string& what);

/// Reads a scoring matrix from a JSON file: `M_star` (an `exp epo`
/// results.json) or `scoring_matrix`, 3 x 3 non-negative numbers. Throws
/// InputError naming the file.
Eigen::Matrix3d ReadScoringMatrix(const std::string& path);

}  // namespace mrsim::experiments
