// Dense path samples, the separation risk, the between-node obstacle check,
// best-of-N swarms and Dec-VMCPSO sweeps (planners/vmc.h, vmcpso.h,
// dec_vmcpso.h; docs/rendezvous.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "planners/dec_vmcpso.h"
#include "tests/planners/closest_approach.h"
#include "planners/error.h"
#include "planners/parallel.h"
#include "planners/team/rendezvous.h"

namespace mrsim::planners {
namespace {

using test_util::ClosestApproach;
using test_util::SmallSwarm;

// A dynamic vector from values (fixed-size temporaries trip GCC 12's
// -Warray-bounds inside Eigen's AVX loads).
Eigen::VectorXd V(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v(i++) = x;
  return v;
}

TEST(Lgl, InterpolationMatrixReproducesPolynomialsUpToDegreeN) {
  const Lgl lgl = MakeLgl(8);
  Eigen::VectorXd tau_out(7);
  tau_out << -1.0, -0.93, -0.4, 0.0, 0.123, 0.77, 1.0;
  const Eigen::MatrixXd E = InterpolationMatrix(lgl, tau_out);
  auto poly = [](double x) { return 0.3 - 1.7 * x + 0.5 * std::pow(x, 3) + 2.0 * std::pow(x, 8); };  // degree 8
  Eigen::VectorXd f(lgl.N + 1);
  for (int k = 0; k <= lgl.N; ++k) f(k) = poly(lgl.tau(k));
  const Eigen::VectorXd g = E * f;
  for (Eigen::Index m = 0; m < tau_out.size(); ++m) EXPECT_NEAR(g(m), poly(tau_out(m)), 1e-12) << tau_out(m);
  // Rows are partitions of unity (constants are reproduced).
  for (Eigen::Index m = 0; m < E.rows(); ++m) EXPECT_NEAR(E.row(m).sum(), 1.0, 1e-13);
}

TEST(TeammatePath, InterpolatesDenseSamplesAndClampsOutsideTheirSpan) {
  TeammatePath m;
  m.t = V({0.0, 10.0});
  m.x = V({0.0, 1.0});
  m.y = V({0.0, 0.0});
  EXPECT_NEAR(m.At(2.5).x(), 0.25, 1e-15);  // node interpolation
  m.dense_t0_s = 1.0;
  m.dense_dt_s = 0.5;
  m.dense_x = V({0.0, 1.0, 3.0});
  m.dense_y = V({0.0, -1.0, -1.0});
  EXPECT_NEAR(m.At(1.25).x(), 0.5, 1e-15);
  EXPECT_NEAR(m.At(1.75).x(), 2.0, 1e-15);
  EXPECT_NEAR(m.At(1.75).y(), -1.0, 1e-15);
  EXPECT_EQ(m.At(-4.0), Eigen::Vector2d(0.0, 0.0));   // at its start before it sets off
  EXPECT_EQ(m.At(40.0), Eigen::Vector2d(3.0, -1.0));  // at rest at its goal afterwards
}

// A straight path along y = 0 from x = -1 to 1 over 10 s (lambda = 1).
VmcPath StraightPath(const Lgl& lgl, VmcGeometry* g) {
  g->start = {-1.0, 0.0};
  g->goal = {1.0, 0.0};
  g->reference = {0.0, -5.0};
  VmcPath p;
  const Eigen::VectorXd lambda = Eigen::VectorXd::Ones(lgl.N + 1);
  EvaluateVmcPath(lgl, *g, lambda, 10.0, &p);
  const Eigen::VectorXd ld = DenseInterpolation(lgl) * lambda;
  EvaluateDensePositions(*g, ld.data(), &p);
  return p;
}

TEST(SeparationRisk, MatchesTheHingeAtTheDistanceOfEachInstant) {
  const Lgl lgl = MakeLgl(6);
  VmcGeometry g;
  const VmcPath p = StraightPath(lgl, &g);
  ASSERT_EQ(p.dense_x.size(), kDenseSamples);
  // Dense samples are uniform in time on the straight line: x = -1 + 2 h.
  for (int m = 0; m < kDenseSamples; ++m) EXPECT_NEAR(p.dense_x(m), -1.0 + 2.0 * m / (kDenseSamples - 1), 1e-12);
  // A teammate standing 5 cm beside the line at x = 0: only the samples
  // closer than 10 cm count, each max(0, 1/d - 1/0.1).
  TeammatePath still;
  still.t = V({0.0, 100.0});
  still.x = V({0.0, 0.0});
  still.y = V({0.05, 0.05});
  double expected = 0.0;
  for (int m = 0; m < kDenseSamples; ++m) {
    const double x = -1.0 + 2.0 * m / (kDenseSamples - 1);
    expected += std::max(0.0, 1.0 / std::hypot(x, 0.05) - 10.0);
  }
  EXPECT_GT(expected, 0.0);
  EXPECT_NEAR(SeparationRisk(p, still, 0.10), expected, 1e-9);
  // A teammate that moves alongside 20 cm away at the same speed: no risk;
  // the same teammate 20 cm away but 5 cm to the side of the path: 5 cm.
  TeammatePath beside;
  beside.t = V({0.0, 10.0});
  beside.x = V({-1.0, 1.0});
  beside.y = V({0.2, 0.2});
  EXPECT_EQ(SeparationRisk(p, beside, 0.10), 0.0);
  beside.y = V({0.05, 0.05});
  EXPECT_NEAR(SeparationRisk(p, beside, 0.10), kDenseSamples * (1.0 / 0.05 - 10.0), 1e-6);
  // A teammate crossing our line at x = 0: at t = 5 s it meets us there; at
  // t = 15 s, after we stopped at x = 1, it is 1 m away: separation is
  // between positions at the same time.
  TeammatePath crossing;
  crossing.t = V({0.0, 10.0});
  crossing.x = V({0.0, 0.0});
  crossing.y = V({-1.0, 1.0});
  double meet = 0.0;  // at sample m both are at distance |-1 + 2h| from the origin, h = m / 63
  for (int m = 0; m < kDenseSamples; ++m) {
    const double c = -1.0 + 2.0 * m / (kDenseSamples - 1);
    meet += std::max(0.0, 1.0 / std::max(1e-3, std::sqrt(2.0) * std::abs(c)) - 10.0);
  }
  EXPECT_GT(meet, 50.0);
  EXPECT_NEAR(SeparationRisk(p, crossing, 0.10), meet, 1e-9);
  crossing.t = V({10.0, 20.0});
  EXPECT_EQ(SeparationRisk(p, crossing, 0.10), 0.0);
}

// Every sample evaluated, as (4.29)'s separation variant reads: the
// reference SeparationRisk's skipping of provably far samples must match.
double BruteForceSeparation(const VmcPath& p, const TeammatePath& m, double sep) {
  const Eigen::Index M = p.dense_x.size();
  const double t0 = p.t(0), T = p.t(p.t.size() - 1) - p.t(0);
  double sum = 0.0;
  for (Eigen::Index k = 0; k < M; ++k) {
    const Eigen::Vector2d q = m.At(t0 + T * static_cast<double>(k) / static_cast<double>(M - 1));
    const double d = std::max(1e-3, std::hypot(p.dense_x(k) - q.x(), p.dense_y(k) - q.y()));
    sum += std::max(0.0, 1.0 / d - 1.0 / sep);
  }
  return sum;
}

TEST(SeparationRisk, SkippingFarSamplesGivesTheSumOfEverySampleBitForBit) {
  const Lgl lgl = MakeLgl(8);
  Rng rng(20261217);
  auto U = [&](double a, double b) { return a + (b - a) * rng.Uniform(); };
  int with_risk = 0;
  for (int trial = 0; trial < 400; ++trial) {
    // A wavy path in a 1 m square and a teammate that wanders through it,
    // given as nodes or as dense samples, moving or standing still.
    VmcGeometry g;
    g.start = {U(-0.5, 0.5), U(-0.5, 0.5)};
    g.goal = {U(-0.5, 0.5), U(-0.5, 0.5)};
    g.reference = DefaultReferencePoint(g.start, g.goal);
    Eigen::VectorXd lambda(lgl.N + 1);
    for (int k = 0; k <= lgl.N; ++k) lambda(k) = (k == 0 || k == lgl.N) ? 1.0 : U(0.7, 1.3);
    VmcPath p;
    EvaluateVmcPath(lgl, g, lambda, U(2.0, 20.0), &p);
    const Eigen::VectorXd ld = DenseInterpolation(lgl) * lambda;
    EvaluateDensePositions(g, ld.data(), &p);
    TeammatePath m;
    const int nodes = 2 + static_cast<int>(U(0.0, 6.0));
    m.t.resize(nodes);
    m.x.resize(nodes);
    m.y.resize(nodes);
    double t = U(-5.0, 10.0);
    const bool still = trial % 5 == 0;
    for (int k = 0; k < nodes; ++k) {
      m.t(k) = t;
      t += U(0.1, 5.0);
      m.x(k) = still ? 0.1 : U(-0.6, 0.6);
      m.y(k) = still ? -0.05 : U(-0.6, 0.6);
    }
    if (trial % 2 == 1) {  // dense samples every 0.05 s of the node polyline
      const int n = static_cast<int>(std::ceil((m.t(nodes - 1) - m.t(0)) / 0.05)) + 1;
      m.dense_t0_s = m.t(0);
      m.dense_dt_s = (m.t(nodes - 1) - m.t(0)) / (n - 1);
      m.dense_x.resize(n);
      m.dense_y.resize(n);
      for (int i = 0; i < n; ++i) {
        const double ti = m.t(0) + m.dense_dt_s * i;
        Eigen::Index k = 1;
        while (k < nodes - 1 && m.t(k) < ti) ++k;
        const double a = std::clamp((ti - m.t(k - 1)) / (m.t(k) - m.t(k - 1)), 0.0, 1.0);
        m.dense_x(i) = m.x(k - 1) + a * (m.x(k) - m.x(k - 1));
        m.dense_y(i) = m.y(k - 1) + a * (m.y(k) - m.y(k - 1));
      }
    }
    if (trial % 3 == 0) m.ComputeBounds();
    const double sep = U(0.02, 0.3);
    const double expected = BruteForceSeparation(p, m, sep);
    with_risk += expected > 0.0;
    EXPECT_EQ(SeparationRisk(p, m, sep), expected) << "trial " << trial;
  }
  EXPECT_GT(with_risk, 100);  // the cases exercise both near and far teammates
}

TEST(DenseObstacles, CatchAPathThatCutsAnObstacleBetweenItsNodes) {
  const Lgl lgl = MakeLgl(4);  // nodes at x = -1, -0.65, 0, 0.65, 1
  VmcGeometry g;
  const VmcPath p = StraightPath(lgl, &g);
  SafeRadiusObstacles obstacles;
  obstacles.Add({0.33, 0.0}, 0.1);  // between nodes 2 and 3, more than 0.3 m from both
  CostSpec spec;
  spec.v_max_mps = 1.0;  // the path runs at 0.2 m/s
  spec.obstacles = &obstacles;
  EXPECT_TRUE(CheckConstraints(p, spec).feasible());
  EXPECT_EQ(EvaluateCost(p, spec).obstacle, 0.0);
  spec.weights.dense_obstacles = true;
  EXPECT_FALSE(CheckConstraints(p, spec).feasible());
  EXPECT_LT(CheckConstraints(p, spec).min_margin_m, -0.09);  // a sample within 1 cm of the centre
  EXPECT_GT(EvaluateCost(p, spec).obstacle, 0.0);
}

std::vector<VmcpsoProblem> Swap(CostWeights::RiskModel model, double C0) {
  // Two robots swapping places on a line: their straight paths meet
  // head-on at the origin at t = 9 s.
  std::vector<VmcpsoProblem> team(2);
  team[0].start = {-0.9, 0.0};
  team[0].goal = {0.9, 0.0};
  team[1].start = {0.9, 0.02};
  team[1].goal = {-0.9, 0.02};
  for (VmcpsoProblem& p : team) {
    p.cost.v_max_mps = 0.13;
    p.cost.arrival_time_s = 18.0;
    p.cost.weights.C0 = C0;
    p.cost.weights.risk_model = model;
    p.cost.weights.separation_m = 0.10;
  }
  return team;
}

TEST(DecVmcpso, SeparationRiskKeepsTheSeparationAtEveryInstant) {
  const VmcpsoOptions o = SmallSwarm(16, 100, 120);
  // Without the term the plans meet on some seeds (the straight lines cross
  // 2 cm apart; the small swarm bends some out of the way by chance).
  double closest = 1.0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const auto plain = PlanDecVmcpso(Swap(CostWeights::RiskModel::kSeparation, 0.0), o, seed);
    closest = std::min(closest, ClosestApproach(plain[0], plain[1]));
  }
  EXPECT_LT(closest, 0.05);
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const auto sep = PlanDecVmcpso(Swap(CostWeights::RiskModel::kSeparation, 100.0), o, seed);
  // With it the second robot keeps ~10 cm at every instant (dense samples
  // every 0.3 s leave a few mm of slack), and both still arrive on time.
    EXPECT_GT(ClosestApproach(sep[0], sep[1]), 0.09) << "seed " << seed;
    for (const auto& r : sep) {
      EXPECT_TRUE(r.feasible()) << "seed " << seed;
      EXPECT_LT(std::abs(*r.t_err_s), 1.0) << "seed " << seed;
    }
  }
}

