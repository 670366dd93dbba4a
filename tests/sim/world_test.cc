#include "sim/world.h"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <thread>

#include "planners/team/policy.h"
#include "render/renderer.h"
#include "sim/episode.h"
#include "sim/model.h"

namespace mrsim::sim {
namespace {

const std::string kSrc = MRSIM_SOURCE_DIR;
// A town with mesh buildings, three e-pucks, two UAVs with cameras and three
// threats: every subsystem of a World has something to do.
const std::string kTown = kSrc + "/worlds/urban_mesh.world";

std::shared_ptr<const Model> Town() {
  static const std::shared_ptr<const Model> m = Model::Load(kTown);
  return m;
}

WorldOptions Everything(PhysicsBackend physics = PhysicsBackend::kBullet) {
  WorldOptions o;
  o.physics = physics;
  o.engagement = true;
  return o;
}

planners::team::UavPatrol Patrol(const World& w) {
  std::vector<planners::team::UavPatrol::Route> routes;
  for (const UavDef& u : w.model().uavs()) routes.push_back({u.waypoints_m, u.loop, InitialReference(u)});
  return planners::team::UavPatrol(routes, w.dt_s());
}

// Steps a World with fixed UGV commands and its UAVs on patrol.
void Drive(World& w, planners::team::UavPatrol& patrol, int steps) {
  for (int k = 0; k < steps; ++k) {
    planners::team::Commands c = patrol.Act(w.Observe());
    c.ugvs.resize(w.ugv_count());
    for (int i = 0; i < w.ugv_count(); ++i) c.ugvs[i] = {0.05 + 0.01 * i, 0.3 - 0.2 * i};
    w.Apply(c);
    w.Step();
  }
}

TEST(Model, ReadsEveryModelFileOnceWhateverConsumesIt) {
  ResetModelFileReads();
  const std::shared_ptr<const Model> model = Model::Load(kTown);
  // Every consumer a command builds: both physics backends, UAVs, cameras,
  // C2, engagement, FCL geometry, the planners' grid, two renderers.
  World bullet(model, Everything(), 1);
  World kinematic(model, Everything(PhysicsBackend::kKinematic), 1);
  const Geometry geometry(*model);
  model->planner_sdf();
  render::Renderer r1(*model), r2(*model);
  const std::map<std::string, int> reads = ModelFileReads();
  EXPECT_EQ(reads.count(kSrc + "/models/epuck.urdf"), 1u);
  EXPECT_EQ(reads.count(kSrc + "/models/quadrotor.urdf"), 1u);
  int meshes = 0;
  for (const auto& [path, n] : reads) {
    EXPECT_EQ(n, 1) << path;
    meshes += path.ends_with(".obj");
  }
  EXPECT_EQ(meshes, 3);  // building_block, building_l, building_tower
}

TEST(World, TwoWorldsFromOneModelAndSeedStayEqualOver10000Steps) {
  World a(Town(), Everything(), 7), b(Town(), Everything(), 7);
  planners::team::UavPatrol pa = Patrol(a), pb = Patrol(b);
  ASSERT_EQ(a.state_hash(), b.state_hash());
  for (int chunk = 0; chunk < 10; ++chunk) {
    Drive(a, pa, 1000);
    Drive(b, pb, 1000);
    ASSERT_EQ(a.state_hash(), b.state_hash()) << "after " << (chunk + 1) * 1000 << " steps";
  }
  EXPECT_EQ(a.step_count(), 10000);
  ASSERT_NE(a.c2(), nullptr);
  EXPECT_GT(a.c2()->threat_map().update_count(), 40);  // the C2 took part: one update per second
}

TEST(World, HashDivergesWhenAnyOneSubsystemIsPerturbed) {
  auto pair_after = [](const WorldOptions& oa, const WorldOptions& ob, auto perturb) {
    World a(Town(), oa, 3), b(Town(), ob, 3);
    planners::team::UavPatrol pa = Patrol(a), pb = Patrol(b);
    Drive(a, pa, 300);
    Drive(b, pb, 300);
    EXPECT_EQ(a.state_hash(), b.state_hash());  // equal until the perturbation
    perturb(b);
    Drive(a, pa, 300);
    Drive(b, pb, 300);
    return std::make_pair(a.state_hash(), b.state_hash());
  };
  const WorldOptions o = Everything();
  {  // UGV physics: one robot's command for one step
    const auto [ha, hb] = pair_after(o, o, [](World& w) {
      w.SetCommand(w.ugv(1), 0.13, 0);
      w.Step();
    });
    EXPECT_NE(ha, hb);
  }
  {  // UAVs: one reference nudged by 1 mm
    const auto [ha, hb] = pair_after(o, o, [](World& w) {
      const UavState s = w.state(w.uav(0));
      planners::UavTrajectoryState r{s.X_WB.translation().x() + 1e-3, s.X_WB.translation().y(), 0, 0.3, 1.5};
      w.SetReference(w.uav(0), r, 0);
      w.Step();
    });
    EXPECT_NE(ha, hb);
  }
  {  // Engagement state: one threat destroyed
    const auto [ha, hb] = pair_after(o, o, [](World& w) { w.Destroy(w.threat(0)); });
    EXPECT_NE(ha, hb);
  }
  {  // Engagement target of one robot
    const auto [ha, hb] = pair_after(o, o, [](World& w) { w.SetEngagementTarget(w.ugv(0), 2); });
    EXPECT_NE(ha, hb);
  }
  {  // C2 map and known threats alone: another map spread (sigma) in one World
    WorldOptions wider = o;
    wider.c2_options.sigma_scale = 0.6;
    World a(Town(), o, 3), b(Town(), wider, 3);
    planners::team::UavPatrol pa = Patrol(a), pb = Patrol(b);
    Drive(a, pa, 600);
    Drive(b, pb, 600);
    ASSERT_EQ(a.physics()->state_hash(), b.physics()->state_hash());  // the bodies agree ...
    EXPECT_NE(a.state_hash(), b.state_hash());                        // ... the C2's map does not
  }
}

TEST(World, TwoWorldsSteppedOnTwoThreadsEqualTheSameSteppedInTurn) {
  // Two different Worlds (Bullet and kinematic physics) from one Model.
  auto run = [](std::uint64_t seed, std::uint64_t* hash) {
    World w(Town(), Everything(seed == 11 ? PhysicsBackend::kBullet : PhysicsBackend::kKinematic), seed);
    planners::team::UavPatrol p = Patrol(w);
    Drive(w, p, 1500);
    *hash = w.state_hash();
  };
  std::uint64_t t1 = 0, t2 = 0, s1 = 0, s2 = 0;
  std::thread a(run, 11, &t1), b(run, 12, &t2);
  a.join();
  b.join();
  run(11, &s1);
  run(12, &s2);
  EXPECT_EQ(t1, s1);
  EXPECT_EQ(t2, s2);
  EXPECT_NE(s1, s2);
}

TEST(World, ResetReplaysAFreshWorldAndInvalidatesOldIds) {
  World a(Town(), Everything(PhysicsBackend::kKinematic), 5);
  planners::team::UavPatrol p1 = Patrol(a);
  Drive(a, p1, 400);
  const RobotId old = a.ugv(0);
  a.Reset(9);
  EXPECT_THROW(a.state(old), SimError);
  World fresh(Town(), Everything(PhysicsBackend::kKinematic), 9);
  planners::team::UavPatrol p2 = Patrol(a), p3 = Patrol(fresh);
  Drive(a, p2, 400);
  Drive(fresh, p3, 400);
  EXPECT_EQ(a.state_hash(), fresh.state_hash());
  World other(Town(), Everything(PhysicsBackend::kKinematic), 9);
  EXPECT_THROW(other.state(a.ugv(0)), SimError);  // an id of another World
}

TEST(World, ObservationCarriesPosesKnownThreatsAndTargets) {
  World w(Town(), Everything(), 1);
  planners::team::UavPatrol p = Patrol(w);
  const planners::team::Observation o0 = w.Observe();
  ASSERT_EQ(o0.ugvs.size(), 3u);
  EXPECT_TRUE(o0.known_threats.empty());  // nothing reported before the first camera pass
  ASSERT_NE(o0.threat_map, nullptr);
  Drive(w, p, 6000);  // 30 s of patrol
  const planners::team::Observation o = w.Observe();
  EXPECT_DOUBLE_EQ(o.t_s, w.time_s());
  EXPECT_EQ(o.uavs.size(), w.model().uavs().size());
  EXPECT_FALSE(o.known_threats.empty());  // 30 s of patrol find threats
  for (const auto& k : o.known_threats) {  // every known threat lies near a true one of its type
    double best = 1e9;
    for (const ThreatDef& t : w.model().def().threats)
      if (t.type == k.type) best = std::min(best, (t.position_m.head<2>() - k.p_m).norm());
    EXPECT_LT(best, 0.15);
  }
  EXPECT_THROW(w.Apply(planners::team::Commands{{{0, 0}}, {}}), SimError);  // one command for three UGVs
}

}  // namespace
}  // namespace mrsim::sim
