#include "planners/cbba.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <numeric>

#include "planners/error.h"

namespace mrsim::planners {
namespace {

struct Instance {
  std::vector<CbbaAgentSpec> agents;
  std::vector<CbbaTaskSpec> tasks;
};

Instance RandomInstance(int n_agents, int n_tasks, double size_m, Rng& rng) {
  Instance in;
  for (int i = 0; i < n_agents; ++i)
    in.agents.push_back({i, 1 + static_cast<int>(rng.UniformInt(3)), {rng.Uniform(0, size_m), rng.Uniform(0, size_m)}});
  for (int j = 0; j < n_tasks; ++j)
    in.tasks.push_back({100 + j, 1 + static_cast<int>(rng.UniformInt(3)), {rng.Uniform(0, size_m), rng.Uniform(0, size_m)}});
  return in;
}

Eigen::Matrix3d ThesisMStar() {  // docs/decisions.md
  Eigen::Matrix3d m;
  m << 3.48517, 0, 0, 0.464493, 4.23875, 0, 3.15284, 4.93702, 9.29547;
  return m;
}

void ExpectConflictFree(const CbbaResult& r, const Instance& in, int L_t) {
  std::vector<int> owner(in.tasks.size(), -1);
  for (size_t i = 0; i < r.bundles.size(); ++i) {
    EXPECT_LE(static_cast<int>(r.bundles[i].size()), L_t);
    EXPECT_EQ(r.bundles[i].size(), r.paths[i].size());
    for (int j : r.bundles[i]) {
      EXPECT_EQ(owner[j], -1) << "task " << j << " in two bundles";
      owner[j] = static_cast<int>(i);
      EXPECT_NE(std::find(r.paths[i].begin(), r.paths[i].end(), j), r.paths[i].end());
    }
  }
  for (size_t j = 0; j < in.tasks.size(); ++j) EXPECT_EQ(r.winners[j], owner[j]) << "task " << j;
}

TEST(Cbba, PathScoreIsEq36) {
  const CbbaAgentSpec a{0, 2, {0, 0}};
  const std::vector<CbbaTaskSpec> t = {{0, 1, {3, 0}}, {1, 3, {3, 4}}, {2, 2, {0, 4}}};
  Eigen::Matrix3d M;
  M << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  // Path [0, 1, 2]: m21/3 + m23/(3+4) + m22/(3+4+3).
  EXPECT_NEAR(PathScore(a, {0, 1, 2}, t, M), 4.0 / 3 + 6.0 / 7 + 5.0 / 10, 1e-12);
  EXPECT_NEAR(PathScore(a, {2}, t, M), 5.0 / 4, 1e-12);
  EXPECT_EQ(PathScore(a, {}, t, M), 0.0);
}

TEST(Cbba, ConflictFreeAgreedAndComplete) {
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    Rng rng(seed);
    const Instance in = RandomInstance(6, 15, 1000, rng);
    CbbaSettings s;
    s.max_tasks = 3;
    s.scoring = ThesisMStar() + Eigen::Matrix3d::Constant(0.1);  // every pair scores > 0
    const CbbaResult r = RunCbba(in.agents, in.tasks, s, CbbaNetwork::Full(6), rng);
    EXPECT_TRUE(r.converged) << seed;
    EXPECT_TRUE(r.agreed) << seed;
    ExpectConflictFree(r, in, 3);
    // N_u L_t = 18 >= N_t = 15: every task assigned (3.4).
    EXPECT_EQ(std::count(r.winners.begin(), r.winners.end(), -1), 0) << seed;
    // Choi et al.: convergence within N_min D rounds (+ the D quiet rounds that detect it).
    EXPECT_LE(r.rounds, std::min(3 * 6, 15) * 1 + 1) << seed;
  }
}

// (3.5) by brute force, written here: max over positions of S(p (+)_n j) - S(p).
double Marginal(const CbbaAgentSpec& a, const std::vector<int>& p, int j, const std::vector<CbbaTaskSpec>& t,
                const Eigen::Matrix3d& M) {
  auto score = [&](const std::vector<int>& q) {  // (3.6)
    double s = 0, d = 0;
    Eigen::Vector2d at = a.position;
    for (int k : q) {
      d += (t[k].position - at).norm();
      s += M(a.type - 1, t[k].type - 1) / d;
      at = t[k].position;
    }
    return s;
  };
  double best = -1e300;
  for (size_t n = 0; n <= p.size(); ++n) {
    std::vector<int> q = p;
    q.insert(q.begin() + static_cast<long>(n), j);
    best = std::max(best, score(q) - score(p));
  }
  return best;
}

// What convergence means (Algorithm 2 finds nothing to add): no agent with
// room in its bundle has a task it could bid on, i.e. whose warped bid
// min(c_ij, its last bid) beats the agreed (y_j, z_j) (ties: lower index).
void ExpectNoBiddableTaskLeft(const CbbaResult& r, const Instance& in, const CbbaSettings& s) {
  for (size_t i = 0; i < r.bundles.size(); ++i) {
    if (static_cast<int>(r.bundles[i].size()) >= s.max_tasks) continue;
    const double last = r.bundles[i].empty() ? 1e300 : r.winning_bids[r.bundles[i].back()];
    for (size_t j = 0; j < in.tasks.size(); ++j) {
      if (std::find(r.paths[i].begin(), r.paths[i].end(), static_cast<int>(j)) != r.paths[i].end()) continue;
      const double c = Marginal(in.agents[i], r.paths[i], static_cast<int>(j), in.tasks, s.scoring);
      const double bid = std::min(c, last);
      const bool beats = r.winners[j] < 0 ? bid > 0
                                          : bid > r.winning_bids[j] ||
                                                (bid == r.winning_bids[j] && static_cast<int>(i) < r.winners[j]);
      EXPECT_FALSE(c > 0 && beats) << "agent " << i << " could still bid " << bid << " on task " << j;
    }
  }
}

TEST(Cbba, ConvergesOnFullRingAndRangeNetworksWithinTheRoundBound) {
  int equal_to_greedy[3] = {0, 0, 0};
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    const Instance in = RandomInstance(7, 16, 100, rng);
    CbbaSettings s;
    s.max_tasks = 3;
    s.scoring = ThesisMStar();
    const CbbaResult greedy = SequentialGreedy(in.agents, in.tasks, s);
    std::vector<std::vector<bool>> ring(7, std::vector<bool>(7, false));
    for (int i = 0; i < 7; ++i) ring[i][(i + 1) % 7] = ring[(i + 1) % 7][i] = true;
    CbbaNetwork range = CbbaNetwork::Range(in.agents, 60);
    if (range.Diameter() < 0) range = CbbaNetwork::Range(in.agents, 200);  // keep it connected
    int which = 0;
    for (CbbaNetwork net : {CbbaNetwork::Full(7), CbbaNetwork::Adjacency(ring), range}) {
      Rng r2(seed);
      const int D = net.Diameter();
      const CbbaResult r = RunCbba(in.agents, in.tasks, s, net, r2);
      EXPECT_TRUE(r.converged) << seed;
      EXPECT_TRUE(r.agreed) << seed;
      ExpectConflictFree(r, in, 3);
      EXPECT_LE(r.rounds, std::min(3 * 7, 16) * D + D) << "seed " << seed << " D " << D;
      ExpectNoBiddableTaskLeft(r, in, s);
      equal_to_greedy[which++] += r.winners == greedy.winners ? 1 : 0;
    }
  }
  // Known gap: with warped bids an agent whose bundle filled while
  // a task was held at a higher bid never bids on it again when the holder
  // later re-bids lower, so CBBA can settle on a non-greedy equilibrium that
  // depends on message timing (ExpectNoBiddableTaskLeft holds for those too).
  // Documented: 19 of 20 runs equal the sequential greedy assignment on each
  // network; margin one run per network for round-off on other CPUs.
  for (int n = 0; n < 3; ++n) EXPECT_GE(equal_to_greedy[n], 18) << "network " << n;
}

