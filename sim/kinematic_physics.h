#pragma once
/// @file
/// The `kinematic` backend: exact unicycle integration of the saturated
/// command (planners::IntegrateUnicycle); a step that would make a robot's
/// cylinder touch an obstacle (FCL) or another robot is not taken: the robot
/// stays where it was, with zero forward speed, turns in place by the
/// commanded yaw rate (a round base cannot collide by turning) and reports
/// `blocked`. Robots are
/// updated one after the other in canonical order.

#include <memory>

#include "sim/physics.h"

namespace mrsim::sim {

class KinematicPhysics final : public Physics {
 public:
  KinematicPhysics(const Model& model, const PhysicsOptions& options);
  /// As above for a WorldDef, compiled on the spot (its files are read).
  KinematicPhysics(const WorldDef& def, const PhysicsOptions& options);
  ~KinematicPhysics() override;

  PhysicsBackend backend() const override { return PhysicsBackend::kKinematic; }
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
