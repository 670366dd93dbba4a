#pragma once
/// @file
/// Threat visibility maps of a world (thesis Sect. 2.4, Fig. 2.7) for
/// experiments: the sampled signed-distance grid, one sweep map per threat
/// (planners/visibility.h), the common map (2.15), and their pictures. Used
/// by `mrsim exp visibility` and reusable by other experiments (surveillance).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "planners/clearance.h"
#include "planners/outline_visibility.h"
#include "planners/visibility.h"
#include "sim/geometry.h"
#include "sim/model.h"
#include "sim/world_def.h"

namespace mrsim::experiments {

/// A threat seen as a vantage point, with its viability S_j.
struct VisibilityThreat {
  sim::ThreatDef def;
  bool alive = true;
};

/// How a map is computed (docs/visibility.md).
enum class VisibilityMethod {
  /// Exact shadows of the obstacles' cross-section in the plane
  /// (Geometry::Outline, planners/outline_visibility.h).
  kOutline,
  /// The thesis's sweep on the sampled signed-distance grid, with mrsim's
  /// edge refinement (planners/visibility.h).
  kSweep,
};

/// "outline" or "sweep".
const char* VisibilityMethodName(VisibilityMethod method);
/// The method of that name (VisibilityMethodName), nullopt for another name.
std::optional<VisibilityMethod> VisibilityMethodFromName(std::string_view name);

/// Where and how the planar maps are computed.
struct VisibilityGridOptions {
  double cell_m = 0.01;  ///< Grid cell size h (200 x 200 on the 2 m lab arena).
  double z_m = 0.025;    ///< Height of the plane [m]: mid-height of an e-puck.
  VisibilityMethod method = VisibilityMethod::kOutline;
};

/// Maps of every threat over the world's arena, all on `layout`.
struct ThreatVisibility {
  planners::MapLayout layout;       ///< The maps' cells: the arena in cells of VisibilityGridOptions::cell_m.
  /// The arena's signed distance sampled in the plane on `layout` (the
  /// sweep's input; only for VisibilityMethod::kSweep).
  std::optional<planners::SdfGrid> sdf;
  planners::PlanarOutline outline;  ///< The obstacles cut by the plane (the outline method's input).
  VisibilityMethod method = VisibilityMethod::kOutline;
  std::vector<planners::VisibilityMap> maps;  ///< One per threat, in order.
  std::vector<std::uint8_t> alive;            ///< S_j per threat.
  std::vector<std::uint8_t> common;           ///< (2.15): 1 seen by a live threat, 0 hidden.
};

/// The world's threats, all alive.
std::vector<VisibilityThreat> WorldThreats(const sim::WorldDef& world);

/// Threats from a JSON file {"threats": [{"name", "type", "position": [x, y],
/// "alive"}]} ("type" defaults to 1, "alive" to true). Throws InputError
/// naming the file and the field.
std::vector<VisibilityThreat> LoadVisibilityThreats(const std::string& path);

/// One threat's map from `vantage_m` on vis's layout by vis.method, into `out`.
void ComputeThreatMap(const ThreatVisibility& vis, const Eigen::Vector2d& vantage_m, planners::VisibilityMap* out);

/// Cuts the obstacles by the plane z_m (and for the sweep samples the
/// arena's signed distance in it with FCL, `geometry`), then computes one map
/// per threat by options.method plus the common map. Throws InputError if there are no
/// threats or a threat lies outside the arena.
ThreatVisibility ComputeThreatVisibility(const sim::Geometry& geometry, const sim::WorldDef& world,
                                         const std::vector<VisibilityThreat>& threats,
                                         const VisibilityGridOptions& options = {});

/// Writes DIR/visibility_<threat name>.png for each threat and
/// DIR/visibility_common.png: top views of the world with the map on the
/// ground (black hidden, white visible, as in Fig. 2.7), threats drawn
/// (destroyed ones crossed out) and the vantage threat marked. Creates DIR.
/// Returns the paths written. Throws RenderError (GL, PNG).
std::vector<std::string> WriteVisibilityPngs(const sim::Model& world, const std::vector<VisibilityThreat>& threats,
                                             const ThreatVisibility& maps, const std::string& dir, int size_px = 800);

/// ComputeThreatVisibility then WriteVisibilityPngs.
std::vector<std::string> WriteVisibilityPngs(const sim::Model& world, const std::vector<VisibilityThreat>& threats,
                                             const std::string& dir, const VisibilityGridOptions& options = {});

}  // namespace mrsim::experiments
