#include "python/engagement_stepper.h"

#include <chrono>
#include <string>

#include "planners/marl/rewards.h"
#include "sim/error.h"

namespace mrsim::python {

using planners::team::Option;
using planners::team::RobotFeatures;
using planners::team::SmdpStep;

namespace {

// Thrown inside the worker by a Choose that is told to stop; caught by the
// worker's own loop only.
struct Aborted {};

}  // namespace

// The behaviour policy of the worker's episode: records the reports and
// asks the caller at every decision.
class EngagementStepper::Bridge final : public planners::team::BehaviourPolicy {
 public:
  explicit Bridge(EngagementStepper& owner) : owner_(owner) {}
  Option Choose(int robot, const RobotFeatures& f) override {
    owner_.features_[robot] = f;
    return owner_.WaitForAnswer(robot);
  }
  void Step(int robot, const RobotFeatures& f, const SmdpStep& s) override {
    EngagementStepper& o = owner_;
    o.features_[robot] = f;
    o.t_s_ = s.t_s;
    if (s.destroyed) o.destroyed_[robot] = 1;
    // The step that just ended, (5.40)–(5.44) as planners/marl's learner
    // records it; the first report of a robot ends no step.
    if (!o.started_[robot]) {
      o.started_[robot] = 1;
      return;
    }
    const planners::marl::RewardInputs in{
        .robot_type = f.robot_type, .W = f.W, .A = f.A, .robot_m = s.robot_m, .target_m = s.target_m,
        .goal_m = s.goal_m, .closest_threat_type = f.closest_threat_type, .closest_threat_m = s.closest_threat_m,
        .first_target_type = f.first_target_type, .first_target_m = s.first_target_m,
        .first_target_destroyed = s.first_target_destroyed, .robot_destroyed = s.destroyed, .t_s = s.t_s,
        .mission_time_s = o.scaling_.mission_time_s, .distance_scale_m = o.scaling_.arena_diagonal_m};
    o.rewards_[robot] += planners::marl::Reward(in).total();
  }
  std::string name() const override { return "python"; }

 private:
  EngagementStepper& owner_;
};

EngagementStepper::EngagementStepper(std::shared_ptr<const sim::Model> model, experiments::EngagementSettings settings)
    : bridge_(std::make_unique<Bridge>(*this)) {
  settings.behaviour = bridge_.get();
  episode_ = std::make_unique<experiments::EngagementEpisode>(std::move(model), settings);
  scaling_.arena_diagonal_m = episode_->arena_diagonal_m();
  scaling_.mission_time_s = episode_->mission_time_s();
  const int n = episode_->world().ugv_count();
  // Until a robot's first planning step: its type, range and distance to
  // the goal from the start pose (the team computes the rest).
  features_.resize(n);
  const sim::WorldDef& def = episode_->world().model().def();
  for (int i = 0; i < n; ++i) {
    const sim::UgvDef& u = episode_->world().model().ugvs()[i].def;
    RobotFeatures& f = features_[i];
    f.robot_type = u.type;
    f.own_range_m = def.mission.engagement.ugv_types[u.type - 1].attack_range_m;
    if (def.mission.goal_m) f.goal_distance_m = (*def.mission.goal_m - u.pose.xyz_m.head<2>()).norm();
  }
  rewards_.assign(n, 0.0);
  started_.assign(n, 0);
  destroyed_.assign(n, 0);
  std::unique_lock lock(mutex_);
  worker_turn_ = true;
  worker_ = std::thread([this] {
    std::optional<experiments::EngagementResult> result;
    std::exception_ptr error;
    try {
      result = episode_->Run();
    } catch (const Aborted&) {
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard g(mutex_);
    result_ = std::move(result);
    error_ = error;
    pending_ = -1;
    worker_turn_ = false;
    cv_.notify_all();
  });
  WaitForTurn(lock, false);
  lock.unlock();
  Rethrow();
}

EngagementStepper::~EngagementStepper() { Close(); }

Option EngagementStepper::WaitForAnswer(int robot) {
  std::unique_lock lock(mutex_);
  pending_ = robot;
  answer_.reset();
  worker_turn_ = false;
  cv_.notify_all();
  WaitForTurn(lock, true);
  if (abort_) throw Aborted{};
  return *answer_;
}

void EngagementStepper::RunWorker(std::unique_lock<std::mutex>& lock) {
  worker_turn_ = true;
  cv_.notify_all();
  WaitForTurn(lock, false);
}

void EngagementStepper::WaitForTurn(std::unique_lock<std::mutex>& lock, bool worker) {
  lock.unlock();
  const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(50);
  while (worker_turn_.load(std::memory_order_acquire) != worker && std::chrono::steady_clock::now() < until) {
  }
  lock.lock();
  cv_.wait(lock, [&] { return worker_turn_.load() == worker; });
}

void EngagementStepper::Answer(Option option) {
  if (closed_) throw sim::SimError("engagement stepper: the episode was closed");
  if (pending_ < 0) throw sim::SimError("engagement stepper: no decision is pending (the episode is over)");
  if (answering_.exchange(true)) throw sim::SimError("engagement stepper: answered from two threads at once");
  struct Done {
    std::atomic<bool>& flag;
    ~Done() { flag = false; }
  } done{answering_};
  {
    std::unique_lock lock(mutex_);
    answer_ = option;
    RunWorker(lock);
  }
  Rethrow();
}

void EngagementStepper::Close() {
  if (closed_) return;
  closed_ = true;
  {
    std::unique_lock lock(mutex_);
    if (pending_ >= 0) {
      abort_ = true;
      RunWorker(lock);
    }
  }
  if (worker_.joinable()) worker_.join();
}

void EngagementStepper::Rethrow() {
  if (!error_) return;
  std::exception_ptr e = error_;
  error_ = nullptr;
  std::rethrow_exception(e);
}

std::vector<double> EngagementStepper::TakeRewards() {
  std::vector<double> out(rewards_.size(), 0.0);
  out.swap(rewards_);
  return out;
}

planners::marl::StateVector EngagementStepper::scaled_features(int i) const {
  return planners::marl::ScaleFeatures(features_[i], scaling_);
}

const experiments::EngagementResult& EngagementStepper::result() const {
  if (!result_) throw sim::SimError("engagement stepper: no result (the episode is still running or was closed)");
  return *result_;
}

}  // namespace mrsim::python
