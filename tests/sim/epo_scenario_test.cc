#include "sim/epo_scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sim/model.h"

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

// One U3 at (15, 1) km against one T1 at (15, 21) km that cannot hurt it,
// with mission time T_m.
EpoEpisodeResult OneU3AgainstOneT1(double mission_time_s) {
  EpoScenarioParams p;
  p.robot_types = {3};
  p.robot_starts_m = {{15000, 1000}};
  p.start_clearance_m = 0;
  p.mission_time_s = mission_time_s;
  EpoInitialCondition ic;
  ic.threat_types = {1};
  ic.threat_positions_m = {{15000, 21000}};
  const Geometry g{WorldDef{}};
  const Engagement e(p.engagement, g);
  planners::Rng rng(1);
  return RunEpoEpisode(p, ic, Eigen::Matrix3d::Ones(), e, rng, true);
}

// The U3 drives to its stand-off point, kills the threat (0.8 per shot) and
// the episode ends with all alive.
TEST(EpoScenario, OneRobotDestroysAHarmlessThreat) {
  const EpoEpisodeResult r = OneU3AgainstOneT1(3600.0);
  EXPECT_EQ(r.survivors, 1);
  EXPECT_EQ(r.threats_destroyed, 1);
  EXPECT_EQ(r.end_reason, EpoEndReason::kThreatsGone);
  ASSERT_FALSE(r.events.empty());
  // First shot when the threat enters the 12 km range: 20 km - 12 km = 8 km at 10 m/s.
  EXPECT_NEAR(r.events.front().t_s, 800.0, 1.0);
  for (const auto& ev : r.events) EXPECT_EQ(ev.attacker_side, Side::kRobot);
}

