// planners/marl against computations made here, independently of it: Baird's
// counterexample in matrix form (Sutton & Barto, 2nd ed., Sect. 11.2 and
// 11.7), option values of a small SMDP by value iteration, diffusion steps by
// hand, and the basis of thesis (5.11)–(5.13) by hand. docs/learning.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "planners/error.h"
#include "planners/marl/diffusion.h"
#include "planners/marl/features.h"
#include "planners/marl/gq.h"
#include "planners/marl/learned_policy.h"
#include "planners/marl/team_learner.h"
#include "planners/rng.h"

namespace mrsim::planners::marl {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// ---------------------------------------------------------------- features

TEST(MarlFeatures, ScalesAsDocumented) {
  team::RobotFeatures f;
  f.W = true;
  f.elapsed_s = 30;
  f.A = false;
  f.first_target_type = 0;
  f.closest_threat_type = 3;
  f.robot_type = 2;
  f.goal_distance_m = 1.5;
  f.first_target_distance_m = std::numeric_limits<double>::infinity();
  f.closest_threat_distance_m = 0.75;
  f.first_target_alive = false;
  f.alive = true;
  f.V = true;
  f.enemies_in_range = 2;
  const StateVector s = ScaleFeatures(f, {3.0, 60.0});
  const double expected[kFeatureCount] = {1, 0.5, 0, 0, 3, 2, 0.5, 1.0, 0.25, 0, 1, 1, 2};
  for (int j = 0; j < kFeatureCount; ++j) EXPECT_DOUBLE_EQ(s[j], expected[j]) << FeatureName(j);
  const VectorXd hand = Eigen::Map<const VectorXd>(expected, kFeatureCount);
  EXPECT_LE((RobotStateBasis(f, {3.0, 60.0}) - StateBasis(hand)).norm(), 1e-15);
  EXPECT_EQ(kNoObjectDistance, 1.0);
  f.closest_threat_distance_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ScaleFeatures(f, {3.0, 60.0})[kClosestThreatDistance], 1.0);
  // --type-scale: the three type features only, multiplied.
  const StateVector t = ScaleFeatures(f, {3.0, 60.0, 0.25});
  const StateVector u = ScaleFeatures(f, {3.0, 60.0});
  for (int j = 0; j < kFeatureCount; ++j) {
    const bool type = j == kFirstTargetType || j == kClosestThreatType || j == kRobotType;
    EXPECT_DOUBLE_EQ(t[j], type ? 0.25 * u[j] : u[j]) << FeatureName(j);
  }
  EXPECT_DOUBLE_EQ(t[kClosestThreatType], 0.75);
  EXPECT_DOUBLE_EQ(t[kRobotType], 0.5);
}

TEST(MarlFeatures, RejectsBadInput) {
  team::RobotFeatures f;
  EXPECT_THROW(ScaleFeatures(f, {0.0, 60.0}), PlannerError);
  EXPECT_THROW(ScaleFeatures(f, {3.0, -1.0}), PlannerError);
  EXPECT_THROW(ScaleFeatures(f, {3.0, 60.0, 0.0}), PlannerError);
  EXPECT_THROW(ScaleFeatures(f, {3.0, 60.0, std::numeric_limits<double>::infinity()}), PlannerError);
  f.goal_distance_m = -1;
  EXPECT_THROW(ScaleFeatures(f, {3.0, 60.0}), PlannerError);
  f.goal_distance_m = std::nan("");
  EXPECT_THROW(ScaleFeatures(f, {3.0, 60.0}), PlannerError);
  f.goal_distance_m = 1;
  f.robot_type = 0;
  EXPECT_THROW(ScaleFeatures(f, {3.0, 60.0}), PlannerError);
  EXPECT_THROW(StateBasis(VectorXd::Constant(3, -0.5)), PlannerError);
}

TEST(MarlBasis, MonomialCountAndOrder) {
  const std::vector<Monomial>& m = StateBasisMonomials();
  ASSERT_EQ(m.size(), 105u);
  EXPECT_EQ(kStateBasisSize, 105);
  EXPECT_EQ(kStateOptionSize, 525);
  EXPECT_EQ(m[0], (Monomial{-1, -1}));
  for (int j = 0; j < 13; ++j) EXPECT_EQ(m[1 + j], (Monomial{j, -1}));
  // Quadratic terms row-major over j <= k: the term (j, k) sits at
  // 14 + (13 + 12 + ... + (13 - j + 1)) + (k - j).
  std::set<std::pair<int, int>> seen;
  for (int j = 0; j < 13; ++j)
    for (int k = j; k < 13; ++k) {
      int offset = 14;
      for (int r = 0; r < j; ++r) offset += 13 - r;
      EXPECT_EQ(m[offset + k - j], (Monomial{j, k}));
      seen.insert({j, k});
    }
  EXPECT_EQ(seen.size(), 91u);
  EXPECT_EQ(m[14], (Monomial{0, 0}));
  EXPECT_EQ(m[15], (Monomial{0, 1}));
  EXPECT_EQ(m[27], (Monomial{1, 1}));
  EXPECT_EQ(m[104], (Monomial{12, 12}));
  EXPECT_EQ(MonomialName(m[0]), "1");
  EXPECT_EQ(MonomialName(m[1]), "W");
  EXPECT_EQ(MonomialName(m[14]), "W^2");
  EXPECT_EQ(MonomialName(m[15]), "W*T");
}

TEST(MarlBasis, TwoVariablePolynomialByHand) {
  VectorXd s(2);
  s << 2, 3;
  const VectorXd p = PolynomialBasis(s);  // 1, x, y, x^2, xy, y^2
  VectorXd expected(6);
  expected << 1, 2, 3, 4, 6, 9;
  EXPECT_EQ(p, expected);
  const VectorXd x = StateBasis(s);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(x[i], expected[i] / 25.0);
}

