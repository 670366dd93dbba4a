#pragma once
/// @file
/// Shortest paths on a grid around a ClearanceField: the global guess that
/// seeds VMCPSO's swarm (docs/planner_reliability.md) and the feasibility
/// measure of the held-out problem generator.

#include <Eigen/Dense>
#include <vector>

#include "planners/clearance.h"

namespace mrsim::planners {

/// A path found by GridShortestPath.
struct GridPath {
  std::vector<Eigen::Vector2d> points;  ///< from a to b (empty: none)
  double length_m = 0;                  ///< of the polyline through `points`
  bool found() const { return !points.empty(); }
};

/// Dijkstra over the cells of a `cell_m` grid covering [lo, hi] whose centre
/// has Margin >= margin_m, 16-connected (straight, diagonal and knight's
/// moves, each allowed when the cells it passes through are free), from the
/// cell of a to the cell of b. The path is a, the cell centres, b. With
/// `shortcut`, each point is joined to the farthest later point up to which
/// every straight segment keeps Margin >= margin_m at every cell_m / 2 (string
/// pulling, greedy: the farthest point before the first blocked one). No path when a or b is outside the box or in a blocked cell.
GridPath GridShortestPath(const ClearanceField& field, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                          const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell_m, double margin_m = 0.0,
                          bool shortcut = false);

}  // namespace mrsim::planners
