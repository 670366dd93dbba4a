// The EPO drive-and-engage team (planners/team/epo_team.h) on hand-made observations.
#include "planners/team/epo_team.h"

#include <gtest/gtest.h>

#include <cmath>

#include "planners/error.h"

namespace mrsim::planners::team {
namespace {

Observation TwoRobotsThreeThreats() {
  Observation obs;
  obs.ugvs = {{{0, 0, 0}, 0, 0, 3, true}, {{1000, 0, 0}, 0, 0, 1, true}};
  obs.known_threats = {{0, {0, 8000}, 1, true}, {1, {1000, 3000}, 1, true}, {2, {20000, 20000}, 3, true}};
  return obs;
}

EpoTeamOptions Options() {
  EpoTeamOptions o;
  o.cbba.max_tasks = 1;
  o.goal_m = {500, 29000};
  return o;
}

TEST(EpoTeam, DrivesToTheStandOffPointOfTheFirstTaskAndPrefersIt) {
  EpoTeam team(Options());
  const Observation obs = TwoRobotsThreeThreats();
  const Commands c = team.Act(obs);
  ASSERT_EQ(c.ugvs.size(), 2u);
  EXPECT_EQ(team.auctions(), 1);
  for (size_t i = 0; i < 2; ++i) {
    const int t = team.targets()[i];
    ASSERT_GE(t, 0);
    EXPECT_EQ(c.ugvs[i].fire_at, t);
    EXPECT_EQ(c.ugvs[i].goal_m, obs.known_threats[t].p_m);
    EXPECT_EQ(c.ugvs[i].stop_m, 0.97 * Options().attack_range_m[obs.ugvs[i].type - 1]);
    EXPECT_EQ(c.ugvs[i].v_mps, 10.0);
  }
  // One task each (L_t = 1): the two nearest threats, not the far one.
  EXPECT_NE(team.targets()[0], team.targets()[1]);
  EXPECT_NE(team.targets()[0], 2);
  EXPECT_NE(team.targets()[1], 2);
}

TEST(EpoTeam, ReAuctionsOnlyAfterALoss) {
  EpoTeam team(Options());
  Observation obs = TwoRobotsThreeThreats();
  team.Act(obs);
  obs.ugvs[0].pose.y = 100;  // moving changes nothing
  team.Act(obs);
  EXPECT_EQ(team.auctions(), 1);
  const int lost = team.targets()[1];
  obs.known_threats[lost].alive = false;
  const Commands c = team.Act(obs);
  EXPECT_EQ(team.auctions(), 2);
  for (const Command& u : c.ugvs) EXPECT_NE(u.fire_at, lost);
  // A robot loss re-auctions too; the dead robot holds with no target.
  obs.ugvs[1].alive = false;
  const Commands d = team.Act(obs);
  EXPECT_EQ(team.auctions(), 3);
  EXPECT_EQ(d.ugvs[1].fire_at, -1);
  EXPECT_FALSE(d.ugvs[1].goal_m.allFinite());
  EXPECT_EQ(d.ugvs[1].v_mps, 0.0);
}

TEST(EpoTeam, RobotsWithoutATaskGoToTheGoalOrHold) {
  EpoTeamOptions o = Options();
  o.cbba.scoring.setZero();  // nobody bids
  EpoTeam to_goal(o);
  const Commands c = to_goal.Act(TwoRobotsThreeThreats());
  for (const Command& u : c.ugvs) {
    EXPECT_EQ(u.fire_at, -1);
    EXPECT_EQ(u.goal_m, o.goal_m);
    EXPECT_EQ(u.stop_m, 0.0);
  }
  o.idle_to_goal = false;
  EpoTeam hold(o);
  for (const Command& u : hold.Act(TwoRobotsThreeThreats()).ugvs) {
    EXPECT_FALSE(u.goal_m.allFinite());
    EXPECT_EQ(u.v_mps, 0.0);
  }
}

TEST(EpoTeam, RejectsBadOptions) {
  EpoTeamOptions o = Options();
  o.standoff_fraction = 0;
  EXPECT_THROW(EpoTeam{o}, PlannerError);
  o = Options();
  o.attack_range_m[1] = std::nan("");
  EXPECT_THROW(EpoTeam{o}, PlannerError);
}

}  // namespace
}  // namespace mrsim::planners::team
