#pragma once
// Private to sim/: a btDiscreteDynamicsWorld with the objects it needs and
// owns (shapes, meshes, bodies, constraints), the ground and the static
// obstacles of a WorldDef. Shared by BulletPhysics (e-pucks) and UavSim.
#include <btBulletDynamicsCommon.h>

#include <memory>
#include <vector>

#include "sim/internal/bullet_convert.h"
#include "sim/mesh.h"
#include "sim/model.h"
#include "sim/world_def.h"

class btTriangleMesh;

namespace mrsim::sim::internal {

/// A btDiscreteDynamicsWorld with two changes to Bullet 3.24's pipeline that
/// leave the equations alone:
/// - Islands are solved in batches of about kSolverBatchBodies bodies, each
///   batch's solver rows staying in cache across the iterations (one batch
///   for 1000 e-pucks streams 4.6 MB of rows per iteration from memory).
///   Bullet's own island callback finds each island's joints by a linear
///   scan over all joints (quadratic in the number of robots); here they are
///   found by binary search in the joints sorted by island.
/// - The continuous-collision pass is skipped when no body asks for it:
///   Bullet integrates every body once more there (createPredictiveContacts,
///   ~4 % of an e-puck step) only to find no body with a CCD threshold.
/// - Without continuous collision (dispatch info m_useContinuous false) the
///   predicted "interpolation" transform of predictUnconstraintMotion is read
///   by nobody before integrateTransforms overwrites it (no motion states
///   here), so it is not computed; damping, 1 - (1 - d)^dt, is applied only
///   to bodies with d != 0 (Bullet calls pow() twice per body for d = 0).
///   Together ~7 % of an e-puck step.
class DynamicsWorld final : public btDiscreteDynamicsWorld {
 public:
  using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;
  static constexpr int kSolverBatchBodies = 64;

  void solveConstraints(btContactSolverInfo& info) override;

 protected:
  void createPredictiveContacts(btScalar timeStep) override;
  void predictUnconstraintMotion(btScalar timeStep) override;

 private:
  struct Batcher;
  std::vector<btTypedConstraint*> sorted_;  // by island, creation order within one
  std::vector<int> sorted_island_;
  std::vector<btCollisionObject*> batch_bodies_;
  std::vector<btPersistentManifold*> batch_manifolds_;
  std::vector<btTypedConstraint*> batch_constraints_;
};

/// Ground contact of a body's wheels (set as the body's user pointer, read
/// by the compound-plane contact algorithm that EnableWheelContacts
/// registers): each wheel touches the ground as a sphere of its radius about
/// its centre, at one contact point whose friction rows run along the
/// wheel's rolling direction (target velocity: the rim speed the motor
/// holds) and along its axle (target 0).
struct WheelContacts {
  btVector3 centre_C[2];  ///< Wheel centres in the body frame [m].
  btVector3 forward_C;    ///< Rolling direction (the base's x) in the body frame.
  double radius_m[2] = {0, 0};
  double rim_mps[2] = {0, 0};  ///< Rim speed of each wheel relative to the body, forward positive.
  /// Share of the normal load on each wheel (sums to 1): lever rule about the
  /// body's centre of mass along the axle.
  double load_share[2] = {0.5, 0.5};
  /// Normal impulse of both wheels together over one step at rest, m g dt
  /// [N s]: the warm start of new contacts.
  double load_impulse = 0;
  /// Upper bound of the wheel-ground friction coefficient: the motors'
  /// torque limit at the static wheel load (traction beyond it would need
  /// more torque than the motor has).
  double friction_cap = 10;
};

struct BulletWorld {
  // Declaration order = reverse destruction order: the world goes first.
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  // Sphere-plane contacts (the e-puck wheels on the ground), both pair orders.
  std::unique_ptr<btCollisionAlgorithmCreateFunc> sphere_plane, plane_sphere;
  // Wheel-ground contacts of compound bodies (EnableWheelContacts), both pair orders.
  std::unique_ptr<btCollisionAlgorithmCreateFunc> wheels_plane, plane_wheels;
  std::unique_ptr<DynamicsWorld> world;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btTriangleMesh>> meshes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;  // creation order
  std::vector<std::unique_ptr<btTypedConstraint>> constraints;

  BulletWorld();
  ~BulletWorld();
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  /// Creates `world` with this gravity (and registers the sphere-plane
  /// contact algorithm).
  void CreateWorld(const Eigen::Vector3d& gravity_mps2);
  /// Makes compound bodies touch static planes through the WheelContacts of
  /// their user pointer (and nothing else); call before adding bodies.
  void EnableWheelContacts();

  template <class S, class... A>
  S* Shape(A&&... a) {
    auto s = std::make_unique<S>(std::forward<A>(a)...);
    S* p = s.get();
    shapes.push_back(std::move(s));
    return p;
  }

  /// Adds a rigid body (mass 0: static) to the world; restitution 0.
  btRigidBody* Body(double mass, const btVector3& inertia, btCollisionShape* shape, const btTransform& X, double friction,
                    int group, int mask);

  /// Adds the obstacles of `def` in WorldDef order as static bodies; meshes
  /// come from ObstacleMeshes (same indices), as static triangle meshes.
  void AddObstacles(const WorldDef& def, const std::vector<const TriangleMesh*>& obstacle_meshes, double friction,
                    int group, int mask);
};

/// Checks every obstacle pose is finite and returns the model's mesh of each
/// obstacle (others: null). `who` names the caller in messages. Throws SimError.
std::vector<const TriangleMesh*> ObstacleMeshes(const Model& model, const char* who);

}  // namespace mrsim::sim::internal
