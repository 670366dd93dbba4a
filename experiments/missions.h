#pragma once
/// @file
/// The missions behind `mrsim run` and the experiments that drive robots:
/// each builds a sim::World from a compiled Model, a TeamPolicy from
/// planners/team, observers for its outputs, runs sim::RunEpisode once and
/// writes its files (docs/architecture.md "How to add a mission").

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "experiments/film.h"
#include "planners/trajectory_planner.h"
#include "sim/model.h"
#include "sim/physics.h"

namespace mrsim::experiments {

/// `mrsim run` on a world whose rendezvous target stands still (Sect. 4.4).
struct StationaryRendezvousRun {
  std::string world;  ///< The world file (recorded in the summary).
  std::uint64_t seed = 1;
  std::string out = "out/run";
  std::string video;
  FilmSettings film;  ///< View, size, rate and speed of the video and snapshots.
  sim::PhysicsBackend physics = sim::PhysicsBackend::kBullet;
  std::vector<double> snapshots;
  bool refine_pairs = true;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  /// A planner of `registry` by name (docs/planners.md) instead of
  /// Dec-VMCPSO: each robot plans alone from its initial pose to its
  /// stand-off point, and drives that path without re-planning. Empty: Dec-VMCPSO.
  std::string planner;
  const planners::PlannerRegistry* registry = nullptr;  ///< borrowed; null: DefaultPlannerRegistry()
  /// The mission time; absent: the latest t_d + 15 s, at least the world's <mrsim:duration>.
  std::optional<double> duration_s;
};
/// Plans with Dec-VMCPSO (or `planner`), tracks, measures; writes summary.json,
/// trajectory.csv and the video and snapshots asked for. Returns 0 when every
/// robot arrived without a collision, else 1 (MarkRendezvousOutcome). A
/// `planner` that fails for a robot (no path, or a path CheckTrajectory
/// rejects) is an mrsim::Error of kind kRuntime naming the robot and why.
int RunStationaryRendezvous(const std::shared_ptr<const sim::Model>& model, const StationaryRendezvousRun& run);

/// The moving-target rendezvous (Sect. 4.3.2): `mrsim exp moving-target`,
/// and `mrsim run` on a world whose target moves.
struct MovingTargetRun {
  std::string out;
  std::string world;  ///< The world file (recorded in the summary).
  std::string video;
  FilmSettings film;  ///< View, size, rate and speed of the video and snapshots.
  std::uint64_t seed = 1;
  sim::PhysicsBackend physics = sim::PhysicsBackend::kBullet;
  bool plots = true;
  bool thesis_loop = false;  ///< The loop exactly as Algorithms 7-8 print it.
  /// Decision: re-plan every 0.5 s (the thesis gives Table 4.4's 0.05 s per
  /// step but not the period); Sect. 4.3.2's N = 9, M = 2, S = 50, 100 iterations.
  double planning_period_s = 0.5;
  /// The mission time; absent: the world's <mrsim:duration>, else the latest t_d + 15 s.
  std::optional<double> duration_s;
  /// Decision: stop 0.15 m short of the target on the arrival heading (as
  /// `mrsim run` does for the stationary rendezvous): the stand-off points of
  /// headings 45 deg apart are 0.115 m apart, more than the 0.07 m e-puck
  /// diameter. Arrival = centre within standoff + 3 mm of the moving target.
  double standoff_m = 0.15;
  double arrival_slack_m = 0.003;
  std::vector<double> snapshots{0, 5, 10, 15, 20};
  /// The user chose `snapshots`: a time after the mission's end is an
  /// error. The default times are only those within the mission.
  bool snapshots_given = false;
};
/// Writes summary.json, velocities.csv, trajectory.csv, snapshots, plots and
/// the video asked for. Returns 0.
int RunMovingTargetMission(const std::shared_ptr<const sim::Model>& model, const MovingTargetRun& run);

/// The teammate term of (4.30)/(4.31) as mrsim's rendezvous missions use it:
/// robots planned earlier are moving obstacles that later ones keep this far
/// from, centre to centre, at equal times (1.5 cm between two 7 cm e-pucks).
inline constexpr double kSeparationM = 0.085;

}  // namespace mrsim::experiments
