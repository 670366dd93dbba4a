#pragma once
/// @file
/// The `bullet` backend. Each UGV is one rigid body, the chassis with the
/// casters merged in and the wheels' mass carried, that only yaws (ideal
/// casters). Its wheels are massless: each touches a static ground plane at
/// one contact (a sphere of the wheel radius about its centre, so in the
/// wheel's mid-plane) with Coulomb friction in two rows, along the rolling
/// direction with the rim speed its motor holds as target and along the axle
/// with 0; the traction is capped at the motor's torque limit. The chassis
/// touches obstacles and other robots. PhysicsOptions::wheel_bodies gives
/// the earlier model: wheel bodies on hinge constraints with velocity motors
/// of the URDF's torque limit. Double-precision Bullet, stepSimulation(dt, 0)
/// with a constant dt.
///
/// Why massless wheels rather than wheel bodies or btMultiBody (the
/// measurements are in docs/speed.md): a wheel's spin inertia (2.1e-6 kg m^2,
/// 0.005 kg at the rim against the robot's 0.15 kg) and its motor (a
/// velocity servo that reaches 6.5 rad/s in under 1 ms at the torque limit)
/// leave the rim speed equal to the commanded one whenever the ground can
/// carry the traction, so one body and 6 solver rows per robot give the same
/// motion as 3 bodies and 16 rows (10 of them hinge rows, rebuilt every
/// step), at a third of the instructions. btMultiBody would remove the hinge
/// rows as well but adds an articulated-body pass per robot and per
/// contact row.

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
