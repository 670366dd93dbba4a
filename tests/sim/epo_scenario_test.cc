#include "sim/epo_scenario.h"

#include "sim/model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mrsim::sim {
namespace {

TEST(EpoScenario, InitialConditionsAreUniformAndClearOfTheStarts) {
  const EpoScenarioParams p;
  const EpoEpisodeRunner run(p, 3);
  int types[3] = {0, 0, 0};
  for (int n = 0; n < 300; ++n) {
    const EpoInitialCondition ic = run.InitialCondition(0, n);
    ASSERT_EQ(ic.threat_types.size(), 20u);
    for (size_t j = 0; j < ic.threat_types.size(); ++j) {
      ++types[ic.threat_types[j] - 1];
      const auto& q = ic.threat_positions_m[j];
      EXPECT_TRUE(q.x() >= 0 && q.x() <= 30000 && q.y() >= 0 && q.y() <= 30000);
      for (const auto& s : p.robot_starts_m) EXPECT_GE((q - s).norm(), p.start_clearance_m);
    }
  }
  // 6000 draws of a uniform type: each count within 4 binomial sd of 2000.
  for (int c : types) EXPECT_NEAR(c, 2000, 4 * std::sqrt(6000 * (1 / 3.0) * (2 / 3.0)));
  // Training and held-out streams differ.
  EXPECT_NE(run.InitialCondition(0, 0).threat_positions_m[0], run.InitialCondition(1, 0).threat_positions_m[0]);
}

TEST(EpoScenario, ReplaysBitForBit) {
  const EpoEpisodeRunner a(EpoScenarioParams{}, 7), b(EpoScenarioParams{}, 7);
  const Eigen::Matrix3d M = Eigen::Matrix3d::Ones();
  for (int n = 0; n < 5; ++n) {
    const auto ra = a.Run(M, 0, n, true), rb = b.Run(M, 0, n, true);
    EXPECT_EQ(ra.survivors, rb.survivors);
    EXPECT_EQ(ra.end_time_s, rb.end_time_s);
    ASSERT_EQ(ra.events.size(), rb.events.size());
    for (size_t k = 0; k < ra.events.size(); ++k) {
      EXPECT_EQ(ra.events[k].t_s, rb.events[k].t_s);
      EXPECT_EQ(ra.events[k].killed, rb.events[k].killed);
    }
  }
}

// One U3 against one T1 that cannot hurt it: it drives to its stand-off
// point, kills the threat (0.8 per shot) and the episode ends with all alive.
TEST(EpoScenario, OneRobotDestroysAHarmlessThreat) {
  EpoScenarioParams p;
  p.robot_types = {3};
  p.robot_starts_m = {{15000, 1000}};
  p.start_clearance_m = 0;
  EpoInitialCondition ic;
  ic.threat_types = {1};
  ic.threat_positions_m = {{15000, 21000}};
  const Geometry g{WorldDef{}};
  const Engagement e(p.engagement, g);
  planners::Rng rng(1);
  const EpoEpisodeResult r = RunEpoEpisode(p, ic, Eigen::Matrix3d::Ones(), e, rng, true);
  EXPECT_EQ(r.survivors, 1);
  EXPECT_EQ(r.threats_destroyed, 1);
  EXPECT_EQ(r.end_reason, EpoEndReason::kThreatsGone);
  ASSERT_FALSE(r.events.empty());
  // First shot when the threat enters the 12 km range: 20 km - 12 km = 8 km at 10 m/s.
  EXPECT_NEAR(r.events.front().t_s, 800.0, 1.0);
  for (const auto& ev : r.events) EXPECT_EQ(ev.attacker_side, Side::kRobot);
}

// With M = 0 no robot bids, so every robot drives to the goal.
TEST(EpoScenario, ZeroScoringSendsEveryoneToTheGoal) {
  EpoScenarioParams p;
  p.threat_count = 0;
  const EpoEpisodeRunner run(p, 1);
  const EpoEpisodeResult r = run.Run(Eigen::Matrix3d::Zero(), 0, 0);
  // No threats: the episode ends at once with everyone alive.
  EXPECT_EQ(r.survivors, 5);
  EXPECT_EQ(r.end_reason, EpoEndReason::kThreatsGone);
  EpoInitialCondition ic;
  ic.threat_types = {3};
  ic.threat_positions_m = {{1000, 29000}};  // far from the goal's column
  const World world(Model::Compile(EpoWorldDef(p, ic)), EpoWorldOptions(p), 0);
  const Engagement& e = run.engagement();
  const auto paths = planners::team::EpoTeam(EpoTeamOptionsFor(p, Eigen::Matrix3d::Zero(), e)).Assign(world.Observe());
  for (const auto& path : paths) EXPECT_TRUE(path.empty());
  const auto ones = planners::team::EpoTeam(EpoTeamOptionsFor(p, Eigen::Matrix3d::Ones(), e)).Assign(world.Observe());
  int assigned = 0;
  for (const auto& path : ones) assigned += static_cast<int>(path.size());
  EXPECT_EQ(assigned, 1);
}

TEST(EpoScenario, RejectsBadParameters) {
  EpoScenarioParams p;
  p.robot_speed_mps = 0;
  EXPECT_THROW(EpoEpisodeRunner(p, 1), SimError);
  p = EpoScenarioParams{};
  p.robot_starts_m.pop_back();
  EXPECT_THROW(EpoEpisodeRunner(p, 1), SimError);
}

}  // namespace
}  // namespace mrsim::sim