TEST(DecVmcpso, ExtraSweepsSeeEveryTeammateAndRepeat) {
  const VmcpsoOptions o = SmallSwarm(12, 60, 60);
  const auto team = Swap(CostWeights::RiskModel::kSeparation, 100.0);
  const auto a = PlanDecVmcpso(team, o, 9, 2), b = PlanDecVmcpso(team, o, 9, 2);
  ASSERT_EQ(a.size(), 2u);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].decision, b[i].decision);
  EXPECT_GT(ClosestApproach(a[0], a[1]), 0.09);
  EXPECT_THROW(PlanDecVmcpso(team, o, 9, 0), PlannerError);
}

// A small timed problem and a small swarm for the restart tests.
VmcpsoProblem RestartProblem() {
  VmcpsoProblem p;
  p.start = {-0.5, -0.5};
  p.goal = {0.5, 0.4};
  p.cost.arrival_time_s = 12.0;
  p.cost.arrival_heading_rad = std::numbers::pi / 2;
  return p;
}
VmcpsoOptions RestartOptions() {
  VmcpsoOptions o;
  o.nodes = 10;
  o.particles = 30;
  o.iterations = 40;
  return o;
}

TEST(Vmcpso, RestartsRunIndependentSwarmsAndKeepTheBest) {
  const VmcpsoProblem p = RestartProblem();
  VmcpsoOptions o = RestartOptions();
  Rng r1(4);
  const PlanResult one = PlanVmcpso(p, o, r1);
  o.restarts = 3;
  Rng r3(4), r3b(4);
  const PlanResult three = PlanVmcpso(p, o, r3), again = PlanVmcpso(p, o, r3b);
  EXPECT_EQ(three.evaluations, 3 * one.evaluations);
  EXPECT_EQ(three.decision, again.decision);
  EXPECT_NEAR(three.cost, EvaluateCost(three.path, p.cost).total(), 1e-9);  // the kept swarm's own J
  o.restarts = 0;
  Rng r0(4);
  EXPECT_THROW(PlanVmcpso(p, o, r0), PlannerError);
}

