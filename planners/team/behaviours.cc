#include "planners/team/behaviours.h"

#include <cmath>

namespace mrsim::planners::team {

const char* OptionName(Option o) {
  switch (o) {
    case Option::kEngagement: return "engagement";
    case Option::kConcealment: return "concealment";
    case Option::kMoveToTarget: return "move_to_target";
    case Option::kMoveToGoal: return "move_to_goal";
    case Option::kStandby: return "standby";
  }
  return "?";
}

std::optional<Option> OptionFromNumber(int n) {
  if (n < 1 || n > kOptionCount) return std::nullopt;
  return static_cast<Option>(n);
}

void OptionClock::Start(const RobotFeatures& f, int first_target_id) {
  started_ = true;
  steps_ = 0;
  last_ = f;
  last_target_ = first_target_id;
}

bool OptionClock::Step(const RobotFeatures& f, int first_target_id) {
  if (!started_) return true;
  ++steps_;
  bool end = steps_ > max_steps_;                 // (5.45): more than k SMDP steps
  end = end || f.W != last_.W || f.A != last_.A;  // (5.46), (5.47)
  // (5.48): the closest threat comes inside its own attack range.
  auto inside = [](const RobotFeatures& g) {
    return g.closest_threat_type > 0 && g.closest_threat_distance_m <= g.closest_threat_range_m;
  };
  end = end || (inside(f) && !inside(last_));
  end = end || (last_target_ >= 0 && !f.first_target_alive && first_target_id == last_target_);  // (5.49)
  end = end || first_target_id != last_target_;  // CBBA changed the first task (mrsim addition)
  end = end || (last_.alive && !f.alive);        // (5.50)
  last_ = f;
  last_target_ = first_target_id;
  return end;
}

Option RulePolicy::Choose(int, const RobotFeatures& f) {
  if (f.threatened_by_unbeatable) return Option::kConcealment;
  if (f.first_target_type == 0) return Option::kMoveToGoal;
  if (f.first_target_distance_m <= near_factor_ * f.own_range_m) return Option::kEngagement;
  return Option::kMoveToTarget;
}

std::string FixedPolicy::name() const { return "fixed:" + std::to_string(static_cast<int>(o_)); }

RandomPolicy::RandomPolicy(std::uint64_t seed, int robots) {
  for (int i = 0; i < robots; ++i) rngs_.push_back(Rng::Derive(seed, {static_cast<std::uint64_t>(i)}));
}

Option RandomPolicy::Choose(int robot, const RobotFeatures&) {
  return static_cast<Option>(1 + static_cast<int>(rngs_[robot].UniformInt(kOptionCount)));
}

std::unique_ptr<BehaviourPolicy> MakeBehaviourPolicy(const std::string& spec, std::uint64_t seed, int robots) {
  if (spec == "rule") return std::make_unique<RulePolicy>();
  if (spec == "random") return std::make_unique<RandomPolicy>(seed, robots);
  if (spec.rfind("fixed:", 0) == 0 && spec.size() == 7) {
    if (auto o = OptionFromNumber(spec[6] - '0')) return std::make_unique<FixedPolicy>(*o);
  }
  return nullptr;
}

}  // namespace mrsim::planners::team
