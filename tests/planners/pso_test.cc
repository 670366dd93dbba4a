#include "planners/pso.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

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

// One step of (3.10) written out: v <- K [v + c1 r1 (pBest - x) + c2 r2 (gBest - x)],
// x <- x + v, r1 and r2 per dimension and particle (particle-major, one
// 64-bit draw for both, pair i from the i % 4-th of four generators seeded
// by the swarm's generator: Rng::UniformPairsX4), then clamped to the bounds
// with that velocity component set to zero. K from (3.11) with phi = 4.1.
TEST(PsoSwarm, OneMoveIsEq310) {
  const double K = 2.0 / std::abs(2.0 - 4.1 - std::sqrt(4.1 * 4.1 - 4 * 4.1));
  Eigen::MatrixXd X0(2, 3), V0(2, 3);
  X0 << 0.0, 1.0, 2.0, 0.0, -1.0, 0.5;
  V0 << 0.3, -0.2, 10.0, 0.1, 0.0, -0.4;  // particle 2 is pushed past x = 3
  const Eigen::VectorXd lb = Eigen::Vector2d(-3, -3), ub = Eigen::Vector2d(3, 3);
  PsoSwarm swarm(X0, lb, ub, 2.05, 2.05, V0);
  swarm.Tell(Eigen::Vector3d(3.0, 1.0, 2.0));  // all improve on +inf; gBest = particle 1
  EXPECT_EQ(swarm.state().gbest, 1);
  EXPECT_EQ(swarm.state().pbest, X0);
  Rng rng(21), replay(21);
  swarm.Move(rng);
  std::vector<Rng> lanes;
  for (int l = 0; l < 4; ++l) lanes.emplace_back(replay.NextU64());
  Eigen::MatrixXd X = X0, V = V0;
  for (int s = 0; s < 3; ++s)
    for (int d = 0; d < 2; ++d) {
      double r1, r2;
      lanes[static_cast<size_t>(2 * s + d) % 4].UniformPair(&r1, &r2);
      const double v = K * (V0(d, s) + 2.05 * r1 * (X0(d, s) - X0(d, s)) + 2.05 * r2 * (X0(d, 1) - X0(d, s)));
      const double x = X0(d, s) + v;
      X(d, s) = std::clamp(x, -3.0, 3.0);
      V(d, s) = x == X(d, s) ? v : 0.0;
    }
  EXPECT_EQ(X(0, 2), 3.0);  // clamped
  EXPECT_EQ(V(0, 2), 0.0);
  for (int s = 0; s < 3; ++s)
    for (int d = 0; d < 2; ++d) {
      EXPECT_NEAR(swarm.positions()(d, s), X(d, s), 1e-15) << d << ", " << s;
      EXPECT_NEAR(swarm.state().V(d, s), V(d, s), 1e-15) << d << ", " << s;
    }
  // pBest moves only where the cost improved (Algorithm 5 lines 9-13);
  // gBest is the best pBest.
  const Eigen::MatrixXd moved = swarm.positions();
  swarm.Tell(Eigen::Vector3d(5.0, 0.5, 1.5));
  EXPECT_EQ(swarm.state().pbest.col(0), X0.col(0));
  EXPECT_EQ(swarm.state().pbest.col(1), moved.col(1));
  EXPECT_EQ(swarm.state().pbest.col(2), moved.col(2));
  EXPECT_EQ(swarm.state().pbest_cost, Eigen::Vector3d(3.0, 0.5, 1.5));
  EXPECT_EQ(swarm.state().gbest, 1);
  EXPECT_EQ(swarm.best_cost(), 0.5);
}

// The PSO update's batch of draws is the same numbers as UniformPair one
// by one, and leaves the stream where they would.
TEST(Rng, UniformPairsAreSuccessiveUniformPairs) {
  for (long n : {0L, 1L, 7L, 4800L}) {
    Rng rng(99), replay(99);
    std::vector<double> a(static_cast<size_t>(n) + 1, -1.0), b(static_cast<size_t>(n) + 1, -1.0);
    rng.UniformPairs(a.data(), b.data(), n);
    for (long i = 0; i < n; ++i) {
      double ra, rb;
      replay.UniformPair(&ra, &rb);
      ASSERT_EQ(a[static_cast<size_t>(i)], ra) << n << " " << i;
      ASSERT_EQ(b[static_cast<size_t>(i)], rb) << n << " " << i;
    }
    EXPECT_EQ(a[static_cast<size_t>(n)], -1.0);  // nothing written past n
    EXPECT_EQ(rng.NextU64(), replay.NextU64()) << n;
  }
}

