#include "planners/vmcpso.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "experiments/plan_problem.h"
#include "planners/error.h"

namespace mrsim::planners {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// The thesis arena with Algorithm 5 as printed (the file sets Table 4.1's
// S = 200; mrsim plan's polish and grid-path guess are turned off).
experiments::PlanProblem Arena() {
  experiments::PlanProblem p = experiments::LoadPlanProblem(MRSIM_SOURCE_DIR "/experiments/problems/urban13_min_time.json");
  p.options.polish_iterations = 0;
  p.options.path_guess = false;
  return p;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Thesis arena, Table 4.1 parameters, cost (4.28): minimum time.
TEST(Vmcpso, MinimumTimeOnTheThesisArenaIsFeasibleAndShort) {
  experiments::PlanProblem a = Arena();
  const double straight = (a.problem.goal - a.problem.start).norm() / a.problem.cost.v_max_mps;  // 18.5 s
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Rng rng(seed);
    const PlanResult r = PlanVmcpso(a.problem, a.options, rng);
    EXPECT_TRUE(r.feasible()) << "seed " << seed;
    EXPECT_GE(r.info.tf_s, straight);
    EXPECT_LT(r.info.tf_s, 1.15 * straight) << "seed " << seed;
    EXPECT_NEAR(r.cost, r.info.tf_s, 1e-9);  // feasible: J is the time alone
    EXPECT_EQ(r.iterations, 150);
    EXPECT_EQ(r.evaluations, 150 * 200);
    // The path starts at the start and ends at the goal (lambda_0 = lambda_N = 1).
    EXPECT_NEAR(r.path.x(0), -0.8, 1e-12);
    EXPECT_NEAR(r.path.y(24), 0.9, 1e-12);
  }
}

// Table 4.2: t_d in {20, 25, 30} s x gamma_d in {0, 45, 90} deg, cost (4.31).
// Two bounds per cell on the medians over seeds 1-5: the thesis's J (mrsim
// must still beat its optimiser), and mrsim's own medians of J and planned
// |t_err| as docs/vmcpso_table.md documents them (same seeds, same
// settings) with a margin of 50 % (+ 5 ms for |t_err|, whose documented
// values are down to 0.3 ms) for round-off on other CPUs: a cost regression
// of that size fails in every cell.
TEST(Vmcpso, TerminalTimeAndAngleCasesOfTable42) {
  const double td[] = {20, 25, 30}, gd[] = {0, 45, 90};
  const double thesis_J[3][3] = {{3.2251, 3.8580, 4.6457}, {9.5107, 7.5441, 10.5731}, {1.7508, 2.1583, 3.4264}};
  const double readme_J[3][3] = {{1.320, 0.158, 0.123}, {0.047, 0.027, 0.032}, {0.618, 0.079, 0.142}};
  const double readme_terr[3][3] = {
      {1.008, 0.0008485, 0.0002676}, {0.0007855, 0.001636, 0.0004507}, {0.3475, 0.002707, 0.002623}};
  for (int i = 0; i < 3; ++i) {      // gamma
    for (int j = 0; j < 3; ++j) {    // t_d
      experiments::PlanProblem a = Arena();
      a.problem.reference_point.reset();  // heading-aware default
      a.problem.cost.arrival_time_s = td[j];
      a.problem.cost.arrival_heading_rad = gd[i] * kDeg;
      std::vector<double> J, terr;
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        Rng rng(seed);
        const PlanResult r = PlanVmcpso(a.problem, a.options, rng);
        EXPECT_TRUE(r.feasible()) << "t_d " << td[j] << " gamma " << gd[i] << " seed " << seed;
        J.push_back(r.cost);
        terr.push_back(std::abs(*r.t_err_s));
      }
      const std::string where = "t_d " + std::to_string(td[j]) + " gamma " + std::to_string(gd[i]);
      EXPECT_LT(Median(J), thesis_J[i][j]) << where;
      EXPECT_LE(Median(J), 1.5 * readme_J[i][j]) << where;
      // At t_d = 20 s an arrival from due west or south needs more than the
      // 1.5 s of slack the straight line leaves: the optimum of (4.31) arrives
      // a fraction of a second late rather than pay 10/rad of heading error.
      EXPECT_LE(Median(terr), 1.5 * readme_terr[i][j] + 0.005) << where;
    }
  }
}

