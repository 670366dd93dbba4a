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
// and 90 deg). Returns the arrival times (-1: not within 8 cm, or 1 cm of the
// stand-off distance, by 26 s) and, through `replans`, how many times each
// robot planned anew.
std::vector<double> RunMovingTarget(std::uint64_t seed, const MovingTargetOptions& options, CostSpec base,
                                    std::vector<int>* replans = nullptr, double standoff_m = 0.0) {
  std::vector<MovingTargetGoal> goals = {{20.0, 45 * kDeg, standoff_m}, {20.0, 90 * kDeg, standoff_m}};
  MovingTargetPlanner planner(options, base, goals, seed);
  std::vector<Pose2> robots = {{-1.10, -0.90, 0.6}, {-0.80, -0.80, 0.6}};
  const int n = 2;
  if (replans) replans->assign(n, 0);
  Eigen::Vector2d target(1.0, 1.0);
  const Eigen::Vector2d tv(-0.043, 0.0);
  const double dt = 0.1, arrive_r = standoff_m > 0 ? standoff_m + 0.01 : 0.08;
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
      if (replans && plans[i].replanned) ++(*replans)[i];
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

// The cost borrows the problem's obstacle field: keep the problem alive.
CostSpec Urban13() {
  static const experiments::PlanProblem arena =
      experiments::LoadPlanProblem(MRSIM_SOURCE_DIR "/experiments/problems/urban13_min_time.json");
  return arena.problem.cost;
}

// The loop as printed is chaotic (every step re-plans with fresh random
// draws), so measure it over seeds: in most runs both robots arrive within
// 1.5 s of t_d = 20 s.
TEST(MovingTarget, RobotsReachTheMovingTargetNearTdInMostRuns) {
  int ok = 0;
  for (std::uint64_t seed = 11; seed <= 15; ++seed) {
    const std::vector<double> a = RunMovingTarget(seed, MovingTargetOptions{}, Urban13());
    const bool on_time = std::all_of(a.begin(), a.end(), [](double t) { return t > 0 && std::abs(t - 20.0) <= 1.5; });
    ok += on_time ? 1 : 0;
  }
  EXPECT_GE(ok, 3);
}

// mrsim's settings of `mrsim exp moving-target`: an agreed arrival time,
// committed approaches with the teammate risk, stand-off points 15 cm short
// of the target (two robots cannot share it). In urban13's denser streets
// the fast first phase can still lead a robot into a detour it cannot make
// up, so count: both robots arrive in every run, together (within 1 s) in
// nearly all (measured when written: 9 of 10), and once on track they stop
// taking new plans.
TEST(MovingTarget, CommittedApproachesArriveTogether) {
  MovingTargetOptions o;
  o.common_arrival_time = true;
  o.commit_drift_m = 0.03;
  o.risk_in_reach = true;
  CostSpec base = Urban13();
  base.weights.I_F = base.weights.I_A;
  base.weights.angle_nodes = 3;
  int together = 0;
  for (std::uint64_t seed = 11; seed <= 20; ++seed) {
    std::vector<int> replans;
    const std::vector<double> a = RunMovingTarget(seed, o, base, &replans, 0.15);
    EXPECT_GT(a[0], 0) << seed;
    EXPECT_GT(a[1], 0) << seed;
    together += a[0] > 0 && a[1] > 0 && std::abs(a[0] - a[1]) <= 1.0 ? 1 : 0;
    // 0.1 s steps until about t = 20 s: following every plan, a robot takes 200.
    for (int r : replans) EXPECT_LT(r, 100) << seed;
  }
  EXPECT_GE(together, 8);
}

TEST(MovingTarget, TeamAgreesOnTheLatestFirstGlobalArrivalTime) {
  MovingTargetOptions o;
  o.common_arrival_time = true;
  o.gpp.particles = o.lpp.particles = 20;
  o.gpp.iterations = o.lpp.iterations = 30;
  CostSpec base;
  base.v_max_mps = 0.13;
  base.w_max_radps = 135 * kDeg;
  // Robot 0 is 3 m away: at 0.13 m/s it cannot arrive before 23 s.
  const std::vector<MovingTargetGoal> goals = {{10.0, 0.0}, {12.0, 0.0}};
  MovingTargetPlanner planner(o, base, goals, 7);
  const std::vector<Pose2> robots = {{-3.0, 0.0, 0.0}, {-0.5, 0.2, 0.0}};
  const auto plans = planner.Step(0.0, robots, {{0.0, 0.0}, {0.0, 0.0}});
  const double agreed = planner.goals()[0].arrival_time_s;
  EXPECT_EQ(planner.goals()[1].arrival_time_s, agreed);
  EXPECT_GE(agreed, 3.0 / 0.13 - 1e-9);
  // The agreed time is the later global plan's terminal time, planned again with it.
  EXPECT_NEAR(std::max(plans[0].global.info.tf_s, plans[1].global.info.tf_s), agreed, 1.0);
  // Without the agreement each robot keeps its own t_d.
  MovingTargetPlanner own(MovingTargetOptions{}, base, goals, 7);
  own.Step(0.0, robots, {{0.0, 0.0}, {0.0, 0.0}});
  EXPECT_EQ(own.goals()[0].arrival_time_s, 10.0);
  EXPECT_EQ(own.goals()[1].arrival_time_s, 12.0);
}

TEST(MovingTarget, CommittedRobotKeepsItsPlanUntilItDrifts) {
  MovingTargetOptions o;
  o.commit_drift_m = 0.03;
  o.gpp.particles = o.lpp.particles = 20;
  o.gpp.iterations = o.lpp.iterations = 30;
  CostSpec base;
  base.v_max_mps = 0.13;
  base.w_max_radps = 135 * kDeg;
  MovingTargetPlanner planner(o, base, {{15.0, 0.0}}, 3);
  const TargetState still{{1.0, 0.0}, {0.0, 0.0}};
  const auto p0 = planner.Step(0.0, {{0.0, 0.0, 0.0}}, still);
  ASSERT_TRUE(p0[0].target_in_reach);  // 1 m straight ahead
  EXPECT_TRUE(p0[0].replanned);
  // On its reference one period later: the same plan, not planned again.
  const DesiredState d = PathReference(p0[0].local.info).At(0.5);
  const auto p1 = planner.Step(0.5, {{d.x, d.y, d.theta}}, still);
  EXPECT_FALSE(p1[0].replanned);
  EXPECT_EQ(p1[0].local.decision, p0[0].local.decision);
  // 5 cm off the reference: planned again from where it is.
  const DesiredState d2 = PathReference(p0[0].local.info).At(1.0);
  const auto p2 = planner.Step(1.0, {{d2.x, d2.y + 0.05, d2.theta}}, still);
  EXPECT_TRUE(p2[0].replanned);
  EXPECT_NEAR(p2[0].local.info.geometry.start.y(), d2.y + 0.05, 1e-9);
  // The target changes course: its predicted point moves, the robot re-plans.
  const DesiredState d3 = PathReference(p2[0].local.info).At(1.5);
  const auto p3 = planner.Step(1.5, {{d3.x, d3.y, d3.theta}}, {{1.0, 0.0}, {0.0, 0.02}});
  EXPECT_TRUE(p3[0].replanned);
}

}  // namespace
}  // namespace mrsim::planners
