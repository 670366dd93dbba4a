#include "sim/internal/bullet_world.h"

#include <BulletCollision/CollisionDispatch/btCompoundCompoundCollisionAlgorithm.h>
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

// A contact algorithm between a convex or compound body and a static
// plane that owns one manifold with (body, plane) as its bodies; the
// derived class writes the points. btManifoldResult swaps each point itself
// for a (plane, body) pair.
class PlaneContactAlgorithm : public btCollisionAlgorithm {
 public:
  PlaneContactAlgorithm(const btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* a,
                        const btCollisionObjectWrapper* b, bool swapped)
      : btCollisionAlgorithm(ci), swapped_(swapped) {
    const btCollisionObject* body = (swapped ? b : a)->getCollisionObject();
    const btCollisionObject* plane = (swapped ? a : b)->getCollisionObject();
    if (m_dispatcher->needsCollision(body, plane)) manifold_ = m_dispatcher->getNewManifold(body, plane);
  }
  ~PlaneContactAlgorithm() override {
    if (manifold_) m_dispatcher->releaseManifold(manifold_);
  }

  void processCollision(const btCollisionObjectWrapper* a, const btCollisionObjectWrapper* b, const btDispatcherInfo&,
                        btManifoldResult* out) override {
    if (!manifold_) return;
    const btCollisionObjectWrapper* body = swapped_ ? b : a;
    const btCollisionObjectWrapper* p = swapped_ ? a : b;
    const auto* plane = static_cast<const btStaticPlaneShape*>(p->getCollisionShape());
    const btTransform& X_WP = p->getWorldTransform();
    const btVector3 n_W = X_WP.getBasis() * plane->getPlaneNormal();
    out->setPersistentManifold(manifold_);
    AddPoints(*body, n_W, n_W.dot(X_WP.getOrigin()) + plane->getPlaneConstant(), *p->getCollisionObject(), out);
    if (manifold_->getNumContacts()) out->refreshContactPoints();
  }
  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&, btManifoldResult*) override {
    return 1;
  }
  void getAllContactManifolds(btManifoldArray& manifolds) override {
    if (manifold_) manifolds.push_back(manifold_);
  }

 protected:
  // Adds the contacts of `body` with the plane {x : n_W . x = offset}.
  virtual void AddPoints(const btCollisionObjectWrapper& body, const btVector3& n_W, btScalar offset,
                         const btCollisionObject& plane, btManifoldResult* out) = 0;
  // Adds the contact of a sphere (centre c_W, radius r) if it is near
  // enough; returns whether it did.
  bool AddSphere(const btVector3& c_W, btScalar r, const btVector3& n_W, btScalar offset, btManifoldResult* out) {
    const btScalar height = n_W.dot(c_W) - offset;
    const btScalar depth = height - r;
    if (!(depth < manifold_->getContactBreakingThreshold())) return false;
    out->addContactPoint(n_W, c_W - height * n_W, depth);
    return true;
  }

  btPersistentManifold* manifold_ = nullptr;

 private:
  bool swapped_;
};

// Contact of a sphere with a static plane: the plane's point under the
// centre, depth = centre height - radius. The contact Bullet's
// btConvexPlaneCollisionAlgorithm finds for a sphere (its support point
// along -n; no perturbation for non-polyhedral shapes), without its two
// transform inversions and virtual support query: ~9 % of an e-puck step.
class SpherePlaneAlgorithm final : public PlaneContactAlgorithm {
 public:
  using PlaneContactAlgorithm::PlaneContactAlgorithm;

 private:
  void AddPoints(const btCollisionObjectWrapper& body, const btVector3& n_W, btScalar offset, const btCollisionObject&,
                 btManifoldResult* out) override {
    const auto* sphere = static_cast<const btSphereShape*>(body.getCollisionShape());
    AddSphere(body.getWorldTransform().getOrigin(), sphere->getRadius(), n_W, offset, out);
  }
};

// The wheels of a body (WheelContacts) on a static plane, one point per
// wheel: a sphere of the wheel's radius about its centre, as above. Each
// point's friction rows are set here (Bullet's solver keeps them when
// BT_CONTACT_FLAG_LATERAL_FRICTION_INITIALIZED is set and the solver mode
// has SOLVER_ENABLE_FRICTION_DIRECTION_CACHING): the first along the
// wheel's rolling direction with the rim speed as target relative velocity
// (a conveyor-belt contact: no slip means the ground under the wheel moves
// at the rim speed relative to the body), the second along the axle with
// target 0. The friction coefficient is the ground's (the wheels' own is
// 1), capped by WheelContacts::friction_cap.
class WheelsPlaneAlgorithm final : public PlaneContactAlgorithm {
 public:
  using PlaneContactAlgorithm::PlaneContactAlgorithm;