// The pinned nodes of exact terminal conditions, checked from their
// definition: node k is on the ray from x_r through the prey's position at
// t_k and on the approach line behind the goal, nearer the goal as k grows.
TEST(Vmcpso, ApproachLineLambdasPutTheLastNodesOnTheApproachLine) {
  const Lgl lgl = MakeLgl(24);
  VmcGeometry g;
  g.start = {-0.8, -0.8};
  g.goal = {0.9, 0.9};
  for (double gamma_deg : {0.0, 45.0, 90.0, -30.0}) {
    const double gamma = gamma_deg * kDeg;
    g.reference = HeadingReferencePoint(g.start, g.goal, gamma);
    const auto lam = ApproachLineLambdas(lgl, g, gamma, 5);
    ASSERT_TRUE(lam.has_value()) << gamma_deg;
    ASSERT_EQ(lam->size(), 5);
    const Eigen::Vector2d d(std::cos(gamma), std::sin(gamma));
    double prev = std::numeric_limits<double>::infinity();
    for (int j = 0; j < 5; ++j) {
      const int k = 19 + j;
      const double h = 0.5 * (lgl.tau(k) + 1.0);
      const Eigen::Vector2d prey = g.start + h * (g.goal - g.start);
      const Eigen::Vector2d x = g.reference + (*lam)(j) * (prey - g.reference);
      const Eigen::Vector2d to_goal = g.goal - x;
      EXPECT_NEAR(to_goal.x() * d.y() - to_goal.y() * d.x(), 0.0, 1e-12) << gamma_deg << " node " << k;
      EXPECT_GT(to_goal.dot(d), 0.0) << gamma_deg << " node " << k;
      EXPECT_LT(to_goal.norm(), prev) << gamma_deg << " node " << k;
      prev = to_goal.norm();
    }
  }
  // Arriving back towards the start: the rays cross the approach line
  // ahead of the goal, so there are no such nodes.
  g.reference = DefaultReferencePoint(g.start, g.goal);
  EXPECT_FALSE(ApproachLineLambdas(lgl, g, -135.0 * kDeg, 5).has_value());
  EXPECT_THROW(ApproachLineLambdas(lgl, g, 0.0, 0), PlannerError);
  EXPECT_THROW(ApproachLineLambdas(lgl, g, 0.0, 24), PlannerError);
}

// With exact terminal conditions the plan of a Table 4.2 cell arrives at t_d
// exactly, its last chords point along gamma_d to rounding, and the swarm
// stops as soon as it has such a path clear of the obstacles.
TEST(Vmcpso, ExactTerminalConditionsMeetTdAndGammaD) {
  for (double gamma_deg : {0.0, 45.0, 90.0}) {
    experiments::PlanProblem a = Arena();
    a.problem.reference_point.reset();
    a.problem.cost.arrival_time_s = 30.0;
    a.problem.cost.arrival_heading_rad = gamma_deg * kDeg;
    a.options.exact_terminal = true;
    a.options.stop_cost = 1e-9;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      Rng rng(seed);
      const PlanResult r = PlanVmcpso(a.problem, a.options, rng);
      const std::string where = "gamma " + std::to_string(gamma_deg) + " seed " + std::to_string(seed);
      EXPECT_TRUE(r.feasible()) << where;
      EXPECT_LT(r.cost, 1e-9) << where;
      EXPECT_EQ(*r.t_err_s, 0.0) << where;
      EXPECT_LT(r.iterations, 150) << where;
      // Chords from the last five nodes to the goal, from the path itself.
      const Eigen::Index N = r.path.x.size() - 1;
      for (Eigen::Index k = N - 5; k < N; ++k) {
        const double chord = std::atan2(r.path.y(N) - r.path.y(k), r.path.x(N) - r.path.x(k));
        EXPECT_NEAR(WrapAngle(chord - gamma_deg * kDeg), 0.0, 1e-10) << where << " node " << k;
      }
      // The returned decision is a warm start that reproduces the plan.
      VmcpsoOptions once = a.options;
      once.iterations = 1;
      once.path_guess = false;
      VmcpsoProblem warm = a.problem;
      warm.initial_guesses = {r.decision};
      Rng rng2(seed + 100);
      const PlanResult again = PlanVmcpso(warm, once, rng2);
      EXPECT_EQ(again.cost, r.cost) << where;
      EXPECT_EQ(again.info.lambda, r.info.lambda) << where;
    }
  }
}

// The plans of one problem under two option sets, each from a stream of seed.
std::pair<PlanResult, PlanResult> PlanBothFromOneSeed(const VmcpsoProblem& p, const VmcpsoOptions& a,
                                                      const VmcpsoOptions& b, std::uint64_t seed) {
  Rng ra(seed), rb(seed);
  PlanResult x = PlanVmcpso(p, a, ra);
  return {std::move(x), PlanVmcpso(p, b, rb)};
}

