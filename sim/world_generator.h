#pragma once
/// @file
/// Urban world generator: a street grid with city blocks, lots in the blocks,
/// buildings of varied footprint and height (boxes, cylinders and meshes),
/// one UGV at the start corner, start and goal on the outer street.

#include <string>
#include <vector>

#include "planners/rng.h"
#include "sim/world_def.h"

namespace mrsim::sim {

/// Parameters of GenerateUrbanWorld. Lengths [m].
struct UrbanWorldOptions {
  double width_m = 2.0, height_m = 2.0;  ///< Arena size, centred on the origin.
  int buildings = 13;
  double mesh_fraction = 0.0;      ///< Share of buildings drawn as meshes, [0, 1].
  double street_width_m = 0.3;     ///< Streets between blocks and around the arena.
  double block_pitch_m = 1.0;      ///< Target distance between parallel streets.
  double min_height_m = 0.08, max_height_m = 0.4;
  /// Unit building meshes: footprint [-0.5, 0.5]^2, z in [0, 1]; scaled to a lot.
  std::vector<std::string> mesh_paths;
  std::string ugv_urdf_path;  ///< The UGV placed at the start; none if empty.
};

/// Generates a world; every draw comes from `rng`. Throws SimError when the
/// options are invalid or the buildings do not fit.
WorldDef GenerateUrbanWorld(const UrbanWorldOptions& options, planners::Rng& rng);

}  // namespace mrsim::sim
