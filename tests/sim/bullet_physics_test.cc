#include "sim/bullet_physics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "planners/vmc.h"
#include "sim/error.h"

namespace mrsim::sim {
namespace {

constexpr const char* kEpuck = MRSIM_SOURCE_DIR "/models/epuck.urdf";

WorldDef FlatWorld(int robots = 1) {
  WorldDef def;
  def.arena_min_m = Eigen::Vector2d(-5, -5);
  def.arena_max_m = Eigen::Vector2d(5, 5);
  for (int i = 0; i < robots; ++i) {
    UgvDef u;
    u.name = "ugv" + std::to_string(i);
    u.urdf_path = kEpuck;
    u.pose.xyz_m = Eigen::Vector3d(0, 0.5 * i, 0);
    def.ugvs.push_back(u);
  }
  return def;
}

// Mean measured (v, w) over [t_settle, t_end] for a constant command.
Eigen::Vector2d SteadyState(double v, double w, double t_settle = 2.0, double t_end = 4.0) {
  BulletPhysics p(FlatWorld(), {});
  const RobotId id = p.ugv(0);
  p.SetCommand(id, v, w);
  const int settle = static_cast<int>(t_settle / p.dt_s());
  const int total = static_cast<int>(t_end / p.dt_s());
  for (int k = 0; k < settle; ++k) p.Step();
  // Average from displacement and heading change (independent of the
  // instantaneous velocity readout).
  const UgvState a = p.ugv_state(id);
  double arc = 0, prev_x = a.pose.x, prev_y = a.pose.y, turned = 0, prev_th = a.pose.theta;
  for (int k = settle; k < total; ++k) {
    p.Step();
    const UgvState s = p.ugv_state(id);
    arc += std::hypot(s.pose.x - prev_x, s.pose.y - prev_y) * (v >= 0 ? 1 : -1);
    turned += planners::WrapAngle(s.pose.theta - prev_th);
    prev_x = s.pose.x;
    prev_y = s.pose.y;
    prev_th = s.pose.theta;
  }
  const double T = (total - settle) * p.dt_s();
  return {arc / T, turned / T};
}

TEST(BulletPhysics, ReproducesCommandedSpeedsWithinFivePercent) {
  for (const auto& [v, w] : {std::pair{0.1, 0.0}, {0.05, 0.5}, {0.08, -1.0}, {0.0, 1.5}, {-0.06, 0.3}}) {
    const Eigen::Vector2d m = SteadyState(v, w);
    if (v != 0) EXPECT_NEAR(m.x(), v, 0.05 * std::abs(v)) << "v=" << v << " w=" << w;
    else EXPECT_NEAR(m.x(), 0.0, 0.002) << "w=" << w;
    if (w != 0) EXPECT_NEAR(m.y(), w, 0.05 * std::abs(w)) << "v=" << v << " w=" << w;
    else EXPECT_NEAR(m.y(), 0.0, 0.01) << "v=" << v;
  }
}

TEST(BulletPhysics, StaysOnTheGroundAndUpright) {
  BulletPhysics p(FlatWorld(), {});
  p.SetCommand(p.ugv(0), 0.1, 0.8);
  for (int k = 0; k < 2000; ++k) p.Step();
  const UgvState s = p.ugv_state(p.ugv(0));
  EXPECT_NEAR(s.p_WB.z(), 0.0, 2e-3);
  const Eigen::Vector3d up = s.R_WB * Eigen::Vector3d::UnitZ();
  EXPECT_GT(up.z(), std::cos(0.1));
}

TEST(BulletPhysics, WallStopsTheRobotWhileTheWheelsSlip) {
  WorldDef def = FlatWorld();
  ObstacleDef wall;
  wall.name = "wall";
  wall.box_size_m = Eigen::Vector3d(0.1, 2, 0.2);
  wall.X_WS.translation() = Eigen::Vector3d(0.3, 0, 0.1);  // face at x = 0.25
  def.obstacles.push_back(wall);
  BulletPhysics p(def, {});
  const RobotId id = p.ugv(0);
  p.SetCommand(id, 0.1, 0);
  for (int k = 0; k < static_cast<int>(6.0 / p.dt_s()); ++k) p.Step();
  const UgvState at6 = p.ugv_state(id);
  for (int k = 0; k < static_cast<int>(2.0 / p.dt_s()); ++k) p.Step();
  const UgvState s = p.ugv_state(id);
  // The body (radius 0.035 m) rests against the face at x = 0.25 and makes
  // no progress, while free driving would have covered 0.2 m in 2 s.
  EXPECT_NEAR(s.pose.x, 0.25 - 0.035, 0.003);
  EXPECT_LT(std::abs(s.pose.x - at6.pose.x), 0.001);
  // Odometry kept counting wheel turns (slip): far past the wall.
  EXPECT_GT(s.odometry.x, 0.5);
}

TEST(BulletPhysics, OdometryFollowsTheBodyWithoutSlip) {
  BulletPhysics p(FlatWorld(), {});
  const RobotId id = p.ugv(0);
  p.SetCommand(id, 0.08, 0.4);
  for (int k = 0; k < static_cast<int>(5.0 / p.dt_s()); ++k) p.Step();
  const UgvState s = p.ugv_state(id);
  EXPECT_NEAR(s.odometry.x, s.pose.x, 0.01);
  EXPECT_NEAR(s.odometry.y, s.pose.y, 0.01);
  EXPECT_NEAR(planners::WrapAngle(s.odometry.theta - s.pose.theta), 0.0, 0.05);
}

// From rest, a full-speed command accelerates the robot at the Coulomb limit
// of its two wheel contacts, mu g (0.8 x 9.81 = 7.85 m/s^2), with neither
// wheel taking more of the load than the other (it would turn).
TEST(BulletPhysics, AcceleratesAtTheFrictionLimitWithoutTurning) {
  BulletPhysics p(FlatWorld(), {});
  const RobotId id = p.ugv(0);
  p.SetCommand(id, 0.13, 0);
  p.Step();
  p.Step();
  const UgvState s = p.ugv_state(id);
  const double a = 0.8 * 9.81;
  EXPECT_NEAR(s.v_mps, a * 2 * p.dt_s(), 0.02 * a * 2 * p.dt_s());
  EXPECT_NEAR(s.w_radps, 0.0, 1e-6);
  EXPECT_NEAR(s.pose.theta, 0.0, 1e-6);
}

// On a high-friction ground the motors' torque limit (0.02 N m at a radius of
// 0.0205 m, models/epuck.urdf) limits the traction: 2 x 0.976 N on 0.15 kg,
// 13.0 m/s^2 rather than mu g = 49 m/s^2.
TEST(BulletPhysics, MotorTorqueLimitsTheTraction) {
  WorldDef def = FlatWorld();
  def.ground_friction = 5;
  BulletPhysics p(def, {});
  const RobotId id = p.ugv(0);
  p.SetCommand(id, 0.13, 0);
  p.Step();
  const double a = 2 * 0.02 / 0.0205 / 0.150;
  EXPECT_NEAR(p.ugv_state(id).v_mps, a * p.dt_s(), 0.02 * a * p.dt_s());
}

// The earlier model, each wheel a rigid body on a hinge motor
// (PhysicsOptions::wheel_bodies), still drives as commanded.
TEST(BulletPhysics, WheelBodiesOnHingesReproduceCommandedSpeeds) {
  PhysicsOptions o;
  o.wheel_bodies = true;
  for (const auto& [v, w] : {std::pair{0.1, 0.0}, {0.05, 0.5}, {0.0, 1.5}}) {
    BulletPhysics p(FlatWorld(), o);
    const RobotId id = p.ugv(0);
    p.SetCommand(id, v, w);
    for (int k = 0; k < static_cast<int>(3.0 / p.dt_s()); ++k) p.Step();
    const UgvState s = p.ugv_state(id);
    EXPECT_NEAR(s.v_mps, v, 0.05 * std::max(std::abs(v), 0.02)) << "v=" << v << " w=" << w;
    EXPECT_NEAR(s.w_radps, w, 0.05 * std::max(std::abs(w), 0.2)) << "v=" << v << " w=" << w;
    EXPECT_NEAR(s.p_WB.z(), 0.0, 2e-3);
  }
}

TEST(BulletPhysics, RejectsNonFiniteCommands) {
  BulletPhysics p(FlatWorld(), {});
  EXPECT_THROW(p.SetCommand(p.ugv(0), std::nan(""), 0), SimError);
  EXPECT_THROW(p.SetCommand(p.ugv(0), 0, INFINITY), SimError);
}

}  // namespace
}  // namespace mrsim::sim
