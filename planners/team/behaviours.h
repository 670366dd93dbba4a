#pragma once
/// @file
/// The five behaviours of thesis Sect. 5.1 as options, the robot features
/// of Table 5.1 they are chosen from, the option termination conditions of
/// (5.45)–(5.50), and the hand-written behaviour policies (rule, fixed,
/// random) the learned one of Sect. 5.4 is compared with
/// (docs/engagement.md).

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planners/rng.h"

namespace mrsim::planners::team {

/// Sect. 5.1's behaviours, numbered as in the thesis.
enum class Option : int { kEngagement = 1, kConcealment = 2, kMoveToTarget = 3, kMoveToGoal = 4, kStandby = 5 };
inline constexpr int kOptionCount = 5;

/// "engagement", "concealment", "move_to_target", "move_to_goal", "standby".
const char* OptionName(Option o);
/// Option of number 1..5; nullopt otherwise.
std::optional<Option> OptionFromNumber(int n);

/// The engagement rules as the team knows them (Tables 2.1–2.3 and the
/// scenario's attack ranges); index [k - 1] for type k.
struct EngagementRules {
  /// ugv_kill[k_i - 1][k_j - 1]: P(robot of type k_i destroys threat of type k_j).
  std::array<std::array<double, 3>, 3> ugv_kill{};
  /// threat_kill[k_j - 1][k_i - 1]: P(threat of type k_j destroys robot of type k_i).
  std::array<std::array<double, 3>, 3> threat_kill{};
  std::array<double, 3> ugv_range_m{}, threat_range_m{};
  double UgvKill(int robot_type, int threat_type) const { return ugv_kill[robot_type - 1][threat_type - 1]; }
  double ThreatKill(int threat_type, int robot_type) const { return threat_kill[threat_type - 1][robot_type - 1]; }
  double UgvRange(int type) const { return ugv_range_m[type - 1]; }
  double ThreatRange(int type) const { return threat_range_m[type - 1]; }
};

/// Table 5.1's 13 features of one robot at a decision point (raw units;
/// a learner scales them), plus what the rule policy also looks at.
struct RobotFeatures {
  bool W = false;                ///< Weapon cooldown.
  double elapsed_s = 0;          ///< Elapsed mission time.
  bool A = false;                ///< An enemy inside the attack range and in line of sight.
  int first_target_type = 0;     ///< k_j1, 0 without a task.
  int closest_threat_type = 0;   ///< k_j-, 0 without a known live threat.
  int robot_type = 1;            ///< k_i.
  double goal_distance_m = 0;    ///< D_g.
  /// D_j1 and D_j- [m]; +infinity without a task / a known live threat.
  double first_target_distance_m = std::numeric_limits<double>::infinity();
  double closest_threat_distance_m = std::numeric_limits<double>::infinity();
  bool first_target_alive = false;  ///< S_j1.
  bool alive = true;                ///< S_i.
  bool V = false;                   ///< Seen by the threats.
  int enemies_in_range = 0;         ///< N_e: known live threats within the robot's attack range.
  // Beyond Table 5.1 (the rule policy's test):
  double own_range_m = 0;            ///< The robot's attack range.
  double closest_threat_range_m = 0;  ///< The closest threat's attack range (5.48).
  /// A known live threat that can destroy the robot, which the robot cannot
  /// destroy, has it within its attack range and in its visibility map.
  bool threatened_by_unbeatable = false;
};

/// The termination conditions (5.45)–(5.50) of a running option, checked
/// once per SMDP step (docs/engagement.md): more than max_steps steps; W
/// or A flipped; the closest threat came inside its attack range; the first
/// allocated target was destroyed or (mrsim addition) CBBA gave the robot
/// another first target; the robot was destroyed.
class OptionClock {
 public:
  explicit OptionClock(int max_steps = 20) : max_steps_(max_steps) {}
  /// Called every SMDP step with the robot's features and its first task's
  /// id (-1 none). Returns true when a new option must be chosen (always on
  /// the first call).
  bool Step(const RobotFeatures& f, int first_target_id);
  /// The option is starting (resets the step count and the reference state).
  void Start(const RobotFeatures& f, int first_target_id);
  int steps() const { return steps_; }

