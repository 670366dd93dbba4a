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

/// Parameters of GenerateEngagementWorld (the scenarios of thesis Sect. 5.5;
/// docs/engagement.md). Lengths [m].
struct EngagementWorldOptions {
  double width_m = 3.0, height_m = 3.0;  ///< Arena size, centred on the origin.
  std::vector<int> ugv_types{1, 1, 2, 2, 3, 3};
  int threats = 20;    ///< N_t
  int obstacles = 20;  ///< N_obs; the first two are meshes when meshes are given.
  int uavs = 2;
  double mission_time_s = 60.0;  ///< T_m
  /// Robots start in this strip along the south edge, the goal lies this far
  /// inside the north edge.
  double start_strip_m = 0.4;
  double goal_margin_m = 0.2;
  double mesh_fraction = 0.2;  ///< Share of the other obstacles drawn as meshes.
  /// Least free gap between obstacles (so that a 7 cm e-puck passes) and
  /// between obstacles and threats or starts.
  double obstacle_gap_m = 0.16;
  EngagementDef engagement = DefaultEngagement();
  std::vector<std::string> mesh_paths;  ///< Unit building meshes (as UrbanWorldOptions).
  std::string ugv_urdf_path, uav_urdf_path;
  /// The engagement parameters of mrsim's engagement worlds: Tables 2.1-2.3
  /// with attack ranges UGV 0.5 / 0.65 / 0.8 m, threats 0.45 / 0.6 / 0.75 m.
  static EngagementDef DefaultEngagement();
};

/// Random robot positions, threat positions and types and obstacle
/// positions (Sect. 5.5); every draw comes from `rng`. No threat starts
/// within its own attack range of a robot. Throws SimError on invalid
/// options or when the objects do not fit.
WorldDef GenerateEngagementWorld(const EngagementWorldOptions& options, planners::Rng& rng);

}  // namespace mrsim::sim