// The four-lane draws are four generators, each seeded by one draw of the
// parent, taken in turn; the parent advances by those four draws.
TEST(Rng, UniformPairsX4AreFourSeededStreamsInterleaved) {
  for (long n : {0L, 1L, 3L, 4L, 5L, 7L, 4800L}) {
    Rng rng(99), replay(99);
    std::vector<Rng> lanes;
    for (int l = 0; l < 4; ++l) lanes.emplace_back(replay.NextU64());
    std::vector<double> a(static_cast<size_t>(n) + 1, -1.0), b(static_cast<size_t>(n) + 1, -1.0);
    rng.UniformPairsX4(a.data(), b.data(), n);
    for (long i = 0; i < n; ++i) {
      double ra, rb;
      lanes[static_cast<size_t>(i % 4)].UniformPair(&ra, &rb);
      ASSERT_EQ(a[static_cast<size_t>(i)], ra) << n << " " << i;
      ASSERT_EQ(b[static_cast<size_t>(i)], rb) << n << " " << i;
    }
    EXPECT_EQ(a[static_cast<size_t>(n)], -1.0);  // nothing written past n
    EXPECT_EQ(b[static_cast<size_t>(n)], -1.0);
    EXPECT_EQ(rng.NextU64(), replay.NextU64()) << n;
  }
}

// Uniform on [0, 1): the mean 1/2, the variance 1/12, and no correlation
// between a pair's two values, neighbours, or the same lane's successive
// values (4e5 pairs: the standard error of a correlation is 1.6e-3).
TEST(Rng, UniformPairsX4AreUniformAndUncorrelated) {
  const long n = 400000;
  std::vector<double> a(static_cast<size_t>(n)), b(static_cast<size_t>(n));
  Rng rng(2026);
  rng.UniformPairsX4(a.data(), b.data(), n);
  auto corr = [&](const std::vector<double>& u, const std::vector<double>& v, long lag) {
    double su = 0, sv = 0, suu = 0, svv = 0, suv = 0;
    const long m = n - lag;
    for (long i = 0; i < m; ++i) {
      const double x = u[static_cast<size_t>(i)], y = v[static_cast<size_t>(i + lag)];
      su += x;
      sv += y;
      suu += x * x;
      svv += y * y;
      suv += x * y;
    }
    const double mu = su / m, mv = sv / m;
    return (suv / m - mu * mv) / std::sqrt((suu / m - mu * mu) * (svv / m - mv * mv));
  };
  double mean = 0, var = 0, lo = 1, hi = 0;
  for (double x : a) {
    mean += x;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  mean /= n;
  for (double x : a) var += (x - mean) * (x - mean);
  var /= n;
  EXPECT_NEAR(mean, 0.5, 3e-3);
  EXPECT_NEAR(var, 1.0 / 12.0, 1e-3);
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_LT(std::abs(corr(a, b, 0)), 0.01);  // the two halves of a draw
  EXPECT_LT(std::abs(corr(a, a, 1)), 0.01);  // neighbouring lanes
  EXPECT_LT(std::abs(corr(a, a, 4)), 0.01);  // one lane's successive draws
  EXPECT_LT(std::abs(corr(b, b, 4)), 0.01);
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

// stop_cost ends the run after the first iteration whose gBest reaches it;
// the swarm up to there is the same as without it.
TEST(Pso, StopCostEndsTheRunOnceReached) {
  const Eigen::VectorXd lb = Eigen::VectorXd::Constant(4, -5), ub = Eigen::VectorXd::Constant(4, 5);
  PsoOptions full;
  full.iterations = 200;
  full.record_particle_history = true;
  Rng r1(11), r2(11);
  const Eigen::MatrixXd X0 = UniformSwarm(4, 20, -5, 5, r1);
  UniformSwarm(4, 20, -5, 5, r2);
  const PsoResult a = MinimizePso(Sphere, X0, lb, ub, full, r1);
  PsoOptions stop = full;
  stop.stop_cost = 1e-3;
  const PsoResult b = MinimizePso(Sphere, X0, lb, ub, stop, r2);
  // The first iteration of the full run at or below 1e-3.
  int first = -1;
  for (size_t i = 0; i < a.best_cost_history.size() && first < 0; ++i)
    if (a.best_cost_history[i] <= 1e-3) first = static_cast<int>(i);
  ASSERT_GT(first, 0);
  EXPECT_EQ(b.iterations, first + 1);
  EXPECT_EQ(b.evaluations, (first + 1) * 20L);
  EXPECT_LE(b.best_cost, 1e-3);
  EXPECT_EQ(b.best_cost, a.best_cost_history[static_cast<size_t>(first)]);
  ASSERT_EQ(b.particle_history.rows(), first + 1);
  EXPECT_EQ(b.particle_history, a.particle_history.topRows(first + 1));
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
