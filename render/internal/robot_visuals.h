#pragma once
/// @file
/// The visual geometry of a URDF robot at zero joint positions, in its base
/// (root link) frame, as lit triangles. Visuals of the root link are marked
/// "body colour" (negative alpha) so that each robot can be coloured by its
/// type; other links keep their URDF material colour.

#include <string>

#include "render/internal/mesh_builder.h"

namespace mrsim::render::internal {

/// Loads and validates `urdf_path` (sim::LoadUrdf), then adds its visuals to
/// `out`. Links without visuals are not drawn. Throws sim::FileError for a
/// bad URDF or mesh, RenderError for unsupported mesh URIs.
void AddRobotVisuals(const std::string& urdf_path, MeshBuilder* out);

}  // namespace mrsim::render::internal
