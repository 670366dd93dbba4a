// The rewards (5.40)–(5.44) by hand, and the team learner's bookkeeping of
// Algorithm 11 on hand-made SMDP steps (docs/learning.md).
#include <gtest/gtest.h>

#include <cmath>

#include "planners/error.h"
#include "planners/marl/rewards.h"
#include "planners/marl/team_learner.h"

namespace mrsim::planners::marl {
namespace {

TEST(MarlRewards, HandComputedAttackAndKill) {
  RewardInputs in;
  in.robot_type = 1;
  in.distance_scale_m = 3;  // the arena diagonal
  in.robot_m = {0, 0};
  in.closest_threat_type = 3;  // P[1, 3] = -1, v = 1.0, 1.5 m = 0.5 diagonals
  in.closest_threat_m = {1.5, 0};
  in.W = false;
  in.A = true;
  in.first_target_type = 2;  // v = 0.8, aim 0.6 m = 0.2 diagonals from it
  in.first_target_m = {0, 2};
  in.target_m = {0, 1.4};
  in.goal_m = {3, 1.4};  // 3 m = 1 diagonal from the aim
  in.first_target_destroyed = true;
  in.t_s = 10;
  in.mission_time_s = 60;
  const RewardTerms r = Reward(in);
  EXPECT_NEAR(r.r1, -0.60653065971263342, 1e-15);  // -1 exp(-0.5 / 1.0)
  EXPECT_NEAR(r.r2, 1.5576015661428098, 1e-15);    // 2 exp(-0.2 / 0.8)
  EXPECT_EQ(r.r3, 10);
  EXPECT_EQ(r.r4, 0);
  EXPECT_NEAR(r.r5, -1.8393972058572117, 1e-15);  // -5 exp(-1), t < T_m
  EXPECT_NEAR(r.total(), -0.60653065971263342 + 1.5576015661428098 + 10 - 1.8393972058572117, 1e-14);
}

TEST(MarlRewards, HandComputedCooldownDeathAndMissionEnd) {
  RewardInputs in;
  in.robot_type = 2;
  in.distance_scale_m = 3;
  in.robot_m = {1, 1};
  in.closest_threat_type = 2;  // P[2, 2] = -2 at distance 0
  in.closest_threat_m = {1, 1};
  in.W = true;                 // r2 = 1 - exp(-d(x_i, x_j1) / v)
  in.first_target_type = 1;    // v = 0.5, 0.3 m = 0.1 diagonals from the robot
  in.first_target_m = {1.3, 1};
  in.target_m = {2, 2};        // ignored by r2 under cooldown
  in.goal_m = {2, 2};          // r5 = +5 exp(0) at t >= T_m
  in.robot_destroyed = true;
  in.t_s = 60;
  in.mission_time_s = 60;
  const RewardTerms r = Reward(in);
  EXPECT_NEAR(r.r1, -2, 1e-15);
  EXPECT_NEAR(r.r2, 0.18126924692201818, 1e-15);
  EXPECT_EQ(r.r3, 0);
  EXPECT_EQ(r.r4, -10);
  EXPECT_NEAR(r.r5, 5, 1e-15);
  // Not in range, no cooldown: 1 x exp(-d(x_target, x_j1) / v); no threat, no task: 0.
  in.W = false;
  in.A = false;
  in.first_target_type = 3;  // v = 1.0, aim 0.9 m = 0.3 diagonals away
  in.target_m = {1.3, 1.9};
  EXPECT_NEAR(Reward(in).r2, 0.74081822068171788, 1e-15);
  in.first_target_type = 0;
  in.closest_threat_type = 0;
  EXPECT_EQ(Reward(in).r1, 0);
  EXPECT_EQ(Reward(in).r2, 0);
  in.distance_scale_m = 0;
  EXPECT_THROW(Reward(in), PlannerError);
  in.distance_scale_m = 1;
  in.robot_type = 4;
  EXPECT_THROW(Reward(in), PlannerError);
}

// Two robots of one type: a decision, three rewarded steps, a termination.
TEST(MarlTeamLearner, TransitionsAfterTerminationAndSameTypeDiffusion) {
  TeamLearner learner({1, 1}, GqParams{}, Exploration{});
  learner.BeginEpisode(1, {3.0, 60.0}, 7);
  team::RobotFeatures f;
  f.robot_type = 1;
  f.goal_distance_m = 1;
  team::SmdpStep s;
  s.goal_m = {1, 0};
  s.decision = true;
  // Step 0: no option ran yet; robot 0 and 1 choose.
  for (int i = 0; i < 2; ++i) {
    learner.Step(i, f, s);
    learner.Choose(i, f);
  }
  learner.EndStep(0);
  EXPECT_TRUE(learner.Weights()[0].isZero());
  s.decision = false;
  for (int k = 1; k <= 3; ++k) {
    s.t_s = 0.5 * k;
    s.decision = k == 3;  // robot 0's option ends after K = 3 steps
    learner.Step(0, f, s);
    if (s.decision) learner.Choose(0, f);
    s.decision = false;
    learner.Step(1, f, s);
    learner.EndStep(s.t_s);
    if (k < 3) {
      EXPECT_TRUE(learner.Weights()[0].isZero()) << k;
    }
  }
  // Robot 0's transition (R-bar = -5 exp(-1 / 3) each step) moved both
  // robots' weights (same type, (5.51)) equally.
  const std::vector<Eigen::VectorXd> w = learner.Weights();
  EXPECT_GT(w[0].lpNorm<Eigen::Infinity>(), 0);
  EXPECT_EQ(w[0], w[1]);
  EXPECT_LT(w[0].sum(), 0);  // the rewards were negative
  // The final report at T_m: +5 exp(-1/3) each (5.44), terminal transitions.
  s.t_s = 60;
  s.final = s.decision = true;
  learner.Step(0, f, s);
  learner.Step(1, f, s);
  learner.EndStep(60);
  const LearningStats st = learner.EndEpisode();
  EXPECT_EQ(st.transitions, 3);  // robot 0 twice, robot 1 at the end
  EXPECT_NEAR(st.reward_sum, (6 * -5 + 2 * 5) * std::exp(-1.0 / 3.0), 1e-12);
}

// With one step to go (K = 1, terminal) and zero weights, delta = R-bar: the
// first update moves block o by alpha_1 * R * phi (TDC, chi = 0).
TEST(MarlTeamLearner, FirstTerminalUpdateIsTheRewardTimesTheBasis) {
  TeamLearner learner({2}, GqParams{}, Exploration{0.0, 1.0, 0.0}, false);
  learner.BeginEpisode(1, {3.0, 60.0}, 1);
  team::RobotFeatures f;
  f.robot_type = 2;
  team::SmdpStep s;
  s.decision = true;
  learner.Step(0, f, s);
  const team::Option o = learner.Choose(0, f);
  EXPECT_EQ(o, team::Option::kEngagement);  // greedy with zero weights: the lowest option
  learner.EndStep(0);
  s.t_s = 0.5;
  s.destroyed = true;  // r4 = -10, r5 = -5 exp(0)
  f.alive = false;
  learner.Step(0, f, s);
  learner.EndStep(0.5);
  team::RobotFeatures f0;
  f0.robot_type = 2;
  const Eigen::VectorXd x = RobotStateBasis(f0, {3.0, 60.0});
  const Eigen::VectorXd w = learner.Weights()[0];
  EXPECT_TRUE(w.head(kStateBasisSize).isApprox(-15.0 * x, 1e-14));
  EXPECT_TRUE(w.tail(kStateOptionSize - kStateBasisSize).isZero());
  EXPECT_EQ(learner.EndEpisode().transitions, 1);
}

// The outcome reward: a kill is worth 10 N_u / N_t, a death -10; over an
// episode the team's sum is 10 N_u (N_d / N_t + N_s / N_u - 1).
TEST(MarlOutcomeReward, KillsAndDeathsAtTheTeamsScale) {
  const RewardSpec spec{RewardKind::kOutcome, 6, 20};
  EXPECT_DOUBLE_EQ(OutcomeReward(0, false, spec), 0.0);
  EXPECT_DOUBLE_EQ(OutcomeReward(1, false, spec), 3.0);
  EXPECT_DOUBLE_EQ(OutcomeReward(2, true, spec), 6.0 - 10.0);
  EXPECT_THROW(OutcomeReward(-1, false, spec), PlannerError);
  EXPECT_THROW(OutcomeReward(0, false, RewardSpec{RewardKind::kOutcome, 0, 20}), PlannerError);
  // A made-up episode of 6 robots and 20 threats: robots 0..5 destroy
  // (3, 0, 2, 0, 1, 0) threats, robots 1 and 3 die. N_d = 6, N_s = 4.
  const int kills[6] = {3, 0, 2, 0, 1, 0};
  const bool dies[6] = {false, true, false, true, false, false};
  double team = 0;
  for (int i = 0; i < 6; ++i) team += OutcomeReward(kills[i], dies[i], spec);
  EXPECT_NEAR(team, 60.0 * (6.0 / 20 + 4.0 / 6 - 1), 1e-12);
  EXPECT_EQ(ParseRewardKind("outcome"), RewardKind::kOutcome);
  EXPECT_EQ(ParseRewardKind("thesis"), RewardKind::kThesis);
  EXPECT_STREQ(RewardKindName(RewardKind::kOutcome), "outcome");
  EXPECT_THROW(ParseRewardKind("Outcome"), PlannerError);
}

// StepReward follows the spec: the outcome kind ignores the shaping terms.
TEST(MarlOutcomeReward, StepRewardUsesTheOutcomeKindWhenAsked) {
  team::RobotFeatures f;
  f.robot_type = 1;
  f.closest_threat_type = 2;
  team::SmdpStep s;
  s.kills = 1;
  s.robot_m = {0.1, 0};
  s.closest_threat_m = {0.2, 0};
  const FeatureScaling scaling{3.0, 60.0};
  EXPECT_DOUBLE_EQ(StepReward(f, s, scaling, RewardSpec{RewardKind::kOutcome, 4, 8}), 5.0);
  // The thesis kind: r1 = P[1][2] exp(-(0.1 / 3) / v[2]) = -2 exp(-(0.1 / 3) / 0.8); r5 = -5
  // exp(0) (aim and goal both at the origin); no r2 (no task).
  const double expected = -2 * std::exp(-(0.1 / 3) / 0.8) - 5;
  EXPECT_NEAR(StepReward(f, s, scaling), expected, 1e-12);
}

}  // namespace
}  // namespace mrsim::planners::marl
