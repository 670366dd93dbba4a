#include "sim/internal/bullet_world.h"

#include <BulletCollision/CollisionDispatch/btSimulationIslandManager.h>
#include <BulletCollision/CollisionShapes/btTriangleMesh.h>

#include <algorithm>
#include <new>
#include <string>

#include "sim/error.h"

namespace mrsim::sim::internal {

void DynamicsWorld::createPredictiveContacts(btScalar timeStep) {
  releasePredictiveContacts();
  for (int i = 0; i < m_nonStaticRigidBodies.size(); ++i)
    if (m_nonStaticRigidBodies[i]->getCcdSquareMotionThreshold() != 0) {
      btDiscreteDynamicsWorld::createPredictiveContacts(timeStep);
      return;
    }
}

namespace {

int IslandOf(const btTypedConstraint* c) {
  const int a = c->getRigidBodyA().getIslandTag();
  return a >= 0 ? a : c->getRigidBodyB().getIslandTag();
}

// Contact of a sphere with a static plane: the plane's point under the
// centre, depth = centre height - radius. The contact Bullet's
// btConvexPlaneCollisionAlgorithm finds for a sphere (its support point
// along -n; no perturbation for non-polyhedral shapes), without its two
// transform inversions and virtual support query: ~9 % of an e-puck step.
class SpherePlaneAlgorithm final : public btCollisionAlgorithm {
 public:
  SpherePlaneAlgorithm(const btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* a,
                       const btCollisionObjectWrapper* b, bool swapped)
      : btCollisionAlgorithm(ci), swapped_(swapped) {
    const btCollisionObject* sphere = (swapped ? b : a)->getCollisionObject();
    const btCollisionObject* plane = (swapped ? a : b)->getCollisionObject();
    if (m_dispatcher->needsCollision(sphere, plane)) manifold_ = m_dispatcher->getNewManifold(sphere, plane);
  }
  ~SpherePlaneAlgorithm() override {
    if (manifold_) m_dispatcher->releaseManifold(manifold_);
  }

  void processCollision(const btCollisionObjectWrapper* a, const btCollisionObjectWrapper* b, const btDispatcherInfo&,
                        btManifoldResult* out) override {
    if (!manifold_) return;
    const btCollisionObjectWrapper* s = swapped_ ? b : a;
    const btCollisionObjectWrapper* p = swapped_ ? a : b;
    const auto* plane = static_cast<const btStaticPlaneShape*>(p->getCollisionShape());
    const auto* sphere = static_cast<const btSphereShape*>(s->getCollisionShape());
    const btTransform& X_WP = p->getWorldTransform();
    const btVector3 n_W = X_WP.getBasis() * plane->getPlaneNormal();
    const btVector3& c_W = s->getWorldTransform().getOrigin();
    const btScalar height = n_W.dot(c_W - X_WP.getOrigin()) - plane->getPlaneConstant();
    const btScalar depth = height - sphere->getRadius();
    out->setPersistentManifold(manifold_);
    // The manifold's bodies are (sphere, plane); btManifoldResult swaps the
    // point for a (plane, sphere) pair itself.
    if (depth < manifold_->getContactBreakingThreshold()) out->addContactPoint(n_W, c_W - height * n_W, depth);
    if (manifold_->getNumContacts()) out->refreshContactPoints();
  }
  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&, btManifoldResult*) override {
    return 1;
  }
  void getAllContactManifolds(btManifoldArray& manifolds) override {
    if (manifold_) manifolds.push_back(manifold_);
  }

 private:
  btPersistentManifold* manifold_ = nullptr;
  bool swapped_;
};

struct SpherePlaneCreateFunc final : btCollisionAlgorithmCreateFunc {
  explicit SpherePlaneCreateFunc(bool swapped) { m_swapped = swapped; }
  btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* a,
                                                 const btCollisionObjectWrapper* b) override {
    // The dispatcher's pool holds Bullet's largest algorithm; this one is smaller.
    void* mem = ci.m_dispatcher1->allocateCollisionAlgorithm(sizeof(SpherePlaneAlgorithm));
    return new (mem) SpherePlaneAlgorithm(ci, a, b, m_swapped);
  }
};

}  // namespace

struct DynamicsWorld::Batcher final : btSimulationIslandManager::IslandCallback {
  DynamicsWorld& w;
  const btContactSolverInfo& info;
  Batcher(DynamicsWorld& world, const btContactSolverInfo& i) : w(world), info(i) {}

  void processIsland(btCollisionObject** bodies, int num_bodies, btPersistentManifold** manifolds, int num_manifolds,
                     int island) override {
    if (island < 0) {  // islands not split: everything in one call
      Solve(bodies, num_bodies, manifolds, num_manifolds, w.sorted_.data(), static_cast<int>(w.sorted_.size()));
      return;
    }
    const auto [lo, hi] = std::equal_range(w.sorted_island_.begin(), w.sorted_island_.end(), island);
    w.batch_bodies_.insert(w.batch_bodies_.end(), bodies, bodies + num_bodies);
    w.batch_manifolds_.insert(w.batch_manifolds_.end(), manifolds, manifolds + num_manifolds);
    w.batch_constraints_.insert(w.batch_constraints_.end(), w.sorted_.begin() + (lo - w.sorted_island_.begin()),
                                w.sorted_.begin() + (hi - w.sorted_island_.begin()));
    if (static_cast<int>(w.batch_bodies_.size()) >= kSolverBatchBodies) Flush();
  }

