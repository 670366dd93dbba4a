#include "planners/trajectory_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "planners/error.h"
#include "planners/team/path_tracking.h"

namespace mrsim::planners {
namespace {

constexpr double kPi = std::numbers::pi;

TrajectoryRequest Request(Eigen::Vector2d goal) {
  TrajectoryRequest r;
  r.start = {0, 0, 0};
  r.goal = goal;
  r.limits = {0.1, 1.0};
  r.bounds_min = {-2, -2};
  r.bounds_max = {2, 2};
  return r;
}

TEST(TimeScalePath, MinimumTimeAtVmaxAndTurnsOnTheSpotAtWmax) {
  // A quarter turn on the spot (pi/2 at 1 rad/s), then 1 m at 0.1 m/s.
  const TimedPath p = TimeScalePath({{0, 0, 0}, {0, 0, kPi / 2}, {0, 1, kPi / 2}}, {0.1, 1.0}, 2.0, std::nullopt);
  ASSERT_EQ(p.states().size(), 3u);
  EXPECT_DOUBLE_EQ(p.t0(), 2.0);
  EXPECT_NEAR(p.states()[1].t_s, 2.0 + kPi / 2, 1e-12);
  EXPECT_NEAR(p.tf(), 2.0 + kPi / 2 + 10.0, 1e-12);
  EXPECT_NEAR(p.states()[0].w_radps, 1.0, 1e-12);
  EXPECT_NEAR(p.states()[1].v_mps, 0.1, 1e-12);
}

TEST(TimeScalePath, ArrivesAtTheDesiredTimeWhenItIsLater) {
  // 1 m, t_d = 20 s: the speed that takes 20 s is 0.05 m/s.
  const TimedPath p = TimeScalePath({{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}}, {0.1, 1.0}, 0.0, 20.0);
  EXPECT_NEAR(p.tf(), 20.0, 1e-6);
  EXPECT_NEAR(p.states()[0].v_mps, 0.05, 1e-8);
  // t_d earlier than the minimum time: the minimum time (10 s).
  EXPECT_NEAR(TimeScalePath({{0, 0, 0}, {1, 0, 0}}, {0.1, 1.0}, 0.0, 5.0).tf(), 10.0, 1e-12);
  EXPECT_THROW(TimeScalePath({{0, 0, 0}}, {0.1, 1.0}, 0.0, std::nullopt), PlannerError);
}

TEST(TimedPath, InterpolatesAndRestsOutsideItsSpan) {
  const TimedPath p({{0, 0, 0, 0, 0.1, 0}, {10, 1, 0, 0, 0, 0}});
  const DesiredState mid = p.At(2.5);
  EXPECT_DOUBLE_EQ(mid.x, 0.25);
  EXPECT_DOUBLE_EQ(mid.v, 0.1);
  EXPECT_DOUBLE_EQ(p.At(-1).v, 0.0);
  EXPECT_DOUBLE_EQ(p.At(20).x, 1.0);
  EXPECT_DOUBLE_EQ(p.At(20).v, 0.0);
  EXPECT_DOUBLE_EQ(p.Length(), 1.0);
}

TEST(CheckTrajectory, RejectsNonFiniteValuesTimeReversalsAndPathsThroughObstacles) {
  SafeRadiusObstacles obstacles;
  obstacles.Add({0.5, 0.0}, 0.1);  // safe radius 0.1 m around (0.5, 0)
  TrajectoryRequest r = Request({1, 0});
  r.obstacles = &obstacles;
  r.body_tolerance_m = 0.025;
  const TimedPath through({{0, 0, 0, 0, 0.1, 0}, {10, 1, 0, 0, 0, 0}});
  const std::string why = CheckTrajectory(r, through);
  // The first 5 mm probe more than 2.5 cm inside the safe radius: d < 0.075 m, so x > 0.425 m: x = 0.430 m at t = 4.3 s.
  EXPECT_EQ(why, "the path passes through an obstacle at (0.430, 0.000) m, t = 4.300 s");
  r.obstacles = nullptr;
  EXPECT_EQ(CheckTrajectory(r, through), "");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(CheckTrajectory(r, TimedPath({{0, 0, 0, 0, 0, 0}, {1, nan, 0, 0, 0, 0}})).find("sample 1 has a non-finite"),
            std::string::npos);
  EXPECT_NE(CheckTrajectory(r, TimedPath({{0, 0, 0, 0, 0, 0}, {0, 1, 0, 0, 0, 0}})).find("does not increase"),
            std::string::npos);
  EXPECT_NE(CheckTrajectory(r, TimedPath({{0, 0, 0, 0, 0, 0}, {1, 0.9, 0, 0, 0, 0}})).find("from the goal"),
            std::string::npos);
  EXPECT_NE(CheckTrajectory(r, TimedPath({{0, 0.5, 0, 0, 0, 0}, {1, 1, 0, 0, 0, 0}})).find("from the robot"),
            std::string::npos);
  EXPECT_NE(CheckTrajectory(r, TimedPath({{0, 0, 0, 0, 0, 0}})).find("1 samples"), std::string::npos);
}

class FixedPlanner final : public TrajectoryPlanner {
 public:
  explicit FixedPlanner(TimedPath p, bool throws = false) : p_(std::move(p)), throws_(throws) {}
  TrajectoryPlan Plan(const TrajectoryRequest&) override {
    if (throws_) throw std::runtime_error("out of memory in the plug-in");
    return {true, "", p_};
  }

