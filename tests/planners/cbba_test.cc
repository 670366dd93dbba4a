#include "planners/cbba.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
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

Eigen::Matrix3d ThesisMStar() {  // SPEC §2.3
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

TEST(Cbba, ConvergesOnFullRingAndRangeNetworksWithinTheRoundBound) {
  int equal_to_greedy = 0, total = 0;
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
    for (CbbaNetwork net : {CbbaNetwork::Full(7), CbbaNetwork::Adjacency(ring), range}) {
      Rng r2(seed);
      const int D = net.Diameter();
      const CbbaResult r = RunCbba(in.agents, in.tasks, s, net, r2);
      EXPECT_TRUE(r.converged) << seed;
      EXPECT_TRUE(r.agreed) << seed;
      ExpectConflictFree(r, in, 3);
      EXPECT_LE(r.rounds, std::min(3 * 7, 16) * D + D) << "seed " << seed << " D " << D;
      ++total;
      equal_to_greedy += r.winners == greedy.winners ? 1 : 0;
    }
  }
  // Known gap (issue 6): with warped bids an agent whose bundle filled while
  // a task was held at a higher bid never bids on it again when the holder
  // later re-bids lower, so CBBA can settle on a non-greedy equilibrium that
  // depends on message timing. Measured when written: 57 of 60 runs equal
  // the sequential greedy assignment.
  EXPECT_GE(equal_to_greedy, total * 9 / 10);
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
  EXPECT_TRUE(after.bundles[2].empty());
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
