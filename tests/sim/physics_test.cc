#include "sim/physics.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <utility>

#include "planners/rng.h"
#include "sim/error.h"
#include "sim/world_file.h"

namespace mrsim::sim {
namespace {

constexpr const char* kEpuck = MRSIM_SOURCE_DIR "/models/epuck.urdf";

// Conformance suite: every backend must pass these.
class PhysicsConformance : public ::testing::TestWithParam<PhysicsBackend> {};

WorldDef ThreeRobotsAndAWall() {
  WorldDef def;
  def.arena_min_m = Eigen::Vector2d(-2, -2);
  def.arena_max_m = Eigen::Vector2d(2, 2);
  const char* names[3] = {"c", "a", "b"};  // canonical order sorts them
  for (int i = 0; i < 3; ++i) {
    UgvDef u;
    u.name = names[i];
    u.urdf_path = kEpuck;
    u.pose.xyz_m = Eigen::Vector3d(-0.3, -0.3 + 0.3 * i, 0);
    u.pose.rpy_rad.z() = 0.3 * i;
    def.ugvs.push_back(u);
  }
  ObstacleDef wall;
  wall.name = "wall";
  wall.box_size_m = Eigen::Vector3d(0.1, 3, 0.2);
  wall.X_WS.translation() = Eigen::Vector3d(0.5, 0, 0.1);
  def.obstacles.push_back(wall);
  return def;
}

// Random commands from a seeded stream, changed every 200 steps.
std::uint64_t RunSeeded(PhysicsBackend b, const WorldDef& def, std::uint64_t seed, int steps) {
  auto p = MakePhysics(b, def);
  planners::Rng rng = planners::Rng::Derive(seed, {7});
  for (int k = 0; k < steps; ++k) {
    if (k % 200 == 0)
      for (int i = 0; i < p->ugv_count(); ++i) p->SetCommand(p->ugv(i), rng.Uniform(-0.13, 0.13), rng.Uniform(-2, 2));
    p->Step();
  }
  return p->state_hash();
}

TEST_P(PhysicsConformance, ReplaysBitForBitInFreshWorlds) {
  const WorldDef def = ThreeRobotsAndAWall();
  const std::uint64_t a = RunSeeded(GetParam(), def, 42, 10000);
  const std::uint64_t b = RunSeeded(GetParam(), def, 42, 10000);
  EXPECT_EQ(a, b);
  // The hash sees the state: another seed's commands give another state.
  EXPECT_NE(a, RunSeeded(GetParam(), def, 43, 10000));
}

TEST_P(PhysicsConformance, OrdersRobotsByName) {
  auto p = MakePhysics(GetParam(), ThreeRobotsAndAWall());
  ASSERT_EQ(p->ugv_count(), 3);
  EXPECT_EQ(p->ugv_name(p->ugv(0)), "a");
  EXPECT_EQ(p->ugv_name(p->ugv(1)), "b");
  EXPECT_EQ(p->ugv_name(p->ugv(2)), "c");
  EXPECT_NEAR(p->ugv_state(p->ugv(1)).pose.y, 0.3, 1e-9);  // "b" was defined third
}

TEST_P(PhysicsConformance, DrivesStraightAtTheCommandedSpeed) {
  WorldDef def;
  UgvDef u;
  u.name = "u";
  u.urdf_path = kEpuck;
  u.pose.rpy_rad.z() = 1.0;
  def.ugvs.push_back(u);
  auto p = MakePhysics(GetParam(), def);
  p->SetCommand(p->ugv(0), 0.1, 0);
  const int n = static_cast<int>(std::lround(5.0 / p->dt_s()));
  for (int k = 0; k < n; ++k) p->Step();
  const UgvState s = p->ugv_state(p->ugv(0));
  // 0.5 m along heading 1 rad, minus at most the Bullet start-up (< 1 cm).
  const double along = s.pose.x * std::cos(1.0) + s.pose.y * std::sin(1.0);
  EXPECT_NEAR(along, 0.5, 0.01);
  EXPECT_NEAR(-s.pose.x * std::sin(1.0) + s.pose.y * std::cos(1.0), 0.0, 0.003);
  EXPECT_NEAR(p->time_s(), 5.0, 1e-9);
}

// The wheel joint positions follow the wheels' travel: models/epuck.urdf's
// wheels (radius 20.5 mm, 53 mm apart, axes +y) turn v t / r driving
// straight and -+ (w L / 2) t / r turning in place. Summed from the wrapped
// angles step by step (each step turns them far less than half a turn).
TEST_P(PhysicsConformance, WheelAnglesFollowTheWheelTravel) {
  WorldDef def;
  UgvDef u;
  u.name = "u";
  u.urdf_path = kEpuck;
  def.ugvs.push_back(u);
  constexpr double kR = 0.0205, kL = 0.053;
  for (const auto& [v, w] : {std::pair{0.1, 0.0}, std::pair{0.0, 1.0}}) {
    auto p = MakePhysics(GetParam(), def);
    p->SetCommand(p->ugv(0), v, w);
    std::array<double, 2> last = p->ugv_state(p->ugv(0)).wheel_angles_rad, total{0, 0};
    EXPECT_EQ(last[0], 0.0);
    EXPECT_EQ(last[1], 0.0);
    const int n = static_cast<int>(std::lround(2.0 / p->dt_s()));
    for (int k = 0; k < n; ++k) {
      p->Step();
      const std::array<double, 2> now = p->ugv_state(p->ugv(0)).wheel_angles_rad;
      for (int i = 0; i < 2; ++i) {
        EXPECT_LE(std::abs(now[i]), M_PI + 1e-12);
        total[i] += std::remainder(now[i] - last[i], 2 * M_PI);
      }
      last = now;
    }
    const double left = (v - w * kL / 2) / kR * 2.0, right = (v + w * kL / 2) / kR * 2.0;
    // Bullet: the start-up lag and slip, a few per cent.
    const double tol = GetParam() == PhysicsBackend::kBullet ? 0.06 : 1e-6;
    EXPECT_NEAR(total[0], left, tol * std::max(std::abs(left), 1.0)) << "v " << v << " w " << w;
    EXPECT_NEAR(total[1], right, tol * std::max(std::abs(right), 1.0)) << "v " << v << " w " << w;
  }
}

TEST_P(PhysicsConformance, WallStopsTheRobot) {
  WorldDef def = ThreeRobotsAndAWall();
  def.ugvs.resize(1);
  def.ugvs[0].pose = PoseDef{};
  auto p = MakePhysics(GetParam(), def);
  p->SetCommand(p->ugv(0), 0.13, 0);
  for (int k = 0; k < static_cast<int>(8.0 / p->dt_s()); ++k) p->Step();
  // Wall face at x = 0.45, robot radius 0.035.
  EXPECT_NEAR(p->ugv_state(p->ugv(0)).pose.x, 0.45 - 0.035, 0.004);
}

TEST_P(PhysicsConformance, RobotsDoNotPassThroughEachOther) {
  WorldDef def;
  for (int i = 0; i < 2; ++i) {
    UgvDef u;
    u.name = i ? "b" : "a";
    u.urdf_path = kEpuck;
    u.pose.xyz_m.x() = i ? 0.3 : 0.0;
    u.pose.rpy_rad.z() = i ? M_PI : 0.0;
    def.ugvs.push_back(u);
  }
  auto p = MakePhysics(GetParam(), def);
  p->SetCommand(p->ugv(0), 0.1, 0);
  p->SetCommand(p->ugv(1), 0.1, 0);
  for (int k = 0; k < static_cast<int>(4.0 / p->dt_s()); ++k) p->Step();
  const double gap = p->ugv_state(p->ugv(1)).pose.x - p->ugv_state(p->ugv(0)).pose.x;
  EXPECT_GT(gap, 2 * 0.035 - 0.004);
}

TEST_P(PhysicsConformance, RejectsIdsOfAnotherWorld) {
  auto p = MakePhysics(GetParam(), ThreeRobotsAndAWall());
  auto q = MakePhysics(GetParam(), ThreeRobotsAndAWall());
  EXPECT_THROW(p->ugv_state(q->ugv(0)), SimError);
  EXPECT_THROW(p->ugv(3), SimError);
  EXPECT_THROW(p->SetCommand(p->ugv(0), NAN, 0), SimError);
}

TEST_P(PhysicsConformance, LoadsTheUrban13World) {
  const WorldDef def = LoadWorldFile(MRSIM_SOURCE_DIR "/worlds/urban13.world");
  auto p = MakePhysics(GetParam(), def);
  ASSERT_EQ(p->ugv_count(), 1);
  EXPECT_NEAR(p->ugv_state(p->ugv(0)).pose.x, -0.8, 1e-6);
  EXPECT_DOUBLE_EQ(p->dt_s(), 0.005);
}

INSTANTIATE_TEST_SUITE_P(Backends, PhysicsConformance,
                         ::testing::Values(PhysicsBackend::kBullet, PhysicsBackend::kKinematic),
                         [](const auto& info) { return std::string(PhysicsBackendName(info.param)); });

TEST(Physics, ParsesBackendNames) {
  EXPECT_EQ(ParsePhysicsBackend("bullet"), PhysicsBackend::kBullet);
  EXPECT_EQ(ParsePhysicsBackend("kinematic"), PhysicsBackend::kKinematic);
  EXPECT_THROW(ParsePhysicsBackend("ode"), SimError);
}

}  // namespace
}  // namespace mrsim::sim
