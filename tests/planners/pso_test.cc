#include "planners/pso.h"

#include <gtest/gtest.h>

#include <cmath>

#include "planners/error.h"

namespace mrsim::planners {
namespace {

Eigen::MatrixXd UniformSwarm(int dim, int S, double lo, double hi, Rng& rng) {
  Eigen::MatrixXd X(dim, S);
  for (int s = 0; s < S; ++s)
    for (int d = 0; d < dim; ++d) X(d, s) = rng.Uniform(lo, hi);
  return X;
}

void Sphere(const Eigen::MatrixXd& X, Eigen::VectorXd& J) { J = X.colwise().squaredNorm().transpose(); }

void Rosenbrock(const Eigen::MatrixXd& X, Eigen::VectorXd& J) {
  for (Eigen::Index s = 0; s < X.cols(); ++s) {
    double f = 0;
    for (Eigen::Index d = 0; d + 1 < X.rows(); ++d) {
      const double a = X(d + 1, s) - X(d, s) * X(d, s), b = 1 - X(d, s);
      f += 100 * a * a + b * b;
    }
    J(s) = f;
  }
}

TEST(Pso, ConstrictionFactorIsClercs) {
  // (3.11) with phi = 4.1: K = 2 / |2 - 4.1 - sqrt(4.1^2 - 16.4)|.
  EXPECT_NEAR(ConstrictionFactor(4.1), 0.7298437881283576, 1e-12);
  EXPECT_THROW(ConstrictionFactor(4.0), PlannerError);
}

TEST(Pso, FindsSphereOptimumFromManySeeds) {
  const int dim = 10;
  const Eigen::VectorXd lb = Eigen::VectorXd::Constant(dim, -5), ub = Eigen::VectorXd::Constant(dim, 5);
  PsoOptions o;
  o.iterations = 300;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    const PsoResult r = MinimizePso(Sphere, UniformSwarm(dim, 30, -5, 5, rng), lb, ub, o, rng);
    EXPECT_LT(r.best_cost, 1e-10) << "seed " << seed;
    EXPECT_LT(r.best.norm(), 1e-5) << "seed " << seed;
  }
}

TEST(Pso, FindsRosenbrockOptimumFromManySeeds) {
  const int dim = 2;
  const Eigen::VectorXd lb = Eigen::VectorXd::Constant(dim, -2), ub = Eigen::VectorXd::Constant(dim, 2);
  PsoOptions o;
  o.iterations = 400;
  int found = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    const PsoResult r = MinimizePso(Rosenbrock, UniformSwarm(dim, 40, -2, 2, rng), lb, ub, o, rng);
    if ((r.best - Eigen::Vector2d(1, 1)).norm() < 1e-3) ++found;
  }
  EXPECT_EQ(found, 20);
}

TEST(Pso, HistoryIsMonotoneAndCountsEvaluations) {
  const Eigen::VectorXd lb = Eigen::VectorXd::Constant(3, -5), ub = Eigen::VectorXd::Constant(3, 5);
  PsoOptions o;
  o.iterations = 50;
  o.record_particle_history = true;
  Rng rng(7);
  const PsoResult r = MinimizePso(Sphere, UniformSwarm(3, 12, -5, 5, rng), lb, ub, o, rng);
  ASSERT_EQ(r.best_cost_history.size(), 50u);
  EXPECT_EQ(r.evaluations, 50 * 12);
  for (size_t i = 1; i < r.best_cost_history.size(); ++i) EXPECT_LE(r.best_cost_history[i], r.best_cost_history[i - 1]);
  ASSERT_EQ(r.particle_history.rows(), 50);
  ASSERT_EQ(r.particle_history.cols(), 12);
  for (int i = 1; i < 50; ++i)  // pBest costs never get worse (Algorithm 5 lines 9-13)
    for (int s = 0; s < 12; ++s) EXPECT_LE(r.particle_history(i, s), r.particle_history(i - 1, s));
  EXPECT_DOUBLE_EQ(r.best_cost_history.back(), r.best_cost);
}

TEST(Pso, StaysInsideBounds) {
  // Optimum outside the box: the swarm must end on the boundary, never beyond.
  const Eigen::VectorXd lb = Eigen::VectorXd::Constant(2, 1), ub = Eigen::VectorXd::Constant(2, 3);
  bool inside = true;
  auto cost = [&](const Eigen::MatrixXd& X, Eigen::VectorXd& J) {
    inside = inside && (X.array() >= 1).all() && (X.array() <= 3).all();
    Sphere(X, J);
  };
  Rng rng(3);
  const PsoResult r = MinimizePso(cost, UniformSwarm(2, 20, -10, 10, rng), lb, ub, PsoOptions{100}, rng);
  EXPECT_TRUE(inside);
  EXPECT_NEAR(r.best(0), 1, 1e-9);
  EXPECT_NEAR(r.best(1), 1, 1e-9);
}

TEST(Pso, SameSeedSameResult) {
  const Eigen::VectorXd lb = Eigen::VectorXd::Constant(4, -2), ub = Eigen::VectorXd::Constant(4, 2);
  auto run = [&](std::uint64_t seed) {
    Rng rng(seed);
    return MinimizePso(Rosenbrock, UniformSwarm(4, 20, -2, 2, rng), lb, ub, PsoOptions{60}, rng);
  };
  const PsoResult a = run(11), b = run(11), c = run(12);
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.best_cost_history, b.best_cost_history);
  EXPECT_NE(a.best, c.best);
}

TEST(Pso, NanCostCountsAsInfinity) {
  const Eigen::VectorXd lb = Eigen::VectorXd::Constant(1, -1), ub = Eigen::VectorXd::Constant(1, 1);
  auto cost = [](const Eigen::MatrixXd& X, Eigen::VectorXd& J) {
    for (Eigen::Index s = 0; s < X.cols(); ++s) J(s) = X(0, s) > 0 ? std::nan("") : X(0, s) * X(0, s);
  };
  Rng rng(5);
  const PsoResult r = MinimizePso(cost, UniformSwarm(1, 10, -1, 1, rng), lb, ub, PsoOptions{80}, rng);
  EXPECT_FALSE(std::isnan(r.best_cost));
  EXPECT_LE(r.best(0), 0.0);
}

TEST(Pso, RejectsInconsistentInput) {
  Rng rng(1);
  const Eigen::MatrixXd X = Eigen::MatrixXd::Zero(2, 4);
  EXPECT_THROW(MinimizePso(Sphere, X, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(3), {}, rng), PlannerError);
  EXPECT_THROW(MinimizePso(Sphere, X, Eigen::VectorXd::Ones(2), Eigen::VectorXd::Zero(2), {}, rng), PlannerError);
  Eigen::VectorXd nanb = Eigen::VectorXd::Ones(2);
  nanb(0) = std::nan("");
  EXPECT_THROW(MinimizePso(Sphere, X, -Eigen::VectorXd::Ones(2), nanb, {}, rng), PlannerError);
}

}  // namespace
}  // namespace mrsim::planners
