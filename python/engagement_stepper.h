#pragma once
/// @file
/// The engagement mission one decision at a time (docs/python.md): the
/// episode of experiments/engagement_mission.h runs, unchanged, on a worker
/// thread whose behaviour policy hands every Choose call (robot i's option at
/// its decision point, thesis Sect. 5.1, (5.45)–(5.50)) to the caller and
/// waits for the answer. Only one of the two threads runs at a time, so the
/// episode is the one EngagementEpisode::Run() plays with a policy that
/// makes the same choices: same seed, same choices, same World state hash.
///
/// Each SMDP step's reward (5.40)–(5.44) of every robot is summed until the
/// caller takes it (TakeRewards), as the learner of planners/marl records it.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "experiments/engagement_mission.h"
#include "planners/marl/features.h"
#include "planners/team/behaviours.h"

namespace mrsim::python {

class EngagementStepper {
 public:
  /// Builds the episode (settings.behaviour is replaced by the stepper's
  /// own) and runs it to the first decision. Throws what EngagementEpisode
  /// throws (InputError: not an engagement world, bad mission time).
  EngagementStepper(std::shared_ptr<const sim::Model> model, experiments::EngagementSettings settings);
  /// Stops a running episode (Close) and joins the worker.
  ~EngagementStepper();
  EngagementStepper(const EngagementStepper&) = delete;
  EngagementStepper& operator=(const EngagementStepper&) = delete;

  /// The robot whose option is asked for, or -1 once the episode is over.
  int pending() const { return pending_; }
  /// Answers the pending decision and runs to the next one or to the end.
  /// Throws SimError when nothing is pending or another thread is answering;
  /// rethrows an error of the episode. One caller thread at a time.
  void Answer(planners::team::Option option);
  /// Ends the episode where it stands (the worker unwinds and exits);
  /// afterwards only done(), closed() and the accessors below may be used.
  void Close();
  bool done() const { return pending_ < 0; }
  bool closed() const { return closed_; }

  /// Each robot's reward summed over the SMDP steps since the last call
  /// (zero for a robot without a finished step), then reset.
  std::vector<double> TakeRewards();
  /// Robot i's features at its last SMDP step (at the start: the first).
  const planners::team::RobotFeatures& features(int i) const { return features_[i]; }
  /// ScaleFeatures of features(i) (planners/marl/features.h).
  planners::marl::StateVector scaled_features(int i) const;
  /// Whether robot i has reported its destruction (its last SMDP step).
  bool reported_destroyed(int i) const { return destroyed_[i]; }
  /// Time of the SMDP step being decided (the last one when done) [s].
  double t_s() const { return t_s_; }

  const experiments::EngagementEpisode& episode() const { return *episode_; }
  /// The episode's result; only when done() and not closed().
  const experiments::EngagementResult& result() const;

 private:
  class Bridge;
  // Worker side: called from Bridge::Choose; blocks until answered.
  planners::team::Option WaitForAnswer(int robot);
  // Caller side: lets the worker run until it asks again or finishes.
  void RunWorker(std::unique_lock<std::mutex>& lock);
  // Waits (lock held on entry and exit) until worker_turn_ == worker: spins
  // for a few tens of microseconds first, since the other side usually
  // answers within that, then sleeps on cv_.
  void WaitForTurn(std::unique_lock<std::mutex>& lock, bool worker);
  void Rethrow();

  std::unique_ptr<Bridge> bridge_;
  std::unique_ptr<experiments::EngagementEpisode> episode_;
  planners::marl::FeatureScaling scaling_;
  std::vector<planners::team::RobotFeatures> features_;
  std::vector<double> rewards_;
  std::vector<std::uint8_t> started_, destroyed_;
  double t_s_ = 0;

  std::mutex mutex_;
  std::condition_variable cv_;
  // True while the worker runs, false while the caller does; written under
  // mutex_, read while spinning without it (WaitForTurn).
  std::atomic<bool> worker_turn_{false};
  bool abort_ = false;
  std::atomic<bool> answering_{false};  // an Answer is running (one caller thread at a time)
  bool closed_ = false;
  int pending_ = -1;
  std::optional<planners::team::Option> answer_;
  std::optional<experiments::EngagementResult> result_;
  std::exception_ptr error_;
  std::thread worker_;
};

}  // namespace mrsim::python