TEST(MarlBasis, NormalisedBasisSumsToOne) {
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    VectorXd s(kFeatureCount);
    for (int j = 0; j < kFeatureCount; ++j) s[j] = rng.Uniform(0, 3);
    const VectorXd x = StateBasis(s);
    ASSERT_EQ(x.size(), kStateBasisSize);
    EXPECT_NEAR(x.sum(), 1.0, 1e-14);
    EXPECT_GE(x.minCoeff(), 0.0);
    EXPECT_LE(x.maxCoeff(), 1.0);
    // Independent: the monomial (j, k) over the sum of all of them.
    double sum = 1;
    for (int j = 0; j < 13; ++j) sum += s[j];
    for (int j = 0; j < 13; ++j)
      for (int k = j; k < 13; ++k) sum += s[j] * s[k];
    EXPECT_NEAR(x[0], 1 / sum, 1e-15);
    EXPECT_NEAR(x[1 + 4], s[4] / sum, 1e-15);
    EXPECT_NEAR(x[104], s[12] * s[12] / sum, 1e-15);
  }
  // Only s_2 = 1: the constant, s_2 and s_2^2 share the sum 3.
  VectorXd s = VectorXd::Zero(kFeatureCount);
  s[2] = 1;
  const VectorXd x = StateBasis(s);
  const int sq = 14 + 13 + 12;  // (2, 2)
  EXPECT_DOUBLE_EQ(x[0], 1.0 / 3);
  EXPECT_DOUBLE_EQ(x[3], 1.0 / 3);
  EXPECT_DOUBLE_EQ(x[sq], 1.0 / 3);
  EXPECT_EQ(StateBasisMonomials()[sq], (Monomial{2, 2}));
  EXPECT_DOUBLE_EQ(x.sum(), 1.0);
  // All-zero state: the constant alone.
  EXPECT_EQ(StateBasis(VectorXd::Zero(kFeatureCount))[0], 1.0);
}

TEST(MarlBasis, StateOptionBlocks) {
  VectorXd x(kStateBasisSize);
  for (int i = 0; i < kStateBasisSize; ++i) x[i] = i + 1;
  for (int o = 0; o < kOptions; ++o) {
    const VectorXd phi = StateOptionVector(x, o, kOptions);
    ASSERT_EQ(phi.size(), 525);
    for (int k = 0; k < 525; ++k) {
      const bool inside = k >= o * 105 && k < (o + 1) * 105;
      EXPECT_EQ(phi[k], inside ? static_cast<double>(k - o * 105 + 1) : 0.0);
    }
  }
  EXPECT_THROW(StateOptionVector(x, 5, kOptions), PlannerError);
  EXPECT_EQ(OptionIndex(team::Option::kEngagement), 0);
  EXPECT_EQ(OptionOfIndex(4), team::Option::kStandby);
}

// ---------------------------------------------------------------- GQ

GqParams Params(Method m, double gamma, double alpha0, double kappa, double eta) {
  GqParams p;
  p.method = m;
  p.gamma = gamma;
  p.alpha0 = alpha0;
  p.kappa = kappa;
  p.eta = eta;
  return p;
}

TEST(MarlGq, StepSizesAndExploration) {
  GqParams p;
  p.alpha0 = 1;
  p.kappa = 1;
  EXPECT_DOUBLE_EQ(StepSize(p, 4), 0.25);
  p.kappa = 0.75;
  EXPECT_DOUBLE_EQ(StepSize(p, 16), 0.125);
  p.kappa = 0;
  p.alpha0 = 0.3;
  EXPECT_DOUBLE_EQ(StepSize(p, 1000), 0.3);
  p.kappa = 0.5;
  EXPECT_THROW(StepSize(p, 1), PlannerError);
  p.kappa = 1;
  EXPECT_THROW(StepSize(p, 0), PlannerError);
  Exploration e{0.5, 0.9, 0.1};
  EXPECT_DOUBLE_EQ(e.Epsilon(1), 0.5);
  EXPECT_DOUBLE_EQ(e.Epsilon(3), 0.5 * 0.81);
  EXPECT_DOUBLE_EQ(e.Epsilon(1000), 0.1);
  EXPECT_DOUBLE_EQ(MeanReward({1, 2, 6}), 3.0);
  EXPECT_THROW(MeanReward({}), PlannerError);
}

TEST(MarlGq, GreedyTiesGoToTheLowerOption) {
  GqLearner g(2, 4, GqParams{});
  VectorXd x(2);
  x << 0.25, 0.75;
  EXPECT_EQ(g.Greedy(x), 0);
  VectorXd w = VectorXd::Zero(8);
  w.segment(2, 2) << 1, 1;  // option 1: Q = 0.25 + 0.75 = 1
  w.segment(6, 2) << 1, 1;  // option 3: the same
  w[0] = 0.5;               // option 0: Q = 0.125
  g.set_weights(w);
  EXPECT_EQ(g.Value(x, 1), 1.0);
  EXPECT_EQ(g.Value(x, 3), 1.0);
  EXPECT_EQ(g.Greedy(x), 1);
  Rng rng(3);
  EXPECT_EQ(g.EpsilonGreedy(x, 0, rng), 1);
  std::vector<int> counts(4, 0);
  for (int t = 0; t < 4000; ++t) ++counts[g.EpsilonGreedy(x, 1, rng)];
  for (int c : counts) EXPECT_NEAR(c, 1000, 150);
}

