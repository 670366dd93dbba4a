#pragma once
/// @file
/// Probabilistic engagement between UGVs and threats (docs/decisions.md, thesis
/// (2.6)–(2.9), Tables 2.1–2.3): every unit carries the attack status
/// Ξ = ⟨W, A, S, V⟩, attacks are Bernoulli kills drawn from the episode's Rng,
/// line of sight comes from the FCL Geometry, and every attack is logged.
///
/// One Step(t) does, for both sides at once (simultaneous fire):
///  1. W from (2.9): W = 0 iff t − t_a > t_ac (never attacked: W = 0);
///  2. A = 1 iff a live enemy is within the unit's attack range and in line
///     of sight; V = 1 iff a live enemy within `vision_range_m` sees the unit;
///  3. every live unit with W = 0 and A = 1 picks a target among the live,
///     visible (V = 1) enemies in range and sight that it can hurt (μ > 0):
///     its preferred target if eligible, else the highest μ, then the
///     nearest, then the lower index. A unit never fires a weapon that
///     cannot hurt (μ = 0) — its cooldown is kept for a real target;
///  4. t_a ← t for every attacker, then the kills are drawn, robots in index
///     order first, then threats: the target dies with probability μ
///     ((2.7), (2.8); Bern(S = 0 | μ)). Kills take effect after all draws,
///     so two units can destroy each other in the same step.

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "planners/rng.h"
#include "sim/geometry.h"
#include "sim/world_def.h"

namespace mrsim::sim {

enum class Side { kRobot, kThreat };

/// Attack status Ξ = ⟨W, A, S, V⟩ (2.6) plus the last attack time t_a.
struct AttackStatus {
  bool W = false;  ///< weapon cooldown: true while cooling down (2.9)
  bool A = false;  ///< an enemy is inside attack range and in line of sight
  bool S = true;   ///< viability: alive
  bool V = false;  ///< seen by the other side
  double t_attack_s = -std::numeric_limits<double>::infinity();  ///< t_a
};

/// One robot or threat taking part in the engagement.
struct EngagementUnit {
  int type = 1;  ///< k_i or k_j, 1..3
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< weapon / sensor position [m]
  AttackStatus status;
};

/// One attack: who fired at whom, when, and whether the target died.
struct EngagementEvent {
  double t_s = 0;
  Side attacker_side = Side::kRobot;
  int attacker = 0;  ///< index in its side's list
  int target = 0;    ///< index in the other side's list
  double p_kill = 0; ///< μ of Table 2.1 / 2.2
  bool killed = false;
  Eigen::Vector3d attacker_p_m = Eigen::Vector3d::Zero();  ///< Weapon positions at the attack.
  Eigen::Vector3d target_p_m = Eigen::Vector3d::Zero();
};

struct EngagementOptions {
  /// A unit is visible (V = 1) to an enemy within this distance and in line
  /// of sight [m]; +infinity: line of sight alone decides (the robots get
  /// threat positions from the C2 vehicle, Sect. 2.1).
  double vision_range_m = std::numeric_limits<double>::infinity();
  /// Robots fire only at their preferred target (their CBBA task) and never
  /// at other threats; threats always fire at any eligible robot.
  bool robots_fire_only_at_preferred = false;
  /// Obstacles whose model name is listed do not block line of sight.
  std::vector<std::string> los_ignore;
};

/// Line-of-sight answers by ordered pair of units (robot to threat, threat
/// to robot) with the two points they were asked for. The geometry is
/// static, so an answer holds while both points stay exactly where they
/// were: within a step every pair is asked once, and a pair whose units have
/// not moved since the last step is not asked again. Keep one per World
/// (a cache is not shared between threads).
class SightCache {
 public:
  void Clear() { from_robot_.clear(), from_threat_.clear(); }

 private:
  friend class Engagement;
  struct Entry {
    Eigen::Vector3d a, b;
    signed char answer = -1;  ///< -1 never asked
  };
  /// Sizes the cache for these unit counts (keeping the answers if they did
  /// not change) and records whether the geometry has no obstacle at all, in
  /// which case every segment is in line of sight and nothing is stored.
  void Fit(size_t robots, size_t threats, bool open_sky);
  int robots_ = 0, threats_ = 0;
  bool open_sky_ = false;
  std::vector<int> live_robots_, live_threats_;  ///< scratch: indices of the live units
  std::vector<Entry> from_robot_, from_threat_;
};

/// The engagement rules of a scenario. Borrows `geometry` (which must
/// outlive it; a Geometry is single-threaded, so one model per thread).
class Engagement {
 public:
  /// Throws SimError if a table entry is outside [0, 1] or a range or
  /// cooldown is negative or non-finite.
  Engagement(const EngagementDef& def, const Geometry& geometry, EngagementOptions options = {});

  /// μ for an attack by `attacker_side` of type `attacker_type` on an enemy
  /// of type `target_type` (Table 2.1 for robots, Table 2.2 for threats).
  double KillProbability(Side attacker_side, int attacker_type, int target_type) const;
  /// Attack range of a unit [m] (scenario parameter).
  double AttackRange(Side side, int type) const;
  /// t_ac of Table 2.3 [s].
  double Cooldown(Side side, int type) const;
  /// Line of sight between two points through the Geometry (FCL).
  bool LineOfSight(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  /// Updates W, A, V of every live unit at time t_s (steps 1–2 above).
  void UpdateStatus(double t_s, std::vector<EngagementUnit>& robots, std::vector<EngagementUnit>& threats) const;

  /// One engagement step at t_s (steps 1–4). `robot_targets[i]` is robot
  /// i's preferred target (threat index, -1 none; may be empty), likewise
  /// `threat_targets`. Appends the attacks to `log` (may be null). Returns
  /// the number of units destroyed.
  /// `sight` (may be null) carries line-of-sight answers from step to step.
  int Step(double t_s, std::vector<EngagementUnit>& robots, std::vector<EngagementUnit>& threats, planners::Rng& rng,
           std::vector<EngagementEvent>* log, const std::vector<int>& robot_targets = {},
           const std::vector<int>& threat_targets = {}, SightCache* sight = nullptr) const;

  const EngagementDef& def() const { return def_; }

 private:
  void UpdateStatus(double t_s, std::vector<EngagementUnit>& robots, std::vector<EngagementUnit>& threats,
                    SightCache* memo) const;
  int ChooseTarget(Side side, int me, const std::vector<EngagementUnit>& mine,
                   const std::vector<EngagementUnit>& enemies, int preferred, bool only_preferred,
                   SightCache* memo) const;
  bool InRangeAndSight(Side side, int me, const std::vector<EngagementUnit>& mine,
                       const std::vector<EngagementUnit>& enemies, int enemy, SightCache* memo) const;
  /// LineOfSight(from.p_W, to.p_W) for unit `from` of `side` and unit `to` of the other side.
  bool Sight(Side side, int from, const EngagementUnit& from_unit, int to, const EngagementUnit& to_unit,
             SightCache* memo) const;

  EngagementDef def_;
  const Geometry* geometry_;
  EngagementOptions options_;
};

}  // namespace mrsim::sim