// The restarts run on `jobs` threads: the kept swarm, its J and the
// evaluation count are those of running them one after another.
TEST(Vmcpso, RestartsOnSeveralThreadsGiveTheSamePlan) {
  const VmcpsoProblem p = RestartProblem();
  VmcpsoOptions o = RestartOptions();
  o.restarts = 5;
  Rng r1(8);
  const PlanResult serial = PlanVmcpso(p, o, r1);
  o.jobs = 3;
  Rng r3(8);
  const PlanResult parallel = PlanVmcpso(p, o, r3);
  EXPECT_EQ(serial.decision, parallel.decision);
  EXPECT_EQ(serial.cost, parallel.cost);
  EXPECT_EQ(serial.evaluations, parallel.evaluations);
  EXPECT_EQ(serial.evaluations, 5L * 30 * 40);
  EXPECT_EQ(r1.NextU64(), r3.NextU64());  // the caller's stream advanced alike
  o.jobs = 0;
  Rng r0(8);
  EXPECT_THROW(PlanVmcpso(p, o, r0), PlannerError);
}

TEST(RendezvousTeam, AimsAtStandOffPointsOnTheArrivalHeadings) {
  std::vector<team::RendezvousRobot> robots(2);
  robots[0].target = robots[1].target = {1.0, 2.0};
  robots[0].arrival_heading_rad = std::numbers::pi;      // arrives moving west: stops east of the target
  robots[1].arrival_heading_rad = std::numbers::pi / 2;  // moving north: stops south of it
  team::RendezvousOptions o;
  o.standoff_m = 0.15;
  o.arrival_radius_m = 0.153;
  const team::RendezvousTeam t(robots, nullptr, o, 1);
  EXPECT_NEAR(t.goal(0).x(), 1.15, 1e-12);
  EXPECT_NEAR(t.goal(0).y(), 2.0, 1e-12);
  EXPECT_NEAR(t.goal(1).x(), 1.0, 1e-12);
  EXPECT_NEAR(t.goal(1).y(), 1.85, 1e-12);
  o.standoff_m = -0.1;
  EXPECT_THROW(team::RendezvousTeam(robots, nullptr, o, 1), PlannerError);
}

