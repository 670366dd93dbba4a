#include "planners/marl/rewards.h"

#include <cmath>

#include "planners/error.h"

namespace mrsim::planners::marl {

namespace {

void CheckType(int k, int lo, const char* what) {
  if (k < lo || k > 3) throw PlannerError(std::string("reward: ") + what + " out of range");
}

}  // namespace

double ThreatLevelPenalty(int robot_type, int threat_type) {
  static constexpr double kP[3][3] = {{-2, -2, -1}, {-1, -2, -2}, {-1, -1, -2}};
  CheckType(robot_type, 1, "robot type");
  CheckType(threat_type, 1, "threat type");
  return kP[robot_type - 1][threat_type - 1];
}

double ThreatDistanceScale(int threat_type) {
  static constexpr double kV[3] = {0.5, 0.8, 1.0};
  CheckType(threat_type, 1, "threat type");
  return kV[threat_type - 1];
}

RewardTerms Reward(const RewardInputs& in) {
  if (!(in.distance_scale_m > 0) || !std::isfinite(in.distance_scale_m))
    throw PlannerError("reward: distance scale must be > 0");
  CheckType(in.robot_type, 1, "robot type");
  CheckType(in.closest_threat_type, 0, "closest threat type");
  CheckType(in.first_target_type, 0, "first target type");
  auto d = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return (a - b).norm() / in.distance_scale_m; };
  RewardTerms r;
  if (in.closest_threat_type > 0) {
    const int k = in.closest_threat_type;
    r.r1 = ThreatLevelPenalty(in.robot_type, k) * std::exp(-d(in.robot_m, in.closest_threat_m) / ThreatDistanceScale(k));
  }
  if (in.first_target_type > 0) {
    const double v = ThreatDistanceScale(in.first_target_type);
    if (in.W)
      r.r2 = 1 - std::exp(-d(in.robot_m, in.first_target_m) / v);
    else
      r.r2 = (in.A ? 2.0 : 1.0) * std::exp(-d(in.target_m, in.first_target_m) / v);
  }
  r.r3 = in.first_target_destroyed ? 10.0 : 0.0;
  r.r4 = in.robot_destroyed ? -10.0 : 0.0;
  const double g = std::exp(-d(in.target_m, in.goal_m));
  r.r5 = in.t_s < in.mission_time_s ? -5 * g : 5 * g;
  return r;
}

double OutcomeReward(int kills, bool destroyed, const RewardSpec& spec) {
  if (kills < 0) throw PlannerError("outcome reward: negative kill count");
  if (spec.robots < 1 || spec.threats < 1) throw PlannerError("outcome reward: team sizes must be at least 1");
  return 10.0 * spec.robots * kills / spec.threats - (destroyed ? 10.0 : 0.0);
}

const char* RewardKindName(RewardKind kind) { return kind == RewardKind::kOutcome ? "outcome" : "thesis"; }

RewardKind ParseRewardKind(const std::string& name) {
  if (name == "thesis") return RewardKind::kThesis;
  if (name == "outcome") return RewardKind::kOutcome;
  throw PlannerError("reward: expected thesis or outcome, got \"" + name.substr(0, 40) + "\"");
}

}  // namespace mrsim::planners::marl