// The local swarm runs only when the pinned searches fail (t_d = 20 s with
// gamma_d = 0: no path meets both conditions; t_d = 25 s: every seed finds
// one), adds its work, and never returns a worse plan than the one before it.
TEST(Vmcpso, TheLocalSwarmRunsOnlyAfterTheFullSearchAndNeverLosesGround) {
  for (double td : {20.0, 25.0}) {
    experiments::PlanProblem a = Arena();
    a.problem.reference_point.reset();
    a.problem.cost.arrival_time_s = td;
    a.problem.cost.arrival_heading_rad = 0.0;
    a.options.exact_terminal = true;
    a.options.stop_cost = 1e-9;
    a.options.particles = 60;
    a.options.iterations = 40;
    a.options.polish_iterations = 10;
    a.options.pinned_attempts = 2;
    a.options.fallback_restarts = 1;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      VmcpsoOptions plain = a.options, local = a.options;
      plain.local_iterations = 0;
      local.local_iterations = 30;
      const auto [x, y] = PlanBothFromOneSeed(a.problem, plain, local, seed);
      const std::string where = "t_d " + std::to_string(td) + " seed " + std::to_string(seed);
      if (x.cost <= 1e-9) {
        EXPECT_EQ(y.evaluations, x.evaluations) << where;
        EXPECT_EQ(y.info.lambda, x.info.lambda) << where;
      } else {
        EXPECT_GE(y.evaluations, x.evaluations + 60L * 30) << where;
        EXPECT_LE(y.cost, x.cost) << where;
        // The plan is what its path costs.
        EXPECT_NEAR(EvaluateCost(y.path, a.problem.cost).total(), y.cost, 1e-9 * (1 + y.cost)) << where;
      }
      if (td == 20.0) {
        EXPECT_GT(x.cost, 1e-9) << where;  // the case this test is for
      }
    }
  }
  experiments::PlanProblem a = Arena();
  VmcpsoOptions bad = a.options;
  bad.local_iterations = -1;
  Rng rng(1);
  EXPECT_THROW(PlanVmcpso(a.problem, bad, rng), PlannerError);
  bad.local_iterations = 10;
  bad.local_width = 0.0;
  EXPECT_THROW(PlanVmcpso(a.problem, bad, rng), PlannerError);
  bad.local_width = NAN;
  EXPECT_THROW(PlanVmcpso(a.problem, bad, rng), PlannerError);
}

// Restarts with a stop cost run in rounds of two whatever the thread count:
// one and two threads give the same plan, and a round that reaches the stop
// cost is the last.
TEST(Vmcpso, RestartsWithAStopCostDoNotDependOnTheThreads) {
  experiments::PlanProblem a = Arena();
  a.problem.reference_point.reset();
  a.problem.cost.arrival_time_s = 25.0;
  a.problem.cost.arrival_heading_rad = 45.0 * kDeg;
  a.options.exact_terminal = true;
  a.options.stop_cost = 1e-9;
  a.options.restarts = 4;
  a.options.path_guess = false;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    VmcpsoOptions one = a.options, two = a.options;
    one.jobs = 1;
    two.jobs = 2;
    const auto [x, y] = PlanBothFromOneSeed(a.problem, one, two, seed);
    EXPECT_EQ(x.info.lambda, y.info.lambda) << seed;
    EXPECT_EQ(x.cost, y.cost) << seed;
    EXPECT_EQ(x.evaluations, y.evaluations) << seed;
    EXPECT_LE(x.cost, 1e-9) << seed;
    // Stopped after the first round: the plan and the work of two restarts
    // (the same two streams).
    VmcpsoOptions first = one;
    first.restarts = 2;
    Rng r3(seed);
    const PlanResult z = PlanVmcpso(a.problem, first, r3);
    EXPECT_EQ(x.info.lambda, z.info.lambda) << seed;
    EXPECT_EQ(x.evaluations, z.evaluations) << seed;
  }
}

// Where nothing can be pinned (minimum time; an arrival heading whose rays
// cross the approach line ahead of the goal) the option changes nothing.
TEST(Vmcpso, ExactTerminalConditionsLeaveOtherProblemsAlone) {
  experiments::PlanProblem a = Arena();
  a.options.iterations = 30;
  // 0: minimum time; 1: gamma_d whose rays cross ahead of the goal; 2: a
  // start-heading term, which keeps J above 0 on every path (no stop).
  for (int c : {0, 1, 2}) {
    const bool backwards = c == 1;
    VmcpsoProblem p = a.problem;
    if (backwards) {
      p.cost.arrival_time_s = 30.0;
      p.cost.arrival_heading_rad = -135.0 * kDeg;
      p.reference_point = DefaultReferencePoint(p.start, p.goal);
    }
    if (c == 2) {
      p.reference_point.reset();
      p.cost.arrival_time_s = 25.0;
      p.cost.arrival_heading_rad = 45.0 * kDeg;
      p.cost.start_heading_rad = 10.0 * kDeg;
    }
    VmcpsoOptions on = a.options, off = a.options;
    on.exact_terminal = true;
    off.exact_terminal = false;
    Rng r1(5), r2(5);
    const PlanResult x = PlanVmcpso(p, on, r1), y = PlanVmcpso(p, off, r2);
    EXPECT_EQ(x.info.lambda, y.info.lambda) << c;
    EXPECT_EQ(x.cost, y.cost) << c;
    EXPECT_EQ(x.evaluations, y.evaluations) << c;
  }
}