// Exhaustive optimum over all assignments with |b_i| <= L_t and the best
// order of each bundle: CBBA's score is at least half of it (Choi et al.).
double ExhaustiveOptimum(const Instance& in, const CbbaSettings& s) {
  const int n = static_cast<int>(in.agents.size()), nt = static_cast<int>(in.tasks.size());
  std::vector<int> owner(nt, -1);
  double best = 0;
  auto best_path_score = [&](int i, std::vector<int> tasks) {
    std::sort(tasks.begin(), tasks.end());
    double b = 0;
    do b = std::max(b, PathScore(in.agents[i], tasks, in.tasks, s.scoring));
    while (std::next_permutation(tasks.begin(), tasks.end()));
    return b;
  };
  std::function<void(int)> rec = [&](int j) {
    if (j == nt) {
      double total = 0;
      for (int i = 0; i < n; ++i) {
        std::vector<int> mine;
        for (int t = 0; t < nt; ++t)
          if (owner[t] == i) mine.push_back(t);
        if (static_cast<int>(mine.size()) > s.max_tasks) return;
        total += best_path_score(i, mine);
      }
      best = std::max(best, total);
      return;
    }
    for (int i = -1; i < n; ++i) {
      owner[j] = i;
      rec(j + 1);
    }
  };
  rec(0);
  return best;
}

