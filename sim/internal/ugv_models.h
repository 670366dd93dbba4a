#pragma once
// Private to sim/: the UGVs of a WorldDef in canonical order with their
// validated URDF models (shared by the physics backends).
#include <vector>

#include "sim/diff_drive.h"
#include "sim/urdf_model.h"
#include "sim/world_def.h"

namespace mrsim::sim::internal {

struct UgvModel {
  UgvDef def;
  UrdfModel urdf;
  DiffDriveModel dd;
};

/// UGVs sorted by name; URDFs loaded once per path. Throws FileError /
/// SimError on duplicate names, non-finite poses or limits, bad URDFs.
std::vector<UgvModel> LoadUgvModels(const WorldDef& def);

}  // namespace mrsim::sim::internal
