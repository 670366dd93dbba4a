#include "render/internal/robot_visuals.h"

#include <cmath>
#include <functional>

namespace mrsim::render::internal {

namespace {

bool Moving(sim::UrdfJointKind k) { return k == sim::UrdfJointKind::kContinuous || k == sim::UrdfJointKind::kRevolute; }

// Two crossed bars on each face of a cylinder (axis z of X_PV), in a light
// grey, 0.4 mm outside the faces.
void AddWheelMarks(double radius, double length, const Eigen::Isometry3d& X_PV, MeshBuilder* out) {
  const Rgba mark{0.85f, 0.85f, 0.82f, 1};
  for (double side : {-1.0, 1.0})
    for (double angle : {0.0, 1.5707963267948966}) {
      Eigen::Isometry3d X = X_PV;
      X.translate(Eigen::Vector3d(0, 0, side * (length / 2 + 0.0004)));
      X.rotate(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
      out->AddBox(Eigen::Vector3d(1.7 * radius, 0.22 * radius, 0.0006), X, mark);
    }
}

}  // namespace

std::vector<RobotPart> BuildRobotParts(const sim::UrdfModel& urdf, const sim::Assets& assets) {
  std::vector<RobotPart> parts(1);
  // Adds link `link_name` (at X_GL in part g) and the links below it.
  std::function<void(const std::string&, int, const Eigen::Isometry3d&, const sim::UrdfJoint*)> visit =
      [&](const std::string& link_name, int g, const Eigen::Isometry3d& X_GL, const sim::UrdfJoint* turning) {
        const int li = urdf.FindLink(link_name);
        if (li < 0) return;
        for (const sim::UrdfVisual& visual : urdf.links[li].visuals) {
          const sim::UrdfShape& s = visual.shape;
          const Eigen::Isometry3d X_GV = X_GL * s.X_LS;
          Rgba color{0.6f, 0.6f, 0.6f, 1};
          if (visual.rgba) {
            const Eigen::Vector4d& c = *visual.rgba;
            color = Rgba{static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]),
                         static_cast<float>(c[3])};
          }
          if (link_name == urdf.root_link) color.a = -1;  // body colour of the instance
          MeshBuilder& mb = parts[g].mesh;
          switch (s.kind) {
            case sim::ShapeKind::kBox: mb.AddBox(s.box_size_m, X_GV, color); break;
            case sim::ShapeKind::kCylinder: {
              mb.AddCylinder(s.radius_m, s.length_m, X_GV, color, 24);
              // A wheel: the cylinder's axis is its turning joint's axis.
              if (turning && turning->kind == sim::UrdfJointKind::kContinuous &&
                  std::abs((X_GV.linear().col(2)).dot(turning->axis.normalized())) > 0.999)
                AddWheelMarks(s.radius_m, s.length_m, X_GV, &mb);
              break;
            }
            case sim::ShapeKind::kSphere: mb.AddSphere(s.radius_m, X_GV, color); break;
            case sim::ShapeKind::kMesh:
              mb.AddMesh(*assets.Mesh(s.mesh_path, s.mesh_scale, urdf.file + ": <visual><mesh>"), X_GV, color);
              break;
          }
        }
        // Child joints in name order (UrdfModel::joints is sorted by name).
        for (const sim::UrdfJoint& j : urdf.joints) {
          if (j.parent != link_name) continue;
          if (Moving(j.kind)) {
            RobotPart p;
            p.parent = g;
            p.joint = j.name;
            p.X_PJ = X_GL * j.X_PJ;
            p.axis = j.axis.normalized();
            parts.push_back(std::move(p));
            visit(j.child, static_cast<int>(parts.size()) - 1, Eigen::Isometry3d::Identity(), &j);
          } else {
            visit(j.child, g, X_GL * j.X_PJ, turning);
          }
        }
      };
  visit(urdf.root_link, 0, Eigen::Isometry3d::Identity(), nullptr);
  return parts;
}

}  // namespace mrsim::render::internal