TEST(Vmcpso, SameSeedSamePlan) {
  experiments::PlanProblem a = Arena();
  a.options.iterations = 40;
  Rng r1(3), r2(3), r3(4);
  const PlanResult p1 = PlanVmcpso(a.problem, a.options, r1);
  const PlanResult p2 = PlanVmcpso(a.problem, a.options, r2);
  const PlanResult p3 = PlanVmcpso(a.problem, a.options, r3);
  EXPECT_EQ(p1.info.lambda, p2.info.lambda);
  EXPECT_EQ(p1.info.tf_s, p2.info.tf_s);
  EXPECT_EQ(p1.cost_history, p2.cost_history);
  EXPECT_NE(p1.info.lambda, p3.info.lambda);
}

TEST(Vmcpso, NodeCoordinatesAlsoSolveAnOpenProblem) {
  VmcpsoProblem p;
  p.start = {0, 0};
  p.goal = {1, 0};
  p.cost.v_max_mps = 0.1;
  VmcpsoOptions o;
  o.nodes = 10;
  o.particles = 60;
  o.iterations = 200;
  o.harmonic_coordinates = false;
  Rng rng(1);
  const PlanResult r = PlanVmcpso(p, o, rng);
  EXPECT_TRUE(r.feasible());
  EXPECT_LT(r.info.tf_s, 10.5);  // straight line at 0.1 m/s: 10 s
}

TEST(Vmcpso, HarmonicBasisIsAChangeOfVariables) {
  for (int N : {4, 9, 24}) {
    const Lgl lgl = MakeLgl(N);
    const Eigen::MatrixXd B = HarmonicBasis(lgl);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(B);
    const auto s = svd.singularValues();
    EXPECT_GT(s(s.size() - 1), 1e-6 * s(0)) << "N=" << N;  // invertible
  }
}

TEST(Vmcpso, HarmonicInitialisationFollowsEq422) {
  const Lgl lgl = MakeLgl(12);
  Rng rng(5);
  const Eigen::MatrixXd L = HarmonicInitialLambdas(lgl, 50, 3, 0.2, rng);
  ASSERT_EQ(L.rows(), 11);
  // Each column minus one lies in the span of sin(m pi w_{0:k}/w_{0:N}), m = 1..3.
  Eigen::MatrixXd S(11, 3);
  double acc = lgl.weights(0);
  for (int k = 1; k < 12; ++k) {
    acc += lgl.weights(k);
    for (int m = 1; m <= 3; ++m) S(k - 1, m - 1) = std::sin(m * std::numbers::pi * acc / 2.0);
  }
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd d = L.col(s).array() - 1.0;
    const Eigen::VectorXd c = S.colPivHouseholderQr().solve(d);
    EXPECT_LT((S * c - d).norm(), 1e-12);
    EXPECT_LE(c.cwiseAbs().maxCoeff(), 0.2 + 1e-12);  // r in [-1, 1] times A
  }
}

// The swarm cost (one matrix product for all particles, then (4.16)-(4.31))
// against the path built node by node: lambda_k = 1 + sum_m c_m sin(m pi h_k),
// h_k = (tau_k + 1) / 2, lambda_0 = lambda_N = 1, then EvaluateVmcPath, the
// final-time repair and EvaluateCost.
// A small problem (N = 6) for the batch tests: one obstacle, t_d = 14 s,
// gamma_d = 0.3 rad.
struct SmallBatchProblem {
  static constexpr int N = 6;
  Lgl lgl = MakeLgl(N);
  VmcGeometry g;
  SafeRadiusObstacles obs;
  CostSpec spec;
  explicit SmallBatchProblem(double t0_s) {
    g.start = {0, 0};
    g.goal = {1, 0.5};
    g.reference = {1.5, -2};
    g.t0_s = t0_s;
    obs.Add({0.5, 0.3}, 0.15);
    spec.v_max_mps = 0.1;
    spec.w_max_radps = 0.5;
    spec.arrival_time_s = 14.0;
    spec.arrival_heading_rad = 0.3;
    spec.obstacles = &obs;
  }
  // Three decisions in harmonic coordinates; t_f too fast (repaired), about
  // right, slow.
  static Eigen::MatrixXd ThreeParticles() {
    Eigen::MatrixXd X(N, 3);
    X << 0.02, -0.05, 0.0,  //
        -0.03, 0.01, 0.04,  //
        0.01, 0.0, -0.02,   //
        0.0, 0.02, 0.01,    //
        0.005, -0.01, 0.0,  //
        9.0, 15.0, 30.0;
    return X;
  }
};