// Three robots crossing at the origin, and order-search options for them.
const Eigen::Vector2d kCrossingStarts[] = {{-0.8, 0.0}, {0.0, -0.8}, {-0.566, -0.566}};
team::RendezvousOptions OrderSearchOptions(int restarts) {
  team::RendezvousOptions o;
  o.vmcpso = test_util::SmallSwarm(8, 30, 30);
  o.vmcpso.restarts = restarts;
  o.weights.C0 = 100.0;
  o.weights.risk_model = CostWeights::RiskModel::kSeparation;
  o.weights.separation_m = 0.085;
  o.search_planning_order = true;
  return o;
}
std::vector<Pose2> CrossingPoses() {
  std::vector<Pose2> poses;
  for (const auto& s : kCrossingStarts) poses.push_back({s.x(), s.y(), std::atan2(-s.y(), -s.x())});
  return poses;
}

// The order search runs each plan's swarms on `jobs` threads; the chosen
// order and every plan are the same whatever the count.
TEST(RendezvousTeam, OrderSearchIsTheSameOnOneOrThreeThreads) {
  std::vector<team::RendezvousRobot> robots(3);
  for (int i = 0; i < 3; ++i) {
    robots[i].target = -kCrossingStarts[i];
    robots[i].arrival_time_s = 14.0;
  }
  team::RendezvousOptions o = OrderSearchOptions(3);
  const std::vector<Pose2> poses = CrossingPoses();
  team::RendezvousTeam one(robots, nullptr, o, 5);
  o.jobs = 3;
  team::RendezvousTeam three(robots, nullptr, o, 5);
  const auto c1 = one.Act(0.0, poses), c3 = three.Act(0.0, poses);
  EXPECT_EQ(one.planning_order(), three.planning_order());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(one.plans()[i].decision, three.plans()[i].decision) << i;
    EXPECT_EQ(c1[i].v_mps, c3[i].v_mps);
    EXPECT_EQ(c1[i].w_radps, c3[i].w_radps);
  }
  o.jobs = 0;
  EXPECT_THROW(team::RendezvousTeam(robots, nullptr, o, 5), PlannerError);
}

