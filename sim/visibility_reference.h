#pragma once
/// @file
/// The exact answer the visibility sweep (planners/visibility.h) is checked
/// against: brute-force ray casting with FCL line of sight from every cell
/// centre to the vantage point, and the cell-by-cell comparison of two maps
/// (docs/decisions.md: they must agree except on shadow boundaries).

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "planners/clearance.h"
#include "sim/geometry.h"

namespace mrsim::sim {

/// Visible flags (1 = the segment from the cell centre to the vantage point
/// is clear, Geometry::LineOfSight) for every cell of `layout` (its origin,
/// cell size and counts; the values are not read), in the plane z = z_m.
/// Same layout as planners::VisibilityMap. Throws SimError on non-finite input.
std::vector<std::uint8_t> ExactVisibility(const Geometry& geometry, const planners::MapLayout& layout,
                                          const Eigen::Vector2d& vantage_m, double z_m);
/// As above, on the layout of `grid`.
std::vector<std::uint8_t> ExactVisibility(const Geometry& geometry, const planners::SdfGrid& grid,
                                          const Eigen::Vector2d& vantage_m, double z_m);

/// How two nx x ny visibility maps compare.
struct VisibilityAgreement {
  long cells = 0;
  long agree = 0;
  long disagree = 0;
  long false_visible = 0;  ///< Disagreeing cells that `approx` calls visible.
  /// Disagreeing cells that are not on a shadow boundary of the exact map,
  /// i.e. whose 8 neighbours all have the cell's own exact value.
  long off_boundary = 0;
  /// Largest Chebyshev distance [cells] from a disagreeing cell to a cell of
  /// the other exact value (1 = on a shadow boundary; capped at 33).
  int max_boundary_distance = 0;
  double fraction() const { return cells > 0 ? static_cast<double>(agree) / static_cast<double>(cells) : 1.0; }
  VisibilityAgreement& operator+=(const VisibilityAgreement& o);
};

/// Compares `approx` with `exact` cell by cell (row-major, j * nx + i).
/// Throws SimError if the sizes are not nx * ny.
VisibilityAgreement CompareVisibility(std::span<const std::uint8_t> exact, std::span<const std::uint8_t> approx,
                                      int nx, int ny);

}  // namespace mrsim::sim
