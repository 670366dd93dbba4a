#include "planners/marl/learned_policy.h"

#include <utility>

#include "planners/error.h"
#include "planners/marl/gq.h"

namespace mrsim::planners::marl {

LearnedPolicy::LearnedPolicy(std::vector<Eigen::VectorXd> weights, const FeatureScaling& scaling, double epsilon,
                             Rng* rng)
    : weights_(std::move(weights)), scaling_(scaling), epsilon_(epsilon), rng_(rng) {
  for (const Eigen::VectorXd& w : weights_)
    if (w.size() != kStateOptionSize) throw PlannerError("marl policy: each robot needs kStateOptionSize weights");
  if (!(epsilon >= 0 && epsilon <= 1)) throw PlannerError("marl policy: epsilon must be in [0, 1]");
  if (epsilon > 0 && rng == nullptr) throw PlannerError("marl policy: epsilon-greedy needs an Rng");
}

const Eigen::VectorXd& LearnedPolicy::RobotWeights(int robot) const {
  if (robot < 0 || robot >= static_cast<int>(weights_.size())) throw PlannerError("marl policy: no weights for robot");
  return weights_[robot];
}

double LearnedPolicy::Value(int robot, const team::RobotFeatures& f, team::Option o) const {
  return OptionValue(RobotWeights(robot), RobotStateBasis(f, scaling_), OptionIndex(o), kOptions);
}

team::Option LearnedPolicy::Choose(int robot, const team::RobotFeatures& f) {
  const Eigen::VectorXd& w = RobotWeights(robot);
  if (epsilon_ > 0 && rng_->Uniform() < epsilon_)
    return OptionOfIndex(static_cast<int>(rng_->UniformInt(static_cast<std::uint64_t>(kOptions))));
  return OptionOfIndex(GreedyOption(w, RobotStateBasis(f, scaling_), kOptions));
}

}  // namespace mrsim::planners::marl
