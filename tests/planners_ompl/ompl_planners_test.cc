#include "planners_ompl/ompl_planners.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <regex>

namespace mrsim::planners_ompl {
namespace {

using planners::TrajectoryRequest;

// A disc obstacle (safe radius 0.2 m at (0.5, 0)) between start and goal.
TrajectoryRequest Request(const planners::SafeRadiusObstacles* obstacles) {
  TrajectoryRequest r;
  r.start = {0, 0, 0};
  r.goal = {1, 0};
  r.arrival_heading_rad = std::numbers::pi / 2;
  r.limits = {0.13, 2.356194490192345};
  r.obstacles = obstacles;
  r.bounds_min = {-0.5, -0.8};
  r.bounds_max = {1.5, 0.8};
  r.seed = 7;
  return r;
}

void ExpectDubinsPathAround(OmplAlgorithm algorithm) {
  planners::SafeRadiusObstacles obstacles;
  obstacles.Add({0.5, 0.0}, 0.2);
  TrajectoryRequest r = Request(&obstacles);
  r.arrival_time_s = 30.0;  // feasible: the detour is about 1.3 m, 10 s at v_max
  OmplTrajectoryPlanner planner(algorithm);
  const planners::TrajectoryPlan p = planners::PlanAndCheck(planner, r);
  ASSERT_TRUE(p.ok) << p.failure;
  const auto& s = p.path.states();
  EXPECT_NEAR(p.path.tf(), 30.0, 1e-6);
  EXPECT_NEAR(std::hypot(s.back().x_m - 1.0, s.back().y_m), 0.0, 0.01);
  EXPECT_NEAR(planners::WrapAngle(s.back().theta_rad - r.arrival_heading_rad.value()), 0.0, 0.02);
  EXPECT_GT(p.path.Length(), 1.0 + 0.1);  // a detour, not the straight line
  for (const planners::TimedState& q : s) {
    EXPECT_GE(std::hypot(q.x_m - 0.5, q.y_m), 0.2 - 1e-3);  // outside the safe radius
    EXPECT_LE(std::abs(q.v_mps), 0.13 + 1e-9);
    EXPECT_LE(std::abs(q.w_radps), 2.356194490192345 + 1e-6);
  }
}

TEST(OmplTrajectoryPlanner, RrtStarGoesAroundTheObstacleWithTheGoalHeadingAtTd) {
  ExpectDubinsPathAround(OmplAlgorithm::kRrtStar);
}

TEST(OmplTrajectoryPlanner, BitStarGoesAroundTheObstacleWithTheGoalHeadingAtTd) {
  ExpectDubinsPathAround(OmplAlgorithm::kBitStar);
}

TEST(OmplTrajectoryPlanner, ArrivesAsEarlyAsPossibleWhenTdIsTooEarlyAndReportsABlockedGoal) {
  TrajectoryRequest r = Request(nullptr);
  r.arrival_time_s = 1.0;  // 1 m needs at least 7.7 s at 0.13 m/s
  OmplTrajectoryPlanner planner(OmplAlgorithm::kBitStar);
  const planners::TrajectoryPlan p = planners::PlanAndCheck(planner, r);
  ASSERT_TRUE(p.ok) << p.failure;
  EXPECT_NEAR(p.path.states()[p.path.states().size() / 2].v_mps, 0.13, 1e-9);
  EXPECT_GT(p.path.tf(), 1.0 / 0.13);
  planners::SafeRadiusObstacles on_goal;
  on_goal.Add({1.0, 0.0}, 0.1);
  const planners::TrajectoryPlan q = planners::PlanAndCheck(planner, Request(&on_goal));
  EXPECT_FALSE(q.ok);
  EXPECT_NE(q.failure.find("the goal is inside"), std::string::npos) << q.failure;
}

TEST(RegisterOmplPlanners, AddsBothNames) {
  planners::PlannerRegistry reg;
  RegisterOmplPlanners(&reg);
  EXPECT_EQ(reg.Names(), (std::vector<std::string>{"ompl-bitstar", "ompl-rrtstar"}));
  EXPECT_TRUE(std::regex_match(OmplVersion(), std::regex(R"(\d+\.\d+\.\d+)"))) << OmplVersion();
}

}  // namespace
}  // namespace mrsim::planners_ompl
