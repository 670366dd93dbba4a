#include "render/internal/robot_visuals.h"

#include <urdf_parser/urdf_parser.h>

#include <filesystem>
#include <functional>

#include "render/error.h"
#include "sim/error.h"
#include "sim/mesh.h"
#include "sim/urdf_model.h"

namespace mrsim::render::internal {

namespace {

namespace fs = std::filesystem;

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  return X;
}

std::string ResolveMesh(const std::string& uri, const std::string& urdf_path) {
  std::string p = uri;
  if (p.rfind("file://", 0) == 0) p = p.substr(7);
  else if (p.find("://") != std::string::npos)
    throw RenderError(urdf_path + ": mesh URI \"" + uri + "\": only plain and file:// paths are supported");
  fs::path path(p);
  if (path.is_relative()) path = fs::path(urdf_path).parent_path() / path;
  return path.lexically_normal().string();
}

}  // namespace

void AddRobotVisuals(const std::string& urdf_path, MeshBuilder* out) {
  // sim validates the file first: urdfdom alone accepts NaN and crashes on
  // deep nesting (PITFALLS).
  const sim::UrdfModel checked = sim::LoadUrdf(urdf_path);
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path);
  if (!model || !model->getRoot()) throw RenderError(urdf_path + ": urdfdom could not parse the robot");
  const urdf::LinkConstSharedPtr root = model->getRoot();

  std::function<void(const urdf::LinkConstSharedPtr&, const Eigen::Isometry3d&)> visit =
      [&](const urdf::LinkConstSharedPtr& link, const Eigen::Isometry3d& X_BL) {
        for (const auto& visual : link->visual_array) {
          if (!visual || !visual->geometry) continue;
          const Eigen::Isometry3d X_BV = X_BL * ToIsometry(visual->origin);
          Rgba color{0.6f, 0.6f, 0.6f, 1};
          if (visual->material) {
            const auto& c = visual->material->color;
            color = Rgba{c.r, c.g, c.b, c.a};
          }
          if (link == root) color.a = -1;  // body colour of the instance
          const urdf::Geometry& g = *visual->geometry;
          switch (g.type) {
            case urdf::Geometry::BOX: {
              const auto& b = static_cast<const urdf::Box&>(g);
              out->AddBox(Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z), X_BV, color);
              break;
            }
            case urdf::Geometry::CYLINDER: {
              const auto& c = static_cast<const urdf::Cylinder&>(g);
              out->AddCylinder(c.radius, c.length, X_BV, color);
              break;
            }
            case urdf::Geometry::SPHERE: {
              const auto& s = static_cast<const urdf::Sphere&>(g);
              out->AddSphere(s.radius, X_BV, color);
              break;
            }
            case urdf::Geometry::MESH: {
              const auto& m = static_cast<const urdf::Mesh&>(g);
              const std::string path = ResolveMesh(m.filename, urdf_path);
              sim::Diagnostic where;
              where.file = urdf_path;
              where.element = "<visual><mesh>";
              const sim::TriangleMesh mesh =
                  sim::LoadMesh(path, Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z), where);
              out->AddMesh(mesh, X_BV, color);
              break;
            }
          }
        }
        for (const auto& joint : link->child_joints) {
          const urdf::LinkConstSharedPtr child = model->getLink(joint->child_link_name);
          if (child) visit(child, X_BL * ToIsometry(joint->parent_to_joint_origin_transform));
        }
      };
  visit(root, Eigen::Isometry3d::Identity());
  (void)checked;
}

}  // namespace mrsim::render::internal