TEST(MarlGq, OptionRecordKeepsAlgorithm11sBookkeeping) {
  OptionRecord rec;
  VectorXd s(2), s2(2);
  s << 1, 0;
  s2 << 0, 1;
  EXPECT_FALSE(rec.Transition(s2, false));
  EXPECT_THROW(rec.AddReward(1), PlannerError);
  rec.Start(s, 1);
  EXPECT_FALSE(rec.Transition(s2, false));  // no step yet
  rec.AddReward(2);
  rec.AddReward(-1);
  rec.AddReward(5);
  const std::optional<Experience> e = rec.Transition(s2, true);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->state, s);
  EXPECT_EQ(e->option, 1);
  EXPECT_EQ(e->steps, 3);
  EXPECT_DOUBLE_EQ(e->mean_reward, 2.0);
  EXPECT_EQ(e->next_state, s2);
  EXPECT_TRUE(e->terminal);
  EXPECT_EQ(rec.steps(), 3);  // asking does not reset
  rec.Start(s2, 0);
  EXPECT_EQ(rec.steps(), 0);
}

// One update of each method, by hand. Basis of 2, two options.
TEST(MarlGq, OneUpdateByHand) {
  VectorXd w0(4), h0(4), s(2), s2(2);
  w0 << 0.5, -1, 2, 1;
  h0 << 0.1, 0.2, -0.3, 0.4;
  s << 0.25, 0.75;
  s2 << 0.5, 0.5;
  const double r = 1.5, gamma = 0.9;
  const int K = 2;
  const double d = gamma * gamma;
  // Greedy at s2: Q(s2, 0) = 0.25 - 0.5 = -0.25; Q(s2, 1) = 1 + 0.5 = 1.5 -> o' = 1.
  VectorXd phi(4), phi2(4);
  phi << 0.25, 0.75, 0, 0;  // option 0
  phi2 << 0, 0, 0.5, 0.5;
  const double delta = r + d * 1.5 - (0.125 - 0.75);
  const double ph = 0.25 * 0.1 + 0.75 * 0.2;
  const double alpha = 0.2, eta = 0.5, beta = alpha * eta;
  struct Case {
    Method m;
    VectorXd w, h;
  };
  std::vector<Case> cases = {
      {Method::kTdc, w0 + alpha * (delta * phi - d * phi2 * ph), h0 + beta * (delta - ph) * phi},
      {Method::kGtd2, w0 + alpha * (phi - d * phi2) * ph, h0 + beta * (delta - ph) * phi},
      {Method::kTd0, w0 + alpha * delta * phi, h0},
  };
  for (const Case& c : cases) {
    const GqParams p = Params(c.m, gamma, alpha, 0, eta);
    GqLearner g(2, 2, p);
    g.set_weights(w0);
    g.set_corrector(h0);
    g.Update({s, 0, r, K, s2, false}, 7);
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(g.weights()[k], c.w[k], 1e-15) << MethodName(c.m) << " " << k;
      EXPECT_NEAR(g.corrector()[k], c.h[k], 1e-15) << MethodName(c.m) << " " << k;
    }
  }
  // Terminal: Q(s', .) = 0.
  GqLearner g(2, 2, Params(Method::kTdc, gamma, alpha, 0, eta));
  g.set_weights(w0);
  g.set_corrector(h0);
  g.Update({s, 0, r, K, s2, true}, 1);
  const double delta_t = r - (0.125 - 0.75);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(g.weights()[k], w0[k] + alpha * delta_t * phi[k], 1e-15);
}

// ---------------------------------------------------------------- Baird

// Baird's counterexample (Sutton & Barto, 2nd ed., Example 11.1): seven
// states; state i < 6 has features 2 e_i + e_7, state 6 has e_6 + 2 e_7;
// reward 0; the target policy always takes "solid" (to state 6); the
// behaviour takes it with probability 1/7 and its stationary distribution is
// uniform. Expected updates (one "sweep"): every state weighted 1/7, each
// with its solid transition (importance ratio 7 times probability 1/7).
struct Baird {
  MatrixXd X = MatrixXd::Zero(7, 8);
  MatrixXd D = MatrixXd::Identity(7, 7) / 7.0;
  MatrixXd P = MatrixXd::Zero(7, 7);  // target policy: everything to state 6
  double gamma = 0.99;
  Baird() {
    for (int i = 0; i < 6; ++i) X(i, i) = 2, X(i, 7) = 1;
    X(6, 6) = 1, X(6, 7) = 2;
    P.col(6).setOnes();
  }
  static VectorXd W0() {
    VectorXd w(8);
    w << 1, 1, 1, 1, 1, 1, 10, 1;
    return w;
  }
  VectorXd ExpectedTdError(const VectorXd& w) const { return gamma * P * X * w - X * w; }
  double Rmsve(const VectorXd& w) const {  // true values are all 0
    const VectorXd v = X * w;
    return std::sqrt(v.dot(D * v));
  }
  double Rmspbe(const VectorXd& w) const {
    const MatrixXd G = X.transpose() * D * X;
    const MatrixXd proj = X * G.completeOrthogonalDecomposition().pseudoInverse() * X.transpose() * D;
    const VectorXd pd = proj * ExpectedTdError(w);
    return std::sqrt(pd.dot(D * pd));
  }
  // One expected sweep through planners/marl's per-transition corrections.
  void Sweep(Method m, double alpha, double beta, VectorXd* w, VectorXd* h) const {
    VectorXd dw = VectorXd::Zero(8), dh = VectorXd::Zero(8);
    for (int s = 0; s < 7; ++s)
      AccumulateCorrection(m, *w, *h, X.row(s).transpose(), 0.0, gamma, X.row(6).transpose(), 1.0 / 7, &dw, &dh);
    *w = Advance(*w, alpha, dw);
    *h = Advance(*h, beta, dh);
  }
};

