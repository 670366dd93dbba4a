#include "sim/kinematic_physics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mrsim::sim {
namespace {

constexpr const char* kEpuck = MRSIM_SOURCE_DIR "/models/epuck.urdf";

WorldDef OneRobot() {
  WorldDef def;
  UgvDef u;
  u.name = "u";
  u.urdf_path = kEpuck;
  def.ugvs.push_back(u);
  return def;
}

TEST(KinematicPhysics, FollowsTheExactCircularArc) {
  KinematicPhysics p(OneRobot(), {});
  const double v = 0.1, w = 0.5;
  p.SetCommand(p.ugv(0), v, w);
  const int n = 400;  // 2 s
  for (int k = 0; k < n; ++k) p.Step();
  const double t = n * p.dt_s(), R = v / w;
  const UgvState s = p.ugv_state(p.ugv(0));
  EXPECT_NEAR(s.pose.x, R * std::sin(w * t), 1e-9);
  EXPECT_NEAR(s.pose.y, R * (1 - std::cos(w * t)), 1e-9);
  EXPECT_NEAR(s.pose.theta, w * t, 1e-9);
}

TEST(KinematicPhysics, SaturatesAtTheRobotLimits) {
  KinematicPhysics p(OneRobot(), {});
  p.SetCommand(p.ugv(0), 1.0, -10.0);
  p.Step();
  EXPECT_DOUBLE_EQ(p.ugv_state(p.ugv(0)).v_mps, 0.13);
  EXPECT_DOUBLE_EQ(p.ugv_state(p.ugv(0)).w_radps, -2.356194490192345);
}

TEST(KinematicPhysics, StopsOneStepBeforeTouchingAnObstacle) {
  WorldDef def = OneRobot();
  ObstacleDef box;
  box.name = "box";
  box.box_size_m = Eigen::Vector3d(0.2, 0.2, 0.2);
  box.X_WS.translation() = Eigen::Vector3d(0.5, 0, 0.1);  // face at x = 0.4
  def.obstacles.push_back(box);
  KinematicPhysics p(def, {});
  p.SetCommand(p.ugv(0), 0.1, 0);
  for (int k = 0; k < 1000; ++k) p.Step();
  const UgvState s = p.ugv_state(p.ugv(0));
  EXPECT_TRUE(s.blocked);
  EXPECT_EQ(s.v_mps, 0.0);
  // Touching would be at x = 0.4 - 0.035; the last free step ends within one step of it.
  EXPECT_LE(s.pose.x, 0.365 + 1e-9);
  EXPECT_GT(s.pose.x, 0.365 - 0.1 * p.dt_s() - 1e-9);
  // Turning in place stays allowed, backing away too.
  p.SetCommand(p.ugv(0), -0.1, 0);
  p.Step();
  EXPECT_FALSE(p.ugv_state(p.ugv(0)).blocked);
}

}  // namespace
}  // namespace mrsim::sim
