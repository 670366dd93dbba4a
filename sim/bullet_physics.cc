#include "sim/bullet_physics.h"

#include <BulletCollision/CollisionShapes/btTriangleMesh.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "sim/error.h"
#include "sim/internal/bullet_world.h"
#include "sim/model.h"
#include "sim/mesh.h"

namespace mrsim::sim {

using internal::FromBt;
using internal::ToBt;

namespace {

// Collision groups: wheels touch only the ground (obstacles and other robots
// meet the chassis, which covers the wheels); chassis touch obstacles and
// other chassis. The chassis never reaches the ground: it cannot tip (see
// the angular factor) and hangs on its wheels, 0.5 mm above it at the
// casters, so chassis-ground pairs would only cost time.
constexpr int kGroupGround = 1, kGroupChassis = 2, kGroupWheel = 4, kGroupStatic = 8;
// Collision margin of robot shapes [m] (Bullet's default 0.04 m is larger
// than the e-puck's wheels).
constexpr double kRobotMargin = 0.0005;

struct Ugv {
  std::string name;
  btRigidBody* chassis = nullptr;
  // Wheel bodies and hinges (PhysicsOptions::wheel_bodies), left, right.
  btRigidBody* wheel[2] = {nullptr, nullptr};
  btHingeConstraint* hinge[2] = {nullptr, nullptr};
  // Massless wheels: their ground contacts (the chassis's user pointer), the
  // commanded wheel rates [rad/s, forward positive] and joint positions.
  std::unique_ptr<internal::WheelContacts> contacts;
  double rate_radps[2] = {0, 0};
  double joint_rad[2] = {0, 0};
  double axis_sign[2] = {1, 1};
  Eigen::Isometry3d X_PB = Eigen::Isometry3d::Identity();  // base frame in the chassis body frame
  Eigen::Matrix3d R_PW0[2] = {Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()};  // wheels at the start
  std::unique_ptr<DiffDrive> drive;
  std::unique_ptr<WheelOdometry> odometry;
  double v_max = 0, w_max = 0, max_impulse = 0;
};

}  // namespace

struct BulletPhysics::Impl : internal::BulletWorld {
  std::vector<Ugv> ugvs;
  double dt = 0, t = 0;
  std::uint32_t generation = 0;

  btCollisionShape* UrdfShapeOf(const UrdfShape& s) {
    switch (s.kind) {
      case ShapeKind::kBox: return Shape<btBoxShape>(ToBt(Eigen::Vector3d(0.5 * s.box_size_m)));
      case ShapeKind::kCylinder: return Shape<btCylinderShapeZ>(btVector3(s.radius_m, s.radius_m, 0.5 * s.length_m));
      case ShapeKind::kSphere: return Shape<btSphereShape>(s.radius_m);
      case ShapeKind::kMesh: {
        // Moving bodies need convex shapes (docs/dependencies.md): the mesh's convex hull.
        const TriangleMesh mesh = LoadMesh(s.mesh_path, s.mesh_scale, Diagnostic{});
        auto* hull = Shape<btConvexHullShape>();
        for (const auto& v : mesh.vertices) hull->addPoint(ToBt(v), false);
        hull->recalcLocalAabb();
        return hull;
      }
    }
    throw SimError("bullet physics: unknown shape");
  }

  // Ground contact of a wheel: a sphere of the wheel's radius (its
  // cylinder's), so that the contact point lies exactly in the wheel's
  // mid-plane (a thin Bullet cylinder touches the ground at either rim edge,
  // which changes the effective axle length by up to a wheel width).
  static double WheelRadius(const UrdfLink& wheel) {
    for (const auto& s : wheel.collisions)
      if (s.kind == ShapeKind::kCylinder) return s.radius_m;
    throw SimError("bullet physics: wheel link \"" + wheel.name + "\" has no cylinder collision");
  }