TEST(MarlBaird, SemiGradientTdDiverges) {
  const Baird b;
  VectorXd w = Baird::W0(), h = VectorXd::Zero(8);
  VectorXd w_ref = w;  // semi-gradient DP in matrix form
  for (int sweep = 0; sweep < 500; ++sweep) {
    b.Sweep(Method::kTd0, 0.01, 0.0, &w, &h);
    w_ref += 0.01 * b.X.transpose() * b.D * b.ExpectedTdError(w_ref);
  }
  EXPECT_LE((w - w_ref).norm(), 1e-9 * w_ref.norm());
  const double rmsve = b.Rmsve(w);
  std::printf("Baird TD(0), alpha 0.01, 500 expected sweeps: RMSVE %.6g\n", rmsve);
  EXPECT_GT(rmsve, 100.0);
}

TEST(MarlBaird, TdcConverges) {
  const Baird b;
  const double alpha = 0.005, beta = 0.05;
  VectorXd w = Baird::W0(), h = VectorXd::Zero(8);
  VectorXd w_ref = w, h_ref = h;  // expected TDC in matrix form
  const MatrixXd XtD = b.X.transpose() * b.D;
  for (int sweep = 0; sweep < 1000; ++sweep) {
    b.Sweep(Method::kTdc, alpha, beta, &w, &h);
    const VectorXd delta = b.ExpectedTdError(w_ref);
    const VectorXd w_next = w_ref + alpha * (XtD * delta - b.gamma * (b.P * b.X).transpose() * b.D * b.X * h_ref);
    h_ref += beta * (XtD * delta - XtD * b.X * h_ref);
    w_ref = w_next;
  }
  EXPECT_LE((w - w_ref).norm(), 1e-9 * w_ref.norm());
  EXPECT_LE((h - h_ref).norm(), 1e-9 * (1 + h_ref.norm()));
  const double rmspbe = b.Rmspbe(w), rmsve = b.Rmsve(w);
  std::printf("Baird TDC, alpha 0.005, beta 0.05, 1000 expected sweeps: RMSPBE %.6g, RMSVE %.6g\n", rmspbe, rmsve);
  EXPECT_LT(rmspbe, 0.01);
  EXPECT_NEAR(rmsve, 1.93, 0.1);
  EXPECT_LT(rmsve, b.Rmsve(Baird::W0()));
}

// ---------------------------------------------------------------- SMDP chain

// States 0..4, 5 terminal. Options: walk (+1, K = 1, reward -1), run (+2
// capped at 5, K = 2, rewards -1, -1), rest (-1 floored at 0, K = 3, rewards
// 0.2 each). Entering 5 adds +10 to the last step's reward. The learner's
// target is Q(s, o) = R-bar + gamma^K max Q(s', .) with R-bar the mean of
// the K rewards (thesis (5.26), Algorithm 9).
struct Chain {
  static constexpr int kStates = 5, kOptionsN = 3;
  struct Outcome {
    int next;
    std::vector<double> rewards;
  };
  // `slipped`: run moves only +1, rest lasts one step (the random variant).
  static Outcome Step(int s, int o, bool slipped = false) {
    Outcome out;
    if (o == 0) out = {s + 1, {-1}};
    if (o == 1) out = {std::min(s + (slipped ? 1 : 2), 5), {-1, -1}};
    if (o == 2) out = {std::max(s - 1, 0), std::vector<double>(slipped ? 1 : 3, 0.2)};
    if (out.next == 5) out.rewards.back() += 10;
    return out;
  }
  // Q* by value iteration, independently of planners/marl: the expectation
  // over a slip of probability `slip` of R-bar + gamma^K max Q(s', .).
  static MatrixXd TrueValues(double gamma, double reward_scale = 1, double slip = 0) {
    MatrixXd q = MatrixXd::Zero(kStates, kOptionsN);
    auto backup = [&](const Outcome& out) {
      double mean = 0;
      for (double r : out.rewards) mean += r;
      mean = reward_scale * mean / out.rewards.size();
      const double v_next = out.next == 5 ? 0.0 : q.row(out.next).maxCoeff();
      return mean + std::pow(gamma, out.rewards.size()) * v_next;
    };
    for (int it = 0; it < 2000; ++it) {
      MatrixXd next(kStates, kOptionsN);
      for (int s = 0; s < kStates; ++s)
        for (int o = 0; o < kOptionsN; ++o)
          next(s, o) = (1 - slip) * backup(Step(s, o, false)) + slip * backup(Step(s, o, true));
      q = next;
    }
    return q;
  }
  static VectorXd OneHot(int s) { return VectorXd::Unit(kStates, std::min(s, kStates - 1)); }
  // A uniformly random (state, option) transition; reward noise sd `noise`.
  static Experience Sample(Rng& rng, double noise = 0, double reward_scale = 1, double slip = 0) {
    const int s = static_cast<int>(rng.UniformInt(kStates)), o = static_cast<int>(rng.UniformInt(kOptionsN));
    Outcome out = Step(s, o, slip > 0 && rng.Bernoulli(slip));
    for (double& r : out.rewards) r = reward_scale * r + (noise > 0 ? noise * rng.Normal() : 0.0);
    return {OneHot(s), o, MeanReward(out.rewards), static_cast<int>(out.rewards.size()), OneHot(out.next),
            out.next == 5};
  }
};

double MaxRelativeError(const GqLearner& g, const MatrixXd& q) {
  double worst = 0;
  for (int s = 0; s < Chain::kStates; ++s)
    for (int o = 0; o < Chain::kOptionsN; ++o)
      worst = std::max(worst, std::abs(g.Value(Chain::OneHot(s), o) - q(s, o)) / std::abs(q(s, o)));
  return worst;
}

