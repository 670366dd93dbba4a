#include "planners/marl/team_learner.h"

#include <algorithm>
#include <cmath>

#include "planners/error.h"
#include "planners/marl/rewards.h"

namespace mrsim::planners::marl {

TeamLearner::TeamLearner(std::vector<int> types, const GqParams& params, const Exploration& exploration,
                         bool cooperative)
    : types_(std::move(types)), cooperative_(cooperative), exploration_(exploration),
      gq_(static_cast<int>(types_.size()), kStateBasisSize, kOptions, params) {
  if (types_.empty()) throw PlannerError("team learner: no robots");
}

void TeamLearner::BeginEpisode(long n, const FeatureScaling& scaling, std::uint64_t seed, const RewardSpec& reward) {
  if (n < 1) throw PlannerError("team learner: episode numbers start at 1");
  const size_t N = types_.size();
  n_ = n;
  epsilon_ = exploration_.Epsilon(n);
  scaling_ = scaling;
  reward_ = reward;
  rngs_.clear();
  for (size_t i = 0; i < N; ++i) rngs_.push_back(Rng::Derive(seed, {static_cast<std::uint64_t>(i)}));
  records_.assign(N, OptionRecord());
  last_basis_.assign(N, Eigen::VectorXd());
  pending_.assign(N, std::nullopt);
  alive_.assign(N, true);
  dying_.assign(N, false);
  stats_ = LearningStats();
  last_t_s_ = 0;
  rounds_.clear();
}

bool LearningRound::any() const {
  for (const std::optional<Experience>& e : experiences)
    if (e) return true;
  return false;
}

double StepReward(const team::RobotFeatures& f, const team::SmdpStep& s, const FeatureScaling& scaling,
                  const RewardSpec& reward) {
  if (reward.kind == RewardKind::kOutcome) return OutcomeReward(s.kills, s.destroyed, reward);
  RewardInputs in;
  in.robot_type = f.robot_type;
  in.W = f.W;
  in.A = f.A;
  in.robot_m = s.robot_m;
  in.target_m = s.target_m;
  in.goal_m = s.goal_m;
  in.closest_threat_type = f.closest_threat_type;
  in.closest_threat_m = s.closest_threat_m;
  in.first_target_type = f.first_target_type;
  in.first_target_m = s.first_target_m;
  in.first_target_destroyed = s.first_target_destroyed;
  in.robot_destroyed = s.destroyed;
  in.t_s = s.t_s;
  in.mission_time_s = scaling.mission_time_s;
  in.distance_scale_m = scaling.arena_diagonal_m;
  return Reward(in).total();
}

team::Option TeamLearner::Choose(int robot, const team::RobotFeatures& f) {
  const Eigen::VectorXd x = RobotStateBasis(f, scaling_);
  const int o = gq_.agent(robot).EpsilonGreedy(x, epsilon_, rngs_.at(robot));
  records_[robot].Start(x, o);
  last_basis_[robot] = x;
  return OptionOfIndex(o);
}

void TeamLearner::Step(int robot, const team::RobotFeatures& f, const team::SmdpStep& s) {
  OptionRecord& rec = records_.at(robot);
  const Eigen::VectorXd x = RobotStateBasis(f, scaling_);
  last_basis_[robot] = x;
  if (!rec.started()) return;  // the first step: no option has run yet
  const double r = StepReward(f, s, scaling_, reward_);
  rec.AddReward(r);
  stats_.reward_sum += r;
  if (s.decision || s.destroyed || s.final) pending_[robot] = rec.Transition(x, s.destroyed || s.final);
  if (s.final) rec = OptionRecord();
  if (s.destroyed) {
    rec = OptionRecord();
    dying_[robot] = true;
  }
}

void TeamLearner::EndStep(double t_s) { Round(t_s); }

void TeamLearner::Apply(const LearningRound& round, long n) {
  if (!round.any()) return;
  // A robot destroyed in this step still reports its last transition; from
  // the next round on nobody listens to it (Sect. 5.5).
  if (cooperative_) {
    const Eigen::MatrixXd w = SameTypeWeights(types_, round.alive);
    gq_.SetMatrices(w, w);
  }
  gq_.Update(round.experiences, n);
}

void TeamLearner::Replay(const std::vector<LearningRound>& rounds, long n,
                         const std::function<void(const LearningRound&)>& after) {
  for (const LearningRound& r : rounds) {
    if (r.experiences.size() != types_.size() || r.alive.size() != types_.size())
      throw PlannerError("team learner: a round of another team size");
    Apply(r, n);
    if (after) after(r);
  }
}

void TeamLearner::Round(double t_s) {
  last_t_s_ = t_s;
  for (size_t i = 0; i < pending_.size(); ++i) {
    if (!pending_[i]) continue;
    // |delta| at the robot's own weights, before the round (learning.csv).
    const Experience& e = *pending_[i];
    const GqLearner& g = gq_.agent(static_cast<int>(i));
    const double next = e.terminal ? 0.0 : g.Value(e.next_state, g.Greedy(e.next_state));
    const double delta = e.mean_reward + std::pow(g.params().gamma, e.steps) * next - g.Value(e.state, e.option);
    stats_.sum_abs_delta += std::abs(delta);
    ++stats_.transitions;
  }
  rounds_.push_back({t_s, pending_, alive_});
  Apply(rounds_.back(), n_);
  for (size_t i = 0; i < pending_.size(); ++i) {
    pending_[i].reset();
    if (dying_[i]) alive_[i] = false;
  }
}

LearningStats TeamLearner::EndEpisode() {
  bool any = false;
  for (size_t i = 0; i < records_.size(); ++i)
    if (records_[i].started() && records_[i].steps() > 0) {
      pending_[i] = records_[i].Transition(last_basis_[i], true);
      any = true;
    }
  if (any) Round(last_t_s_);  // else no round: rounds() holds the SMDP steps only
  records_.assign(records_.size(), OptionRecord());
  return stats_;
}

std::vector<Eigen::VectorXd> TeamLearner::Weights() const {
  std::vector<Eigen::VectorXd> w;
  for (int i = 0; i < gq_.agents(); ++i) w.push_back(gq_.agent(i).weights());
  return w;
}

}  // namespace mrsim::planners::marl
