#pragma once
/// @file
/// The one episode loop (docs/architecture.md): every control period the
/// TeamPolicy gets the World's observation and its commands are applied; the
/// World steps at its physics rate in between. Metrics, trajectory rows,
/// videos and snapshots are observers. A mission adds a policy and
/// observers, never a loop.

#include <functional>
#include <limits>
#include <span>
#include <vector>

#include "planners/team/policy.h"
#include "sim/geometry.h"
#include "sim/world.h"

namespace mrsim::sim {

struct EpisodeOptions {
  double control_dt_s = 0.05;  ///< Policy period; a multiple of the physics step.
  double duration_s = 30.0;    ///< Stop at this time at the latest.
  RobotShape robot_shape;      ///< For clearance and robot-robot contact.
  /// Run the MetricsObserver; false for missions that read none of its
  /// metrics (EpisodeResult::robots is then empty).
  bool metrics = true;
  /// Asked before every period: false skips the policy (and building its
  /// observation) for that period and the World keeps the commands it holds —
  /// for a policy whose commands change only on events (the EPO team after a
  /// loss, sim/epo_scenario.cc). Empty: the policy acts every period.
  std::function<bool(const World&)> act_if;
  /// Fill EpisodeFrame::ugvs after every period; false leaves them empty
  /// after the start (observers that read the World themselves; needs metrics off).
  bool measure = true;
};

/// What observers see after every control period (and once at the start).
struct EpisodeFrame {
  double t_s = 0;
  std::vector<UgvState> ugvs;              ///< Canonical order.
  planners::team::Commands commands;       ///< Applied in the period just ended (zero at the start).
};

/// Watches an episode; may end it early.
class EpisodeObserver {
 public:
  virtual ~EpisodeObserver() = default;
  /// Called once before the first period, then after every period.
  virtual void Observe(const World& world, const EpisodeFrame& frame) = 0;
  /// Called after every physics step, the period's last included, before
  /// Observe (the World between control periods: video frames at their own
  /// rate). Does nothing unless overridden.
  virtual void ObserveStep(const World&) {}
  /// Asked before every period: true ends the episode.
  virtual bool Done(const World&, const EpisodeFrame&) { return false; }
};

/// An observer from callables (`done` may be empty).
class FunctionObserver final : public EpisodeObserver {
 public:
  using ObserveFn = std::function<void(const World&, const EpisodeFrame&)>;
  using DoneFn = std::function<bool(const World&, const EpisodeFrame&)>;
  explicit FunctionObserver(ObserveFn observe, DoneFn done = {}) : observe_(std::move(observe)), done_(std::move(done)) {}
  void Observe(const World& world, const EpisodeFrame& frame) override {
    if (observe_) observe_(world, frame);
  }
  bool Done(const World& world, const EpisodeFrame& frame) override { return done_ && done_(world, frame); }

 private:
  ObserveFn observe_;
  DoneFn done_;
};

/// Safety and distance metrics of one robot over an episode.
struct RobotMetrics {
  double min_clearance_m = std::numeric_limits<double>::infinity();
  double min_robot_distance_m = std::numeric_limits<double>::infinity();  ///< Centre to centre.
  int collisions = 0;  ///< Contact episodes (obstacle or robot), counted on entry.
  double path_length_m = 0;
};

/// The per-robot metrics as an observer (RunEpisode runs one unless
/// EpisodeOptions::metrics is false).
class MetricsObserver final : public EpisodeObserver {
 public:
  explicit MetricsObserver(RobotShape shape) : shape_(shape) {}
  void Observe(const World& world, const EpisodeFrame& frame) override;
  const std::vector<RobotMetrics>& robots() const { return robots_; }

 private:
  RobotShape shape_;
  std::vector<RobotMetrics> robots_;
  std::vector<bool> in_contact_;
  std::vector<Eigen::Vector2d> last_;
  std::vector<Eigen::Vector2d> anchor_;   // where each robot's clearance was last computed
  std::vector<double> anchor_clearance_;  // and its value there
};

struct EpisodeResult {
  std::vector<RobotMetrics> robots;
  double end_time_s = 0;
  long physics_steps = 0;
};

/// Runs `policy` on `world` until an observer says done or the duration
/// has passed. Throws SimError if the control period is not a positive
/// multiple of the physics step or the duration is not positive.
EpisodeResult RunEpisode(World& world, planners::team::TeamPolicy& policy, const EpisodeOptions& options,
                         std::span<EpisodeObserver* const> observers = {});

}  // namespace mrsim::sim