// The mission time ends the episode at the first step past T_m, before that
// step's engagement: the threat comes into range at t = 800 s, one step
// after T_m = 799.5 s, so nobody fires.
TEST(EpoScenario, StopsAtTheMissionTimeBeforeItsEngagement) {
  const EpoEpisodeResult r = OneU3AgainstOneT1(799.5);
  EXPECT_EQ(r.end_reason, EpoEndReason::kMissionTime);
  EXPECT_EQ(r.end_time_s, 800.0);
  EXPECT_EQ(r.steps, 800);
  EXPECT_TRUE(r.events.empty());
  EXPECT_EQ(r.threats_destroyed, 0);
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

// Episodes recorded with the scenario's former loop of its own (the kinematic
// loop sim/epo_scenario.cc had before it ran on sim::RunEpisode: engagement at
// t, re-auction, straight moves, end checks before every engagement). Four
// parameter sets (default; robots fire at any threat; idle robots hold), the
// seeds 1, 2, 3, M = ones and the thesis's M*, both streams; all four end
// reasons occur, and shots at t = 0 (before anyone moves) in every episode.
TEST(EpoScenario, ReproducesTheRecordedEpisodesOfTheFormerLoop) {
  struct Recorded {
    int params, matrix, stream, n, survivors, destroyed;
    double end_time_s;
    EpoEndReason reason;
    int cbba_runs;
    long steps;
    int shots, kills, shots_at_0;
    double last_shot_s;
  };
  const Recorded recorded[] = {
      {0, 0, 0,  0, 2, 20,   1863, EpoEndReason::kThreatsGone, 23, 1863, 33, 23, 1,   1862},
      {0, 0, 0,  1, 2, 20,   2193, EpoEndReason::kThreatsGone, 23, 2193, 28, 23, 1,   2192},
      {0, 0, 0,  2, 1,  2,    104, EpoEndReason::kQuiescent,  7,  104, 11,  6, 2,     54},
      {0, 0, 0,  3, 0,  1,    212, EpoEndReason::kRobotsGone,  6,  212,  8,  6, 1,    211},
      {0, 0, 0,  4, 1, 20,   2802, EpoEndReason::kThreatsGone, 21, 2802, 32, 24, 6,   2801},
      {0, 0, 0,  5, 1, 20,   2351, EpoEndReason::kThreatsGone, 20, 2351, 37, 24, 5,   2350},
      {0, 0, 0,  6, 1, 20,   2730, EpoEndReason::kThreatsGone, 22, 2730, 41, 24, 7,   2729},
      {0, 0, 0,  7, 3, 19,   3011, EpoEndReason::kQuiescent, 21, 3011, 27, 21, 3,   1801},
      {0, 0, 0,  8, 1,  2,    385, EpoEndReason::kQuiescent,  6,  385, 12,  6, 3,    200},
      {0, 0, 0,  9, 2, 18,   3601, EpoEndReason::kMissionTime, 20, 3601, 31, 21, 3,   2735},
      {0, 0, 0, 10, 3, 20,   2238, EpoEndReason::kThreatsGone, 22, 2238, 31, 22, 1,   2237},
      {0, 0, 0, 11, 2, 20,   1562, EpoEndReason::kThreatsGone, 21, 1562, 34, 23, 5,   1561},
      {0, 1, 1,  0, 2, 20,   2559, EpoEndReason::kThreatsGone, 19, 2559, 29, 23, 5,   2558},
      {0, 1, 1,  1, 2, 20,   2686, EpoEndReason::kThreatsGone, 21, 2686, 29, 23, 4,   2685},
      {0, 1, 1,  2, 2, 20,   1641, EpoEndReason::kThreatsGone, 18, 1641, 34, 23, 8,   1640},
      {0, 1, 1,  3, 1, 18,   3601, EpoEndReason::kMissionTime, 18, 3601, 34, 22, 7,   2787},
      {0, 1, 1,  4, 3, 20,   2909, EpoEndReason::kThreatsGone, 19, 2909, 28, 22, 5,   2908},
      {0, 1, 1,  5, 5, 20,   2270, EpoEndReason::kThreatsGone, 19, 2270, 23, 20, 2,   2269},
      {1, 0, 0,  0, 1, 20,   3014, EpoEndReason::kThreatsGone, 22, 3014, 33, 24, 5,   3013},
      {1, 0, 0,  1, 2, 20,   2750, EpoEndReason::kThreatsGone, 18, 2750, 29, 24, 6,   2749},
      {1, 0, 0,  2, 0,  3,     28, EpoEndReason::kRobotsGone,  3,   28, 13, 10, 8,     27},
      {1, 0, 0,  3, 2, 19,   3601, EpoEndReason::kMissionTime, 18, 3601, 36, 24, 7,   2547},
      {2, 1, 0,  0, 3, 20,   2746, EpoEndReason::kThreatsGone, 18, 2746, 29, 22, 5,   2745},
      {2, 1, 0,  1, 1, 19,   3601, EpoEndReason::kMissionTime, 21, 3601, 34, 23, 4,   3349},
      {2, 1, 0,  2, 3, 20,   2425, EpoEndReason::kThreatsGone, 20, 2425, 28, 24, 6,   2424},
      {2, 1, 0,  3, 2, 20,   2943, EpoEndReason::kThreatsGone, 19, 2943, 26, 23, 4,   2942},
  };
  std::vector<EpoScenarioParams> params(3);
  params[1].robots_engage_only_target = false;
  params[2].idle_to_goal = false;
  Eigen::Matrix3d thesis;
  thesis << 3.48517, 0, 0, 0.464493, 4.23875, 0, 3.15284, 4.93702, 9.29547;
  const Eigen::Matrix3d matrices[] = {Eigen::Matrix3d::Ones(), thesis};
  for (const Recorded& r : recorded) {
    const EpoEpisodeRunner runner(params[r.params], 1 + r.params);
    const EpoEpisodeResult e = runner.Run(matrices[r.matrix], r.stream, r.n, true);
    SCOPED_TRACE("params " + std::to_string(r.params) + " M " + std::to_string(r.matrix) + " stream " +
                 std::to_string(r.stream) + " episode " + std::to_string(r.n));
    EXPECT_EQ(e.survivors, r.survivors);
    EXPECT_EQ(e.threats_destroyed, r.destroyed);
    EXPECT_EQ(e.end_time_s, r.end_time_s);
    EXPECT_EQ(e.end_reason, r.reason);
    EXPECT_EQ(e.cbba_runs, r.cbba_runs);
    EXPECT_EQ(e.steps, r.steps);
    ASSERT_EQ(static_cast<int>(e.events.size()), r.shots);
    int kills = 0, at_0 = 0;
    for (const EngagementEvent& ev : e.events) {
      kills += ev.killed ? 1 : 0;
      at_0 += ev.t_s == 0.0 ? 1 : 0;
    }
    EXPECT_EQ(kills, r.kills);
    EXPECT_EQ(at_0, r.shots_at_0);
    EXPECT_EQ(e.events.back().t_s, r.last_shot_s);
  }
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
