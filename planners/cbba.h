#pragma once
/// @file
/// Consensus-based bundle algorithm (docs/decisions.md, thesis (3.1)–(3.6),
/// Algorithms 2–3; Choi, Brunet, How 2009) with bid warping (Johnson, Ponda,
/// Choi, How 2012). Each agent is an object holding its own (b, p, y, z, s);
/// agents only learn about each other through messages carried by a Network
/// that can be partial, lossy, or lose members.

#include <Eigen/Dense>
#include <cstdint>
#include <optional>
#include <vector>

#include "planners/rng.h"

namespace mrsim::planners {

/// A robot taking part in the auction. Types are 1..3 (rows of M).
struct CbbaAgentSpec {
  int id = 0;
  int type = 1;
  Eigen::Vector2d position{0, 0};
};

/// A task (threat). Types are 1..3 (columns of M).
struct CbbaTaskSpec {
  int id = 0;
  int type = 1;
  Eigen::Vector2d position{0, 0};
};

/// Auction settings.
struct CbbaSettings {
  int max_tasks = 3;                                  ///< L_t
  Eigen::Matrix3d scoring = Eigen::Matrix3d::Ones();  ///< M: rows robot type, columns task type
  /// Bids never increase along a bundle (docs/decisions.md): (3.6) is not
  /// diminishing-marginal-gain, and unwarped CBBA may then cycle.
  bool bid_warping = true;
  /// Give up after this many rounds (0: 4 * N_min * D + 10).
  int max_rounds = 0;
  /// Rounds without any change of (y, z) that count as converged (0: the
  /// network diameter D, or N_agents on a lossy network).
  int quiet_rounds = 0;
  /// Distances below this are treated as this [m], so a task at the
  /// agent's position scores finitely.
  double min_distance_m = 1e-6;
};

/// Path score (3.6): sum_q m[k_i][k_{p_q}] / (d(i, p_1) + ... + d(p_{q-1}, p_q)).
double PathScore(const CbbaAgentSpec& agent, const std::vector<int>& path, const std::vector<CbbaTaskSpec>& tasks,
                 const Eigen::Matrix3d& scoring, double min_distance_m = 1e-6);

/// What an agent broadcasts: winning bids y, winners z (agent index or -1)
/// and the timestamps s of its latest information about every agent.
struct CbbaMessage {
  int sender = -1;
  std::vector<double> y;
  std::vector<int> z;
  std::vector<double> s;
};

/// One agent: its bundle, path and its view of the auction.
class CbbaAgent {
 public:
  CbbaAgent(int index, CbbaAgentSpec spec, const std::vector<CbbaTaskSpec>* tasks, const CbbaSettings* settings,
            int n_agents);
  /// Phase 1 (Algorithm 2): add tasks while |b| < L_t. Returns true if the
  /// bundle changed.
  bool BuildBundle();
  /// The message it sends now.
  CbbaMessage Message() const;
  /// Phase 2 (Algorithm 3): the update/reset/leave table of docs/decisions.md for a
  /// message from a neighbour received at time `now`; then releases the
  /// tasks it was outbid on and all tasks added after them.
  void Receive(const CbbaMessage& m, double now);
  /// Forget every bid of a departed agent (its tasks are re-auctioned).
  void ForgetAgent(int k);

  int index() const { return index_; }
  const CbbaAgentSpec& spec() const { return spec_; }
  const std::vector<int>& bundle() const { return b_; }
  const std::vector<int>& path() const { return p_; }
  const std::vector<double>& winning_bids() const { return y_; }
  const std::vector<int>& winners() const { return z_; }
  /// Score of its path (3.6).
  double Score() const;

 private:
  void Update(int j, const CbbaMessage& m);
  void Reset(int j);
  void ReleaseOutbid();
  bool Beats(double bid_a, int agent_a, double bid_b, int agent_b) const;

  int index_;
  CbbaAgentSpec spec_;
  const std::vector<CbbaTaskSpec>* tasks_;
  const CbbaSettings* settings_;
  std::vector<int> b_, p_;
  std::vector<double> bids_;  // own bid for b_[n]
  std::vector<double> y_;
  std::vector<int> z_;
  std::vector<double> s_;
};

/// Who can hear whom. Symmetric links; an agent never hears itself.
class CbbaNetwork {
 public:
  /// Everyone hears everyone.
  static CbbaNetwork Full(int n);
  /// Agents within range_m of each other (by their positions).
  static CbbaNetwork Range(const std::vector<CbbaAgentSpec>& agents, double range_m);
  /// Explicit adjacency (n x n, symmetric, zero diagonal).
  static CbbaNetwork Adjacency(std::vector<std::vector<bool>> adjacency);

  bool Linked(int a, int b) const { return adj_[a][b] && alive_[a] && alive_[b]; }
  /// Removes agent k from the network (destroyed robot).
  void Remove(int k) { alive_[k] = false; }
  bool Alive(int k) const { return alive_[k]; }
  int size() const { return static_cast<int>(adj_.size()); }
  /// Largest hop distance between live agents; -1 if they are not connected.
  int Diameter() const;
  /// Probability that one message on one link is lost.
  double message_loss = 0.0;

 private:
  std::vector<std::vector<bool>> adj_;
  std::vector<bool> alive_;
};

/// Outcome of an auction.
struct CbbaResult {
  std::vector<std::vector<int>> bundles;  ///< task indices per agent, in bundle order
  std::vector<std::vector<int>> paths;    ///< task indices per agent, in path order
  std::vector<double> scores;             ///< S_i(p_i) per agent (3.6)
  std::vector<int> winners;               ///< agent index per task, -1 if none (agent 0's view)
  std::vector<double> winning_bids;       ///< per task (agent 0's view)
  int rounds = 0;
  long messages_sent = 0;
  bool converged = false;
  bool agreed = false;  ///< every live agent holds the same y and z
  double total_score = 0.0;
};

/// Synchronous CBBA: every round each live agent builds its bundle, then
/// sends its message to every neighbour (each message lost with the
/// network's probability, drawn from `rng`), then processes what it received
/// in sender order. Stops when (y, z) did not change for `quiet_rounds`
/// rounds. `removals` (round, agent index) take agents out before that round
/// (the auction runs at least until the last of them).
CbbaResult RunCbba(const std::vector<CbbaAgentSpec>& agents, const std::vector<CbbaTaskSpec>& tasks,
                   const CbbaSettings& settings, CbbaNetwork network, Rng& rng,
                   const std::vector<std::pair<int, int>>& removals = {});

/// Sequential greedy assignment (Choi et al. Thm 1 with warped bids): repeat
/// — every agent with room computes its best marginal score c_ij (bid
/// min(c_ij, its last bid)) over the unassigned tasks; the fleet-wide largest
/// bid wins (ties: lower agent, then lower task index) — until no agent has
/// room or no task is left. With bid warping CBBA converges to this on any
/// connected network.
CbbaResult SequentialGreedy(const std::vector<CbbaAgentSpec>& agents, const std::vector<CbbaTaskSpec>& tasks,
                            const CbbaSettings& settings);

}  // namespace mrsim::planners