TEST(MarlChain, LearnsTheTrueOptionValues) {
  const double gamma = 0.9;
  const MatrixXd q = Chain::TrueValues(gamma);
  ASSERT_GT(q.cwiseAbs().minCoeff(), 0.1);  // relative errors are meaningful
  struct Case {
    Method m;
    double alpha0, kappa, eta;
    int updates;
  };
  // Step sizes are indexed by episode (5.27); an episode here is 50 updates.
  const int per_episode = 50;
  const Case cases[] = {{Method::kTdc, 0.2, 0, 1.0, 20000},
                        {Method::kTdc, 1.0, 0.6, 1.0, 30000},
                        {Method::kGtd2, 0.2, 0, 1.0, 60000},
                        {Method::kTd0, 0.2, 0, 1.0, 20000}};
  for (const Case& c : cases) {
    const GqParams p = Params(c.m, gamma, c.alpha0, c.kappa, c.eta);
    GqLearner g(Chain::kStates, Chain::kOptionsN, p);
    Rng rng(11);
    for (int t = 0; t < c.updates; ++t) g.Update(Chain::Sample(rng), 1 + t / per_episode);
    const double err = MaxRelativeError(g, q);
    std::printf("chain %s alpha0 %.2g kappa %.2g, %d updates: max relative error %.3g\n", MethodName(c.m), c.alpha0,
                c.kappa, c.updates, err);
    EXPECT_LT(err, 0.01) << MethodName(c.m) << " kappa " << c.kappa;
    // The greedy option is the optimal one in every state.
    for (int s = 0; s < Chain::kStates; ++s) {
      Eigen::Index best;
      q.row(s).maxCoeff(&best);
      EXPECT_EQ(g.Greedy(Chain::OneHot(s)), static_cast<int>(best)) << "state " << s;
    }
  }
}

// The random variant (slips with probability 0.3, so random K and s', and
// reward noise): decaying steps (5.27) average the noise out.
TEST(MarlChain, LearnsTheTrueOptionValuesOfARandomSmdp) {
  const double gamma = 0.9, slip = 0.3, noise = 0.2;
  const MatrixXd q = Chain::TrueValues(gamma, 1, slip);
  ASSERT_GT(q.cwiseAbs().minCoeff(), 0.1);
  ASSERT_GT((q - Chain::TrueValues(gamma)).cwiseAbs().maxCoeff(), 0.1);  // the slips matter
  GqParams p = Params(Method::kTdc, gamma, 1.0, 1.0, 1.0);
  GqLearner g(Chain::kStates, Chain::kOptionsN, p);
  Rng rng(21);  // seeds 1..6 end between 0.0024 and 0.0045
  const int updates = 300000, per_episode = 200;
  for (int t = 0; t < updates; ++t) g.Update(Chain::Sample(rng, noise, 1, slip), 1 + t / per_episode);
  const double err = MaxRelativeError(g, q);
  std::printf("random chain tdc alpha0 1 kappa 1, %d updates: max relative error %.3g\n", updates, err);
  EXPECT_LT(err, 0.01);
}

// ---------------------------------------------------------------- diffusion

TEST(MarlDiffusion, SameTypeWeights) {
  const std::vector<int> types = {1, 1, 2, 2, 3, 3};
  MatrixXd expected = MatrixXd::Zero(6, 6);
  for (int b = 0; b < 3; ++b) expected.block(2 * b, 2 * b, 2, 2).setConstant(0.5);
  EXPECT_EQ(SameTypeWeights(types), expected);
  // Robot 2 (index 1) destroyed: it and robot 1 are on their own.
  MatrixXd dead = expected;
  dead.block(0, 0, 2, 2) = MatrixXd::Identity(2, 2);
  EXPECT_EQ(SameTypeWeights(types, {true, false, true, true, true, true}), dead);
  // Three of one type.
  EXPECT_EQ(SameTypeWeights({2, 2, 2}), MatrixXd::Constant(3, 3, 1.0 / 3));
  // Symmetric, so rows sum to 1 too: three robots of type 1, one of them destroyed.
  const MatrixXd m = SameTypeWeights({1, 2, 1, 1}, {true, true, false, true});
  EXPECT_EQ(m, m.transpose());
  EXPECT_EQ(m(0, 0), 0.5);
  EXPECT_EQ(m(3, 0), 0.5);
  EXPECT_EQ(m(2, 2), 1.0);
  EXPECT_EQ(m(1, 1), 1.0);
  EXPECT_EQ(m.col(2).sum(), 1.0);
  EXPECT_EQ(m.row(2).sum(), 1.0);
  DiffusionGq d(6, 2, 2, GqParams{});
  EXPECT_THROW(d.SetMatrices(MatrixXd::Constant(6, 6, 0.5), expected), PlannerError);
  EXPECT_NO_THROW(d.SetMatrices(expected, dead));
}

