// Each of the five behaviours of thesis Sect. 5.1 (a fixed option for the
// whole episode) on a small world in Bullet: one type-3 e-puck, one threat,
// one box, and a UAV whose camera covers the arena so that the C2 knows the
// threat after its first pass (docs/engagement.md).
#include <gtest/gtest.h>

#include <cmath>

#include "experiments/engagement_mission.h"
#include "sim/episode.h"
#include "sim/model.h"

namespace mrsim::experiments {
namespace {

using planners::team::Option;

const std::string kModels = std::string(MRSIM_SOURCE_DIR) + "/models";

struct SmallWorld {
  Eigen::Vector2d robot{-0.7, -0.7};
  double heading = 0.0;
  int threat_type = 1;
  Eigen::Vector2d threat{0.5, 0.5};
  Eigen::Vector2d goal{0.7, -0.7};
  double duration = 20.0;
  bool box = false;  // a 0.2 m box at (-0.2, 0), 0.3 m tall
};

sim::WorldDef MakeWorld(const SmallWorld& w) {
  sim::WorldDef def;
  def.name = "small_engagement";
  def.arena_min_m = {-1, -1};
  def.arena_max_m = {1, 1};
  sim::UgvDef u;
  u.name = "ugv1";
  u.type = 3;
  u.urdf_path = kModels + "/epuck.urdf";
  u.pose.xyz_m = Eigen::Vector3d(w.robot.x(), w.robot.y(), 0);
  u.pose.rpy_rad.z() = w.heading;
  def.ugvs.push_back(u);
  sim::UavDef a;
  a.name = "uav1";
  a.urdf_path = kModels + "/quadrotor.urdf";
  a.altitude_m = 2.0;  // a 2 m-wide footprint over the centre
  a.speed_mps = 0.1;
  a.waypoints_m = {{0.1, 0}, {0, 0.1}, {-0.1, 0}, {0, -0.1}};
  a.pose.xyz_m = Eigen::Vector3d(0.1, 0, 2.0);
  a.pose.rpy_rad.z() = std::numbers::pi / 2;
  a.camera.fov_x_rad = 1.2;
  a.camera.range_m = 4.0;
  def.uavs.push_back(a);
  sim::ThreatDef t;
  t.name = "threat1";
  t.type = w.threat_type;
  t.position_m = Eigen::Vector3d(w.threat.x(), w.threat.y(), 0.05);
  def.threats.push_back(t);
  if (w.box) {
    sim::ObstacleDef b;
    b.name = "box";
    b.box_size_m = Eigen::Vector3d(0.2, 0.2, 0.3);
    b.X_WS.translation() = Eigen::Vector3d(-0.2, 0, 0.15);
    def.obstacles.push_back(b);
  }
  def.mission.goal_m = w.goal;
  def.mission.duration_s = w.duration;
  def.mission.engagement = sim::EngagementWorldOptions::DefaultEngagement();
  return def;
}

// Speed, position and attacks of the one robot every control period.
struct Watch final : public sim::EpisodeObserver {
  explicit Watch(const EngagementEpisode& e) : ep(e) {}
  void Observe(const sim::World& world, const sim::EpisodeFrame& f) override {
    const sim::UgvState s = world.state(world.ugv(0));
    const Eigen::Vector2d p(s.pose.x, s.pose.y);
    if (f.t_s > 0) {
      const double v = (p - last).norm() / 0.05;  // measured over the period
      if (ep.team().option(0) == Option::kEngagement) max_engaged_speed = std::max(max_engaged_speed, v);
      max_speed = std::max(max_speed, v);
    }
    last = p;
    if (f.t_s == 0) start = p;
    if (f.t_s >= 2.0 && !at2) at2 = p;
  }
  const EngagementEpisode& ep;
  Eigen::Vector2d last = Eigen::Vector2d::Zero(), start = Eigen::Vector2d::Zero();
  std::optional<Eigen::Vector2d> at2;
  double max_speed = 0, max_engaged_speed = 0;
};

struct Outcome {
  EngagementResult r;
  Eigen::Vector2d end;
  std::optional<Eigen::Vector2d> aim;
  double max_speed, max_engaged_speed;
  Eigen::Vector2d start, at2;
  std::shared_ptr<const sim::Model> model;
};

Outcome RunBehaviour(const SmallWorld& w, const char* policy) {
  Outcome o;
  o.model = sim::Model::Compile(MakeWorld(w));
  EngagementSettings s;
  s.physics = sim::PhysicsBackend::kBullet;
  s.policy = policy;
  s.seed = 5;
  // M = ones: every robot type bids on every threat type (the default M*
  // gives a type-3 robot nothing for a type-1 threat).
  s.scoring = Eigen::Matrix3d::Ones();
  EngagementEpisode ep(o.model, s);
  Watch watch(ep);
  sim::EpisodeObserver* obs[] = {&watch};
  o.r = ep.Run(obs);
  const sim::UgvState st = ep.world().state(ep.world().ugv(0));
  o.end = Eigen::Vector2d(st.pose.x, st.pose.y);
  o.aim = ep.team().aim(0);
  o.max_speed = watch.max_speed;
  o.max_engaged_speed = watch.max_engaged_speed;
  o.start = watch.start;
  o.at2 = watch.at2.value_or(watch.start);
  return o;
}

int RobotAttacks(const EngagementResult& r) {
  int n = 0;
  for (const auto& e : r.events) n += e.attacker_side == sim::Side::kRobot;
  return n;
}

TEST(EngagementBehaviours, EngagementCreepsAtATenthOfVmaxAndFiresAtItsTask) {
  SmallWorld w;
  w.robot = {0.05, 0.05};  // 0.64 m from the threat: inside the type-3 range of 0.8 m
  w.heading = std::numbers::pi / 4;
  w.duration = 15;
  const Outcome o = RunBehaviour(w, "fixed:1");
  const double v_max = 0.13;
  EXPECT_GT(o.max_engaged_speed, 0.5 * v_max / 10) << "it does move towards its stand-off point";
  EXPECT_LE(o.max_engaged_speed, 1.1 * v_max / 10);
  EXPECT_GE(RobotAttacks(o.r), 1);
  for (const auto& e : o.r.events) {
    if (e.attacker_side == sim::Side::kRobot) {
      EXPECT_EQ(e.target, 0);
    }
  }
}

TEST(EngagementBehaviours, ConcealmentEndsOutOfSightOfEveryLiveKnownThreat) {
  SmallWorld w;
  w.robot = {-0.9, -0.3};
  w.threat_type = 3;
  w.threat = {0.5, 0.0};
  w.box = true;
  w.duration = 20;
  const Outcome o = RunBehaviour(w, "fixed:2");
  ASSERT_TRUE(o.aim) << "a hiding place behind the box exists";
  const sim::Geometry geometry(*o.model);
  const Eigen::Vector3d threat(0.5, 0.0, 0.05);
  EXPECT_TRUE(geometry.LineOfSight(Eigen::Vector3d(w.robot.x(), w.robot.y(), 0.05), threat)) << "it starts in sight";
  // Exact check: the segment to the threat crosses the box (slab test).
  const Eigen::Vector3d a(o.end.x(), o.end.y(), 0.05);
  const Eigen::Vector3d d = threat - a;
  double t0 = 0, t1 = 1;
  const Eigen::Vector3d lo(-0.3, -0.1, 0), hi(-0.1, 0.1, 0.3);
  for (int k = 0; k < 2; ++k) {
    double u = (lo[k] - a[k]) / d[k], v = (hi[k] - a[k]) / d[k];
    if (u > v) std::swap(u, v);
    t0 = std::max(t0, u);
    t1 = std::min(t1, v);
  }
  EXPECT_LE(t0, t1) << "end (" << o.end.transpose() << ") is in sight of the threat";
  EXPECT_EQ(RobotAttacks(o.r), 0);
}

TEST(EngagementBehaviours, MoveToTargetReachesTheFirstTaskAtFullSpeedWithoutFiring) {
  SmallWorld w;  // type-1 threat: it cannot hurt the type-3 robot
  w.duration = 18;
  const Outcome o = RunBehaviour(w, "fixed:3");
  ASSERT_TRUE(o.aim);
  EXPECT_NEAR((*o.aim - w.threat).norm(), 0.5 * 0.8, 1e-6) << "the stand-off point: half the type-3 range";
  EXPECT_LT((o.end - *o.aim).norm(), 0.04);
  EXPECT_GT(o.max_speed, 0.9 * 0.13);
  EXPECT_EQ(RobotAttacks(o.r), 0);
}

TEST(EngagementBehaviours, MoveToGoalReachesTheGoal) {
  SmallWorld w;
  w.duration = 18;
  const Outcome o = RunBehaviour(w, "fixed:4");
  EXPECT_LT((o.end - w.goal).norm(), 0.04);
  EXPECT_EQ(RobotAttacks(o.r), 0);
  EXPECT_NEAR(o.r.end_time_s, w.duration, 1e-6) << "nothing ends this episode early";
}

TEST(EngagementBehaviours, StandbyDriftsLessThanAMillimetre) {
  SmallWorld w;
  w.duration = 10;
  const Outcome o = RunBehaviour(w, "fixed:5");
  // From t = 2 s: the e-puck settles on its wheels after the drop at t = 0.
  EXPECT_LT((o.end - o.at2).norm(), 1e-3);
  EXPECT_LT((o.end - o.start).norm(), 1e-3) << "nor does the settling move it";
  EXPECT_EQ(RobotAttacks(o.r), 0);
  EXPECT_NEAR(o.r.end_time_s, w.duration, 1e-6);
}

}  // namespace
}  // namespace mrsim::experiments
