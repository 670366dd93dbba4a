#include "render/internal/robot_visuals.h"

#include <functional>

namespace mrsim::render::internal {

void AddRobotVisuals(const sim::UrdfModel& urdf, const sim::Assets& assets, MeshBuilder* out) {
  std::function<void(const std::string&, const Eigen::Isometry3d&)> visit = [&](const std::string& link_name,
                                                                                 const Eigen::Isometry3d& X_BL) {
    const int li = urdf.FindLink(link_name);
    if (li < 0) return;
    for (const sim::UrdfVisual& visual : urdf.links[li].visuals) {
      const sim::UrdfShape& g = visual.shape;
      const Eigen::Isometry3d X_BV = X_BL * g.X_LS;
      Rgba color{0.6f, 0.6f, 0.6f, 1};
      if (visual.rgba) {
        const Eigen::Vector4d& c = *visual.rgba;
        color = Rgba{static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]), static_cast<float>(c[3])};
      }
      if (link_name == urdf.root_link) color.a = -1;  // body colour of the instance
      switch (g.kind) {
        case sim::ShapeKind::kBox: out->AddBox(g.box_size_m, X_BV, color); break;
        case sim::ShapeKind::kCylinder: out->AddCylinder(g.radius_m, g.length_m, X_BV, color); break;
        case sim::ShapeKind::kSphere: out->AddSphere(g.radius_m, X_BV, color); break;
        case sim::ShapeKind::kMesh:
          out->AddMesh(*assets.Mesh(g.mesh_path, g.mesh_scale, urdf.file + ": <visual><mesh>"), X_BV, color);
          break;
      }
    }
    // Child joints in name order (UrdfModel::joints is sorted by name).
    for (const sim::UrdfJoint& j : urdf.joints)
      if (j.parent == link_name) visit(j.child, X_BL * j.X_PJ);
  };
  visit(urdf.root_link, Eigen::Isometry3d::Identity());
}

}  // namespace mrsim::render::internal
