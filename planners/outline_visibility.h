#pragma once
/// @file
/// Exact planar visibility maps from the obstacles' outline (mrsim, next to
/// the thesis's sampled sweep of planners/visibility.h; docs/visibility.md).
///
/// The map asks the question of Sect. 2.4 -- is the segment from a cell
/// centre to the vantage point x_o clear? -- of the obstacles' cross-section
/// in the map's plane, given as boundary segments (polygon edges, mesh
/// triangles cut by the plane) and discs (spheres, upright cylinders). The
/// cells a segment or a disc hides form one convex region (the obstacle's
/// shadow); each grid row meets it in one interval, found in closed form.
/// Each row's intervals are merged with a difference array, so one map costs
/// O(rows x shapes + cells), with no ray marching and no sampling of the
/// obstacles: the answer is the one exact ray casting gives, up to rays that
/// graze a corner within rounding.

#include <Eigen/Core>
#include <vector>

#include "planners/visibility.h"

namespace mrsim::planners {

/// The obstacles' cross-section in the map's plane [m].
struct PlanarOutline {
  struct Segment {
    Eigen::Vector2d a, b;
  };
  struct Disc {
    Eigen::Vector2d center;
    double radius_m = 0;
  };
  /// A segment blocks every ray that touches it. A closed outline (every
  /// solid's boundary) also hides the points inside it, as each ray to an
  /// inside point crosses the boundary.
  std::vector<Segment> segments;
  std::vector<Disc> discs;  ///< Solid discs.
};

/// The visibility of every cell centre of `layout` from `vantage_m` among
/// `outline` into `out` (its buffers reused; `work` keeps (nx + 1) ny ints):
/// `visible` is 1 iff the segment from the centre to the vantage point
/// touches no segment and no disc of the outline, up to rounding and a
/// widening of 1e-9 m (a ray that grazes a shape is blocked). `rho_m` and
/// `refined` are left empty (the outline gives no level set). A vantage
/// point on a segment or inside or on a disc hides every cell. Throws
/// PlannerError unless every coordinate (vantage point, layout, outline)
/// and radius is finite and within 1e9 m of the origin, the cell size is at
/// least 1e-9 m, the layout has cells and every radius is >= 0.
void ComputeOutlineVisibility(const PlanarOutline& outline, const MapLayout& layout, const Eigen::Vector2d& vantage_m,
                              VisibilityMap* out);

/// As above, returning the map.
VisibilityMap ComputeOutlineVisibility(const PlanarOutline& outline, const MapLayout& layout,
                                       const Eigen::Vector2d& vantage_m);

}  // namespace mrsim::planners
