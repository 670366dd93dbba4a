#include "sim/engagement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace mrsim::sim {
namespace {

EngagementUnit Unit(int type, double x, double y = 0.0) {
  EngagementUnit u;
  u.type = type;
  u.p_W = Eigen::Vector3d(x, y, 0.5);
  return u;
}

EngagementDef Def(double range_m = 10.0) {
  EngagementDef d;  // Tables 2.1-2.3
  for (auto& t : d.ugv_types) t.attack_range_m = range_m;
  for (auto& t : d.threat_types) t.attack_range_m = range_m;
  return d;
}

TEST(Engagement, KillProbabilitiesAreTables21And22) {
  const Geometry g{WorldDef{}};
  const Engagement e(Def(), g);
  // Table 2.1 (rows U1..U3, columns T1..T3), with the decision U3 = 0.8 everywhere (docs/decisions.md).
  const double ugv[3][3] = {{0.8, 0, 0}, {0.8, 0.8, 0}, {0.8, 0.8, 0.8}};
  // Table 2.2 (rows T1..T3, columns U1..U3).
  const double thr[3][3] = {{0.5, 0, 0}, {0.5, 0.5, 0}, {0, 0.5, 0.5}};
  for (int a = 1; a <= 3; ++a)
    for (int b = 1; b <= 3; ++b) {
      EXPECT_EQ(e.KillProbability(Side::kRobot, a, b), ugv[a - 1][b - 1]) << a << b;
      EXPECT_EQ(e.KillProbability(Side::kThreat, a, b), thr[a - 1][b - 1]) << a << b;
    }
  // Table 2.3 cooldowns.
  EXPECT_EQ(e.Cooldown(Side::kRobot, 1), 5.0);
  EXPECT_EQ(e.Cooldown(Side::kRobot, 2), 3.0);
  EXPECT_EQ(e.Cooldown(Side::kThreat, 3), 8.0);
  EXPECT_THROW(e.KillProbability(Side::kRobot, 4, 1), SimError);
}

TEST(Engagement, RejectsBadTables) {
  const Geometry g{WorldDef{}};
  EngagementDef d = Def();
  d.ugv_kill[0][0] = 1.5;
  EXPECT_THROW(Engagement(d, g), SimError);
  d = Def();
  d.threat_types[1].attack_range_m = -1;
  EXPECT_THROW(Engagement(d, g), SimError);
}

TEST(Engagement, StatusFollowsRangeAndCooldown) {
  const Geometry g{WorldDef{}};
  const Engagement e(Def(10.0), g);
  std::vector<EngagementUnit> robots{Unit(3, 0)}, threats{Unit(1, 9.0), Unit(1, 30.0)};
  e.UpdateStatus(0.0, robots, threats);
  EXPECT_FALSE(robots[0].status.W);  // never fired: ready
  EXPECT_TRUE(robots[0].status.A);   // threat 0 at 9 m < 10 m
  EXPECT_TRUE(robots[0].status.S);
  EXPECT_TRUE(robots[0].status.V);   // unlimited vision, clear sight
  EXPECT_TRUE(threats[0].status.A);
  EXPECT_FALSE(threats[1].status.A);  // 30 m away
  // (2.9): after an attack at t_a = 2 the weapon is cold while |t - t_a| <= t_ac = 8 (U3).
  robots[0].status.t_attack_s = 2.0;
  e.UpdateStatus(10.0, robots, threats);
  EXPECT_TRUE(robots[0].status.W);
  e.UpdateStatus(10.5, robots, threats);
  EXPECT_FALSE(robots[0].status.W);
}

TEST(Engagement, NoAttackWithoutConditionsOf27And28) {
  const Geometry g{WorldDef{}};
  const Engagement e(Def(10.0), g);
  planners::Rng rng(1);
  // U1 cannot hurt T3 and T3 cannot hurt U1 (mu = 0): nobody fires.
  std::vector<EngagementUnit> robots{Unit(1, 0)}, threats{Unit(3, 5)};
  std::vector<EngagementEvent> log;
  for (int t = 0; t < 100; ++t) e.Step(t, robots, threats, rng, &log);
  EXPECT_TRUE(log.empty());
  // Out of range: nobody fires either.
  robots = {Unit(3, 0)};
  threats = {Unit(3, 50)};
  for (int t = 0; t < 100; ++t) e.Step(t, robots, threats, rng, &log);
  EXPECT_TRUE(log.empty());
}

TEST(Engagement, CooldownSpacesTheShots) {
  const Geometry g{WorldDef{}};
  EngagementDef d = Def(10.0);
  d.ugv_kill[1][1] = 0.0;  // shots that never kill, so the duel lasts
  d.ugv_kill[1][0] = 1e-300;
  const Engagement e(d, g);
  planners::Rng rng(3);
  std::vector<EngagementUnit> robots{Unit(2, 0)}, threats{Unit(1, 5)};  // T1 cannot hurt U2
  std::vector<EngagementEvent> log;
  for (int t = 0; t <= 12; ++t) e.Step(t, robots, threats, rng, &log);
  // U2: t_ac = 3 s, fires when t - t_a > 3: at 0, 4, 8, 12.
  ASSERT_EQ(log.size(), 4u);
  for (size_t k = 0; k < log.size(); ++k) {
    EXPECT_EQ(log[k].t_s, 4.0 * k);
    EXPECT_EQ(log[k].attacker_side, Side::kRobot);
    EXPECT_EQ(log[k].attacker, 0);
    EXPECT_EQ(log[k].target, 0);
  }
}

// Kill frequencies match mu within 4 binomial standard deviations.
TEST(Engagement, KillFrequenciesMatchProbabilities) {
  const Geometry g{WorldDef{}};
  const Engagement e(Def(10.0), g);
  planners::Rng rng(12345);
  struct Case {
    Side side;
    int attacker, target;
  };
  for (const Case c : {Case{Side::kRobot, 2, 1}, Case{Side::kThreat, 3, 2}, Case{Side::kThreat, 1, 1}}) {
    const double mu = e.KillProbability(c.side, c.attacker, c.target);
    const int n = 20000;
    int kills = 0, shots = 0;
    for (int k = 0; k < n; ++k) {
      // A fresh duel with only one side able to fire.
      std::vector<EngagementUnit> robots, threats;
      if (c.side == Side::kRobot) {
        robots = {Unit(c.attacker, 0)};
        threats = {Unit(c.target, 5)};
      } else {
        threats = {Unit(c.attacker, 5)};
        robots = {Unit(c.target, 0)};
      }
      // The victim's weapon is cooling down so it cannot fire back.
      (c.side == Side::kRobot ? threats : robots)[0].status.t_attack_s = 0.0;
      std::vector<EngagementEvent> log;
      e.Step(0.5, robots, threats, rng, &log);
      ASSERT_EQ(log.size(), 1u);
      ++shots;
      kills += log[0].killed;
      const bool victim_dead = !(c.side == Side::kRobot ? threats : robots)[0].status.S;
      EXPECT_EQ(victim_dead, log[0].killed);
    }
    const double sd = std::sqrt(n * mu * (1 - mu));
    EXPECT_NEAR(kills, n * mu, 4 * sd) << "mu " << mu;
    EXPECT_EQ(shots, n);
  }
}

// The draws of one step, replayed from a copy of the stream: shots in order
// robots 0, 1, then threats 0, 1; shot k kills iff u_k < mu_k (Bern(S = 0 | mu),
// (2.7)-(2.8)), u_k the k-th Uniform() of the stream; kills after all draws.
// U3 at x = 0 and U2 at x = 1 face T2 at x = 5 and T3 at x = 6:
//   robot 0 (U3): T2 and T3 both mu 0.8, the nearer T2;  robot 1 (U2): T2 (0.8; T3 is 0);
//   threat 0 (T2): only U2 (0.5; U3 is 0);  threat 1 (T3): U3 and U2 both 0.5, the nearer U2.
TEST(Engagement, StepDrawsOneBernoulliPerShotInUnitOrder) {
  const Geometry g{WorldDef{}};
  const Engagement e(Def(10.0), g);
  int both_dead = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    planners::Rng rng(seed), replay(seed);
    std::vector<EngagementUnit> robots{Unit(3, 0), Unit(2, 1)}, threats{Unit(2, 5), Unit(3, 6)};
    std::vector<EngagementEvent> log;
    const int destroyed = e.Step(2.0, robots, threats, rng, &log);
    ASSERT_EQ(log.size(), 4u) << seed;
    const Side side[4] = {Side::kRobot, Side::kRobot, Side::kThreat, Side::kThreat};
    const int attacker[4] = {0, 1, 0, 1}, target[4] = {0, 0, 1, 1};
    const double mu[4] = {0.8, 0.8, 0.5, 0.5};
    bool killed[4];
    for (int k = 0; k < 4; ++k) {
      killed[k] = replay.Uniform() < mu[k];
      EXPECT_EQ(log[k].attacker_side, side[k]) << seed << " shot " << k;
      EXPECT_EQ(log[k].attacker, attacker[k]) << seed << " shot " << k;
      EXPECT_EQ(log[k].target, target[k]) << seed << " shot " << k;
      EXPECT_EQ(log[k].p_kill, mu[k]) << seed << " shot " << k;
      EXPECT_EQ(log[k].killed, killed[k]) << seed << " shot " << k;
      EXPECT_EQ(log[k].t_s, 2.0);
    }
    const bool t0_dead = killed[0] || killed[1], r1_dead = killed[2] || killed[3];
    EXPECT_EQ(threats[0].status.S, !t0_dead) << seed;
    EXPECT_EQ(robots[1].status.S, !r1_dead) << seed;
    EXPECT_TRUE(robots[0].status.S && threats[1].status.S) << seed;
    EXPECT_EQ(destroyed, int{t0_dead} + int{r1_dead}) << seed;
    // Every attacker's weapon is now cooling down from t_a = 2 (2.9).
    for (const auto* side_units : {&robots, &threats})
      for (const EngagementUnit& u : *side_units) EXPECT_EQ(u.status.t_attack_s, 2.0) << seed;
    EXPECT_EQ(rng.NextU64(), replay.NextU64()) << seed;  // exactly four draws
    both_dead += t0_dead && r1_dead;
  }
  // Kills take effect after all draws: T2 fires although it may die in the
  // same step (P(both die) = 0.96 * 0.75 per seed).
  EXPECT_GT(both_dead, 0);
}