 private:
  int max_steps_;
  bool started_ = false;
  int steps_ = 0;
  RobotFeatures last_;
  int last_target_ = -1;
};

/// One SMDP step (planning period) of one robot as the team saw it, beyond
/// its features: what a learner needs for the rewards (5.40)–(5.44) and for
/// Algorithm 11's bookkeeping.
struct SmdpStep {
  double t_s = 0;
  Eigen::Vector2d robot_m = Eigen::Vector2d::Zero();
  /// The aim of the option that ran during the step (x_target of (5.41),
  /// (5.44)); the robot's position when it had none.
  Eigen::Vector2d target_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d closest_threat_m = Eigen::Vector2d::Zero();  ///< x_j- (if closest_threat_type > 0).
  Eigen::Vector2d first_target_m = Eigen::Vector2d::Zero();    ///< x_j1 (if first_target_type > 0).
  /// The first task of the previous step is now known to be destroyed
  /// (S_j1 1 -> 0).
  bool first_target_destroyed = false;
  /// The robot was destroyed during the step (S_i 1 -> 0); its last report.
  bool destroyed = false;
  /// Threats the robot destroyed during the step.
  int kills = 0;
  /// The running option terminated ((5.45)–(5.50)); Choose follows unless
  /// the robot was destroyed or the step is final.
  bool decision = false;
  /// The episode is over (T_m, or one side gone): the team's last report,
  /// after its last planning step (EngagementTeam::FinalStep).
  bool final = false;
};

/// Chooses a robot's option at its decision points.
class BehaviourPolicy {
 public:
  virtual ~BehaviourPolicy() = default;
  /// Robot `robot`'s option for features f (called in robot index order).
  virtual Option Choose(int robot, const RobotFeatures& f) = 0;
  /// Every SMDP step, for every robot alive at the step's start, in robot
  /// index order, before Choose (if s.decision). Default: nothing.
  virtual void Step(int /*robot*/, const RobotFeatures& /*f*/, const SmdpStep& /*s*/) {}
  /// After every robot's Step and Choose of the SMDP step at t_s.
  virtual void EndStep(double /*t_s*/) {}
  /// "rule", "fixed:N", "random", ...
  virtual std::string name() const = 0;
};

/// The documented hand-written rule (docs/engagement.md): under fire
/// (threatened_by_unbeatable) → Concealment; no task → Move to the goal;
/// the first task within near_factor x the robot's attack range →
/// Engagement; else Move to the allocated target.
class RulePolicy final : public BehaviourPolicy {
 public:
  explicit RulePolicy(double near_factor = 1.0) : near_factor_(near_factor) {}
  Option Choose(int robot, const RobotFeatures& f) override;
  std::string name() const override { return "rule"; }

 private:
  double near_factor_;
};

/// Always the same option.
class FixedPolicy final : public BehaviourPolicy {
 public:
  explicit FixedPolicy(Option o) : o_(o) {}
  Option Choose(int, const RobotFeatures&) override { return o_; }
  std::string name() const override;

 private:
  Option o_;
};

/// A uniformly random option at every decision; robot i draws from its own
/// stream Rng::Derive(seed, {i}).
class RandomPolicy final : public BehaviourPolicy {
 public:
  RandomPolicy(std::uint64_t seed, int robots);
  Option Choose(int robot, const RobotFeatures& f) override;
  std::string name() const override { return "random"; }

 private:
  std::vector<Rng> rngs_;
};

/// "rule", "fixed:N" (N = 1..5), "random": the policy, or null for any
/// other text. `seed` and `robots` are for the random policy.
std::unique_ptr<BehaviourPolicy> MakeBehaviourPolicy(const std::string& spec, std::uint64_t seed, int robots);

}  // namespace mrsim::planners::team