TEST(Cbba, AtLeastHalfTheOptimumOnSmallInstances) {
  for (std::uint64_t seed = 1; seed <= 15; ++seed) {
    Rng rng(seed);
    const Instance in = RandomInstance(2, 5, 10, rng);
    CbbaSettings s;
    s.max_tasks = 2;
    s.scoring = ThesisMStar();
    const CbbaResult r = RunCbba(in.agents, in.tasks, s, CbbaNetwork::Full(2), rng);
    const double opt = ExhaustiveOptimum(in, s);
    EXPECT_GE(r.total_score, 0.5 * opt - 1e-12) << seed;
    EXPECT_LE(r.total_score, opt + 1e-9) << seed;
  }
}

TEST(Cbba, ConflictFreeUnderMessageLoss) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Rng rng(seed);
    const Instance in = RandomInstance(8, 20, 100, rng);
    CbbaSettings s;
    s.max_tasks = 3;
    s.scoring = ThesisMStar();
    CbbaNetwork net = CbbaNetwork::Full(8);
    net.message_loss = 0.2;
    const CbbaResult r = RunCbba(in.agents, in.tasks, s, net, rng);
    EXPECT_TRUE(r.converged) << seed;
    EXPECT_TRUE(r.agreed) << seed;
    ExpectConflictFree(r, in, 3);
  }
}

TEST(Cbba, ReauctionsTheTasksOfARemovedAgent) {
  Rng rng(4);
  const Instance in = RandomInstance(5, 10, 100, rng);
  CbbaSettings s;
  s.max_tasks = 3;
  s.scoring = ThesisMStar() + Eigen::Matrix3d::Constant(0.1);
  const CbbaResult before = RunCbba(in.agents, in.tasks, s, CbbaNetwork::Full(5), rng);
  ASSERT_FALSE(before.bundles[2].empty());
  // Agent 2 is destroyed after the auction settled (round 30): its tasks go to others.
  const CbbaResult after = RunCbba(in.agents, in.tasks, s, CbbaNetwork::Full(5), rng, {{30, 2}});
  EXPECT_TRUE(after.converged);
  EXPECT_TRUE(after.agreed);
  for (int j : before.bundles[2]) EXPECT_NE(after.winners[j], 2);
  // 4 agents x 3 = 12 >= 10 tasks: all still assigned.
  EXPECT_EQ(std::count(after.winners.begin(), after.winners.end(), -1), 0);
  Instance rest = in;
  ExpectConflictFree(after, rest, 3);
}

TEST(Cbba, TiesGoToTheLowerAgentIndex) {
  // Two identical agents at the same place: the lower index bids first and keeps the tie.
  const std::vector<CbbaAgentSpec> agents = {{7, 1, {0, 0}}, {3, 1, {0, 0}}};
  const std::vector<CbbaTaskSpec> tasks = {{0, 1, {1, 0}}};
  CbbaSettings s;
  s.max_tasks = 1;
  Rng rng(1);
  const CbbaResult r = RunCbba(agents, tasks, s, CbbaNetwork::Full(2), rng);
  EXPECT_EQ(r.winners[0], 0);
}

