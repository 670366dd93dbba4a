#pragma once
/// @file
/// The mutable state of one run, made from a compiled Model and a seed
/// (docs/architecture.md; MuJoCo's mjData, Drake's Context): UGV physics
/// (bullet | kinematic), the UAVs with their gimbal cameras, the C2 vehicle
/// with its known threats and threat map, the engagement state of UGVs and
/// threats, and the mission clock. One Step() advances all of it by the
/// physics step; one state_hash() covers all of it; Reset(seed) rebuilds it
/// so that a reset World replays a fresh one bit for bit.
///
/// Order within Step(): UGV physics, UAVs; then, every C2 period, the camera
/// pass (detections drawn from one stream per UAV, derived from (seed, UAV
/// index)) and the C2 update; then, when enabled, the engagement at the new
/// time (kills drawn from the stream (seed, kEngagementStream)).
///
/// Robots, UAVs and threats are addressed by typed ids (index + the World's
/// generation); ids of another World, or from before a Reset, are rejected.
/// A World is used by one thread at a time; several Worlds made from one
/// Model may run on several threads.

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "planners/rng.h"
#include "planners/team/policy.h"
#include "sim/c2.h"
#include "sim/camera.h"
#include "sim/engagement.h"
#include "sim/geometry.h"
#include "sim/model.h"
#include "sim/physics.h"
#include "sim/uav.h"

namespace mrsim::sim {

/// A UAV handle (see RobotId).
struct UavId {
  std::uint32_t index = 0;
  std::uint32_t generation = 0;
  friend bool operator==(const UavId&, const UavId&) = default;
};

/// A threat handle (see RobotId); threats keep their world-file order.
struct ThreatId {
  std::uint32_t index = 0;
  std::uint32_t generation = 0;
  friend bool operator==(const ThreatId&, const ThreatId&) = default;
};

/// Which subsystems a World simulates, and how.
struct WorldOptions {
  PhysicsBackend physics = PhysicsBackend::kBullet;
  PhysicsOptions physics_options;
  bool ugvs = true;  ///< Simulate the UGVs.
  bool uavs = true;  ///< Simulate the UAVs (when the world has any).
  /// Camera passes and C2 updates every c2.period_s (needs UAVs and threats).
  bool c2 = true;
  C2Options c2_options;
  UavControlOptions uav_control;
  /// Engagement (2.6)–(2.9) between UGVs and threats after every physics step.
  bool engagement = false;
  EngagementOptions engagement_options;
  double weapon_height_m = 0.03;  ///< z of weapons and sensors above the ground [m].

  // For battlefields built in code (the EPO scenario, sim/epo_scenario.h):
  /// Borrowed engagement rules (and their Geometry for line of sight) used
  /// instead of rules built from the Model's mission; must outlive the World.
  const Engagement* engagement_rules = nullptr;
  /// Borrowed stream the kills draw from instead of (seed, kEngagementStream);
  /// it advances with every draw and Reset does not rewind it.
  planners::Rng* engagement_rng = nullptr;
  /// No engagement in a Step that ends after this mission time [s].
  double engagement_until_s = std::numeric_limits<double>::infinity();
  /// Without a C2: Observe() reports every threat of the world as known
  /// (id = threat index, true position, type, alive).
  bool observe_all_threats = false;
};

/// Stream index of the engagement's kill draws (the UAVs use 0, 1, ...).
inline constexpr std::uint64_t kEngagementStream = 1000;

/// The detections and observed cells of the last camera pass.
struct CameraPass {
  double t_s = -1;                    ///< Time of the pass; -1 before the first.
  std::vector<Detection> detections;  ///< All UAVs' detections, UAV by UAV.
  std::vector<int> detection_uav;     ///< The UAV index of each detection.
  planners::CellMask observed;        ///< Cells seen in this pass (2.10).
};

class World {
 public:
  /// Throws SimError / FileError on bad options before any state exists.
  World(std::shared_ptr<const Model> model, const WorldOptions& options, std::uint64_t seed);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Rebuilds every subsystem from the Model with a new seed; old ids become invalid.
  void Reset(std::uint64_t seed);
  /// Advances everything by dt_s() (order: see the file comment).
  void Step();

  const Model& model() const { return *model_; }
  const std::shared_ptr<const Model>& model_ptr() const { return model_; }
  const WorldOptions& options() const { return options_; }
  std::uint64_t seed() const { return seed_; }
  double time_s() const;
  double dt_s() const { return dt_; }
  long step_count() const { return steps_; }
  /// Hash of the UGV and UAV bodies, the C2's known threats and map, the
  /// engagement status of every unit, the event count and the clock.
  std::uint64_t state_hash() const;