 private:
  void AddPoints(const btCollisionObjectWrapper& body, const btVector3& n_W, btScalar offset, const btCollisionObject& plane,
                 btManifoldResult* out) override {
    const auto* w = static_cast<const WheelContacts*>(body.getCollisionObject()->getUserPointer());
    if (w == nullptr) return;
    const btTransform& X_WC = body.getWorldTransform();
    btVector3 forward_W = X_WC.getBasis() * w->forward_C;
    forward_W -= n_W * n_W.dot(forward_W);
    if (forward_W.length2() < 1e-12) return;  // a wheel on its side does not roll on the plane
    forward_W.normalize();
    const btScalar mu = std::min<btScalar>(std::min<btScalar>(plane.getFriction(), 10), w->friction_cap);
    btManifoldPoint* point[2] = {nullptr, nullptr};
    for (int k = 0; k < 2; ++k) {
      if (!AddSphere(X_WC * w->centre_C[k], w->radius_m[k], n_W, offset, out)) continue;
      // The point just added or replaced: the wheel's own lies one radius
      // below its centre, the other wheel's an axle length away.
      btManifoldPoint& pt = manifold_->getContactPoint(Nearest(w->centre_C[k]));
      pt.m_lateralFrictionDir1 = forward_W;
      pt.m_lateralFrictionDir2 = n_W.cross(forward_W);
      pt.m_contactMotion1 = w->rim_mps[k];
      pt.m_contactMotion2 = 0;
      pt.m_combinedFriction = mu;
      pt.m_contactPointFlags |= BT_CONTACT_FLAG_LATERAL_FRICTION_INITIALIZED;
      point[k] = &pt;
    }
    // The body only yaws, so the two normal rows are the same vertical
    // Jacobian and Gauss-Seidel would leave the whole load on whichever row
    // comes first (and the other wheel without traction). The load is split
    // as the suppressed roll balances it: the warm-start impulses are
    // redistributed by WheelContacts::load_share, which the solver then keeps
    // (at rest the warm start already balances gravity; the world's warm
    // start factor is 1).
    if (point[0] && point[1]) {
      btScalar total = point[0]->m_appliedImpulse + point[1]->m_appliedImpulse;
      if (total == 0) total = w->load_impulse;  // new contacts: the static load
      for (int k = 0; k < 2; ++k) point[k]->m_appliedImpulse = w->load_share[k] * total;
    }
  }
  // The manifold's point nearest to a wheel centre (body frame).
  int Nearest(const btVector3& centre_C) const {
    int best = 0;
    for (int i = 1; i < manifold_->getNumContacts(); ++i)
      if ((manifold_->getContactPoint(i).m_localPointA - centre_C).length2() <
          (manifold_->getContactPoint(best).m_localPointA - centre_C).length2())
        best = i;
    return best;
  }
};

template <class Algorithm>
struct PlaneContactCreateFunc final : btCollisionAlgorithmCreateFunc {
  explicit PlaneContactCreateFunc(bool swapped) { m_swapped = swapped; }
  btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* a,
                                                 const btCollisionObjectWrapper* b) override {
    // The dispatcher's pool holds Bullet's largest algorithm; these are smaller.
    static_assert(sizeof(Algorithm) <= sizeof(btCompoundCompoundCollisionAlgorithm));
    void* mem = ci.m_dispatcher1->allocateCollisionAlgorithm(sizeof(Algorithm));
    return new (mem) Algorithm(ci, a, b, m_swapped);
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
  sphere_plane = std::make_unique<PlaneContactCreateFunc<SpherePlaneAlgorithm>>(false);
  plane_sphere = std::make_unique<PlaneContactCreateFunc<SpherePlaneAlgorithm>>(true);
  dispatcher.registerCollisionCreateFunc(SPHERE_SHAPE_PROXYTYPE, STATIC_PLANE_PROXYTYPE, sphere_plane.get());
  dispatcher.registerCollisionCreateFunc(STATIC_PLANE_PROXYTYPE, SPHERE_SHAPE_PROXYTYPE, plane_sphere.get());
  world = std::make_unique<DynamicsWorld>(&dispatcher, &broadphase, &solver, &config);
  world->setGravity(ToBt(gravity_mps2));
  // Static bodies never move (nothing here moves them): their AABBs are
  // computed once, when added, not again in every step.
  world->setForceUpdateAllAabbs(false);
}

void BulletWorld::EnableWheelContacts() {
  wheels_plane = std::make_unique<PlaneContactCreateFunc<WheelsPlaneAlgorithm>>(false);
  plane_wheels = std::make_unique<PlaneContactCreateFunc<WheelsPlaneAlgorithm>>(true);
  dispatcher.registerCollisionCreateFunc(COMPOUND_SHAPE_PROXYTYPE, STATIC_PLANE_PROXYTYPE, wheels_plane.get());
  dispatcher.registerCollisionCreateFunc(STATIC_PLANE_PROXYTYPE, COMPOUND_SHAPE_PROXYTYPE, plane_wheels.get());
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
