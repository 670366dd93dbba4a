#pragma once
/// @file
/// Episode runner: fixed-step physics, a team controller called every
/// control period with the measured states, and per-robot safety metrics.
/// The controller is any callable (planners/team behaviours see plain
/// poses); the observer sees every control step (trajectory rows, frames).

#include <functional>
#include <limits>
#include <vector>

#include "sim/geometry.h"
#include "sim/physics.h"

namespace mrsim::sim {

struct EpisodeOptions {
  double control_dt_s = 0.05;  ///< controller period; a multiple of the physics step
  double duration_s = 30.0;    ///< stop at this time at the latest
  RobotShape robot_shape;      ///< for clearance and robot-robot contact
};

/// Safety and distance metrics of one robot over an episode.
struct RobotMetrics {
  double min_clearance_m = std::numeric_limits<double>::infinity();
  double min_robot_distance_m = std::numeric_limits<double>::infinity();  ///< centre to centre
  int collisions = 0;  ///< contact episodes (obstacle or robot), counted on entry
  double path_length_m = 0;
};

/// (v, w) per UGV in canonical order.
using UgvCommands = std::vector<std::pair<double, double>>;
/// Called every control period with time and states; returns commands.
using TeamControllerFn = std::function<UgvCommands(double t_s, const std::vector<UgvState>& states)>;
/// Called after every control period (and once at t = 0) with the commands applied.
using EpisodeObserverFn =
    std::function<void(double t_s, const std::vector<UgvState>& states, const UgvCommands& commands)>;
/// Returns true to end the episode early (e.g. every robot arrived).
using EpisodeDoneFn = std::function<bool(double t_s, const std::vector<UgvState>& states)>;

struct EpisodeResult {
  std::vector<RobotMetrics> robots;
  double end_time_s = 0;
  long physics_steps = 0;
};

/// Runs until `done` or duration. Throws SimError if the control period is
/// not a positive multiple of the physics step.
EpisodeResult RunEpisode(Physics& physics, const Geometry& geometry, const EpisodeOptions& options,
                         const TeamControllerFn& controller, const EpisodeObserverFn& observer,
                         const EpisodeDoneFn& done);

}  // namespace mrsim::sim