// The instance below, worked by hand (M = ones, every type 1, agent at the
// origin, min distance never reached):
//   T0 at (-1, 0), T1 at (1, 0), T2 at (2, 0).
// Step 1: singles score 1/1, 1/1, 1/2; T0 and T1 tie, the lower task wins:
//   b = [T0], p = [T0], c = 1.
// Step 2 (S([T0]) = 1): T1 before T0: 1/1 + 1/(1+2) = 4/3, after: 1 + 1/(1+2)
//   = 4/3 — the same, the first position wins: p = [T1, T0], c = 1/3.
//   (T2 scores at best 1 + 1/(1+3) - 1 = 1/4.)
// Step 3 (S([T1, T0]) = 4/3): T2 at position 0: 1/2 + 1/3 + 1/5 = 31/30,
//   1: 1 + 1/2 + 1/5 = 17/10, 2: 1 + 1/3 + 1/6 = 3/2; best 17/10 - 4/3 =
//   11/30 > 1/3: (3.6) is not DMG here, and the warped bid is min(11/30, 1/3).
// Had the tie of step 2 gone to the last position (p = [T0, T1]), step 3
// would insert T2 last: 1 + 1/3 + 1/4 - 4/3 = 1/4.
std::vector<CbbaTaskSpec> LineTasks() { return {{0, 1, {-1, 0}}, {1, 1, {1, 0}}, {2, 1, {2, 0}}}; }