  void Flush() {
    if (!w.batch_bodies_.empty())
      Solve(w.batch_bodies_.data(), static_cast<int>(w.batch_bodies_.size()), w.batch_manifolds_.data(),
            static_cast<int>(w.batch_manifolds_.size()), w.batch_constraints_.data(), static_cast<int>(w.batch_constraints_.size()));
    w.batch_bodies_.clear();
    w.batch_manifolds_.clear();
    w.batch_constraints_.clear();
  }

  void Solve(btCollisionObject** bodies, int num_bodies, btPersistentManifold** manifolds, int num_manifolds,
             btTypedConstraint** constraints, int num_constraints) {
    w.getConstraintSolver()->solveGroup(bodies, num_bodies, manifolds, num_manifolds, num_constraints ? constraints : nullptr,
                                        num_constraints, info, w.getDebugDrawer(), w.getDispatcher());
  }
};

void DynamicsWorld::solveConstraints(btContactSolverInfo& info) {
  sorted_.clear();
  for (int i = 0; i < m_constraints.size(); ++i) sorted_.push_back(m_constraints[i]);
  std::stable_sort(sorted_.begin(), sorted_.end(),
                   [](const btTypedConstraint* a, const btTypedConstraint* b) { return IslandOf(a) < IslandOf(b); });
  sorted_island_.resize(sorted_.size());
  for (size_t i = 0; i < sorted_.size(); ++i) sorted_island_[i] = IslandOf(sorted_[i]);
  Batcher batcher(*this, info);
  getConstraintSolver()->prepareSolve(getNumCollisionObjects(), getDispatcher()->getNumManifolds());
  getSimulationIslandManager()->buildAndProcessIslands(getDispatcher(), this, &batcher);
  batcher.Flush();
  getConstraintSolver()->allSolved(info, getDebugDrawer());
}

void DynamicsWorld::predictUnconstraintMotion(btScalar timeStep) {
  const bool continuous = getDispatchInfo().m_useContinuous;
  for (int i = 0; i < m_nonStaticRigidBodies.size(); ++i) {
    btRigidBody* b = m_nonStaticRigidBodies[i];
    if (b->isStaticOrKinematicObject()) continue;
    // BulletWorld::Body never enables Bullet's "additional damping".
    if (b->getLinearDamping() != 0 || b->getAngularDamping() != 0) b->applyDamping(timeStep);
    if (continuous) b->predictIntegratedTransform(timeStep, b->getInterpolationWorldTransform());
  }
}

BulletWorld::BulletWorld() = default;

BulletWorld::~BulletWorld() {
  if (world) {
    for (auto& c : constraints) world->removeConstraint(c.get());
    for (auto& b : bodies) world->removeRigidBody(b.get());
  }
}

void BulletWorld::CreateWorld(const Eigen::Vector3d& gravity_mps2) {
  sphere_plane = std::make_unique<SpherePlaneCreateFunc>(false);
  plane_sphere = std::make_unique<SpherePlaneCreateFunc>(true);
  dispatcher.registerCollisionCreateFunc(SPHERE_SHAPE_PROXYTYPE, STATIC_PLANE_PROXYTYPE, sphere_plane.get());
  dispatcher.registerCollisionCreateFunc(STATIC_PLANE_PROXYTYPE, SPHERE_SHAPE_PROXYTYPE, plane_sphere.get());
  world = std::make_unique<DynamicsWorld>(&dispatcher, &broadphase, &solver, &config);
  world->setGravity(ToBt(gravity_mps2));
  // Static bodies never move (nothing here moves them): their AABBs are
  // computed once, when added, not again in every step.
  world->setForceUpdateAllAabbs(false);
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

void BulletWorld::AddObstacles(const WorldDef& def, const std::vector<const TriangleMesh*>& obstacle_meshes,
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

std::vector<const TriangleMesh*> ObstacleMeshes(const Model& model, const char* who) {
  const WorldDef& def = model.def();
  std::vector<const TriangleMesh*> out(def.obstacles.size(), nullptr);
  for (size_t i = 0; i < def.obstacles.size(); ++i) {
    const ObstacleDef& o = def.obstacles[i];
    if (!o.X_WS.matrix().allFinite()) throw SimError(std::string(who) + ": obstacle \"" + o.name + "\" pose is not finite");
    if (o.shape == ShapeKind::kMesh) {
      out[i] = model.obstacle_mesh(static_cast<int>(i));
      if (out[i] == nullptr) throw SimError(std::string(who) + ": obstacle \"" + o.name + "\": mesh not loaded");
    }
  }
  return out;
}

}  // namespace mrsim::sim::internal
