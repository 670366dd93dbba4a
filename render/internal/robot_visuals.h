#pragma once
/// @file
/// The visual geometry of a URDF robot at zero joint positions, in its base
/// (root link) frame, as lit triangles. Visuals of the root link are marked
/// "body colour" (negative alpha) so that each robot can be coloured by its
/// type; other links keep their URDF material colour.

#include "render/internal/mesh_builder.h"
#include "sim/assets.h"
#include "sim/urdf_model.h"

namespace mrsim::render::internal {

/// Adds the visuals of `urdf` (a model of sim::Assets; its visual meshes come
/// from `assets`) to `out`, walking the tree from the root link through the
/// joints in name order. Links without visuals are not drawn. Throws
/// sim::SimError when a visual mesh is not in `assets`.
void AddRobotVisuals(const sim::UrdfModel& urdf, const sim::Assets& assets, MeshBuilder* out);

}  // namespace mrsim::render::internal
