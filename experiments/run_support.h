#pragma once
/// @file
/// Helpers shared by the experiment commands: atomic file output, the
/// --physics flag, the arrival rule (first time within a radius of the
/// target, the crossing interpolated between control samples) on executed
/// samples and on planned references, policy timing, and running a
/// matplotlib script.

#include <Eigen/Dense>
#include <memory>
#include <nlohmann/json.hpp>
#include <functional>
#include <string>
#include <vector>

#include "experiments/cli.h"
#include "planners/tracking.h"
#include "planners/trajectory_planner.h"
#include "planners/team/policy.h"
#include "sim/model.h"
#include "sim/physics.h"
#include "sim/world_def.h"
#include "sim/world_file.h"

namespace mrsim::experiments {

/// The outcome of a rendezvous run (README "Exit codes"): robot i succeeds
/// when it arrived (`arrival_time_s` not null) without a collision
/// (`collisions` 0). Sets each entry of summary["robots"]'s `success` and
/// `failure` (null, or the reasons in words), summary["success"] (every robot
/// succeeded) and returns it; the caller exits 1 when it is false.
bool MarkRendezvousOutcome(nlohmann::json* summary, double duration_s);

/// Throws InputError (exit 2, before any planning) when a --snapshots time
/// is after the mission's end at end_s: a snapshot that can never be taken.
void CheckSnapshotTimes(const std::vector<double>& times_s, double end_s);

/// 0 when `success`, else 1 after one line on stderr naming each robot that
/// failed and why (the summary of MarkRendezvousOutcome).
int OutcomeExitCode(const nlohmann::json& summary, bool success);

/// The <mrsim:arrival> of robot `name` in the world's mission, or null.
const sim::ArrivalDef* FindArrival(const sim::WorldDef& def, const std::string& name);

/// Times the calls of another policy (wall clock; for the run summaries).
class TimedPolicy final : public planners::team::TeamPolicy {
 public:
  explicit TimedPolicy(planners::team::TeamPolicy& inner) : inner_(inner) {}
  planners::team::Commands Act(const planners::team::Observation& obs) override;
  double first_call_ms() const { return first_ms_; }
  double total_ms() const { return total_ms_; }

 private:
  planners::team::TeamPolicy& inner_;
  double first_ms_ = 0, total_ms_ = 0;
  long calls_ = 0;
};

/// Writes text to path through a temporary file in the same folder and a
/// rename, so readers never see a half-written file (sim/world_file.h).
using sim::WriteFileAtomic;

/// The median of v (the mean of the two middle values when v has an even
/// size); NaN when v is empty.
double Median(std::vector<double> v);

/// "bullet" or "kinematic"; anything else throws InputError naming `flag`.
sim::PhysicsBackend ParsePhysicsFlag(const std::string& flag, const std::string& value);

/// Arrival = the first time the distance to the target drops to `radius`.
/// Fed one sample per control step; the crossing time and heading are
/// interpolated linearly between the last sample outside and the first
/// inside (the heading along the shorter arc).
class ArrivalDetector {
 public:
  explicit ArrivalDetector(double radius_m) : radius_(radius_m) {}
  /// Returns true on the sample that completes the arrival.
  bool Update(double t_s, double distance_m, double heading_rad);
  bool arrived() const { return arrived_; }
  double time_s() const { return time_; }        ///< valid once arrived()
  double heading_rad() const { return heading_; }  ///< valid once arrived()
  double radius_m() const { return radius_; }

 private:
  double radius_;
  bool arrived_ = false, has_prev_ = false;
  double prev_t_ = 0, prev_d_ = 0, prev_h_ = 0;
  double time_ = 0, heading_ = 0;
};

/// The same rule on a planned path: the reference sampled every dt_s from
/// t0 to tf (+ one step), fed to an ArrivalDetector. Not arrived if the
/// reference never comes within the radius.
ArrivalDetector PlannedArrival(const planners::PathReference& ref, const Eigen::Vector2d& target, double radius_m,
                               double dt_s = 1e-3);
/// Same, for a target that moves: target_at(t) is its position at time t.
ArrivalDetector PlannedArrival(const planners::PathReference& ref,
                               const std::function<Eigen::Vector2d(double)>& target_at, double radius_m,
                               double dt_s = 1e-3);
/// Same, on a time-stamped path of a TrajectoryPlanner (stationary target).
ArrivalDetector PlannedArrival(const planners::TimedPath& path, const Eigen::Vector2d& target, double radius_m,
                               double dt_s = 1e-3);

/// Sample mean, standard deviation (n - 1) and the normal-approximation
/// 95 % interval mean ± 1.96 sd / sqrt(n) (sd 0 for one sample).
struct MeanCi {
  double mean = 0, sd = 0, lo = 0, hi = 0;
};
MeanCi MeanWithCi95(const std::vector<double>& x);

/// sim::Model::Load, then the world's warnings (sim/world_validate.h: e.g. a
/// t_d with little margin) on stderr, one line each, so that every command
/// that runs a world says what `world check` would.
std::shared_ptr<const sim::Model> LoadWorldModel(const std::string& path);

/// The models folder: $MRSIM_MODELS_DIR, else share/mrsim/models beside an
/// installed executable (P/bin/mrsim), else the source tree's models/.
std::string ModelsDir();

/// The plot scripts' folder, found as ModelsDir() is: $MRSIM_PLOTS_DIR,
/// share/mrsim/plots of an installed mrsim, the source tree's experiments/plots.
std::string PlotsDir();

/// The UAVs' patrol of a world: each UAV's waypoints from its initial
/// desired state (sim/uav.h InitialReference), advanced every dt_s.
planners::team::UavPatrol MakeUavPatrol(const sim::Model& model, double dt_s);

/// Runs `python3 PlotsDir()/SCRIPT ARGS...`.
/// Returns false, after a note on stderr, when python3 or matplotlib is
/// missing or the script fails; the command's CSV output stands either way.
bool RunPlotScript(const std::string& script, const std::vector<std::string>& args);

}  // namespace mrsim::experiments
