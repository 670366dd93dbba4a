// The mrsim extensions of VMCPSO that `mrsim plan` uses by default: the
// local polish of gBest and the grid-path guess in the initial swarm.
#include <gtest/gtest.h>

#include <cmath>

#include "planners/clearance.h"
#include "planners/lgl.h"
#include "planners/vmcpso.h"

namespace mrsim::planners {
namespace {

// f(x) = sum |x_i - a_i| + 0.5 sum (x_i - a_i)^2 + 3 (x_0 - x_1)^2: kinked at
// its minimum, with a coupling that defeats coordinate-wise search alone.
BatchCost KinkedBowl(const Eigen::VectorXd& a) {
  return [a](const Eigen::MatrixXd& X, Eigen::VectorXd& J) {
    for (Eigen::Index s = 0; s < X.cols(); ++s) {
      const Eigen::VectorXd d = X.col(s) - a;
      J(s) = d.cwiseAbs().sum() + 0.5 * d.squaredNorm() + 3 * std::pow(X(0, s) - X(1, s), 2);
    }
  };
}

double CostOf(const BatchCost& f, const Eigen::VectorXd& x) {
  Eigen::VectorXd J(1);
  f(x, J);
  return J(0);
}

TEST(PolishDecision, ReachesAKinkedMinimumAndNeverReturnsWorse) {
  const int n = 8;
  Eigen::VectorXd a = Eigen::VectorXd::LinSpaced(n, -0.5, 0.5);
  a(1) = a(0);  // the coupling vanishes at a
  const BatchCost f = KinkedBowl(a);
  const Eigen::VectorXd lb = Eigen::VectorXd::Constant(n, -1), ub = Eigen::VectorXd::Constant(n, 1);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(n, 0.9);
  Rng rng(7);
  double J = 0;
  long evals = 0;
  const Eigen::VectorXd x = PolishDecision(f, x0, CostOf(f, x0), lb, ub, 400, &rng, &J, &evals);
  EXPECT_NEAR(J, CostOf(f, x), 1e-15);
  EXPECT_LT(J, 1e-6);  // f's minimum is 0 at a
  EXPECT_LT((x - a).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT(evals, 0);
  // Without the pattern search the quasi-Newton phase alone gets close but
  // stalls on the kinks; it still never returns a point worse than x0.
  double Jq = 0;
  PolishDecision(f, x0, CostOf(f, x0), lb, ub, 400, nullptr, &Jq, nullptr);
  EXPECT_LE(Jq, CostOf(f, x0));
  EXPECT_LE(J, Jq);
  // At the minimum already: unchanged.
  double Ja = 0;
  const Eigen::VectorXd xa = PolishDecision(f, a, 0.0, lb, ub, 50, &rng, &Ja, nullptr);
  EXPECT_EQ(Ja, 0.0);
  EXPECT_EQ(xa, a);
}

TEST(PolishDecision, StopsAtTheBoxWhenTheMinimumIsOutsideIt) {
  const int n = 3;
  const Eigen::VectorXd a = (Eigen::VectorXd(n) << 2.0, 2.0, 0.25).finished();
  const BatchCost f = KinkedBowl(a);
  const Eigen::VectorXd lb = Eigen::VectorXd::Constant(n, -1), ub = Eigen::VectorXd::Constant(n, 1);
  Rng rng(3);
  double J = 0;
  const Eigen::VectorXd x = PolishDecision(f, Eigen::VectorXd::Zero(n), CostOf(f, Eigen::VectorXd::Zero(n)), lb, ub, 300,
                                           &rng, &J, nullptr);
  EXPECT_NEAR(x(0), 1.0, 1e-6);
  EXPECT_NEAR(x(1), 1.0, 1e-6);
  EXPECT_NEAR(x(2), 0.25, 1e-6);
  EXPECT_TRUE((x.array() >= lb.array()).all() && (x.array() <= ub.array()).all());
}

// A building right on the straight line from start to goal.
VmcpsoProblem Blocked(const SafeRadiusObstacles& obs) {
  VmcpsoProblem p;
  p.start = {-0.9, 0.0};
  p.goal = {0.9, 0.05};
  p.cost.v_max_mps = 0.13;
  p.cost.arrival_time_s = 20.0;
  p.cost.obstacles = &obs;
  return p;
}

TEST(VmcpsoPathGuess, OneParticleFollowingTheGridPathClearsABuildingOnTheStraightLine) {
  SafeRadiusObstacles obs;
  obs.Add({0.0, 0.0}, 0.3);
  const VmcpsoProblem p = Blocked(obs);
  VmcpsoOptions o;
  o.particles = 1;
  o.iterations = 1;
  o.path_guess = true;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Rng rng(seed);
    const PlanResult r = PlanVmcpso(p, o, rng);
    // The guess alone: every node outside the safe radius, on time.
    EXPECT_GT(r.violations.min_margin_m, 0.0) << "seed " << seed;
    EXPECT_EQ(r.terms.obstacle, 0.0) << "seed " << seed;
    ASSERT_TRUE(r.t_err_s.has_value());
    EXPECT_LT(std::abs(*r.t_err_s), 1e-6) << "seed " << seed;
  }
  // The same single particle drawn from (4.22) instead starts inside the building.
  o.path_guess = false;
  int inside = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Rng rng(seed);
    inside += PlanVmcpso(p, o, rng).violations.min_margin_m < 0.0;
  }
  EXPECT_GE(inside, 3);
}

TEST(VmcpsoPathGuess, TheDefaultPlanOfABlockedLineIsFeasibleOnEverySeed) {
  SafeRadiusObstacles obs;
  obs.Add({0.0, 0.0}, 0.3);
  obs.Add({0.45, 0.35}, 0.2);
  const VmcpsoProblem p = Blocked(obs);
  VmcpsoOptions o;
  o.particles = 60;
  o.iterations = 60;
  o.path_guess = true;
  o.polish_iterations = 30;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    Rng rng(seed);
    const PlanResult r = PlanVmcpso(p, o, rng);
    EXPECT_TRUE(r.feasible()) << "seed " << seed;
    EXPECT_LT(std::abs(*r.t_err_s), 0.05) << "seed " << seed;
  }
}

}  // namespace
}  // namespace mrsim::planners