TEST(VmcBatchCost, EqualsTheCostOfThePathBuiltNodeByNode) {
  SmallBatchProblem sp(1.0);
  constexpr int N = SmallBatchProblem::N;
  auto& [lgl, g, obs, spec] = sp;
  spec.start_heading_rad = -0.2;
  const Eigen::MatrixXd X = SmallBatchProblem::ThreeParticles();
  for (bool repair : {false, true}) {
    VmcBatchCost batch(lgl, g, spec, repair, HarmonicBasis(lgl));
    Eigen::VectorXd J(3);
    batch(X, J);
    for (int s = 0; s < 3; ++s) {
      Eigen::VectorXd lambda = Eigen::VectorXd::Ones(N + 1);
      for (int k = 1; k < N; ++k)
        for (int m = 1; m < N; ++m) lambda(k) += X(m - 1, s) * std::sin(m * std::numbers::pi * (lgl.tau(k) + 1) / 2);
      VmcPath p;
      EvaluateVmcPath(lgl, g, lambda, X(N - 1, s), &p);
      if (repair) RepairFinalTime(&p, g.t0_s, spec.v_max_mps, spec.w_max_radps);
      const double want = EvaluateCost(p, spec).total();
      EXPECT_NEAR(J(s), want, 1e-9 * std::max(1.0, std::abs(want))) << "particle " << s << " repair " << repair;
      Eigen::VectorXd decoded;
      double tf = 0;
      VmcPath dp;
      batch.Decode(X.col(s), &decoded, &tf, &dp);
      EXPECT_LT((decoded - lambda).cwiseAbs().maxCoeff(), 1e-14);
      EXPECT_NEAR(tf, p.t(N), 1e-12);
    }
    if (repair) {
      VmcPath p;
      EvaluateVmcPath(lgl, g, Eigen::VectorXd::Ones(N + 1), 9.0, &p);
      EXPECT_GT(RepairFinalTime(&p, g.t0_s, spec.v_max_mps, spec.w_max_radps), 1.0);  // particle 0 was too fast
    }
  }
}

// The smoothed repair (SetRepairSmoothing): without t_d, J's time term is
// T_r itself, so J_kappa - J is the log-sum-exp's excess over the maximum,
// which lies in [0, log(2N + 3) / beta] with beta = kappa / T.
TEST(VmcBatchCost, SmoothedRepairLiesWithinTheLogSumExpBoundAboveTheRepair) {
  SmallBatchProblem sp(1.0);
  constexpr int N = SmallBatchProblem::N;
  auto& [lgl, g, obs, spec] = sp;
  spec.arrival_time_s.reset();
  const Eigen::MatrixXd X = SmallBatchProblem::ThreeParticles();
  VmcBatchCost batch(lgl, g, spec, /*repair_final_time=*/true, HarmonicBasis(lgl));
  Eigen::VectorXd J(3), Js(3);
  batch(X, J);
  for (double kappa : {30.0, 300.0, 3000.0, 3e7}) {
    batch.SetRepairSmoothing(kappa);
    batch(X, Js);
    for (int s = 0; s < 3; ++s) {
      const double T = X(N - 1, s) - g.t0_s;
      const double bound = std::log(2.0 * N + 3.0) * T / kappa;
      EXPECT_GE(Js(s) - J(s), -1e-9) << kappa << " " << s;
      EXPECT_LE(Js(s) - J(s), bound + 1e-9) << kappa << " " << s;
    }
  }
  // And above: every one of the other 2N + 2 terms adds at least
  // e^(-beta T_r) >= e^(-beta J) to the sum (the ratios are >= 0 and the
  // time term T_r <= J), so with kappa = 1 the excess is at least
  // (1 / beta) log(1 + (2N + 2) e^(-beta J)), seconds here.
  batch.SetRepairSmoothing(1.0);
  batch(X, Js);
  for (int s = 0; s < 3; ++s) {
    const double beta = 1.0 / (X(N - 1, s) - g.t0_s);
    EXPECT_GE(Js(s) - J(s), std::log(1.0 + (2.0 * N + 2.0) * std::exp(-beta * J(s))) / beta - 1e-9) << s;
  }
  batch.SetRepairSmoothing(0.0);
  batch(X, Js);
  EXPECT_EQ(Js, J);
  EXPECT_THROW(batch.SetRepairSmoothing(-1.0), PlannerError);
  EXPECT_THROW(batch.SetRepairSmoothing(std::numeric_limits<double>::quiet_NaN()), PlannerError);
  VmcBatchCost no_repair(lgl, g, spec, /*repair_final_time=*/false, HarmonicBasis(lgl));
  EXPECT_THROW(no_repair.SetRepairSmoothing(300.0), PlannerError);
}