// With identity matrices the agents are independent learners, bit for bit.
TEST(MarlDiffusion, IdentityEqualsIndependentLearners) {
  GqParams p = Params(Method::kTdc, 0.9, 1.0, 0.7, 0.5);
  for (Method m : {Method::kTdc, Method::kGtd2, Method::kTd0}) {
    p.method = m;
    DiffusionGq d(6, Chain::kStates, Chain::kOptionsN, p);
    std::vector<GqLearner> solo(6, GqLearner(Chain::kStates, Chain::kOptionsN, p));
    std::vector<Rng> rngs;
    for (int i = 0; i < 6; ++i) rngs.push_back(Rng::Derive(5, {static_cast<std::uint64_t>(i)}));
    for (int n = 1; n <= 3000; ++n) {
      std::vector<std::optional<Experience>> ex(6);
      for (int i = 0; i < 6; ++i)
        if (rngs[i].Bernoulli(0.7)) ex[i] = Chain::Sample(rngs[i], 0.3);
      d.Update(ex, n);
      for (int i = 0; i < 6; ++i)
        if (ex[i]) solo[i].Update(*ex[i], n);
    }
    for (int i = 0; i < 6; ++i) {
      const VectorXd &a = d.agent(i).weights(), &b = solo[i].weights();
      const VectorXd &ha = d.agent(i).corrector(), &hb = solo[i].corrector();
      ASSERT_EQ(a.size(), b.size());
      EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * a.size()), 0) << MethodName(m) << " agent " << i;
      EXPECT_EQ(std::memcmp(ha.data(), hb.data(), sizeof(double) * ha.size()), 0) << MethodName(m) << " agent " << i;
      EXPECT_GT(a.norm(), 1.0);  // it learned something
    }
  }
}

// One adapt-then-combine round of two agents, by hand (Algorithm 10).
TEST(MarlDiffusion, OneRoundByHand) {
  GqParams p = Params(Method::kTdc, 0.8, 0.3, 0, 0.5);
  DiffusionGq d(2, 2, 2, p);
  VectorXd w1(4), w2(4), h1(4), h2(4);
  w1 << 1, 0, 0, 2;
  w2 << 0, 3, 1, 0;
  h1 << 0.1, 0, 0, 0.1;
  h2 << 0, 0.2, 0.2, 0;
  d.agent(0).set_weights(w1);
  d.agent(0).set_corrector(h1);
  d.agent(1).set_weights(w2);
  d.agent(1).set_corrector(h2);
  MatrixXd A(2, 2), C(2, 2);
  A << 0.6, 0.5, 0.4, 0.5;
  C << 0.75, 0.25, 0.25, 0.75;
  d.SetMatrices(A, C);
  VectorXd sa(2), sa2(2), sb(2), sb2(2);
  sa << 1, 0;   // agent 0: option 0 in state a, K = 1, to a2
  sa2 << 0, 1;
  sb << 0.5, 0.5;  // agent 1: option 1 in state b, K = 2, to b2
  sb2 << 1, 0;
  std::vector<std::optional<Experience>> ex = {Experience{sa, 0, 1.0, 1, sa2, false},
                                               Experience{sb, 1, -2.0, 2, sb2, false}};
  // phi vectors (block one-hot), o' greedy under the listening agent's weights.
  auto block = [](const VectorXd& x, int o) {
    VectorXd v = VectorXd::Zero(4);
    v.segment(2 * o, 2) = x;
    return v;
  };
  auto greedy = [&](const VectorXd& w, const VectorXd& x) {
    return block(x, 0).dot(w) >= block(x, 1).dot(w) ? 0 : 1;
  };
  const VectorXd* W[2] = {&w1, &w2};
  const VectorXd* H[2] = {&h1, &h2};
  const VectorXd phis[2] = {block(sa, 0), block(sb, 1)};
  const VectorXd xs_next[2] = {sa2, sb2};
  const double R[2] = {1.0, -2.0}, disc[2] = {0.8, 0.64};
  VectorXd sigma[2], varsigma[2];
  for (int i = 0; i < 2; ++i) {
    VectorXd gw = VectorXd::Zero(4), gh = VectorXd::Zero(4);
    for (int l = 0; l < 2; ++l) {
      const VectorXd phi2 = block(xs_next[l], greedy(*W[i], xs_next[l]));
      const double delta = R[l] + disc[l] * W[i]->dot(phi2) - W[i]->dot(phis[l]);
      const double ph = phis[l].dot(*H[i]);
      gw += C(l, i) * (delta * phis[l] - disc[l] * phi2 * ph);
      gh += C(l, i) * (delta - ph) * phis[l];
    }
    sigma[i] = *W[i] + 0.3 * gw;
    varsigma[i] = *H[i] + 0.15 * gh;
  }
  d.Update(ex, 1);
  for (int i = 0; i < 2; ++i) {
    const VectorXd w = A(0, i) * sigma[0] + A(1, i) * sigma[1];
    const VectorXd h = A(0, i) * varsigma[0] + A(1, i) * varsigma[1];
    EXPECT_LE((d.agent(i).weights() - w).norm(), 1e-14) << i;
    EXPECT_LE((d.agent(i).corrector() - h).norm(), 1e-14) << i;
  }
}

// (5.51) on a task shared within each type (rewards scaled by the type, with
// noise): same-type agents end with nearly equal weights, agents of other
// types do not mix in.
TEST(MarlDiffusion, SameTypeAgentsAgree) {
  const std::vector<int> types = {1, 1, 2, 2, 3, 3};
  GqParams p = Params(Method::kTdc, 0.9, 0.1, 0, 1);
  for (bool cooperative : {true, false}) {
    DiffusionGq d(6, Chain::kStates, Chain::kOptionsN, p);
    if (cooperative) d.SetMatrices(SameTypeWeights(types), SameTypeWeights(types));
    std::vector<Rng> rngs;
    for (int i = 0; i < 6; ++i) rngs.push_back(Rng::Derive(9, {static_cast<std::uint64_t>(i)}));
    for (int n = 1; n <= 6000; ++n) {
      std::vector<std::optional<Experience>> ex(6);
      for (int i = 0; i < 6; ++i) ex[i] = Chain::Sample(rngs[i], 2.0, types[i]);
      d.Update(ex, n);
    }
    double worst_pair = 0;
    for (int b = 0; b < 3; ++b) {
      const VectorXd &w1 = d.agent(2 * b).weights(), &w2 = d.agent(2 * b + 1).weights();
      worst_pair = std::max(worst_pair, (w1 - w2).norm() / std::max(w1.norm(), w2.norm()));
      // Each type learns its own task: Q* of rewards scaled by the type.
      const MatrixXd q = Chain::TrueValues(p.gamma, types[2 * b]);
      VectorXd q_flat(15);
      for (int o = 0; o < 3; ++o) q_flat.segment(5 * o, 5) = q.col(o);
      EXPECT_LT((w1 - q_flat).norm() / q_flat.norm(), 0.1) << "type " << types[2 * b];
    }
    std::printf("(5.51) %s: worst same-type relative distance %.3g\n", cooperative ? "diffusion" : "identity",
                worst_pair);
    if (cooperative) {
      EXPECT_LT(worst_pair, 0.05);
    } else {
      EXPECT_GT(worst_pair, 0.05);  // the noise alone keeps independent learners apart
    }
  }
}

