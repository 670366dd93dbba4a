#pragma once
/// @file
/// The learned behaviour policy of thesis Sect. 5.4–5.5: each robot picks the
/// option of the highest Q(s, o) = phi(s, o)^T varphi_i (5.10)–(5.13) under its
/// own weights, or an epsilon-greedy one with a caller's Rng. Weights and the
/// basis definition are plain data (weights(), StateBasisMonomials()), for
/// experiments/ to store.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "planners/marl/features.h"
#include "planners/rng.h"
#include "planners/team/behaviours.h"

namespace mrsim::planners::marl {

class LearnedPolicy final : public team::BehaviourPolicy {
 public:
  /// weights[i]: robot i's varphi, kStateOptionSize entries (block o = option
  /// index o, team::Option o + 1). epsilon > 0 needs rng, which must outlive
  /// the policy. Throws PlannerError on wrong sizes or a missing rng.
  LearnedPolicy(std::vector<Eigen::VectorXd> weights, const FeatureScaling& scaling, double epsilon = 0,
                Rng* rng = nullptr);

  /// Greedy (ties to the lower option number) or epsilon-greedy.
  team::Option Choose(int robot, const team::RobotFeatures& f) override;
  std::string name() const override { return "learned"; }

  /// Q(s, o) of robot `robot` for the features f.
  double Value(int robot, const team::RobotFeatures& f, team::Option o) const;
  const std::vector<Eigen::VectorXd>& weights() const { return weights_; }
  const FeatureScaling& scaling() const { return scaling_; }

 private:
  const Eigen::VectorXd& RobotWeights(int robot) const;
  std::vector<Eigen::VectorXd> weights_;
  FeatureScaling scaling_;
  double epsilon_;
  Rng* rng_;
};

}  // namespace mrsim::planners::marl