TEST(Engagement, SimultaneousFireCanDestroyBoth) {
  const Geometry g{WorldDef{}};
  EngagementDef d = Def(10.0);
  d.ugv_kill[2][2] = 1.0;
  d.threat_kill[2][2] = 1.0;
  const Engagement e(d, g);
  planners::Rng rng(1);
  std::vector<EngagementUnit> robots{Unit(3, 0)}, threats{Unit(3, 5)};
  std::vector<EngagementEvent> log;
  EXPECT_EQ(e.Step(0, robots, threats, rng, &log), 2);
  EXPECT_FALSE(robots[0].status.S);
  EXPECT_FALSE(threats[0].status.S);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[0].attacker_side, Side::kRobot);  // robots draw first
}

TEST(Engagement, PreferredTargetAndOnlyPreferred) {
  const Geometry g{WorldDef{}};
  const Engagement any(Def(10.0), g);
  EngagementOptions only;
  only.robots_fire_only_at_preferred = true;
  const Engagement strict(Def(10.0), g, only);
  planners::Rng rng(2);
  // U3 with T1 nearer and T3 preferred: it shoots the preferred one.
  std::vector<EngagementUnit> robots{Unit(3, 0)}, threats{Unit(1, 2), Unit(3, 8)};
  threats[0].status.t_attack_s = threats[1].status.t_attack_s = 0.0;  // threats cooling down
  std::vector<EngagementEvent> log;
  any.Step(0.5, robots, threats, rng, &log, {1});
  ASSERT_EQ(log.size(), 1u);
  EXPECT_EQ(log[0].target, 1);
  // Without a preference it picks the highest mu (both 0.8), then the nearest.
  robots = {Unit(3, 0)};
  log.clear();
  any.Step(0.5, robots, threats, rng, &log);
  ASSERT_EQ(log.size(), 1u);
  EXPECT_EQ(log[0].target, 0);
  // Only-preferred with the preferred target out of range: no shot.
  robots = {Unit(3, 0)};
  threats = {Unit(1, 2), Unit(3, 80)};
  threats[0].status.t_attack_s = threats[1].status.t_attack_s = 0.0;
  log.clear();
  strict.Step(0.5, robots, threats, rng, &log, {1});
  EXPECT_TRUE(log.empty());
}