// SlidePolishDecision on a path whose node 2 sits 0.5 mm outside a safe
// radius: J never rises, the true cost of the result is what it reports
// (no smoothing left on), and every node that touched a safe radius at the
// start keeps its lambda (its clearance depends on lambda alone).
TEST(SlidePolish, KeepsTheTouchingNodesAndLowersJ) {
  for (bool harmonic : {false, true}) {
    SmallBatchProblem sp(0.0);
    constexpr int N = SmallBatchProblem::N;
    auto& [lgl, g, obs0, spec] = sp;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(N);  // lambda = 1: the prey line
    x(N - 1) = 20.0;                               // late for t_d = 14 s
    VmcPath p0;
    EvaluateVmcPath(lgl, g, Eigen::VectorXd::Ones(N + 1), x(N - 1), &p0);
    SafeRadiusObstacles obs;
    obs.Add({p0.x(2), p0.y(2) + 0.1005}, 0.1);
    spec.obstacles = &obs;
    const Eigen::MatrixXd basis = harmonic ? HarmonicBasis(lgl) : Eigen::MatrixXd();
    VmcBatchCost batch(lgl, g, spec, /*repair_final_time=*/true, basis);
    Eigen::VectorXd lb = Eigen::VectorXd::Constant(N, -0.5), ub = Eigen::VectorXd::Constant(N, 0.5);
    lb(N - 1) = 5.0;
    ub(N - 1) = 40.0;
    Eigen::VectorXd J0(1);
    batch(x, J0);
    Eigen::VectorXd lam0;
    double tf0 = 0;
    VmcPath start;
    batch.Decode(x, &lam0, &tf0, &start);
    std::vector<int> touching;
    for (int k = 1; k < N; ++k)
      if (obs.Margin(start.x(k), start.y(k)) < 2e-3) touching.push_back(k);
    ASSERT_FALSE(touching.empty());
    EXPECT_NEAR(obs.Margin(start.x(2), start.y(2)), 5e-4, 1e-9);
    double J = J0(0);
    long evals = 0;
    Rng rng(5);
    SlidePolishDecision(batch, obs, lb, ub, 30, &rng, &x, &J, &evals);
    EXPECT_LT(J, J0(0) - 1e-3) << harmonic;
    EXPECT_GT(evals, 0);
    Eigen::VectorXd Jx(1);
    batch(x, Jx);
    EXPECT_NEAR(Jx(0), J, 1e-12 * std::max(1.0, J));
    Eigen::VectorXd lam;
    double tf = 0;
    VmcPath end;
    batch.Decode(x, &lam, &tf, &end);
    for (int k : touching) EXPECT_NEAR(lam(k), lam0(k), 1e-9) << "node " << k << " harmonic " << harmonic;
    EXPECT_GT((lam - lam0).cwiseAbs().maxCoeff(), 1e-6);  // the others moved
    EXPECT_THROW(SlidePolishDecision(batch, obs, lb.head(N - 1), ub, 30, &rng, &x, &J, &evals),
                 PlannerError);
  }
}

// Pinned nodes (exact terminal conditions) through the batch: in harmonic
// and node coordinates, with the dense samples, the batch's J and path equal
// those of the PCP vector built by hand with the pinned values put in.
TEST(VmcBatchCost, PinnedNodesEqualThePathBuiltWithThemPutIn) {
  SmallBatchProblem sp(0.0);
  constexpr int N = SmallBatchProblem::N;
  auto& [lgl, g, obs, spec] = sp;
  spec.weights.dense_obstacles = true;  // the dense rows carry the pins' offset too
  const std::vector<std::pair<int, double>> pins{{4, 1.03}, {5, 0.99}};
  Eigen::MatrixXd X(N, 2);
  X << 0.02, -0.05,  //
      -0.03, 0.01,   //
      0.01, 0.0,     //
      0.0, 0.02,     //
      0.005, -0.01,  //
      15.0, 18.0;
  for (bool harmonic : {true, false}) {
    VmcBatchCost batch(lgl, g, spec, /*repair_final_time=*/true, harmonic ? HarmonicBasis(lgl) : Eigen::MatrixXd(),
                       /*dense_positions=*/true, pins);
    batch.Prepare(X);
    for (int s = 0; s < 2; ++s) {
      const double J = batch.Evaluate(X, s);
      Eigen::VectorXd lambda = Eigen::VectorXd::Ones(N + 1);
      for (int k = 1; k < N; ++k) {
        if (!harmonic) lambda(k) += X(k - 1, s);
        else
          for (int m = 1; m < N; ++m) lambda(k) += X(m - 1, s) * std::sin(m * std::numbers::pi * (lgl.tau(k) + 1) / 2);
      }
      for (const auto& [k, v] : pins) lambda(k) = v;
      VmcPath p;
      EvaluateVmcPath(lgl, g, lambda, X(N - 1, s), &p);
      const Eigen::VectorXd dense = DenseInterpolation(lgl) * lambda;
      EvaluateDensePositions(g, dense.data(), &p);
      RepairFinalTime(&p, g.t0_s, spec.v_max_mps, spec.w_max_radps);
      const double want = EvaluateCost(p, spec).total();
      const std::string where = std::string(harmonic ? "harmonic" : "node") + " particle " + std::to_string(s);
      EXPECT_NEAR(J, want, 1e-9 * std::max(1.0, std::abs(want))) << where;
      ASSERT_EQ(batch.path().dense_x.size(), p.dense_x.size()) << where;
      EXPECT_LT((batch.path().dense_x - p.dense_x).cwiseAbs().maxCoeff(), 1e-12) << where;
      EXPECT_LT((batch.path().dense_y - p.dense_y).cwiseAbs().maxCoeff(), 1e-12) << where;
      Eigen::VectorXd decoded;
      double tf = 0;
      VmcPath dp;
      batch.Decode(X.col(s), &decoded, &tf, &dp);
      EXPECT_LT((decoded - lambda).cwiseAbs().maxCoeff(), 1e-14) << where;
      EXPECT_NEAR(tf, p.t(N), 1e-12) << where;
    }
  }
}

