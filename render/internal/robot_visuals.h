#pragma once
/// @file
/// The visual geometry of a URDF robot as lit triangles, split into rigid
/// parts: the root link with every link fixed to it is part 0, and each
/// link behind a moving joint (continuous, revolute) starts a new part with
/// the links fixed to it. A part's triangles are in its own frame (the
/// moving joint's child link frame; the base frame for part 0). Visuals of
/// the root link are marked "body colour" (negative alpha) so that each
/// robot can be coloured by itself; other links keep their URDF material
/// colour. Cylinders that turn about their own axis (wheels) get two light
/// bars across each face, so that their rotation shows.

#include <string>
#include <vector>

#include "render/internal/mesh_builder.h"
#include "sim/assets.h"
#include "sim/urdf_model.h"

namespace mrsim::render::internal {

struct RobotPart {
  int parent = -1;  ///< Index of the parent part (-1 for part 0).
  /// The moving joint at the part's origin (empty for part 0).
  std::string joint;
  /// Joint frame in the parent part's frame, and the unit axis in it.
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  MeshBuilder mesh;
};

/// The parts of `urdf` (a model of sim::Assets; its visual meshes come from
/// `assets`), parents before children, walking the tree from the root link
/// through the joints in name order. Prismatic, planar and floating joints
/// are drawn at zero (fixed). Links without visuals give empty parts where
/// they carry a moving joint. Throws sim::SimError when a visual mesh is not
/// in `assets`.
std::vector<RobotPart> BuildRobotParts(const sim::UrdfModel& urdf, const sim::Assets& assets);

}  // namespace mrsim::render::internal
