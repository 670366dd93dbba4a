// The `point` backend (sim/point_physics.h) and UGVs without a URDF.
#include "sim/point_physics.h"

#include <gtest/gtest.h>

#include "sim/error.h"
#include "sim/model.h"
#include "sim/world.h"

namespace mrsim::sim {
namespace {

WorldDef TwoPointRobots() {
  WorldDef def;
  def.arena_min_m = {0, 0};
  def.arena_max_m = {1000, 1000};
  def.dt_s = 0.7;
  for (const char* name : {"p0", "p1"}) {
    UgvDef u;
    u.name = name;
    u.pose.xyz_m = Eigen::Vector3d(def.ugvs.empty() ? 100.0 : 110.0, 100.0, 0.0);
    u.v_max_mps = 3.0;
    def.ugvs.push_back(u);
  }
  return def;
}

TEST(PointPhysics, DrivesStraightToTheStopDistanceAndHolds) {
  const auto model = Model::Compile(TwoPointRobots());
  EXPECT_EQ(model->ugvs()[0].urdf, nullptr);
  PointPhysics phys(*model, {});
  const RobotId a = phys.ugv(0), b = phys.ugv(1);
  const Eigen::Vector2d goal(400.0, 500.0);
  phys.SetCommand(a, 5.0, 0.0);  // saturated at v_max = 3 m/s
  phys.SetGoal(a, goal, 100.0);
  // b has no goal: it holds whatever its speed.
  phys.SetCommand(b, 3.0, 0.0);
  Eigen::Vector2d p(100.0, 100.0);
  const double dist0 = (goal - p).norm();  // 500 m: 400 m to go at 2.1 m per step
  for (int k = 0; k < 400; ++k) {
    phys.Step();
    // The documented arithmetic, step by step.
    const Eigen::Vector2d d = goal - p;
    const double move = std::min(3.0 * 0.7, d.norm() - 100.0);
    if (move > 1e-9) p += d * (move / d.norm());
    const UgvState s = phys.ugv_state(a);
    ASSERT_EQ(s.pose.x, p.x()) << k;
    ASSERT_EQ(s.pose.y, p.y()) << k;
    EXPECT_EQ(phys.ugv_state(b).pose.x, 110.0);
    EXPECT_EQ(phys.moved_count(), move > 1e-9 ? 1 : 0);
  }
  EXPECT_NEAR((goal - p).norm(), 100.0, 1e-9);
  EXPECT_GT(dist0 - (goal - p).norm(), 399.0);
  EXPECT_EQ(phys.ugv_state(a).v_mps, 0.0);  // arrived: no motion in the last step
  EXPECT_EQ(phys.time_s(), 400 * 0.7);     // step count x dt, no accumulated rounding
  // (0, 0) drops the goal.
  phys.SetGoal(a, Eigen::Vector2d(0, 0), 0);
  phys.SetCommand(a, 0, 0);
  phys.Step();
  EXPECT_EQ(phys.moved_count(), 0);
}

TEST(PointPhysics, OnlyThePointBackendTakesUgvsWithoutUrdf) {
  const auto model = Model::Compile(TwoPointRobots());
  EXPECT_THROW(MakePhysics(PhysicsBackend::kKinematic, *model), SimError);
  EXPECT_THROW(MakePhysics(PhysicsBackend::kBullet, *model), SimError);
  EXPECT_EQ(MakePhysics(PhysicsBackend::kPoint, *model)->backend(), PhysicsBackend::kPoint);
  EXPECT_STREQ(PhysicsBackendName(PhysicsBackend::kPoint), "point");
}

TEST(PointPhysics, WorldAppliesGoToCommandsAndEngagementTargets) {
  WorldDef def = TwoPointRobots();
  def.threats.push_back({"t0", 1, Eigen::Vector3d(900, 900, 0), {}});
  WorldOptions o;
  o.physics = PhysicsBackend::kPoint;
  o.engagement = true;
  o.observe_all_threats = true;
  World w(Model::Compile(def), o, 3);
  const planners::team::Observation obs = w.Observe();
  ASSERT_EQ(obs.known_threats.size(), 1u);
  EXPECT_EQ(obs.known_threats[0].p_m, Eigen::Vector2d(900, 900));
  planners::team::Commands c;
  c.ugvs.resize(2);
  c.ugvs[0].v_mps = 1.0;
  c.ugvs[0].goal_m = Eigen::Vector2d(100, 200);
  c.ugvs[0].fire_at = 0;
  const std::uint64_t before = w.state_hash();
  w.Apply(c);
  EXPECT_NE(w.state_hash(), before);  // the target and the goal are state
  w.Step();
  const double y = w.state(w.ugv(0)).pose.y;
  EXPECT_DOUBLE_EQ(y, 100.0 + 0.7);  // 1 m/s for 0.7 s
  EXPECT_EQ(w.state(w.ugv(1)).pose.y, 100.0);  // default command: hold
  // A destroyed robot ignores its go-to command.
  w.Destroy(w.ugv(0));
  w.Apply(c);
  w.Step();
  EXPECT_EQ(w.state(w.ugv(0)).pose.y, y);
}

}  // namespace
}  // namespace mrsim::sim