// The swarm-wide evaluation (operator(): nodes one after the other, the
// particles side by side, the product split by parity where the basis allows)
// against the path built node by node for each particle, written out here:
// lambda_k = 1 + sum_m c_m B(k, m) with the pins put in, EvaluateVmcPath, the
// dense samples, the repair and EvaluateCost. N = 24 with 40 random
// particles per case, over every combination of the cost's optional terms,
// both coordinate systems, both obstacle models and pinned nodes.
TEST(VmcBatchCost, SwarmEvaluationEqualsThePathsBuiltOneByOne) {
  constexpr int N = 24, S = 40;
  const Lgl lgl = MakeLgl(N);
  const Eigen::MatrixXd B = HarmonicBasis(lgl);
  const Eigen::MatrixXd dense = DenseInterpolation(lgl);
  VmcGeometry g;
  g.start = {-0.8, -0.7};
  g.goal = {0.9, 0.8};
  g.reference = {3.0, -2.5};
  SafeRadiusObstacles circles;
  circles.Add({0.0, 0.1}, 0.16);
  circles.Add({-0.3, -0.4}, 0.2);
  circles.Add({0.15, 0.2}, 0.16);  // overlaps the first
  const SdfGrid sdf = SdfGrid::Sample(
      [](double x, double y) { return std::hypot(x - 0.1, y) - 0.15; }, {-1.5, -1.5}, {1.5, 1.5}, 0.02, 0.1);
  Rng rng(2024);
  int split_cases = 0;
  for (int variant = 0; variant < 64; ++variant) {
    const bool harmonic = variant & 1, repair = variant & 2, with_td = variant & 4, with_gamma = variant & 8;
    const int obstacle_model = (variant >> 4) % 3;  // none, circles, sdf
    const bool pinned = variant & 32;
    for (int extra = 0; extra < 2; ++extra) {  // start heading, I_F and dense obstacles, or none
      CostSpec spec;
      spec.v_max_mps = 0.13;
      spec.w_max_radps = 2.0;
      if (with_td) spec.arrival_time_s = 25.0;
      if (with_gamma) spec.arrival_heading_rad = 0.7;
      spec.obstacles = obstacle_model == 1 ? static_cast<const ClearanceField*>(&circles)
                       : obstacle_model == 2 ? static_cast<const ClearanceField*>(&sdf)
                                             : nullptr;
      if (extra) {
        spec.start_heading_rad = -0.4;
        spec.weights.I_F = 3.0;
        spec.weights.dense_obstacles = true;
      }
      g.t0_s = extra ? 3.5 : 0.0;
      std::vector<std::pair<int, double>> pins;
      if (pinned) pins = {{N - 2, 1.04}, {N - 1, 0.97}};
      VmcBatchCost batch(lgl, g, spec, repair, harmonic ? B : Eigen::MatrixXd(), false, pins);
      EXPECT_EQ(batch.split(), harmonic && !pinned) << "variant " << variant;
      split_cases += batch.split();
      Eigen::MatrixXd X(N, S);
      for (int s = 0; s < S; ++s) {
        for (int m = 1; m < N; ++m) X(m - 1, s) = (s == 0 ? 0.0 : rng.Uniform(-0.3, 0.3)) / (harmonic ? m : 1);
        X(N - 1, s) = g.t0_s + rng.Uniform(5.0, 45.0);
      }
      Eigen::VectorXd J(S);
      batch(X, J);
      for (int s = 0; s < S; ++s) {
        Eigen::VectorXd lambda = Eigen::VectorXd::Ones(N + 1);
        lambda.segment(1, N - 1) += harmonic ? Eigen::VectorXd(B * X.col(s).head(N - 1)) : Eigen::VectorXd(X.col(s).head(N - 1));
        for (const auto& [k, v] : pins) lambda(k) = v;
        VmcPath p;
        EvaluateVmcPath(lgl, g, lambda, X(N - 1, s), &p);
        const Eigen::VectorXd ld = dense * lambda;
        EvaluateDensePositions(g, ld.data(), &p);
        if (repair) RepairFinalTime(&p, g.t0_s, spec.v_max_mps, spec.w_max_radps);
        const double want = EvaluateCost(p, spec).total();
        ASSERT_NEAR(J(s), want, 1e-9 * std::max(1.0, std::abs(want)))
            << "variant " << variant << " extra " << extra << " particle " << s;
      }
    }
  }
  EXPECT_EQ(split_cases, 32);
}