 private:
  TimedPath p_;
  bool throws_;
};

TEST(PlanAndCheck, TurnsBadPathsAndPlugInExceptionsIntoReportedFailures) {
  const TrajectoryRequest r = Request({1, 0});
  const double inf = std::numeric_limits<double>::infinity();
  FixedPlanner bad(TimedPath({{0, 0, 0, 0, 0, 0}, {1, 1, 0, inf, 0, 0}}));
  const TrajectoryPlan p = PlanAndCheck(bad, r);
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.failure.find("invalid path: sample 1 has a non-finite value"), std::string::npos) << p.failure;
  FixedPlanner throws(TimedPath{}, true);
  const TrajectoryPlan q = PlanAndCheck(throws, r);
  EXPECT_FALSE(q.ok);
  EXPECT_EQ(q.failure, "the planner failed: out of memory in the plug-in");
  // A malformed request is the caller's error.
  TrajectoryRequest bad_request = r;
  bad_request.limits.v_max_mps = 0;
  EXPECT_THROW(PlanAndCheck(bad, bad_request), PlannerError);
}

TEST(PlannerRegistry, MakesRegisteredPlannersAndNamesTheKnownOnesOtherwise) {
  PlannerRegistry reg;
  RegisterBuiltinPlanners(&reg);
  EXPECT_EQ(reg.Names(), (std::vector<std::string>{"straight-line", "vmcpso"}));
  EXPECT_NE(reg.Make("vmcpso"), nullptr);
  try {
    reg.Make("rrt");
    FAIL();
  } catch (const PlannerError& e) {
    EXPECT_EQ(std::string(e.what()), "unknown planner \"rrt\"; registered planners: straight-line, vmcpso");
  }
  EXPECT_THROW(reg.Add("vmcpso", "again", [] { return std::make_unique<StraightLinePlanner>(); }), PlannerError);
  EXPECT_THROW(reg.Add("x", "no factory", nullptr), PlannerError);
}

TEST(StraightLinePlanner, TurnsThenDrivesAndArrivesAtTd) {
  TrajectoryRequest r = Request({0, 1});  // goal straight to the left: a quarter turn first
  r.arrival_time_s = 30.0;
  StraightLinePlanner planner;
  const TrajectoryPlan p = PlanAndCheck(planner, r);
  ASSERT_TRUE(p.ok) << p.failure;
  EXPECT_NEAR(p.path.tf(), 30.0, 1e-6);
  EXPECT_NEAR(p.path.states()[1].theta_rad, kPi / 2, 1e-12);
  // Turn (pi/2 / 1 rad/s) then 1 m in the remaining time.
  EXPECT_NEAR(p.path.states()[1].v_mps, 1.0 / (30.0 - kPi / 2), 1e-8);
}

TEST(VmcpsoTrajectoryPlanner, PlansAroundAnObstacleToTheGoal) {
  SafeRadiusObstacles obstacles;
  obstacles.Add({0.5, 0.02}, 0.12);
  TrajectoryRequest r = Request({1, 0});
  r.obstacles = &obstacles;
  r.arrival_time_s = 15.0;
  VmcpsoOptions o;
  o.particles = 60;
  o.iterations = 60;
  VmcpsoTrajectoryPlanner planner(o, CostWeights{});
  const TrajectoryPlan p = PlanAndCheck(planner, r);
  ASSERT_TRUE(p.ok) << p.failure;
  EXPECT_NEAR(p.path.states().back().x_m, 1.0, 1e-6);
  double min_d = 1e9;
  for (const TimedState& s : p.path.states()) min_d = std::min(min_d, std::hypot(s.x_m - 0.5, s.y_m - 0.02));
  EXPECT_GT(min_d, 0.12 - 0.025);  // the body stays out of the obstacle
}

// VMCPSO with a small swarm (60 particles x 60 iterations), for speed.
VmcpsoTrajectoryPlanner SmallVmcpso() {
  VmcpsoOptions o;
  o.particles = 60;
  o.iterations = 60;
  return VmcpsoTrajectoryPlanner(o, CostWeights{});
}

// The arrival heading's direction from the last ~2 cm of a path.
double FinalHeading(const TimedPath& path) {
  const std::vector<TimedState>& st = path.states();
  for (size_t k = st.size() - 1; k-- > 0;) {
    const double dx = st.back().x_m - st[k].x_m, dy = st.back().y_m - st[k].y_m;
    if (std::hypot(dx, dy) > 0.02) return std::atan2(dy, dx);
  }
  return st.back().theta_rad;
}

TEST(VmcpsoTrajectoryPlanner, ArrivesFromBeyondTheGoalWhenGammaDPointsBack) {
  // gamma_d = pi on the goal of a path heading +x: the robot has to pass the
  // goal and come back, which one VMC path cannot (its bearing from x_r is the
  // prey point's); the via route does.
  // v_max 0.1 m/s, w_max 1 rad/s: passing the goal by 0.5 m (5 turning
  // radii), turning round and coming back takes more than 25 s.
  TrajectoryRequest r = Request({1, 0});
  r.arrival_time_s = 35.0;
  r.arrival_heading_rad = kPi;
  VmcpsoTrajectoryPlanner planner = SmallVmcpso();
  const TrajectoryPlan p = PlanAndCheck(planner, r);
  ASSERT_TRUE(p.ok) << p.failure;
  ASSERT_TRUE(planner.last().heading_err_rad.has_value());
  EXPECT_GT(*planner.last().heading_err_rad, 10 * kPi / 180);  // the single path misses gamma_d
  EXPECT_LT(std::abs(WrapAngle(FinalHeading(p.path) - kPi)), 2 * kPi / 180);
  EXPECT_NEAR(p.path.tf(), 35.0, 0.5);
  double max_x = -1e9;
  for (const TimedState& s : p.path.states()) max_x = std::max(max_x, s.x_m);
  EXPECT_GT(max_x, 1.2);  // it came from beyond the goal
}

TEST(VmcpsoTrajectoryPlanner, KeepsTheSinglePathWhenItMeetsGammaD) {
  TrajectoryRequest r = Request({1, 0.2});
  r.arrival_time_s = 15.0;
  r.arrival_heading_rad = 0.3;
  VmcpsoTrajectoryPlanner planner = SmallVmcpso();
  const TrajectoryPlan p = PlanAndCheck(planner, r);
  ASSERT_TRUE(p.ok) << p.failure;
  ASSERT_TRUE(planner.last().heading_err_rad.has_value());
  ASSERT_LT(*planner.last().heading_err_rad, 10 * kPi / 180);
  // The path is the VMC reference itself: t_f and the end tangent as VMCPSO returned them.
  EXPECT_DOUBLE_EQ(p.path.tf(), planner.last().info.tf_s);
  EXPECT_NEAR(p.path.states().back().theta_rad, 0.3, *planner.last().heading_err_rad + 1e-9);
}

TEST(PathTrackingTeam, DrivesAPathAndStopsOnArrival) {
  const TimedPath path = TimeScalePath({{0, 0, 0}, {1, 0, 0}}, {0.1, 1.0}, 0.0, std::nullopt);
  team::PathTrackingTeam team({{path, {1, 0}, {0.1, 1.0}}}, 0.02);
  team::Observation obs;
  obs.ugvs.resize(1);
  Pose2 pose{0, 0, 0};
  for (int k = 0; k < 300 && !team.arrived(0); ++k) {
    obs.t_s = 0.05 * k;
    obs.ugvs[0].pose = pose;
    const team::Commands u = team.Act(obs);
    pose = IntegrateUnicycle(pose, u.ugvs[0].v_mps, u.ugvs[0].w_radps, 0.05);
  }
  ASSERT_TRUE(team.arrived(0));
  EXPECT_NEAR(obs.t_s, 9.8, 0.2);  // 0.98 m at 0.1 m/s
  obs.ugvs[0].pose = pose;
  EXPECT_DOUBLE_EQ(team.Act(obs).ugvs[0].v_mps, 0.0);
  EXPECT_THROW(team::PathTrackingTeam({}, 0.02), PlannerError);
}

TEST(PathTrackingTeam, PastThePathsEndDrivesToItsEndPoint) {
  // A robot left 1 cm to the side of the path's end and 20 deg off its
  // heading, at rest after t_f: Kanayama's law with a reference at rest gives
  // no turn for a sideways error, so it would stay; the end approach brings
  // the centre within the 3 mm arrival radius (unicycle integrated here).
  const TimedPath path = TimeScalePath({{0, 0, 0}, {1, 0, 0}}, {0.1, 1.0}, 0.0, std::nullopt);
  const Eigen::Vector2d target{1.003, 0.0};
  team::PathTrackingTeam team({{path, target, {0.1, 1.0}}}, 0.004);
  team::Observation obs;
  obs.ugvs.resize(1);
  Pose2 pose{0.995, 0.01, 20 * kPi / 180};
  obs.t_s = path.tf() + 1.0;
  obs.ugvs[0].pose = pose;
  // w = w_r + v_r (K_y e_y + K_theta sin e_theta) = 0 with the reference at rest.
  EXPECT_EQ(KanayamaControl(pose, path.At(obs.t_s), KanayamaGains{})(1), 0.0);
  for (int k = 0; k < 400 && !team.arrived(0); ++k) {
    obs.t_s = path.tf() + 1.0 + 0.05 * k;
    obs.ugvs[0].pose = pose;
    const team::Commands u = team.Act(obs);
    EXPECT_LE(std::abs(u.ugvs[0].v_mps), 0.1 + 1e-12);
    EXPECT_LE(std::abs(u.ugvs[0].w_radps), 1.0 + 1e-12);
    pose = IntegrateUnicycle(pose, u.ugvs[0].v_mps, u.ugvs[0].w_radps, 0.05);
  }
  EXPECT_TRUE(team.arrived(0)) << "ended at (" << pose.x << ", " << pose.y << ")";
  // A point behind the robot is reached backwards, without turning round.
  team::PathTrackingTeam back({{path, target, {0.1, 1.0}}}, 0.004);
  pose = {1.05, 0.0, 0.0};
  obs.ugvs[0].pose = pose;
  EXPECT_LT(back.Act(obs).ugvs[0].v_mps, 0.0);
}

TEST(ClosestApproach, TwoStraightRunsOneStartingLater) {
  // a: (0, 0) -> (1, 0) over [0, 10] s; b: (0.5, -0.5) -> (0.5, 0.5) over
  // [2, 12] s, at rest before. For t in [2, 10] the difference is
  // (0.1 t - 0.5, 0.7 - 0.1 t), smallest at t = 6: |(0.1, 0.1)| = 0.1 sqrt 2.
  const TimedPath a({{0, 0, 0, 0, 0.1, 0}, {10, 1, 0, 0, 0, 0}});
  const TimedPath b({{2, 0.5, -0.5, kPi / 2, 0.1, 0}, {12, 0.5, 0.5, kPi / 2, 0, 0}});
  EXPECT_NEAR(ClosestApproach(a, b), 0.1 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(ClosestApproach(b, a), 0.1 * std::sqrt(2.0), 1e-12);
  // Starting together they meet at (0.5, 0) at t = 5.
  const TimedPath c({{0, 0.5, -0.5, kPi / 2, 0.1, 0}, {10, 0.5, 0.5, kPi / 2, 0, 0}});
  EXPECT_NEAR(ClosestApproach(a, c), 0.0, 1e-12);
  EXPECT_TRUE(std::isinf(ClosestApproach(a, TimedPath())));
  // Against a 1 ms sampling of the two references on many-sample paths.
  const TimedPath d = TimeScalePath({{0, 0.2, 0}, {0.6, 0.2, 0}, {0.6, 0.2, 1.2}, {0.9, 0.7, 1.2}}, {0.1, 1.0}, 1.0,
                                    std::nullopt);
  double brute = 1e9;
  for (double t = 0; t <= 14; t += 0.001) {
    const DesiredState p = a.At(t), q = d.At(t);
    brute = std::min(brute, std::hypot(p.x - q.x, p.y - q.y));
  }
  EXPECT_LE(ClosestApproach(a, d), brute + 1e-12);
  EXPECT_NEAR(ClosestApproach(a, d), brute, 1e-4);
}

// A planner whose path leaves the line y = 0.5 for a lane 0.05 * (seed % 4)
// above it (a stochastic planner's variety), or always the line when `fixed`.
class LanePlanner final : public TrajectoryPlanner {
 public:
  explicit LanePlanner(bool fixed) : fixed_(fixed) {}
  TrajectoryPlan Plan(const TrajectoryRequest& r) override {
    seeds.push_back(r.seed);
    const double y = 0.5 + (fixed_ ? 0.0 : 0.05 * static_cast<double>(r.seed % 4));
    return {true, "", TimedPath({{r.t0_s, r.start.x, r.start.y, 0, 0.1, 0}, {r.t0_s + 1, 0.1, y, 0, 0.1, 0},
                                 {r.t0_s + 9, 0.9, y, 0, 0.1, 0}, {r.t0_s + 10, r.goal.x(), r.goal.y(), 0, 0, 0}})};
  }
  std::vector<std::uint64_t> seeds;

 private:
  bool fixed_;
};

TEST(PlanClearOfTeammates, AsksAgainWithDerivedSeedsUntilClear) {
  TrajectoryRequest r;
  r.start = {0, 0.5, 0};
  r.goal = {1, 0.5};
  r.bounds_min = {-1, -1};
  r.bounds_max = {2, 2};
  r.seed = 5;
  // The teammate stands at (0.5, 0.5): a lane d above the line passes it at
  // d (the legs to and from the lane stay about 0.4 m away), so only lanes
  // with seed % 4 == 3 (d = 0.15) keep 0.12 m.
  const std::vector<TimedPath> mates{TimedPath({{0, 0.5, 0.5, 0, 0, 0}, {1, 0.5, 0.5, 0, 0, 0}})};
  std::vector<std::uint64_t> seeds{5};
  for (std::uint64_t k = 2; k <= 20; ++k) seeds.push_back(Rng::Derive(5, {k}).NextU64());
  size_t first = 0;
  while (first < seeds.size() && seeds[first] % 4 != 3) ++first;
  ASSERT_GE(first, 2u) << "seed 5 should need a few attempts";
  ASSERT_LT(first, 20u);

  LanePlanner lanes(false);
  const SeparatedPlan sp = PlanClearOfTeammates(lanes, r, mates, 0.12, 20);
  ASSERT_TRUE(sp.plan.ok) << sp.plan.failure;
  EXPECT_EQ(sp.attempts, static_cast<int>(first) + 1);
  EXPECT_EQ(lanes.seeds, std::vector<std::uint64_t>(seeds.begin(), seeds.begin() + first + 1));
  EXPECT_NEAR(sp.closest_m, 0.15, 1e-12);

  // Fewer attempts than that: the lane that came closest to clear wins.
  LanePlanner few(false);
  const SeparatedPlan best = PlanClearOfTeammates(few, r, mates, 0.12, static_cast<int>(first));
  double widest = 0;
  for (size_t k = 0; k < first; ++k) widest = std::max(widest, 0.05 * static_cast<double>(seeds[k] % 4));
  EXPECT_EQ(best.attempts, static_cast<int>(first));
  EXPECT_NEAR(best.closest_m, widest, 1e-12);

  // A planner that ignores the seed is asked twice at most.
  LanePlanner fixed(true);
  const SeparatedPlan one = PlanClearOfTeammates(fixed, r, mates, 0.12, 20);
  EXPECT_EQ(fixed.seeds.size(), 2u);
  EXPECT_NEAR(one.closest_m, 0.0, 1e-12);
  EXPECT_THROW(PlanClearOfTeammates(fixed, r, mates, 0.12, 0), PlannerError);
  // Without teammates the first plan is taken.
  LanePlanner alone(false);
  EXPECT_EQ(PlanClearOfTeammates(alone, r, {}, 0.12, 20).attempts, 1);
}

}  // namespace
}  // namespace mrsim::planners