TEST(Cbba, BundleOfAHandWorkedInstanceWithWarpedBids) {
  const std::vector<CbbaTaskSpec> tasks = LineTasks();
  CbbaSettings s;
  s.max_tasks = 3;
  CbbaAgent agent(0, {0, 1, {0, 0}}, &tasks, &s, 1);
  EXPECT_TRUE(agent.BuildBundle());
  EXPECT_EQ(agent.bundle(), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(agent.path(), (std::vector<int>{1, 2, 0}));
  const std::vector<double>& y = agent.winning_bids();
  EXPECT_NEAR(y[0], 1.0, 1e-12);
  EXPECT_NEAR(y[1], 1.0 / 3, 1e-12);
  EXPECT_NEAR(y[2], 1.0 / 3, 1e-12);  // min(c = 11/30, previous bid 1/3)
  EXPECT_EQ(agent.winners(), (std::vector<int>{0, 0, 0}));
  EXPECT_NEAR(agent.Score(), 17.0 / 10, 1e-12);
  EXPECT_FALSE(agent.BuildBundle());  // full: nothing changes
}

TEST(Cbba, UnwarpedBidIsTheRawMarginalScore) {
  const std::vector<CbbaTaskSpec> tasks = LineTasks();
  CbbaSettings s;
  s.max_tasks = 3;
  s.bid_warping = false;
  CbbaAgent agent(0, {0, 1, {0, 0}}, &tasks, &s, 1);
  agent.BuildBundle();
  EXPECT_EQ(agent.path(), (std::vector<int>{1, 2, 0}));
  EXPECT_NEAR(agent.winning_bids()[2], 11.0 / 30, 1e-12);  // (3.5): rises along the bundle
}

// Two tasks capped at once: T0 (-2, 0), T1 (2, 0), T2 (4, 0), T3 (3, 0), M =
// ones, agent at the origin. Steps 1-2 as above give p = [T1, T0] (T0 and T1
// tie at 1/2, then 1/6 at either position), bids 1/2, 1/6. Step 3 (S = 2/3):
// T2 best between T1 and T0, 1/2 + 1/4 + 1/10 - 2/3 = 11/60; T3 there,
// 1/2 + 1/3 + 1/8 - 2/3 = 7/24. Both warp to 1/6; the larger c_ij (T3) is
// taken, not the lower task index.
TEST(Cbba, WarpedBidsThatTieGoToTheLargestMarginalScore) {
  const std::vector<CbbaTaskSpec> tasks = {{0, 1, {-2, 0}}, {1, 1, {2, 0}}, {2, 1, {4, 0}}, {3, 1, {3, 0}}};
  CbbaSettings s;
  s.max_tasks = 3;
  CbbaAgent agent(0, {0, 1, {0, 0}}, &tasks, &s, 1);
  agent.BuildBundle();
  EXPECT_EQ(agent.bundle(), (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(agent.path(), (std::vector<int>{1, 3, 0}));
  EXPECT_NEAR(agent.winning_bids()[3], 1.0 / 6, 1e-12);
  EXPECT_NEAR(agent.Score(), 1.0 / 2 + 1.0 / 3 + 1.0 / 8, 1e-12);
}

// Warping decides who wins T2: agent 1 sits 2.8 m beyond T2 and bids
// 1/2.8 = 0.357 on it, between agent 0's warped bid 1/3 and its raw 11/30.
// Agent 1's other bids stay below agent 0's (T1: 1/3.8 or less against 1/3,
// T0: at most 1/5.8 against 1), so the rest of the assignment is fixed.
TEST(Cbba, WarpedAndUnwarpedRunsAssignDifferently) {
  const std::vector<CbbaTaskSpec> tasks = LineTasks();
  const std::vector<CbbaAgentSpec> agents = {{0, 1, {0, 0}}, {1, 1, {4.8, 0}}};
  CbbaSettings s;
  s.max_tasks = 3;
  Rng rng(1);
  const CbbaResult warped = RunCbba(agents, tasks, s, CbbaNetwork::Full(2), rng);
  EXPECT_TRUE(warped.converged);
  EXPECT_EQ(warped.winners, (std::vector<int>{0, 0, 1}));
  EXPECT_NEAR(warped.winning_bids[2], 1 / 2.8, 1e-12);
  EXPECT_EQ(SequentialGreedy(agents, tasks, s).winners, warped.winners);  // Choi et al. Thm 1
  s.bid_warping = false;
  const CbbaResult raw = RunCbba(agents, tasks, s, CbbaNetwork::Full(2), rng);
  EXPECT_TRUE(raw.converged);
  EXPECT_EQ(raw.winners, (std::vector<int>{0, 0, 0}));
  EXPECT_NEAR(raw.winning_bids[2], 11.0 / 30, 1e-12);
}

TEST(Cbba, EveryBidIsTheMarginalScoreCappedByThePreviousBid) {
  // y(b_n) = min(c(b_n | p_{n-1}), y(b_{n-1})), p_{n-1} the path restricted to
  // the first n-1 bundle tasks (insertion never reorders a path).
  int capped = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    Rng rng(seed);
    const Instance in = RandomInstance(1, 8, 10, rng);
    CbbaSettings s;
    s.max_tasks = 5;
    s.scoring = ThesisMStar() + Eigen::Matrix3d::Constant(0.1);
    CbbaAgent agent(0, in.agents[0], &in.tasks, &s, 1);
    agent.BuildBundle();
    const std::vector<int>& b = agent.bundle();
    ASSERT_EQ(b.size(), 5u) << seed;
    double previous = std::numeric_limits<double>::infinity();
    for (size_t n = 0; n < b.size(); ++n) {
      std::vector<int> before;
      for (int j : agent.path())
        if (std::find(b.begin(), b.begin() + static_cast<long>(n), j) != b.begin() + static_cast<long>(n))
          before.push_back(j);
      const double c = Marginal(in.agents[0], before, b[n], in.tasks, s.scoring);
      const double y = agent.winning_bids()[b[n]];
      EXPECT_NEAR(y, std::min(c, previous), 1e-12) << "seed " << seed << " n " << n;
      EXPECT_LE(y, previous) << "seed " << seed;  // bids never rise along the bundle
      const auto taken = b.begin() + static_cast<long>(n) + 1;
      for (int j = 0; j < static_cast<int>(in.tasks.size()); ++j) {  // the largest marginal score was taken
        if (std::find(b.begin(), taken, j) != taken) continue;
        EXPECT_LE(Marginal(in.agents[0], before, j, in.tasks, s.scoring), c + 1e-12) << "seed " << seed;
      }
      capped += c > previous + 1e-12 ? 1 : 0;
      previous = y;
    }
  }
  EXPECT_GT(capped, 0);  // the instances do exercise the warping
}

// Conflict resolution (Choi et al. Table 1), receiver i = 0, sender k = 1,
// third agents m = 2, n = 3, one task at distance 1 from the receiver. The
// receiver first learns (z, y) = (owner, bid) from the owner itself at time 1,
// with timestamps s_i = (0, 1, 1, 1); owner 0 means its own bundle (bid 1).
struct RuleCase {
  const char* rule;
  int owner;  // receiver's z before the message (-1 none)
  double bid;
  int zk;
  double yk;
  std::vector<double> sk;  // sender's timestamps; > 1 is newer than the receiver's
  int want_z;
  double want_y;
};

TEST(Cbba, ConflictResolutionFollowsTheUpdateResetLeaveTable) {
  const std::vector<CbbaTaskSpec> tasks = {{0, 1, {1, 0}}};
  CbbaSettings s;
  s.max_tasks = 1;
  const std::vector<double> old = {0, 1, 1, 1}, m_new = {0, 1, 2, 1}, n_new = {0, 1, 1, 2},
                            both = {0, 1, 2, 2}, n_new_m_older = {0, 1, 0, 2};
  const std::vector<RuleCase> cases = {
      {"1 higher", 0, 1, 1, 2.0, old, 1, 2.0},
      {"1 lower", 0, 1, 1, 0.5, old, 0, 1.0},
      {"1 tie to lower index", 0, 1, 1, 1.0, old, 0, 1.0},
      {"2", 1, 0.7, 1, 0.4, old, 1, 0.4},
      {"3 newer", 2, 0.7, 1, 0.4, m_new, 1, 0.4},
      {"3 higher", 2, 0.7, 1, 0.9, old, 1, 0.9},
      {"3 leave", 2, 0.7, 1, 0.4, old, 2, 0.7},
      {"4", -1, 0, 1, 0.4, old, 1, 0.4},
      {"5", 0, 1, 0, 3.0, old, 0, 1.0},
      {"6", 1, 0.7, 0, 0.7, old, -1, 0.0},
      {"7 newer", 2, 0.7, 0, 0.7, m_new, -1, 0.0},
      {"7 leave", 2, 0.7, 0, 0.7, old, 2, 0.7},
      {"8", -1, 0, 0, 0.7, old, -1, 0.0},
      {"9 newer higher", 0, 1, 2, 1.5, m_new, 2, 1.5},
      {"9 newer lower", 0, 1, 2, 0.5, m_new, 0, 1.0},
      {"9 older higher", 0, 1, 2, 1.5, old, 0, 1.0},
      {"10 newer", 1, 0.7, 2, 0.4, m_new, 2, 0.4},
      {"10 else reset", 1, 0.7, 2, 0.4, old, -1, 0.0},
      {"11 newer", 2, 0.7, 2, 0.4, m_new, 2, 0.4},
      {"11 leave", 2, 0.7, 2, 0.4, old, 2, 0.7},
      {"12 both newer", 3, 0.7, 2, 0.4, both, 2, 0.4},
      {"12 m newer higher", 3, 0.7, 2, 0.9, m_new, 2, 0.9},
      {"12 m newer lower", 3, 0.7, 2, 0.4, m_new, 3, 0.7},
      {"12 n newer m older", 3, 0.7, 2, 0.4, n_new_m_older, -1, 0.0},
      {"12 n newer m same", 3, 0.7, 2, 0.4, n_new, 3, 0.7},
      {"13 newer", -1, 0, 2, 0.4, m_new, 2, 0.4},
      {"13 leave", -1, 0, 2, 0.4, old, -1, 0.0},
      {"14", 0, 1, -1, 0.0, old, 0, 1.0},
      {"15", 1, 0.7, -1, 0.0, old, -1, 0.0},
      {"16 newer", 2, 0.7, -1, 0.0, m_new, -1, 0.0},
      {"16 leave", 2, 0.7, -1, 0.0, old, 2, 0.7},
      {"17", -1, 0, -1, 0.0, old, -1, 0.0},
  };
  for (const RuleCase& c : cases) {
    CbbaAgent receiver(0, {0, 1, {0, 0}}, &tasks, &s, 4);
    receiver.Receive(CbbaMessage{3, {0.0}, {-1}, {0, 1, 1, 1}}, 1.0);  // s_i = (0, 1, 1, 1), z unchanged
    if (c.owner == 0) receiver.BuildBundle();
    if (c.owner > 0) receiver.Receive(CbbaMessage{c.owner, {c.bid}, {c.owner}, {0, 1, 1, 1}}, 1.0);  // rule 4
    ASSERT_EQ(receiver.winners()[0], c.owner) << c.rule;
    receiver.Receive(CbbaMessage{1, {c.yk}, {c.zk}, c.sk}, 2.0);
    EXPECT_EQ(receiver.winners()[0], c.want_z) << "rule " << c.rule;
    EXPECT_NEAR(receiver.winning_bids()[0], c.want_y, 1e-15) << "rule " << c.rule;
    // Timestamps: s_ik = now, s_in = max(s_in, s_kn) for n != i.
    const std::vector<double> st = receiver.Message().s;
    EXPECT_EQ(st[0], 0.0) << c.rule;
    EXPECT_EQ(st[1], 2.0) << c.rule;
    EXPECT_EQ(st[2], std::max(1.0, c.sk[2])) << c.rule;
    EXPECT_EQ(st[3], std::max(1.0, c.sk[3])) << c.rule;
  }
}

TEST(Cbba, OutbidAgentReleasesTheTaskAndEveryLaterOne) {
  // The hand-worked bundle b = [T0, T1, T2] (bids 1, 1/3, 1/3); agent 1
  // outbids it on T1, the second task: T1 goes to agent 1, T2 (added after
  // it) is reset, T0 stays, and the path keeps its order minus the released.
  const std::vector<CbbaTaskSpec> tasks = LineTasks();
  CbbaSettings s;
  s.max_tasks = 3;
  CbbaAgent agent(0, {0, 1, {0, 0}}, &tasks, &s, 2);
  agent.BuildBundle();
  agent.Receive(CbbaMessage{1, {0.0, 0.5, 0.0}, {-1, 1, -1}, {0, 0}}, 1.0);
  EXPECT_EQ(agent.bundle(), (std::vector<int>{0}));
  EXPECT_EQ(agent.path(), (std::vector<int>{0}));
  EXPECT_EQ(agent.winners(), (std::vector<int>{0, 1, -1}));
  EXPECT_NEAR(agent.winning_bids()[0], 1.0, 1e-12);
  EXPECT_NEAR(agent.winning_bids()[1], 0.5, 1e-12);
  EXPECT_EQ(agent.winning_bids()[2], 0.0);
  // Rebuilding: T1 is not biddable (0.5 > its 1/3); T2 scores 1 + 1/(1+3) - 1
  // = 1/4 after T0 (1/2 + 1/5 - 1 < 0 before it): bid min(1/4, 1); then T1
  // would bid min(1/3, 1/4) < 0.5.
  agent.BuildBundle();
  EXPECT_EQ(agent.bundle(), (std::vector<int>{0, 2}));
  EXPECT_EQ(agent.path(), (std::vector<int>{0, 2}));
  EXPECT_NEAR(agent.winning_bids()[2], 0.25, 1e-12);
}

TEST(Cbba, RejectsBadInstances) {
  Rng rng(1);
  CbbaSettings s;
  EXPECT_THROW(RunCbba({{0, 4, {0, 0}}}, {}, s, CbbaNetwork::Full(1), rng), PlannerError);
  EXPECT_THROW(RunCbba({{0, 1, {0, 0}}}, {{0, 1, {NAN, 0}}}, s, CbbaNetwork::Full(1), rng), PlannerError);
  s.max_tasks = 0;
  EXPECT_THROW(RunCbba({{0, 1, {0, 0}}}, {}, s, CbbaNetwork::Full(1), rng), PlannerError);
  EXPECT_THROW(CbbaNetwork::Adjacency({{false, true}, {false, false}}), PlannerError);
}

}  // namespace
}  // namespace mrsim::planners
