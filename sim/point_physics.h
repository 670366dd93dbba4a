#pragma once
/// @file
/// The `point` backend: holonomic point robots on the plane, for missions at
/// battlefield scale (the 30 km EPO battlefield of thesis Sect. 3.3, 10 m/s,
/// 1 s steps; sim/epo_scenario.h). A robot holds a go-to command — a goal
/// point, a stop distance (SetGoal) and a speed (SetCommand's v; w is
/// ignored) — and every step moves straight toward the goal by
///   move = min(v dt, |goal - p| - stop),  p += (goal - p) (move / |goal - p|),
/// and only when move > 1 nm. The heading stays the start pose's yaw (a point
/// does not turn). No collisions, no wheels: UGVs need no URDF
/// (UgvDef::urdf_path may be empty). The clock is step count x dt, so no
/// rounding accumulates.

#include <memory>

#include "sim/physics.h"

namespace mrsim::sim {

class PointPhysics final : public Physics {
 public:
  /// Throws SimError unless dt is finite and positive.
  PointPhysics(const Model& model, const PhysicsOptions& options);
  ~PointPhysics() override;

  PhysicsBackend backend() const override { return PhysicsBackend::kPoint; }
  int ugv_count() const override;
  RobotId ugv(int i) const override;
  const std::string& ugv_name(RobotId id) const override;
  /// v is the speed toward the goal, |v| saturated at v_max; w is ignored.
  /// (0, 0) also drops the goal: the robot holds its position.
  void SetCommand(RobotId id, double v_mps, double w_radps) override;
  /// A non-finite goal drops the goal.
  void SetGoal(RobotId id, const Eigen::Vector2d& goal_m, double stop_m) override;
  void Step() override;
  UgvState ugv_state(RobotId id) const override;
  Eigen::Vector2d ugv_xy(RobotId id) const override;
  double time_s() const override;
  double dt_s() const override;
  std::uint64_t state_hash() const override;
  /// How many robots moved in the last step (an observer's cheap activity check).
  int moved_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mrsim::sim
