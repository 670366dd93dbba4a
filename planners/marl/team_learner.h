#pragma once
/// @file
/// Algorithm 11 on the engagement team (thesis Sect. 5.3–5.5): a
/// team::BehaviourPolicy that chooses every robot's option epsilon-greedily
/// under its own weights, records the reward (5.40)–(5.44) of every SMDP
/// step, turns a terminated option into an SMDP transition (R-bar over its
/// K steps, gamma^K) and, once per SMDP step, runs one round of cooperative
/// GQ by diffusion over same-type robots ((5.51), SameTypeWeights).
/// Decisions: docs/learning.md.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planners/marl/diffusion.h"
#include "planners/marl/features.h"
#include "planners/marl/gq.h"
#include "planners/marl/rewards.h"
#include "planners/rng.h"
#include "planners/team/behaviours.h"

namespace mrsim::planners::marl {

/// The reward (5.40)–(5.44) of one robot for the SMDP step that `s` reports,
/// with the features f at its end (what TeamLearner learns from; also used to
/// measure the return of other policies).
/// With `reward` of kind kOutcome, OutcomeReward of the step instead.
double StepReward(const team::RobotFeatures& f, const team::SmdpStep& s, const FeatureScaling& scaling,
                  const RewardSpec& reward = {});

/// What one episode's learning did.
struct LearningStats {
  long transitions = 0;      ///< SMDP transitions learned from.
  double sum_abs_delta = 0;  ///< Sum of |delta| (each at its own robot's weights, before the round).
  double reward_sum = 0;     ///< Sum of the recorded step rewards.
  double mean_abs_delta() const { return transitions > 0 ? sum_abs_delta / static_cast<double>(transitions) : 0.0; }
};

/// One learning round of an episode (one SMDP step, or the episode's end):
/// each robot's transition of the step (nullopt: none) and which robots the
/// round's (5.51) matrices connect (alive at the step's start). A round
/// without any transition changes no weights.
struct LearningRound {
  double t_s = 0;
  std::vector<std::optional<Experience>> experiences;
  std::vector<bool> alive;
  bool any() const;
};

class TeamLearner final : public team::BehaviourPolicy {
 public:
  /// One learner per robot, robot i of type types[i]; cooperative: (5.51)
  /// matrices over same-type robots, else independent learners.
  TeamLearner(std::vector<int> types, const GqParams& params, const Exploration& exploration, bool cooperative = true);

  /// Starts episode n >= 1 (step sizes alpha_n, beta_n and epsilon_n):
  /// features scaled by `scaling` (T_m = scaling.mission_time_s), robot i's
  /// exploration drawn from Rng::Derive(seed, {i}). Every robot is alive.
  /// `reward`: what the robots are rewarded with (default (5.40)–(5.44)).
  void BeginEpisode(long n, const FeatureScaling& scaling, std::uint64_t seed, const RewardSpec& reward = {});
  /// The running options end as terminal transitions (mission over), one
  /// last round; returns the episode's statistics.
  LearningStats EndEpisode();

  team::Option Choose(int robot, const team::RobotFeatures& f) override;
  void Step(int robot, const team::RobotFeatures& f, const team::SmdpStep& s) override;
  void EndStep(double t_s) override;
  std::string name() const override { return "learning"; }

  /// The rounds of the current episode so far, in order (cleared by
  /// BeginEpisode).
  const std::vector<LearningRound>& rounds() const { return rounds_; }
  /// Applies `rounds` (e.g. those of an episode run by a copy of this
  /// learner) with step index n >= 1, each exactly as the online round
  /// would, and calls after(round) after each. Replaying an episode's rounds
  /// on a learner equal to the one that ran it gives its weights bit for bit.
  void Replay(const std::vector<LearningRound>& rounds, long n,
              const std::function<void(const LearningRound&)>& after = {});

  const std::vector<int>& types() const { return types_; }
  const DiffusionGq& learners() const { return gq_; }
  DiffusionGq& learners() { return gq_; }
  std::vector<Eigen::VectorXd> Weights() const;
  double epsilon() const { return epsilon_; }

 private:
  void Round(double t_s);
  void Apply(const LearningRound& round, long n);
  std::vector<int> types_;
  bool cooperative_;
  Exploration exploration_;
  DiffusionGq gq_;
  long n_ = 0;
  double epsilon_ = 0;
  FeatureScaling scaling_;
  RewardSpec reward_;
  std::vector<Rng> rngs_;
  std::vector<OptionRecord> records_;
  std::vector<Eigen::VectorXd> last_basis_;
  std::vector<std::optional<Experience>> pending_;
  std::vector<bool> alive_, dying_;
  LearningStats stats_;
  double last_t_s_ = 0;
  std::vector<LearningRound> rounds_;
};

}  // namespace mrsim::planners::marl
