#pragma once
/// @file
/// The reward of one robot for one SMDP step (thesis Sect. 5.4.3,
/// (5.40)–(5.44)): R = r1 + r2 + r3 + r4 + r5, distances divided by the
/// arena diagonal as the features are (docs/learning.md).

#include <Eigen/Core>
#include <string>

namespace mrsim::planners::marl {

/// What the reward of one SMDP step looks at (raw units).
struct RewardInputs {
  int robot_type = 1;                  ///< k_i, 1..3.
  bool W = false, A = false;           ///< Weapon cooldown, inside attack range.
  Eigen::Vector2d robot_m = Eigen::Vector2d::Zero();   ///< x_i.
  /// x_target: the point the behaviour drives to (the robot's aim); the
  /// robot's own position when it has none (Standby, no hiding place).
  Eigen::Vector2d target_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();    ///< x_goal.
  int closest_threat_type = 0;         ///< k_j-, 0: no known live threat (r1 = 0).
  Eigen::Vector2d closest_threat_m = Eigen::Vector2d::Zero();  ///< x_j-.
  int first_target_type = 0;           ///< k_j1, 0: no task (r2 = 0).
  Eigen::Vector2d first_target_m = Eigen::Vector2d::Zero();    ///< x_j1.
  bool first_target_destroyed = false;  ///< S_j1 went 1 -> 0 in this step (r3).
  bool robot_destroyed = false;         ///< S_i went 1 -> 0 in this step (r4).
  double t_s = 0;                       ///< t.
  double mission_time_s = 1;            ///< T_m.
  double distance_scale_m = 1;          ///< Distances are divided by this (the arena diagonal, > 0).
};

/// The five terms of (5.40)–(5.44).
struct RewardTerms {
  double r1 = 0, r2 = 0, r3 = 0, r4 = 0, r5 = 0;
  double total() const { return r1 + r2 + r3 + r4 + r5; }
};

/// (5.40): P = [[-2, -2, -1], [-1, -2, -2], [-1, -1, -2]] (rows k_i, columns
/// k_j-) and v = (0.5, 0.8, 1.0) by threat type.
double ThreatLevelPenalty(int robot_type, int threat_type);
double ThreatDistanceScale(int threat_type);

/// r1..r5 of (5.40)–(5.44):
///   r1 = P[k_i, k_j-] exp(-d(x_i, x_j-) / v[k_j-])                (0 without a threat);
///   r2 = 2 exp(-d(x_target, x_j1) / v[k_j1]) if W = 0 and A = 1,
///          exp(-d(x_target, x_j1) / v[k_j1]) if W = 0 and A = 0,
///        1 - exp(-d(x_i, x_j1) / v[k_j1])    if W = 1             (0 without a task);
///   r3 = 10 if S_j1 went 1 -> 0;  r4 = -10 if S_i went 1 -> 0;
///   r5 = -5 exp(-d(x_target, x_goal)) if t < T_m, else +5 exp(-d(x_target, x_goal)),
/// with d the Euclidean distance / distance_scale_m. Throws PlannerError on
/// a type out of range or a non-positive scale.
RewardTerms Reward(const RewardInputs& in);

/// Which reward a learner is given (docs/learning.md, "An outcome reward").
enum class RewardKind {
  kThesis,   ///< (5.40)–(5.44), Reward above.
  kOutcome,  ///< OutcomeReward below: the team's survival + destruction, per robot.
};

/// The reward settings of a team: the kind and the team's sizes N_u, N_t.
struct RewardSpec {
  RewardKind kind = RewardKind::kThesis;
  int robots = 1;   ///< N_u > 0.
  int threats = 1;  ///< N_t > 0.
};

/// The outcome reward of one robot for one SMDP step: 10 N_u / N_t for each
/// threat the robot destroyed in the step, -10 if it was destroyed. Summed
/// over the team and an episode (undiscounted) it is 10 N_u (N_d / N_t +
/// N_s / N_u - 1): the episode's survival + destruction, shifted and scaled,
/// so a policy's return ranks it as the mission's measure does. Throws
/// PlannerError on negative kills or team sizes below 1.
double OutcomeReward(int kills, bool destroyed, const RewardSpec& spec);

/// "thesis" / "outcome", and back (PlannerError on another name).
const char* RewardKindName(RewardKind kind);
RewardKind ParseRewardKind(const std::string& name);

}  // namespace mrsim::planners::marl
