#pragma once
/// @file
/// Semantic checks of a parsed world: missions that cannot succeed are
/// refused before anything is planned. The world-file loader runs them on
/// every world it returns (so `world check` and every command that loads a
/// world see them); code that builds a WorldDef by hand can call them too.
///
/// Errors (FILE:LINE: element: message, at the element's line):
/// - UGVs whose footprint (the URDF body radius) leaves the arena or touches
///   an obstacle (FCL), or overlaps another UGV's footprint at the start;
/// - UAV start points and waypoints outside the arena or inside an obstacle
///   at the flight altitude; threats outside the arena or inside an obstacle;
/// - rendezvous targets outside the arena or where an arriving robot would
///   touch an obstacle; moving targets that leave the arena before the
///   mission needs them (their latest arrival time t_d; the mission duration
///   when no arrival at them has a time) or are not slower than every robot
///   sent to them;
/// - an arrival time t_d the robot cannot make even on the shortest
///   collision-free path at v_max (the robot's own v_max), or a target no
///   collision-free path reaches.
/// Warnings: a t_d whose margin over the shortest-path time is below
/// `WorldCheckOptions::td_warning_margin`.
///
/// The shortest path is searched on a grid over the arena (16-connected,
/// obstacles grown by the robot radius, signed distances from FCL at half the
/// robot's height). The errors use a relaxed grid, where a cell is free when
/// its centre is within half a cell diagonal of free space, and the grid
/// length divided by its worst-case overestimate (1.0275) less two cells: an
/// error means the mission is impossible, not merely hard.

#include <vector>

#include "sim/error.h"
#include "sim/world_def.h"

namespace mrsim::sim {

class Assets;

struct WorldCheckOptions {
  /// Warn when t_d < (1 + margin) * (shortest path length / v_max).
  double td_warning_margin = 0.05;
  /// Most grid cells along the longer arena side (the cell is at most half
  /// the robot radius unless that needs more cells than this).
  int max_grid_cells_per_axis = 300;
  /// Arrivals whose t_d is checked on the grid (two A* searches each); the
  /// others get the straight-line check only. Bounds the time of a hostile
  /// world with thousands of arrivals.
  int max_grid_searches = 16;
  /// Most UGVs and UAVs a world may hold.
  int max_robots = 1000;
};

/// Appends the semantic problems of `def` to `errors` and the warnings to
/// `warnings` (may be null). `def` must have passed the loader's per-element
/// checks (finite numbers, loadable URDFs and meshes); messages name
/// def.source_file and the elements' source lines. Does not throw on bad
/// input. URDFs and meshes come from `assets` when given (sim/assets.h: the
/// loader's, so that no file is read again), else from their files.
void ValidateWorld(const WorldDef& def, std::vector<Diagnostic>* errors, std::vector<Diagnostic>* warnings,
                   const WorldCheckOptions& options = {}, const Assets* assets = nullptr);

}  // namespace mrsim::sim