// The order search plans each common prefix of the orders once and stops an
// order whose partial total reaches the best so far: it must keep the order
// and plans of planning all six orders in full with PlanDecVmcpso (least
// total J, ties to the first order), computed here independently.
TEST(RendezvousTeam, OrderSearchKeepsTheOrderOfPlanningEveryOrderInFull) {
  const auto& starts = kCrossingStarts;
  for (std::uint64_t seed : {5u, 6u, 7u}) {
    std::vector<team::RendezvousRobot> robots(3);
    for (int i = 0; i < 3; ++i) {
      robots[i].target = -starts[i];
      robots[i].arrival_time_s = 14.0;
      robots[i].arrival_heading_rad = std::atan2(-starts[i].y(), -starts[i].x());
    }
    const team::RendezvousOptions o = OrderSearchOptions(2);
    const std::vector<Pose2> poses = CrossingPoses();
    team::RendezvousTeam t(robots, nullptr, o, seed);
    t.Act(0.0, poses);

    // Each robot's problem as the team states it (docs/rendezvous.md).
    std::vector<VmcpsoProblem> problems(3);
    for (int i = 0; i < 3; ++i) {
      VmcpsoProblem& p = problems[i];
      p.start = starts[i];
      p.goal = t.goal(i);
      p.cost.v_max_mps = robots[i].v_max_mps;
      p.cost.w_max_radps = robots[i].w_max_radps;
      p.cost.weights = o.weights;
      p.cost.arrival_time_s = robots[i].arrival_time_s;
      p.cost.arrival_heading_rad = robots[i].arrival_heading_rad;
    }
    const std::uint64_t round_seed = Rng::Derive(seed, {0}).NextU64();  // the first planning round's stream
    std::vector<int> perm = {0, 1, 2}, best_order;
    std::vector<PlanResult> best_plans(3);
    double best = std::numeric_limits<double>::infinity();
    std::vector<double> totals;
    do {
      std::vector<VmcpsoProblem> ps;
      for (int i : perm) ps.push_back(problems[i]);
      const std::vector<PlanResult> r = PlanDecVmcpso(ps, o.vmcpso, round_seed, 1);
      double total = 0.0;
      for (const PlanResult& x : r) total += x.cost;
      totals.push_back(total);
      if (total < best) {
        best = total;
        best_order = perm;
        for (size_t a = 0; a < 3; ++a) best_plans[perm[a]] = r[a];
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
    EXPECT_EQ(t.planning_order(), best_order) << seed;
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(t.plans()[i].decision, best_plans[i].decision) << seed << " robot " << i;
      EXPECT_EQ(t.plans()[i].cost, best_plans[i].cost) << seed << " robot " << i;
    }
    // The orders differ in total J, so the choice is a real one.
    EXPECT_GT(*std::max_element(totals.begin(), totals.end()), *std::min_element(totals.begin(), totals.end()));
  }
}

TEST(ParallelFor, RunsEveryTaskOnceAndRethrowsTheLowestFailure) {
  std::vector<int> hits(100, 0);
  ParallelFor(100, 4, [&](long t, int worker) {
    EXPECT_GE(worker, 0);
    EXPECT_LT(worker, 4);
    ++hits[t];  // each slot is written by one task only
  });
  for (int h : hits) EXPECT_EQ(h, 1);
  try {
    ParallelFor(10, 3, [](long t, int) {
      if (t == 7 || t == 4) throw PlannerError("task " + std::to_string(t));
    });
    FAIL() << "no exception";
  } catch (const PlannerError& e) {
    EXPECT_STREQ(e.what(), "task 4");
  }
  ParallelFor(0, 2, [](long, int) { FAIL(); });
}

}  // namespace
}  // namespace mrsim::planners