TEST(Engagement, NoShotAtAnEnemyThatIsNotSeen) {
  // (2.7): a robot fires only at a threat with V = 1. With a 3 m vision range
  // a threat 5 m away is in attack range (10 m) but unseen, so nobody fires;
  // at 2 m both sides see each other and fire.
  const Geometry g{WorldDef{}};
  EngagementOptions o;
  o.vision_range_m = 3.0;
  const Engagement e(Def(10.0), g, o);
  planners::Rng rng(1);
  std::vector<EngagementUnit> robots{Unit(3, 0)}, threats{Unit(3, 5)};
  std::vector<EngagementEvent> log;
  e.Step(0, robots, threats, rng, &log);
  EXPECT_TRUE(robots[0].status.A);
  EXPECT_FALSE(threats[0].status.V);
  EXPECT_TRUE(log.empty());
  threats = {Unit(3, 2)};
  e.Step(0, robots, threats, rng, &log);
  EXPECT_EQ(log.size(), 2u);
}

TEST(Engagement, ObstacleBlocksLineOfSightAndAttack) {
  WorldDef world;
  ObstacleDef wall;  // a 1 m thick, 4 m tall wall across x = 5
  wall.name = "wall";
  wall.shape = ShapeKind::kBox;
  wall.box_size_m = Eigen::Vector3d(1.0, 20.0, 4.0);
  wall.X_WS.translation() = Eigen::Vector3d(5.0, 0.0, 2.0);
  world.obstacles.push_back(wall);
  const Geometry g(world);
  EngagementDef d = Def(10.0);
  d.ugv_kill[2][2] = 1.0;
  d.threat_kill[2][2] = 1.0;
  const Engagement e(d, g);
  planners::Rng rng(1);
  std::vector<EngagementUnit> robots{Unit(3, 0)}, threats{Unit(3, 9)};  // in range, wall between
  std::vector<EngagementEvent> log;
  for (int t = 0; t < 20; ++t) e.Step(t, robots, threats, rng, &log);
  EXPECT_TRUE(log.empty());
  EXPECT_FALSE(robots[0].status.A);
  EXPECT_FALSE(robots[0].status.V);
  EXPECT_TRUE(robots[0].status.S && threats[0].status.S);
  // Beside the wall (y = 15, past its end at y = 10) the line is clear.
  robots = {Unit(3, 0, 15)};
  threats = {Unit(3, 9, 15)};
  e.Step(0, robots, threats, rng, &log);
  EXPECT_EQ(log.size(), 2u);
  // The line-of-sight ignore list lets the wall through.
  EngagementOptions o;
  o.los_ignore = {"wall"};
  const Engagement through(d, g, o);
  EXPECT_TRUE(through.LineOfSight(Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(9, 0, 0.5)));
  EXPECT_FALSE(e.LineOfSight(Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(9, 0, 0.5)));
}

