#pragma once
/// @file
/// Triangle soups for the lit shader: primitives and meshes, transformed into
/// a common frame, with flat (faces) or smooth (curved sides) normals.

#include <Eigen/Geometry>
#include <vector>

#include "render/scene.h"
#include "sim/mesh.h"

namespace mrsim::render::internal {

/// One vertex of the lit shader. A negative colour alpha marks "use the
/// instance's body colour" (robot bodies coloured by type).
struct LitVertex {
  float p[3];
  float n[3];
  float c[4];
};

/// A growing list of triangles (three vertices each, counter-clockwise seen
/// from outside).
class MeshBuilder {
 public:
  std::vector<LitVertex>& vertices() { return v_; }
  const std::vector<LitVertex>& vertices() const { return v_; }
  /// Bounds of every point added so far, in the builder's frame.
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }

  /// Box of full edge lengths `size`, centred at X's origin.
  void AddBox(const Eigen::Vector3d& size, const Eigen::Isometry3d& X, const Rgba& c);
  /// Cylinder along X's z axis, centred.
  void AddCylinder(double radius, double length, const Eigen::Isometry3d& X, const Rgba& c, int segments = 32);
  void AddSphere(double radius, const Eigen::Isometry3d& X, const Rgba& c, int stacks = 12, int slices = 24);
  /// Cone with its base disc at z = 0 and apex at z = height (frame X).
  void AddCone(double radius, double height, const Eigen::Isometry3d& X, const Rgba& c, int segments = 24);
  /// A triangle mesh with flat face normals.
  void AddMesh(const sim::TriangleMesh& mesh, const Eigen::Isometry3d& X, const Rgba& c);
  void AddTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const Eigen::Vector3d& na, const Eigen::Vector3d& nb, const Eigen::Vector3d& nc, const Rgba& color);

 private:
  std::vector<LitVertex> v_;
  Eigen::AlignedBox3d bounds_;
};

}  // namespace mrsim::render::internal
