#pragma once
/// @file
/// The compiled, immutable form of a world (docs/architecture.md): a WorldDef
/// with every model file it names read once (sim/assets.h), the UGVs and UAVs
/// in canonical (name) order with their validated robot models, and the
/// planners' view of the obstacles (a sampled signed-distance grid).
///
/// A Model is made once per world file and shared read-only — by every
/// sim::World made from it, by renderers and by threads — through
/// `std::shared_ptr<const Model>` (shared, because Worlds, renderers and
/// worker threads each keep it alive for as long as they run). The mutable
/// state of a run lives in sim::World (sim/world.h).

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "planners/clearance.h"
#include "sim/assets.h"
#include "sim/diff_drive.h"
#include "sim/urdf_model.h"
#include "sim/world_def.h"

namespace mrsim::sim {

/// How the planners see the obstacles (planners::SdfGrid, the ClearanceField
/// of VMCPSO and the visibility sweep): the FCL signed distance sampled on
/// the plane z = sdf_z_m over the arena.
struct ModelOptions {
  double sdf_cell_m = 0.01;  ///< Grid cell [m].
  double sdf_z_m = 0.025;    ///< Height of the sampled plane: half the e-puck's body [m].
  /// Safe distance from every surface [m]: e-puck radius 3.5 cm + 2.5 cm margin.
  double sdf_safe_distance_m = 0.06;
};

/// A UGV with its validated URDF and its differential-drive structure; a UGV
/// whose urdf_path is empty is a point robot: null urdf, an empty drive, and
/// only the point backend (sim/point_physics.h) simulates it.
struct UgvModel {
  UgvDef def;
  std::shared_ptr<const UrdfModel> urdf;
  DiffDriveModel drive;
};

class Model {
 public:
  /// Reads the world file at `path` and compiles it; every URDF and mesh it
  /// names is read once. Throws FileError / SimError on bad input.
  static std::shared_ptr<const Model> Load(const std::string& path, const ModelOptions& options = {});
  /// Compiles `def`, reading into `assets` whatever it does not hold yet.
  /// Throws FileError / SimError (duplicate names, non-finite poses or limits,
  /// URDFs without a differential drive) before anything is returned.
  static std::shared_ptr<const Model> Compile(WorldDef def, Assets assets = {}, const ModelOptions& options = {});

  const WorldDef& def() const { return def_; }
  const Assets& assets() const { return assets_; }
  const ModelOptions& options() const { return options_; }
  /// UGVs sorted by name.
  const std::vector<UgvModel>& ugvs() const { return ugvs_; }
  /// UAVs sorted by name.
  const std::vector<UavDef>& uavs() const { return uavs_; }
  /// Index of the UGV called `name` in ugvs(), or -1.
  int FindUgv(const std::string& name) const;
  /// The mesh of obstacle i (null for primitive shapes).
  const TriangleMesh* obstacle_mesh(int i) const { return obstacle_meshes_[i].get(); }
  /// The planners' obstacle field over the arena (ModelOptions), sampled on
  /// first use (thread-safe) and kept: the signed distance to the nearest
  /// obstacle or arena edge, so the edges keep robots in like walls.
  const planners::SdfGrid& planner_sdf() const;

 private:
  Model() = default;
  WorldDef def_;
  Assets assets_;
  ModelOptions options_;
  std::vector<UgvModel> ugvs_;
  std::vector<UavDef> uavs_;
  std::vector<std::shared_ptr<const TriangleMesh>> obstacle_meshes_;
  mutable std::once_flag sdf_once_;
  mutable std::unique_ptr<planners::SdfGrid> sdf_;
};

}  // namespace mrsim::sim
