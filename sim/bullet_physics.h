#pragma once
/// @file
/// The `bullet` backend: each UGV is three rigid bodies (chassis with the
/// casters merged in, two wheels) joined by hinge constraints with velocity
/// motors of the URDF's torque limit; the wheels touch a static ground plane
/// with Coulomb friction, the chassis touches obstacles and other robots.
/// The chassis rotates about the vertical only (ideal casters); wheel contact
/// is a sphere of the wheel radius in the wheel's mid-plane.
/// Double-precision Bullet, stepSimulation(dt, 0) with a constant dt.
///
/// Why rigid bodies + hinges rather than btMultiBody: each robot is its own
/// simulation island of three bodies, which the sequential-impulse solver
/// handles with less overhead per robot than the Featherstone multibody
/// pipeline, and wheel slip comes out of ordinary contact friction.

#include <memory>

#include "sim/physics.h"

namespace mrsim::sim {

class BulletPhysics final : public Physics {
 public:
  BulletPhysics(const Model& model, const PhysicsOptions& options);
  /// As above for a WorldDef, compiled on the spot (its files are read).
  BulletPhysics(const WorldDef& def, const PhysicsOptions& options);
  ~BulletPhysics() override;

  PhysicsBackend backend() const override { return PhysicsBackend::kBullet; }
  int ugv_count() const override;
  RobotId ugv(int i) const override;
  const std::string& ugv_name(RobotId id) const override;
  void SetCommand(RobotId id, double v_mps, double w_radps) override;
  void Step() override;
  UgvState ugv_state(RobotId id) const override;
  double time_s() const override;
  double dt_s() const override;
  std::uint64_t state_hash() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mrsim::sim
