#include "planners/epo.h"

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>

#include "planners/error.h"

namespace mrsim::planners {
namespace {

// A synthetic "episode": the return peaks at M0 and each episode adds its
// own fixed noise (common random numbers: the noise depends on the episode
// only), so the exact optimum of the mean is M0 whatever the noise.
const Eigen::Matrix3d kM0 = (Eigen::Matrix3d() << 7, 0, 0, 1, 5, 0, 3, 4, 9).finished();

double Synthetic(const Eigen::Matrix3d& M, int episode, int /*worker*/) {
  Rng r = Rng::Derive(99, {static_cast<std::uint64_t>(episode)});
  const double noise = 0.2 * (r.Uniform() - 0.5);
  return 1.0 - (M - kM0).squaredNorm() / 900.0 + noise;
}

EpoOptions Sized(int particles, int episodes, int iterations, int jobs = 1) {
  EpoOptions o;
  o.particles = particles;
  o.episodes = episodes;
  o.iterations = iterations;
  o.jobs = jobs;
  return o;
}

TEST(Epo, FindsTheKnownOptimumOfASyntheticObjective) {
  EpoOptions o = Sized(20, 10, 150);
  Epo epo(o, Synthetic, 7);
  epo.Run();
  const Eigen::Matrix3d M = epo.best();
  EXPECT_LT((M - kM0).cwiseAbs().maxCoeff(), 0.3) << M;
  // Entries whose optimum is on the lower bound end there (clamped).
  EXPECT_LT(M(0, 1), 0.3);
  // gBest never gets worse (pBest keeps the best value, Algorithm 4 line 16).
  const auto& g = epo.state().gbest_value;
  for (size_t i = 1; i < g.size(); ++i) EXPECT_GE(g[i], g[i - 1]);
  // Its value is the mean over the episodes (3.9) at the best matrix.
  double mean = 0;
  for (int n = 0; n < o.episodes; ++n) mean += Synthetic(M, n, 0);
  EXPECT_NEAR(epo.best_value(), mean / o.episodes, 1e-12);
}

TEST(Epo, ParticlesStayInsideTheBounds) {
  EpoOptions o = Sized(6, 3, 20);
  o.initial_velocity_fraction = 0.5;
  Epo epo(o, Synthetic, 1);
  epo.Run();
  for (const auto& it : epo.state().positions)
    for (const auto& p : it)
      for (double m : p) {
        EXPECT_GE(m, 0.0);
        EXPECT_LE(m, 10.0);
      }
}

TEST(Epo, ResultDoesNotDependOnTheThreadCount) {
  EpoOptions o = Sized(5, 17, 8);
  Epo a(o, Synthetic, 3);
  a.Run();
  o.jobs = 3;
  Epo b(o, Synthetic, 3);
  b.Run();
  EXPECT_EQ(a.state().values, b.state().values);
  EXPECT_EQ(a.best(), b.best());
}

TEST(Epo, ResumedFromSavedStateEndsIdentical) {
  EpoOptions o = Sized(4, 5, 10);
  Epo whole(o, Synthetic, 11);
  whole.Run();
  Epo first(o, Synthetic, 11);
  for (int i = 0; i < 3; ++i) first.Iterate();
  const EpoState saved = first.state();  // what a checkpoint holds
  Epo resumed(o, Synthetic, saved);
  resumed.Run();
  EXPECT_EQ(resumed.state().values, whole.state().values);
  EXPECT_EQ(resumed.state().swarm.X, whole.state().swarm.X);
  EXPECT_EQ(resumed.state().rng, whole.state().rng);
  EXPECT_EQ(resumed.best(), whole.best());
}

TEST(Epo, CommonRandomNumbersSameEpisodesEveryCall) {
  // Every evaluation asks for episodes 0..N_ep-1.
  std::vector<int> seen(7, 0);
  std::mutex mu;
  EpisodeEvaluator count = [&](const Eigen::Matrix3d&, int n, int) {
    std::lock_guard<std::mutex> lock(mu);
    ++seen.at(n);
    return 0.5;
  };
  EpoOptions o = Sized(3, 7, 4);
  o.jobs = 2;
  Epo epo(o, count, 1);
  epo.Run();
  for (int c : seen) EXPECT_EQ(c, 3 * 4);
}

TEST(Epo, ParticlesAreRowMajorScoringMatrices) {
  // A particle is (m11 m12 m13 m21 ... m33): row k of M is robot type k.
  Eigen::VectorXd x(9);
  x << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  const Eigen::Matrix3d M = MatrixFromParticle(x);
  EXPECT_EQ(M, (Eigen::Matrix3d() << 1, 2, 3, 4, 5, 6, 7, 8, 9).finished());
  EXPECT_EQ(ParticleFromMatrix(M), x);
  // The evaluator sees the matrix of each stored position, read row-major.
  std::vector<Eigen::Matrix3d> seen;
  std::mutex mu;
  EpisodeEvaluator record = [&](const Eigen::Matrix3d& m, int, int) {
    std::lock_guard<std::mutex> lock(mu);
    seen.push_back(m);
    return 0.0;
  };
  Epo epo(Sized(2, 1, 1), record, 4);
  epo.Iterate();
  ASSERT_EQ(seen.size(), 2u);
  for (int s = 0; s < 2; ++s)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(seen[s](r, c), epo.state().positions[0][s][3 * r + c]) << s;
}

TEST(Epo, RejectsBadOptionsAndStates) {
  EpoOptions o;
  o.particles = 0;
  EXPECT_THROW(Epo(o, Synthetic, 1), PlannerError);
  o = EpoOptions{};
  o.lower = 5;
  o.upper = 5;
  EXPECT_THROW(Epo(o, Synthetic, 1), PlannerError);
  o = EpoOptions{};
  o.particles = 3;
  Epo ok(o, Synthetic, 1);
  EpoOptions other = o;
  other.particles = 4;
  EXPECT_THROW(Epo(other, Synthetic, ok.state()), PlannerError);
  EpisodeEvaluator bad = [](const Eigen::Matrix3d&, int, int) { return std::nan(""); };
  o.iterations = 1;
  o.episodes = 2;
  Epo b(o, bad, 1);
  EXPECT_THROW(b.Iterate(), PlannerError);
}

TEST(PsoSwarm, StepwiseEqualsMinimizePso) {
  // MinimizePso is a loop over PsoSwarm: the same numbers either way.
  auto sphere = [](const Eigen::MatrixXd& X, Eigen::VectorXd& J) { J = X.colwise().squaredNorm().transpose(); };
  Rng init(5);
  Eigen::MatrixXd X0(3, 8);
  for (Eigen::Index i = 0; i < X0.size(); ++i) X0.data()[i] = init.Uniform(-4, 4);
  const Eigen::VectorXd lb = Eigen::VectorXd::Constant(3, -5), ub = Eigen::VectorXd::Constant(3, 5);
  PsoOptions po;
  po.iterations = 30;
  Rng r1(9), r2(9);
  const PsoResult res = MinimizePso(sphere, X0, lb, ub, po, r1);
  PsoSwarm sw(X0, lb, ub);
  Eigen::VectorXd J;
  for (int i = 0; i < 30; ++i) {
    sphere(sw.positions(), J);
    sw.Tell(J);
    sw.Move(r2);
  }
  EXPECT_EQ(sw.best(), res.best);
  EXPECT_EQ(sw.best_cost(), res.best_cost);
  EXPECT_EQ(r1.NextU64(), r2.NextU64());
}

TEST(Rng, StateRoundTrip) {
  Rng a(42);
  for (int i = 0; i < 10; ++i) a.NextU64();
  Rng b = Rng::FromState(a.state());
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.NextU64(), b.NextU64());
}

}  // namespace
}  // namespace mrsim::planners