TEST(MarlDiffusion, DestroyedRobotKeepsItsWeights) {
  const std::vector<int> types = {1, 1};
  GqParams p;
  p.alpha0 = 0.5;
  p.kappa = 0;
  DiffusionGq d(2, Chain::kStates, Chain::kOptionsN, p);
  const MatrixXd m = SameTypeWeights(types, {true, false});
  d.SetMatrices(m, m);
  VectorXd w = VectorXd::LinSpaced(15, 1, 15);
  d.agent(1).set_weights(w);
  Rng rng(1);
  for (int n = 1; n <= 50; ++n) d.Update({Chain::Sample(rng), std::nullopt}, n);
  EXPECT_EQ(d.agent(1).weights(), w);
  EXPECT_GT(d.agent(0).weights().norm(), 0.0);
}

// ---------------------------------------------------------------- policy

TEST(MarlPolicy, GreedyEpsilonGreedyAndValues) {
  std::vector<VectorXd> weights(2, VectorXd::Zero(kStateOptionSize));
  // The basis sums to 1, so a block of constant c gives Q = c in every state.
  weights[0].segment(2 * kStateBasisSize, kStateBasisSize).setConstant(1.5);  // move to target
  weights[1].segment(3 * kStateBasisSize, kStateBasisSize).setConstant(-1);   // move to goal, below 0
  team::RobotFeatures f;
  f.goal_distance_m = 2;
  f.elapsed_s = 10;
  f.enemies_in_range = 1;
  LearnedPolicy greedy(weights, {3.0, 60.0});
  EXPECT_EQ(greedy.name(), "learned");
  EXPECT_EQ(greedy.Choose(0, f), team::Option::kMoveToTarget);
  EXPECT_NEAR(greedy.Value(0, f, team::Option::kMoveToTarget), 1.5, 1e-14);
  EXPECT_NEAR(greedy.Value(1, f, team::Option::kMoveToGoal), -1.0, 1e-14);
  EXPECT_EQ(greedy.Choose(1, f), team::Option::kEngagement);  // tie of four zeros: the lowest
  EXPECT_THROW(greedy.Choose(2, f), PlannerError);
  Rng rng(4);
  LearnedPolicy explore(weights, {3.0, 60.0}, 1.0, &rng);
  std::set<team::Option> seen;
  for (int t = 0; t < 200; ++t) seen.insert(explore.Choose(0, f));
  EXPECT_EQ(seen.size(), 5u);
  EXPECT_THROW(LearnedPolicy(weights, {3.0, 60.0}, 0.1, nullptr), PlannerError);
  EXPECT_THROW(LearnedPolicy({VectorXd::Zero(3)}, {3.0, 60.0}), PlannerError);
}

// End to end on the full basis: one-step (terminal) decisions whose reward
// favours Engagement near the first target and Move-to-target far from it;
// the learned policy follows the learner and mostly the better option.
TEST(MarlPolicy, LearnsNearAndFarOnTheFullBasis) {
  const FeatureScaling scaling{3.0, 60.0};
  auto random_features = [](Rng& rng) {
    team::RobotFeatures f;
    f.W = rng.Bernoulli(0.5);
    f.elapsed_s = rng.Uniform(0, 60);
    f.A = rng.Bernoulli(0.5);
    f.first_target_type = 1 + static_cast<int>(rng.UniformInt(3));
    f.closest_threat_type = static_cast<int>(rng.UniformInt(4));
    f.robot_type = 1 + static_cast<int>(rng.UniformInt(3));
    f.goal_distance_m = rng.Uniform(0, 3);
    f.first_target_distance_m = rng.Uniform(0, 3);
    f.closest_threat_distance_m = rng.Uniform(0, 3);
    f.first_target_alive = true;
    f.V = rng.Bernoulli(0.5);
    f.enemies_in_range = static_cast<int>(rng.UniformInt(3));
    return f;
  };
  auto reward = [](const team::RobotFeatures& f, int o) {
    const double d = f.first_target_distance_m / 3.0;
    if (o == OptionIndex(team::Option::kEngagement)) return 1 - 2 * d;
    if (o == OptionIndex(team::Option::kMoveToTarget)) return 2 * d - 1;
    return -1.0;
  };
  GqLearner g(kStateBasisSize, kOptions, Params(Method::kTdc, 0.9, 0.5, 0, 1.0));
  Rng rng(17);
  for (int n = 1; n <= 20000; ++n) {
    const team::RobotFeatures f = random_features(rng);
    const int o = static_cast<int>(rng.UniformInt(kOptions));
    const VectorXd x = RobotStateBasis(f, scaling);
    g.Update({x, o, reward(f, o), 1, x, true}, n);
  }
  LearnedPolicy policy({g.weights()}, scaling);
  int clear = 0, right = 0;
  for (int t = 0; t < 500; ++t) {
    const team::RobotFeatures f = random_features(rng);
    const team::Option chosen = policy.Choose(0, f);
    EXPECT_EQ(OptionIndex(chosen), g.Greedy(RobotStateBasis(f, scaling)));
    const double d = f.first_target_distance_m / 3.0;
    if (d < 0.375 || d > 0.625) {
      ++clear;
      right += chosen == (d < 0.5 ? team::Option::kEngagement : team::Option::kMoveToTarget);
    }
  }
  std::printf("full basis: %d of %d clear-cut decisions right\n", right, clear);
  EXPECT_GE(right, 0.9 * clear);
}

