#pragma once
/// @file
/// Visibility maps on a sampled signed-distance grid (thesis Sect. 2.4,
/// docs/decisions.md): the implicit ray casting of Tsai et al. 2004 [58].
///
/// rho(x; x_o) = min over the segment x_o -> x of the signed distance
/// varrho (2.12); x is visible from the vantage point x_o iff rho >= 0.
/// On the grid, rho_h(x_v) = min(rho_h(x'_v), varrho(x_v)) (2.14), x'_v the
/// point one grid line closer to x_o on the ray, linearly interpolated
/// between its two upwind neighbours; the cells are swept outward from x_o so
/// that both neighbours are known (Algorithm 1). The common threat map (2.15)
/// marks a cell hidden when no live threat sees it.
///
/// The map is planar: the vantage point and the cells lie in the plane the
/// SdfGrid was sampled in; rho(x_o) = varrho(x_o) is read bilinearly
/// (Algorithm 1 line 2). The sweep is first-order accurate: it rounds
/// building corners by a fraction of a cell, so behind a corner close to the
/// vantage point a shadow edge can end a few cells off. By default (mrsim
/// decision, VisibilityOptions::refine_edges) the cells along the sweep's
/// shadow edges are then re-decided by marching their segment through the
/// free discs the samples certify, which puts the edges within one cell of
/// exact ray casting (docs/visibility.md has the measured figures).

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "planners/clearance.h"

namespace mrsim::planners {

/// One visibility map: the visible flag per cell and, from the sweep, rho_h
/// (2.14), on the layout it was computed on (the SdfGrid's for the sweep, a
/// MapLayout for planners/outline_visibility.h; cell (i, j) at index
/// j * nx + i, centre origin + ((i + 0.5) cell, (j + 0.5) cell)).
struct VisibilityMap {
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();
  double cell_m = 1;
  int nx = 0, ny = 0;
  Eigen::Vector2d vantage_m = Eigen::Vector2d::Zero();
  /// rho_h [m]: min signed distance along the ray, truncated to
  /// [-w h, w h] (VisibilityOptions::band_cells). Empty for outline maps.
  std::vector<double> rho_m;
  /// 1 = seen: rho_h >= 0 for the sweep; the segment to the vantage point
  /// clear of the outline for outline maps.
  std::vector<std::uint8_t> visible;
  /// 1 where the edge refinement traced the cell (all 0 without it; empty
  /// for outline maps).
  std::vector<std::uint8_t> refined;
  /// Scratch of the refinement or of the outline's row intervals (kept to
  /// reuse its buffer).
  std::vector<int> work;

  int index(int i, int j) const { return j * nx + i; }
  bool Visible(int i, int j) const { return visible[static_cast<size_t>(index(i, j))] != 0; }
  /// rho_h of cell (i, j); only for maps from the sweep (rho_m not empty).
  double Rho(int i, int j) const { return rho_m.at(static_cast<size_t>(index(i, j))); }
  /// Visible flag of the cell containing p (nearest cell if p is outside).
  bool VisibleAt(const Eigen::Vector2d& p_m) const;
};

/// How the sweep is run.
struct VisibilityOptions {
  /// Truncation band w in cells: the sweep propagates clamp(rho, -w h, w h)
  /// instead of rho. Clamping commutes with the min of (2.14); only the
  /// values the linear interpolation mixes change, so the visible sets
  /// differ only along shadow edges. Untruncated, the kink of rho at a
  /// shadow edge (slopes differ on the two sides near a box corner) is
  /// smeared by the interpolation like first-order upwind advection and the
  /// edge drifts over long distances; truncated, a nearly symmetric step is
  /// carried. Infinity: plain (2.14). Must be > 0.
  double band_cells = 1.0;
  /// mrsim's edge refinement (docs/visibility.md): after the sweep,
  /// the cells on either side of each visible/hidden transition between two
  /// cells outside the obstacles are re-decided by marching the segment to
  /// the vantage point through the discs B(c, varrho_c) of the 4 x 4 samples
  /// around each point (free space, as the samples are exact distances), and
  /// a cell that changes brings its 8 neighbours in. Shadow edges then
  /// follow the sampled corners instead of their first-order rounding. A
  /// cell it changes gets rho_h = 0 (visible) or -1e-3 h (hidden).
  /// false: plain Algorithm 1.
  bool refine_edges = true;
};

/// The visibility map of `sdf` seen from `vantage_m` (Algorithm 1, (2.14)).
/// Throws PlannerError if the vantage point is not finite or lies outside
/// the grid's rectangle [origin, origin + (nx, ny) cell], or if
/// options.band_cells is not > 0.
VisibilityMap ComputeVisibility(const SdfGrid& sdf, const Eigen::Vector2d& vantage_m,
                                const VisibilityOptions& options = {});

/// As ComputeVisibility, into `out`, reusing its buffers: no allocation once
/// `out` has held a map of this size.
void ComputeVisibility(const SdfGrid& sdf, const Eigen::Vector2d& vantage_m, VisibilityMap* out,
                       const VisibilityOptions& options = {});

/// The common threat visibility map (2.15): 1 where at least one live threat
/// (alive[j] != 0) sees the cell (its map says visible), 0 where the cell is
/// hidden from every live threat (so everything is 0 without live threats);
/// same layout as the maps. Throws PlannerError if `maps` is empty, the maps
/// differ in size or alive.size() != maps.size().
std::vector<std::uint8_t> CommonVisibility(std::span<const VisibilityMap> maps, std::span<const std::uint8_t> alive);

/// As CommonVisibility, into `out` (resized to nx * ny).
void CommonVisibility(std::span<const VisibilityMap> maps, std::span<const std::uint8_t> alive,
                      std::vector<std::uint8_t>* out);

}  // namespace mrsim::planners