// The teammate risk in the swarm-wide evaluation, in both risk models,
// equals the particle-by-particle path (Prepare, Evaluate) of the same batch.
TEST(VmcBatchCost, TeammateRiskEqualsTheParticleByParticleCost) {
  constexpr int N = 24, S = 30;
  const Lgl lgl = MakeLgl(N);
  VmcGeometry g;
  g.start = {0, 0};
  g.goal = {1, 0.5};
  g.reference = {1.5, -2};
  TeammatePath mate;  // crosses the prey line during the run
  // Comma initialisers: GCC 12 warns (-Warray-bounds) on fixed-size
  // temporaries copied into these dynamic vectors with AVX loads.
  mate.t.resize(3);
  mate.x.resize(3);
  mate.y.resize(3);
  mate.t << 0.0, 10.0, 20.0;
  mate.x << 0.5, 0.5, 0.5;
  mate.y << -0.5, 0.25, 1.0;
  TeammatePath still;  // standing on the path
  still.t.resize(2);
  still.x.resize(2);
  still.y.resize(2);
  still.t << 0.0, 1.0;
  still.x << 0.7, 0.7;
  still.y << 0.35, 0.35;
  Rng rng(3);
  for (const auto model : {CostWeights::RiskModel::kSeparation, CostWeights::RiskModel::kKernel}) {
    CostSpec spec;
    spec.v_max_mps = 0.1;
    spec.w_max_radps = 1.0;
    spec.arrival_time_s = 14.0;
    spec.weights.risk_model = model;
    spec.weights.separation_m = 0.2;
    spec.weights.risk_length_m = 0.1;
    spec.teammates = {mate, still};
    VmcBatchCost batch(lgl, g, spec, true, HarmonicBasis(lgl));
    Eigen::MatrixXd X(N, S);
    for (int s = 0; s < S; ++s) {
      for (int m = 1; m < N; ++m) X(m - 1, s) = rng.Uniform(-0.2, 0.2) / m;
      X(N - 1, s) = rng.Uniform(8.0, 30.0);
    }
    Eigen::VectorXd J(S);
    batch(X, J);
    batch.Prepare(X);
    int with_risk = 0;
    for (int s = 0; s < S; ++s) {
      const double want = batch.Evaluate(X, s);
      const CostTerms terms = EvaluateCost(batch.path(), spec);
      with_risk += terms.risk > 0;
      ASSERT_NEAR(J(s), want, 1e-9 * std::max(1.0, std::abs(want))) << "particle " << s;
    }
    EXPECT_GT(with_risk, 5);
  }
}

TEST(Vmcpso, ReconstructedPathEqualsThePlan) {
  experiments::PlanProblem a = Arena();
  a.options.iterations = 30;
  Rng rng(2);
  const PlanResult r = PlanVmcpso(a.problem, a.options, rng);
  const TeammatePath m = ReconstructPath(r.info);
  EXPECT_LT((m.x - r.path.x).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((m.y - r.path.y).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((m.t - r.path.t).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Vmcpso, RejectsInvalidProblems) {
  VmcpsoProblem p;
  p.start = {0, 0};
  p.goal = {1, 0};
  VmcpsoOptions o;
  o.iterations = 2;
  o.particles = 3;
  Rng rng(1);
  VmcpsoProblem same = p;
  same.goal = same.start;
  EXPECT_THROW(PlanVmcpso(same, o, rng), PlannerError);
  VmcpsoProblem slow = p;
  slow.cost.v_max_mps = 0;
  EXPECT_THROW(PlanVmcpso(slow, o, rng), PlannerError);
  VmcpsoProblem nan = p;
  nan.goal.x() = std::nan("");
  EXPECT_THROW(PlanVmcpso(nan, o, rng), PlannerError);
  VmcpsoOptions one = o;
  one.nodes = 1;
  EXPECT_THROW(PlanVmcpso(p, one, rng), PlannerError);
}

}  // namespace
}  // namespace mrsim::planners
