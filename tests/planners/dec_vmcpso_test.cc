#include "planners/dec_vmcpso.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "experiments/plan_problem.h"
#include "tests/planners/closest_approach.h"

namespace mrsim::planners {
namespace {

using test_util::ClosestApproach;
using test_util::SmallSwarm;

constexpr double kDeg = std::numbers::pi / 180;

std::vector<VmcpsoProblem> Crossing(double C0) {
  // Three robots whose straight lines meet at the origin at the same time.
  const Eigen::Vector2d starts[] = {{-0.8, 0.0}, {0.0, -0.8}, {-0.566, -0.566}};
  std::vector<VmcpsoProblem> team;
  for (const auto& s : starts) {
    VmcpsoProblem p;
    p.start = s;
    p.goal = -s;
    p.cost.v_max_mps = 0.13;
    p.cost.weights.C0 = C0;
    // The thesis's l = 1 cm only sees robots within a few cm of each other;
    // 10 cm (about three e-puck radii) makes the term act before contact.
    p.cost.weights.risk_length_m = 0.1;
    team.push_back(p);
  }
  return team;
}

TEST(DecVmcpso, RiskTermKeepsRobotsApartOnACrossing) {
  const VmcpsoOptions o = SmallSwarm(16, 100, 120);
  double without = INFINITY, with = INFINITY;
  const auto plain = PlanDecVmcpso(Crossing(0.0), o, 7);
  const auto risk = PlanDecVmcpso(Crossing(100.0), o, 7);
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) {
      without = std::min(without, ClosestApproach(plain[i], plain[j]));
      with = std::min(with, ClosestApproach(risk[i], risk[j]));
    }
  // Without the risk term the straight lines meet (within a few cm); with it
  // the robots stay apart by more than an e-puck diameter (7 cm).
  EXPECT_LT(without, 0.03);
  EXPECT_GT(with, 0.07);
  EXPECT_GT(with, without + 0.05);
  for (const auto& r : risk) EXPECT_TRUE(r.feasible());
}

TEST(DecVmcpso, LaterRobotsSeeEarlierPathsOnly) {
  VmcpsoOptions o;
  o.nodes = 10;
  o.particles = 30;
  o.iterations = 30;
  auto team = Crossing(100.0);
  const auto plans = PlanDecVmcpso(team, o, 3);
  // Robot 0 plans alone: the same as a single VMCPSO with its stream.
  Rng rng = Rng::Derive(3, {0});
  const PlanResult alone = PlanVmcpso(team[0], o, rng);
  EXPECT_EQ(plans[0].info.lambda, alone.info.lambda);
  EXPECT_EQ(plans[0].terms.risk, 0.0);
  EXPECT_GE(plans[2].terms.risk, 0.0);
  // Same seed, same team plan.
  const auto again = PlanDecVmcpso(team, o, 3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(plans[i].info.lambda, again[i].info.lambda);
}

TEST(BoundaryPoint, CandidatesAndReachableSet) {
  BoundaryOptions b;
  CostSpec spec;
  const Pose2 pose{0, 0, 0};
  // Aim straight ahead 1 m: the best candidate is on the heading at n = 10.
  Eigen::Vector2d p = SetBoundaryPoint(pose, {1.0, 0.0}, spec, b);
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), 0.0, 1e-12);
  // Aim behind: the closest candidate is the nearest point of the sector.
  p = SetBoundaryPoint(pose, {-1.0, 0.0}, spec, b);
  EXPECT_NEAR(std::hypot(p.x(), p.y()), 0.1, 1e-12);
  // An obstacle on the aim point pushes the choice out of its safe radius.
  SafeRadiusObstacles obs;
  obs.Add({1.0, 0.0}, 0.16);
  spec.obstacles = &obs;
  p = SetBoundaryPoint(pose, {1.0, 0.0}, spec, b);
  EXPECT_GE(obs.Margin(p.x(), p.y()), 0.0);
  EXPECT_LT(std::hypot(p.x() - 1.0, p.y()), 0.35);
  EXPECT_TRUE(InReachableSet(pose, {1.0, 0.5}, b));
  EXPECT_FALSE(InReachableSet(pose, {1.0, 1.5}, b));   // outside the +-45 deg sector
  EXPECT_FALSE(InReachableSet(pose, {2.2, 0.0}, b));   // beyond (n_h + 1) w_h = 2.1 m
}

// Sect. 4.3.2 with unicycle robots: GPP + LPP every 0.1 s, Kanayama tracking
// of the local plan, for the thesis's second and third robots (gamma_d = 45
// and 90 deg). Returns the arrival times (-1: not within 8 cm by 26 s).
std::vector<double> RunMovingTarget(std::uint64_t seed) {
  const experiments::PlanProblem arena =
      experiments::LoadPlanProblem(MRSIM_SOURCE_DIR "/experiments/problems/urban13_min_time.json");
  const CostSpec base = arena.problem.cost;
  const std::vector<MovingTargetGoal> goals = {{20.0, 45 * kDeg}, {20.0, 90 * kDeg}};
  MovingTargetPlanner planner(MovingTargetOptions{}, base, goals, seed);
  std::vector<Pose2> robots = {{-1.10, -0.90, 0.6}, {-0.80, -0.80, 0.6}};
  const int n = 2;
  Eigen::Vector2d target(1.0, 1.0);
  const Eigen::Vector2d tv(-0.043, 0.0);
  const double dt = 0.1, arrive_r = 0.08;
  KanayamaGains k;
  std::vector<double> arrival(n, -1);
  for (int step = 0; step < 260; ++step) {
    const double t = step * dt;
    std::vector<bool> active(n);
    for (int i = 0; i < n; ++i) active[i] = arrival[i] < 0;
    if (std::none_of(active.begin(), active.end(), [](bool b) { return b; })) break;
    const auto plans = planner.Step(t, robots, {target, tv}, &active);
    for (int i = 0; i < n; ++i) {
      if (!active[i]) continue;
      EXPECT_TRUE(plans[i].planned);
      const PathReference ref(plans[i].local.info);
      for (int sub = 1; sub <= 10; ++sub) {  // track the local plan for one period
        const DesiredState d = ref.At(t + sub * dt / 10);
        const Eigen::Vector2d u = KanayamaControl(robots[i], d, k);
        robots[i] = IntegrateUnicycle(robots[i], u(0), u(1), dt / 10);
      }
    }
    target += tv * dt;
    for (int i = 0; i < n; ++i)
      if (active[i] && std::hypot(robots[i].x - target.x(), robots[i].y - target.y()) < arrive_r) arrival[i] = t + dt;
  }
  return arrival;
}

// The loop is chaotic (every step re-plans with fresh random draws), so
// measure it over seeds: in most runs both robots arrive within 1.5 s of
// t_d = 20 s. (Measured when written: 3 of 5 seeds; the full three-robot
// scenario, with the gamma_d = 0 robot, is the moving-target experiment.)
TEST(MovingTarget, RobotsReachTheMovingTargetNearTdInMostRuns) {
  int ok = 0;
  for (std::uint64_t seed = 11; seed <= 15; ++seed) {
    const std::vector<double> a = RunMovingTarget(seed);
    const bool on_time = std::all_of(a.begin(), a.end(), [](double t) { return t > 0 && std::abs(t - 20.0) <= 1.5; });
    ok += on_time ? 1 : 0;
  }
  EXPECT_GE(ok, 3);
}

}  // namespace
}  // namespace mrsim::planners