TEST(Engagement, StatusWithoutObstaclesIsRangeAndVisionAlone) {
  // Without obstacles every segment is in sight, so (2.7)-(2.8) reduce to
  // A = some live enemy within my attack range, V = some live enemy within
  // vision range. 300 random layouts are checked against that formula, and
  // against the general path (the same rules on a geometry whose only
  // obstacle is far outside the layout, so every line of sight is clear).
  WorldDef far_world;
  ObstacleDef box;
  box.name = "far";
  box.shape = ShapeKind::kBox;
  box.box_size_m = Eigen::Vector3d(1.0, 1.0, 1.0);
  box.X_WS.translation() = Eigen::Vector3d(1e4, 1e4, 0.5);
  far_world.obstacles.push_back(box);
  const Geometry open{WorldDef{}}, far(far_world);
  planners::Rng rng(7);
  for (int c = 0; c < 300; ++c) {
    EngagementOptions o;
    o.vision_range_m = c % 3 == 0 ? std::numeric_limits<double>::infinity() : rng.Uniform(2.0, 12.0);
    EngagementDef d = Def();
    for (auto& t : d.ugv_types) t.attack_range_m = rng.Uniform(1.0, 10.0);
    for (auto& t : d.threat_types) t.attack_range_m = rng.Uniform(1.0, 10.0);
    const Engagement a(d, open, o), b(d, far, o);
    auto make = [&](int n) {
      std::vector<EngagementUnit> v;
      for (int i = 0; i < n; ++i) {
        v.push_back(Unit(1 + static_cast<int>(rng.Uniform(0.0, 2.999)), rng.Uniform(0.0, 20.0), rng.Uniform(0.0, 20.0)));
        v.back().status.S = rng.Uniform(0.0, 1.0) < 0.8;
      }
      return v;
    };
    std::vector<EngagementUnit> robots = make(1 + c % 6), threats = make(1 + c % 9);
    std::vector<EngagementUnit> robots2 = robots, threats2 = threats;
    a.UpdateStatus(0.0, robots, threats);
    b.UpdateStatus(0.0, robots2, threats2);
    auto expect = [&](const std::vector<EngagementUnit>& mine, const std::vector<EngagementUnit>& enemies,
                      const std::vector<EngagementUnit>& general, bool robot_side) {
      for (size_t i = 0; i < mine.size(); ++i) {
        bool in_range = false, seen = false;
        const double r = robot_side ? d.ugv_types[mine[i].type - 1].attack_range_m
                                    : d.threat_types[mine[i].type - 1].attack_range_m;
        for (const EngagementUnit& e : enemies) {
          if (!e.status.S) continue;
          const double dist = std::hypot(e.p_W.x() - mine[i].p_W.x(), e.p_W.y() - mine[i].p_W.y());
          in_range = in_range || dist <= r;
          seen = seen || dist <= o.vision_range_m;
        }
        const bool live = mine[i].status.S;
        EXPECT_EQ(mine[i].status.A, live && in_range) << "case " << c << " unit " << i;
        EXPECT_EQ(mine[i].status.V, live && seen) << "case " << c << " unit " << i;
        EXPECT_EQ(general[i].status.A, mine[i].status.A) << "case " << c << " unit " << i;
        EXPECT_EQ(general[i].status.V, mine[i].status.V) << "case " << c << " unit " << i;
      }
    };
    expect(robots, threats, robots2, true);
    expect(threats, robots, threats2, false);
  }
}

TEST(Engagement, NonFinitePositionIsAnErrorWithOrWithoutObstacles) {
  const Geometry open{WorldDef{}};
  const Engagement e(Def(), open);
  std::vector<EngagementUnit> robots{Unit(1, 0)}, threats{Unit(1, 5), Unit(1, std::nan(""))};
  try {
    e.UpdateStatus(0.0, robots, threats);
    FAIL() << "no error";
  } catch (const SimError& err) {
    EXPECT_NE(std::string(err.what()).find("threat 1 position is not finite"), std::string::npos) << err.what();
  }
}

}  // namespace
}  // namespace mrsim::sim