  const Ugv& at(RobotId id) const {
    if (id.generation != generation || id.index >= ugvs.size())
      throw SimError("bullet physics: invalid robot id " + std::to_string(id.index));
    return ugvs[id.index];
  }
};

BulletPhysics::BulletPhysics(const WorldDef& def, const PhysicsOptions& options) : BulletPhysics(*Model::Compile(def), options) {}

BulletPhysics::BulletPhysics(const Model& model, const PhysicsOptions& options) : impl_(std::make_unique<Impl>()) {
  const WorldDef& def = model.def();
  const double dt = options.dt_s > 0 ? options.dt_s : def.dt_s;
  if (!(std::isfinite(dt) && dt > 0 && dt <= 0.1)) throw SimError("bullet physics: dt_s must be in (0, 0.1]");
  if (!def.gravity_mps2.allFinite()) throw SimError("bullet physics: gravity is not finite");
  if (!(std::isfinite(def.ground_friction) && def.ground_friction >= 0)) throw SimError("bullet physics: bad ground friction");
  if (!(options.solver_iterations >= 1 && options.solver_iterations <= 1000)) throw SimError("bullet physics: solver iterations in [1, 1000]");
  // Everything that can fail on input is read before the world exists.
  const std::vector<UgvModel>& models = model.ugvs();
  const std::vector<const TriangleMesh*> obstacle_meshes = internal::ObstacleMeshes(model, "bullet physics");

  Impl& m = *impl_;
  m.dt = dt;
  m.generation = internal::NextGeneration();
  m.CreateWorld(def.gravity_mps2);
  const bool wheel_bodies = options.wheel_bodies;
  if (!wheel_bodies) m.EnableWheelContacts();
  btContactSolverInfo& si = m.world->getSolverInfo();
  si.m_numIterations = options.solver_iterations;
  // Wheel bodies: one friction direction per contact, along the sliding
  // velocity (Bullet's default): isotropic Coulomb friction. Two directions
  // would be world-fixed where nothing slides (a friction pyramid) and made
  // the e-puck's yaw rate depend on its heading by +-30 %.
  // Massless wheels set their contacts' two directions themselves (rolling
  // direction and axle, internal::WheelContacts); the chassis's contacts
  // with walls and robots get two as well (along and across the sliding,
  // world-fixed where nothing slides). The wheels' load
  // split lives in the warm start, so it starts from the whole of the last
  // step's impulses (Bullet's factor: 0.85).
  if (!wheel_bodies) {
    si.m_solverMode |= SOLVER_ENABLE_FRICTION_DIRECTION_CACHING | SOLVER_USE_2_FRICTION_DIRECTIONS;
    si.m_warmstartingFactor = 1;
  }
  m.world->getDispatchInfo().m_useContinuous = false;
  // Islands (one per robot unless robots touch) are solved in cache-sized
  // batches by internal::DynamicsWorld, which also avoids Bullet 3.24's
  // quadratic per-island joint lookup.

  // Ground, then obstacles in WorldDef order, then robots by name.
  btCollisionShape* ground = m.Shape<btStaticPlaneShape>(btVector3(0, 0, 1), 0);
  m.Body(0, btVector3(0, 0, 0), ground, btTransform::getIdentity(), def.ground_friction, kGroupGround, kGroupChassis | kGroupWheel);
  const int chassis_mask = kGroupStatic | kGroupChassis | (wheel_bodies ? 0 : kGroupGround);
  m.AddObstacles(def, obstacle_meshes, 0.5, kGroupStatic, kGroupChassis);

  for (const auto& um : models) {
    const UrdfModel& urdf = *um.urdf;
    const DiffDriveModel& dd = um.drive;
    Ugv u;
    u.name = um.def.name;
    u.v_max = um.def.v_max_mps;
    u.w_max = um.def.w_max_radps;
    u.drive = std::make_unique<DiffDrive>(dd.wheel_radius_m, dd.axle_length_m, dd.wheel_max_speed_radps);
    const planners::Pose2 start{um.def.pose.xyz_m.x(), um.def.pose.xyz_m.y(), um.def.pose.rpy_rad.z()};
    u.odometry = std::make_unique<WheelOdometry>(*u.drive, start);
    u.max_impulse = dd.wheel_max_torque_nm * dt;
    const Eigen::Isometry3d X_WBase = ToIsometry(um.def.pose);

    // Chassis: the root link and every link fixed to it, merged.
    struct Part {
      const UrdfLink* link;
      Eigen::Isometry3d X_BL;
      bool collides = true;
    };
    std::vector<Part> parts = {{&urdf.links[urdf.FindLink(urdf.root_link)], Eigen::Isometry3d::Identity()}};
    for (size_t i = 0; i < parts.size(); ++i)
      for (const auto& j : urdf.joints)
        if (j.parent == parts[i].link->name && j.kind == UrdfJointKind::kFixed)
          parts.push_back({&urdf.links[urdf.FindLink(j.child)], parts[i].X_BL * j.X_PJ});
    const int joints[2] = {dd.left_joint, dd.right_joint};
    // Massless wheels: the chassis carries their mass (not their spin). Their
    // shapes stay out of the chassis's: they touch only the ground, through
    // the wheel contacts (the chassis's cylinder covers them).
    if (!wheel_bodies)
      for (int k = 0; k < 2; ++k) {
        const UrdfJoint& j = urdf.joints[joints[k]];
        parts.push_back({&urdf.links[urdf.FindLink(j.child)], j.X_PJ, false});
      }
    double mass = 0;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    for (const auto& p : parts)
      if (p.link->inertial) {
        mass += p.link->inertial->mass_kg;
        com += p.link->inertial->mass_kg * (p.X_BL * p.link->inertial->X_LI.translation());
      }
    com /= mass;
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();  // about com, base axes
    for (const auto& p : parts)
      if (p.link->inertial) {
        const auto& in = *p.link->inertial;
        const Eigen::Matrix3d R = (p.X_BL * in.X_LI).linear();
        const Eigen::Vector3d r = p.X_BL * in.X_LI.translation() - com;
        I += R * in.inertia_kgm2 * R.transpose() + in.mass_kg * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
      }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
    Eigen::Matrix3d Rp = es.eigenvectors();
    if (Rp.determinant() < 0) Rp.col(0) = -Rp.col(0);
    Eigen::Isometry3d X_BP = Eigen::Isometry3d::Identity();  // principal frame in base
    X_BP.linear() = Rp;
    X_BP.translation() = com;
    u.X_PB = X_BP.inverse();
    auto* compound = m.Shape<btCompoundShape>();
    for (const auto& p : parts)
      for (const auto& s : p.collides ? p.link->collisions : std::vector<UrdfShape>{}) {
        btCollisionShape* child = m.UrdfShapeOf(s);
        child->setMargin(kRobotMargin);
        compound->addChildShape(ToBt(Eigen::Isometry3d(u.X_PB * p.X_BL * s.X_LS)), child);
      }
    compound->setMargin(kRobotMargin);
    // Chassis friction 0.5 (plastic on walls and other robots); the casters
    // never carry load (see the angular factor below).
    u.chassis = m.Body(mass, ToBt(Eigen::Vector3d(es.eigenvalues())), compound, ToBt(Eigen::Isometry3d(X_WBase * X_BP)), 0.5,
                       kGroupChassis, chassis_mask);

    u.axis_sign[0] = dd.left_axis_sign;
    u.axis_sign[1] = dd.right_axis_sign;
    if (!wheel_bodies) {
      u.contacts = std::make_unique<internal::WheelContacts>();
      internal::WheelContacts& c = *u.contacts;
      c.forward_C = ToBt(Eigen::Vector3d(u.X_PB.linear() * Eigen::Vector3d::UnitX()));
      for (int k = 0; k < 2; ++k) {
        const UrdfJoint& j = urdf.joints[joints[k]];
        c.centre_C[k] = ToBt(Eigen::Vector3d(u.X_PB * j.X_PJ.translation()));
        c.radius_m[k] = Impl::WheelRadius(urdf.links[urdf.FindLink(j.child)]);
      }
      const btVector3 axle_C = c.centre_C[1] - c.centre_C[0];
      const double lever[2] = {std::abs(c.centre_C[1].dot(axle_C)), std::abs(c.centre_C[0].dot(axle_C))};
      for (int k = 0; k < 2; ++k) c.load_share[k] = lever[k] / (lever[0] + lever[1]);
      // Per wheel: traction <= torque limit / radius; at the static load
      // m g / 2 that is a friction coefficient of 0.02 / (0.0205 * 0.74) = 1.33
      // for models/epuck.urdf (the worlds' ground has 0.8).
      const double load_n = 0.5 * mass * def.gravity_mps2.norm();
      if (load_n > 0) c.friction_cap = dd.wheel_max_torque_nm / (dd.wheel_radius_m * load_n);
      c.load_impulse = 2 * load_n * dt;
      u.chassis->setUserPointer(u.contacts.get());
    }
    for (int k = 0; k < 2 && wheel_bodies; ++k) {
      const UrdfJoint& j = urdf.joints[joints[k]];
      const UrdfLink& wl = urdf.links[urdf.FindLink(j.child)];
      const UrdfInertial& in = *wl.inertial;
      const Eigen::Matrix3d Iw = in.X_LI.linear() * in.inertia_kgm2 * in.X_LI.linear().transpose();
      // Wheel body frame = joint frame (axis along the joint axis, y in the base).
      auto* wheel_shape = m.Shape<btSphereShape>(Impl::WheelRadius(wl));
      const Eigen::Isometry3d X_BJ = j.X_PJ;
      // Align the wheel frame's y with the joint axis expressed in the base.
      Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();
      X_BW.translation() = X_BJ.translation();
      const Eigen::Vector3d axis_B = (X_BJ.linear() * j.axis).normalized();
      X_BW.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitY(), axis_B).toRotationMatrix();
      const Eigen::Matrix3d Iww = X_BW.linear().transpose() * X_BJ.linear() * Iw * X_BJ.linear().transpose() * X_BW.linear();
      u.wheel[k] = m.Body(in.mass_kg, btVector3(Iww(0, 0), Iww(1, 1), Iww(2, 2)), wheel_shape, ToBt(Eigen::Isometry3d(X_WBase * X_BW)),
                          1.0, kGroupWheel, kGroupGround);
      const Eigen::Vector3d pivot_P = u.X_PB * X_BJ.translation();
      const Eigen::Vector3d axis_P = u.X_PB.linear() * axis_B;
      auto hinge = std::make_unique<btHingeConstraint>(*u.chassis, *u.wheel[k], ToBt(pivot_P), btVector3(0, 0, 0), ToBt(axis_P),
                                                       btVector3(0, 1, 0));
      hinge->enableAngularMotor(true, 0, u.max_impulse);
      // The classic hinge rows (both bodies' frames, not the frame-offset
      // variant): 2 % fewer instructions per step, same tests passed.
      hinge->setUseFrameOffset(false);
      u.hinge[k] = hinge.get();
      m.world->addConstraint(hinge.get(), true);
      m.constraints.push_back(std::move(hinge));
      u.axis_sign[k] = axis_B.y() > 0 ? 1.0 : -1.0;
      u.R_PW0[k] = (u.X_PB * X_BW).linear();
    }
    // The chassis only yaws: ideal casters (the e-puck's body never tips on
    // flat ground). Without this the body rocks onto a caster at every speed
    // change and the wheels lose part of their load.
    u.chassis->setAngularFactor(btVector3(0, 0, 1));
    // No gyroscopic step (Bullet's implicit one costs ~3 % of a step): the
    // chassis turns about the vertical, a principal axis (X_BP), where
    // w x I w vanishes; a wheel's gyroscopic torque (yaw rate x spin) is
    // horizontal and normal to the axle, carried by the hinge into the
    // chassis, whose angular factor absorbs it without any effect on motion.
    for (btRigidBody* b : {u.chassis, u.wheel[0], u.wheel[1]})
      if (b) {
        b->setFlags(b->getFlags() & ~BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
        b->setActivationState(DISABLE_DEACTIVATION);
      }
    m.ugvs.push_back(std::move(u));
  }
}


BulletPhysics::~BulletPhysics() = default;

int BulletPhysics::ugv_count() const { return static_cast<int>(impl_->ugvs.size()); }

RobotId BulletPhysics::ugv(int i) const {
  if (i < 0 || i >= ugv_count()) throw SimError("bullet physics: UGV index " + std::to_string(i) + " out of range");
  return {static_cast<std::uint32_t>(i), impl_->generation};
}

const std::string& BulletPhysics::ugv_name(RobotId id) const { return impl_->at(id).name; }

void BulletPhysics::SetCommand(RobotId id, double v, double w) {
  const Ugv& c = impl_->at(id);
  if (!std::isfinite(v) || !std::isfinite(w)) throw SimError("bullet physics: non-finite command for UGV \"" + c.name + "\"");
  Ugv& u = impl_->ugvs[id.index];
  const WheelSpeeds s = u.drive->Inverse(std::clamp(v, -u.v_max, u.v_max), std::clamp(w, -u.w_max, u.w_max));
  if (u.contacts) {
    u.rate_radps[0] = s.left_radps;
    u.rate_radps[1] = s.right_radps;
    for (int k = 0; k < 2; ++k) u.contacts->rim_mps[k] = u.rate_radps[k] * u.drive->wheel_radius();
    return;
  }
  // Bullet's hinge motor drives A relative to B: the negative of the wheel's rate.
  u.hinge[0]->enableAngularMotor(true, -u.axis_sign[0] * s.left_radps, u.max_impulse);
  u.hinge[1]->enableAngularMotor(true, -u.axis_sign[1] * s.right_radps, u.max_impulse);
}

namespace {

// Wheel rotation rate relative to the chassis about the hinge axis, positive
// forward. Massless wheels turn at the rate their motors hold, the commanded
// one: a wheel the ground cannot carry slips. (On a ground whose friction
// exceeds WheelContacts::friction_cap the motor would stall instead; this
// readout does not show that.)
double WheelRate(const Ugv& u, int k) {
  if (u.contacts) return u.rate_radps[k];
  const btVector3 axis_W = u.wheel[k]->getWorldTransform().getBasis().getColumn(1);
  return u.axis_sign[k] * (u.wheel[k]->getAngularVelocity() - u.chassis->getAngularVelocity()).dot(axis_W);
}

}  // namespace

void BulletPhysics::Step() {
  Impl& m = *impl_;
  m.world->stepSimulation(m.dt, 0);
  m.t += m.dt;
  for (Ugv& u : m.ugvs) {
    const double turn[2] = {WheelRate(u, 0) * m.dt, WheelRate(u, 1) * m.dt};
    u.odometry->Update(turn[0], turn[1]);
    if (u.contacts)
      for (int k = 0; k < 2; ++k) u.joint_rad[k] = std::remainder(u.joint_rad[k] + u.axis_sign[k] * turn[k], 2 * M_PI);
  }
}

UgvState BulletPhysics::ugv_state(RobotId id) const {
  const Ugv& u = impl_->at(id);
  const Eigen::Isometry3d X_WP = FromBt(u.chassis->getWorldTransform());
  const Eigen::Isometry3d X_WB = X_WP * u.X_PB;
  UgvState s;
  s.p_WB = X_WB.translation();
  s.R_WB = Eigen::Quaterniond(X_WB.linear());
  const Eigen::Vector3d x_W = X_WB.linear().col(0);
  s.pose = {s.p_WB.x(), s.p_WB.y(), std::atan2(x_W.y(), x_W.x())};
  const Eigen::Vector3d omega = FromBt(u.chassis->getAngularVelocity());
  const Eigen::Vector3d v_B = FromBt(u.chassis->getLinearVelocity()) + omega.cross(s.p_WB - X_WP.translation());
  const Eigen::Vector2d heading(std::cos(s.pose.theta), std::sin(s.pose.theta));
  s.v_mps = heading.dot(v_B.head<2>());
  s.w_radps = omega.z();
  s.odometry = u.odometry->pose();
  // Wheel frame y = joint axis: the joint position is the turn of the wheel's
  // x axis about it, relative to the chassis, since the start.
  const Eigen::Matrix3d R_WP = X_WP.linear();
  for (int k = 0; k < 2 && u.contacts; ++k) s.wheel_angles_rad[k] = u.joint_rad[k];
  for (int k = 0; k < 2 && !u.contacts; ++k) {
    const Eigen::Matrix3d R_PW = R_WP.transpose() * FromBt(u.wheel[k]->getWorldTransform()).linear();
    const Eigen::Vector3d e0 = u.R_PW0[k].col(0), e = R_PW.col(0), axis = u.R_PW0[k].col(1);
    s.wheel_angles_rad[k] = std::atan2(axis.dot(e0.cross(e)), e0.dot(e));
  }
  return s;
}

double BulletPhysics::time_s() const { return impl_->t; }
double BulletPhysics::dt_s() const { return impl_->dt; }

std::uint64_t BulletPhysics::state_hash() const {
  internal::Hasher h;
  h.Add(impl_->t);
  for (const auto& b : impl_->bodies) {
    if (b->getInvMass() == 0) continue;
    const btTransform& T = b->getWorldTransform();
    for (int i = 0; i < 3; ++i) h.Add(static_cast<double>(T.getOrigin()[i]));
    const btQuaternion q = T.getRotation();
    for (int i = 0; i < 4; ++i) h.Add(static_cast<double>(q[i]));
    for (int i = 0; i < 3; ++i) h.Add(static_cast<double>(b->getLinearVelocity()[i]));
    for (int i = 0; i < 3; ++i) h.Add(static_cast<double>(b->getAngularVelocity()[i]));
  }
  return h.value();
}

}  // namespace mrsim::sim