  // UGVs, canonical (name) order.
  int ugv_count() const;
  RobotId ugv(int i) const;
  const std::string& name(RobotId id) const;
  const UgvDef& def(RobotId id) const;
  UgvState state(RobotId id) const;
  /// Sets the held (v, w) command; ignored for a destroyed robot. Throws
  /// SimError on a bad id or non-finite command.
  void SetCommand(RobotId id, double v_mps, double w_radps);
  /// Point backend: the go-to command (sim/point_physics.h); ignored for a
  /// destroyed robot or when UGVs are not simulated.
  void SetGoal(RobotId id, const Eigen::Vector2d& goal_m, double stop_m);
  /// The physics backend (null when UGVs are not simulated).
  const Physics* physics() const { return physics_.get(); }

  // UAVs, canonical (name) order.
  int uav_count() const;
  UavId uav(int i) const;
  const std::string& name(UavId id) const;
  UavState state(UavId id) const;
  Eigen::Isometry3d camera_pose(UavId id) const;
  const CameraSensor& camera(UavId id) const;
  /// Sets the UAV's desired trajectory of (2.1) (sim/uav.h SetReference).
  void SetReference(UavId id, const planners::UavTrajectoryState& desired, double u_radps);

  // Threats, world-file order.
  int threat_count() const;
  ThreatId threat(int i) const;
  const ThreatDef& def(ThreatId id) const;

  /// The C2 vehicle (null without UAVs, threats or the c2 option).
  const C2Vehicle* c2() const { return c2_.get(); }
  /// The last camera pass.
  const CameraPass& last_pass() const { return pass_; }
  /// True right after the Step that made a camera pass.
  bool passed_this_step() const { return passed_this_step_; }

  /// Engagement status of a robot / threat (attack status (2.6); S = 1 when
  /// the engagement is off).
  const AttackStatus& status(RobotId id) const;
  const AttackStatus& status(ThreatId id) const;
  /// Every attack so far.
  const std::vector<EngagementEvent>& events() const { return events_; }
  /// Robot i's preferred target (threat index, -1 none) for the next engagements.
  void SetEngagementTarget(RobotId id, int threat_index);
  /// One engagement at the current time without stepping: units that start
  /// inside each other's range fire before anyone moves (sim/epo_scenario.cc).
  /// Needs the engagement option.
  void EngageNow();
  /// Marks a unit destroyed (a scripted loss; the engagement does this itself).
  void Destroy(RobotId id);
  void Destroy(ThreatId id);

  /// The FCL geometry of the obstacles (line of sight, clearance).
  const Geometry& geometry() const { return *geometry_; }

  /// What a team sees now: UGV states, UAVs, the C2's known threats and map.
  planners::team::Observation Observe() const;
  /// Applies a policy's commands (empty lists leave robots as they are): (v, w)
  /// or, on the point backend, also the go-to command; and each UGV
  /// command's fire_at unless kKeepFire (SetEngagementTarget; a known-threat
  /// id is mapped to its true threat, a false alarm holds fire). Throws
  /// SimError when a non-empty list has the wrong length.
  void Apply(const planners::team::Commands& commands);

 private:
  void Build();
  void CameraPassAndC2();
  void Engage();
  std::uint32_t CheckId(std::uint32_t index, std::uint32_t generation, int count, const char* what) const;

  std::shared_ptr<const Model> model_;
  WorldOptions options_;
  std::uint64_t seed_ = 0;
  std::uint32_t generation_ = 0;
  double dt_ = 0;
  long steps_ = 0;
  std::unique_ptr<Geometry> geometry_;
  std::unique_ptr<Physics> physics_;
  std::unique_ptr<UavSim> uavs_;
  std::vector<CameraSensor> cameras_;
  std::vector<planners::Rng> camera_rngs_;
  std::unique_ptr<C2Vehicle> c2_;
  long c2_every_ = 0;
  CameraPass pass_;
  bool passed_this_step_ = false;
  std::unique_ptr<Engagement> engagement_;
  std::vector<EngagementUnit> robot_units_, threat_units_;
  std::vector<int> robot_targets_;
  std::vector<EngagementEvent> events_;
  std::vector<int> robot_kills_;  // threats each robot destroyed (from events_)
  std::optional<planners::Rng> kill_rng_;
  const Engagement* rules_ = nullptr;  // engagement_ or options_.engagement_rules
  SightCache sight_;                    // rules_'s line-of-sight answers, step to step
  planners::Rng* kills_ = nullptr;     // kill_rng_ or options_.engagement_rng
};

}  // namespace mrsim::sim
