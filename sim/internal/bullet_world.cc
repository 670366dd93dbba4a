#include "sim/internal/bullet_world.h"

#include <BulletCollision/CollisionShapes/btTriangleMesh.h>

#include <string>

#include "sim/error.h"

namespace mrsim::sim::internal {

BulletWorld::BulletWorld() = default;

BulletWorld::~BulletWorld() {
  if (world) {
    for (auto& c : constraints) world->removeConstraint(c.get());
    for (auto& b : bodies) world->removeRigidBody(b.get());
  }
}

void BulletWorld::CreateWorld(const Eigen::Vector3d& gravity_mps2) {
  world = std::make_unique<btDiscreteDynamicsWorld>(&dispatcher, &broadphase, &solver, &config);
  world->setGravity(ToBt(gravity_mps2));
}

btRigidBody* BulletWorld::Body(double mass, const btVector3& inertia, btCollisionShape* shape, const btTransform& X,
                               double friction, int group, int mask) {
  btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape, inertia);
  info.m_startWorldTransform = X;
  info.m_friction = friction;
  info.m_restitution = 0;
  auto b = std::make_unique<btRigidBody>(info);
  btRigidBody* p = b.get();
  world->addRigidBody(p, group, mask);
  bodies.push_back(std::move(b));
  return p;
}

void BulletWorld::AddObstacles(const WorldDef& def, const std::vector<std::unique_ptr<TriangleMesh>>& obstacle_meshes,
                               double friction, int group, int mask) {
  for (size_t i = 0; i < def.obstacles.size(); ++i) {
    const ObstacleDef& o = def.obstacles[i];
    btCollisionShape* s = nullptr;
    switch (o.shape) {
      case ShapeKind::kBox: s = Shape<btBoxShape>(ToBt(Eigen::Vector3d(0.5 * o.box_size_m))); break;
      case ShapeKind::kCylinder: s = Shape<btCylinderShapeZ>(btVector3(o.radius_m, o.radius_m, 0.5 * o.length_m)); break;
      case ShapeKind::kSphere: s = Shape<btSphereShape>(o.radius_m); break;
      case ShapeKind::kMesh: {
        auto tm = std::make_unique<btTriangleMesh>();
        const TriangleMesh& mesh = *obstacle_meshes[i];
        for (const auto& t : mesh.triangles)
          tm->addTriangle(ToBt(mesh.vertices[t[0]]), ToBt(mesh.vertices[t[1]]), ToBt(mesh.vertices[t[2]]));
        s = Shape<btBvhTriangleMeshShape>(tm.get(), true);
        meshes.push_back(std::move(tm));
        break;
      }
    }
    Body(0, btVector3(0, 0, 0), s, ToBt(o.X_WS), friction, group, mask);
  }
}

std::vector<std::unique_ptr<TriangleMesh>> LoadObstacleMeshes(const WorldDef& def, const char* who) {
  std::vector<std::unique_ptr<TriangleMesh>> out(def.obstacles.size());
  for (size_t i = 0; i < def.obstacles.size(); ++i) {
    const ObstacleDef& o = def.obstacles[i];
    if (!o.X_WS.matrix().allFinite()) throw SimError(std::string(who) + ": obstacle \"" + o.name + "\" pose is not finite");
    if (o.shape == ShapeKind::kMesh)
      out[i] = std::make_unique<TriangleMesh>(
          LoadMesh(o.mesh_path, o.mesh_scale, Diagnostic{o.source.file, o.source.line, "<mesh><uri>", ""}));
  }
  return out;
}

}  // namespace mrsim::sim::internal