// ------------------------------------------------ team learner (Algorithm 11)

// Two robots of one type, both choose at step 0 (greedy, zero weights: option
// 0). Robot 1 is destroyed in step 1 (R = r4 + r5 = -10 - 5 exp(0), no threat,
// no task, target = goal); robot 0's option runs on until the final report at
// step 3 (R = -5 per step). Robot 1's interrupted option must still teach both
// robots (a terminal transition, K = 1, in the round of step 1); from then on
// nobody listens to robot 1 and its weights stay. Expected weights by hand:
// round 1 (alpha_1 = 1, beta_1 = eta = 0.1, phi = [x, 0, ...]): each robot
// adapts with c = 1/2 of delta = -15 and both combine to -7.5 phi, chi to
// -0.75 phi; round 3: robot 0 alone, terminal, delta = -5 + 7.5 |x|^2,
// varphi_0 = -7.5 phi + delta phi.
TEST(MarlTeamLearner, DestroyedNeighbourAndEpisodeEndAreTerminalTransitions) {
  const GqParams params;  // TDC, alpha_n = 1/n, eta = 0.1
  TeamLearner learner({2, 2}, params, Exploration{0.0, 1.0, 0.0});
  const TeamLearner start = learner;
  const FeatureScaling scaling{3.0, 60.0};
  learner.BeginEpisode(1, scaling, 9);
  team::RobotFeatures f;
  f.robot_type = 2;
  team::SmdpStep s;
  s.decision = true;
  for (int i = 0; i < 2; ++i) {
    learner.Step(i, f, s);
    EXPECT_EQ(learner.Choose(i, f), team::Option::kEngagement);
  }
  learner.EndStep(0);
  // Step 1: robot 1 destroyed.
  team::SmdpStep go = s, dies = s;
  go.t_s = dies.t_s = 0.5;
  go.decision = false;
  dies.destroyed = true;
  team::RobotFeatures dead = f;
  dead.alive = false;
  learner.Step(0, f, go);
  learner.Step(1, dead, dies);
  learner.EndStep(0.5);
  // Step 2: robot 1 no longer reports.
  go.t_s = 1.0;
  learner.Step(0, f, go);
  learner.EndStep(1.0);
  // Step 3: the final report.
  go.t_s = 1.5;
  go.final = go.decision = true;
  learner.Step(0, f, go);
  learner.EndStep(1.5);
  const LearningStats st = learner.EndEpisode();
  EXPECT_EQ(st.transitions, 2);

  const std::vector<LearningRound>& rounds = learner.rounds();
  ASSERT_EQ(rounds.size(), 4u);
  ASSERT_TRUE(rounds[1].experiences[1].has_value());
  EXPECT_FALSE(rounds[1].experiences[0].has_value());
  EXPECT_TRUE(rounds[1].experiences[1]->terminal);
  EXPECT_EQ(rounds[1].experiences[1]->steps, 1);
  EXPECT_DOUBLE_EQ(rounds[1].experiences[1]->mean_reward, -15.0);
  EXPECT_EQ(rounds[1].alive, (std::vector<bool>{true, true}));  // robot 1 still reports in its last step
  EXPECT_FALSE(rounds[2].any());
  EXPECT_EQ(rounds[3].alive, (std::vector<bool>{true, false}));
  ASSERT_TRUE(rounds[3].experiences[0].has_value());
  EXPECT_TRUE(rounds[3].experiences[0]->terminal);
  EXPECT_EQ(rounds[3].experiences[0]->steps, 3);
  EXPECT_DOUBLE_EQ(rounds[3].experiences[0]->mean_reward, -5.0);

  const VectorXd x = RobotStateBasis(f, scaling);
  VectorXd phi = VectorXd::Zero(kStateOptionSize);
  phi.head(kStateBasisSize) = x;
  const double delta = -5.0 + 7.5 * x.squaredNorm();
  const std::vector<VectorXd> w = learner.Weights();
  EXPECT_LT((w[1] - (-7.5 * phi)).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LT((w[0] - (-7.5 + delta) * phi).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LT((learner.learners().agent(1).corrector() - (-0.75 * phi)).lpNorm<Eigen::Infinity>(), 1e-12);

  // Replaying the episode's rounds on a copy of the starting learner gives
  // the same weights and correctors bit for bit (exp marl's --batch).
  TeamLearner replayed = start;
  int calls = 0;
  replayed.Replay(rounds, 1, [&](const LearningRound&) { ++calls; });
  EXPECT_EQ(calls, 4);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(replayed.learners().agent(i).weights(), learner.learners().agent(i).weights()) << i;
    EXPECT_EQ(replayed.learners().agent(i).corrector(), learner.learners().agent(i).corrector()) << i;
  }
  // A round of another team size is refused.
  TeamLearner three({1, 1, 1}, params, Exploration{});
  EXPECT_THROW(three.Replay(rounds, 1), PlannerError);
}

}  // namespace
}  // namespace mrsim::planners::marl
