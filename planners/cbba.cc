#include "planners/cbba.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>

#include "planners/error.h"

namespace mrsim::planners {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

struct Insertion {
  double marginal = kNegInf;
  int position = 0;
};

// Best insertion of task j into path p: max_n S(p (+)_n j) - S(p) (3.5).
Insertion BestInsertion(const CbbaAgentSpec& agent, std::vector<int>& p, int j, const std::vector<CbbaTaskSpec>& tasks,
                        const CbbaSettings& s, double base) {
  Insertion best;
  for (size_t n = 0; n <= p.size(); ++n) {
    p.insert(p.begin() + static_cast<long>(n), j);
    const double c = PathScore(agent, p, tasks, s.scoring, s.min_distance_m) - base;
    p.erase(p.begin() + static_cast<long>(n));
    if (c > best.marginal) {  // first position wins ties
      best.marginal = c;
      best.position = static_cast<int>(n);
    }
  }
  return best;
}

void Validate(const std::vector<CbbaAgentSpec>& agents, const std::vector<CbbaTaskSpec>& tasks,
              const CbbaSettings& s) {
  if (s.max_tasks < 1) throw PlannerError("CBBA: max_tasks (L_t) must be >= 1");
  if (!s.scoring.allFinite() || (s.scoring.array() < 0).any()) {
    throw PlannerError("CBBA: scoring matrix entries must be finite and >= 0");
  }
  for (const auto& a : agents) {
    if (a.type < 1 || a.type > 3) throw PlannerError("CBBA: agent " + std::to_string(a.id) + " type must be 1..3");
    if (!a.position.allFinite()) throw PlannerError("CBBA: agent " + std::to_string(a.id) + " position must be finite");
  }
  for (const auto& t : tasks) {
    if (t.type < 1 || t.type > 3) throw PlannerError("CBBA: task " + std::to_string(t.id) + " type must be 1..3");
    if (!t.position.allFinite()) throw PlannerError("CBBA: task " + std::to_string(t.id) + " position must be finite");
  }
}

}  // namespace

double PathScore(const CbbaAgentSpec& agent, const std::vector<int>& path, const std::vector<CbbaTaskSpec>& tasks,
                 const Eigen::Matrix3d& scoring, double min_distance_m) {
  double score = 0.0, dist = 0.0;
  Eigen::Vector2d at = agent.position;
  for (int j : path) {
    dist += std::max((tasks[j].position - at).norm(), min_distance_m);  // cumulative travel to task j
    score += scoring(agent.type - 1, tasks[j].type - 1) / dist;        // (3.6)
    at = tasks[j].position;
  }
  return score;
}

CbbaAgent::CbbaAgent(int index, CbbaAgentSpec spec, const std::vector<CbbaTaskSpec>* tasks,
                     const CbbaSettings* settings, int n_agents)
    : index_(index),
      spec_(std::move(spec)),
      tasks_(tasks),
      settings_(settings),
      y_(tasks->size(), 0.0),
      z_(tasks->size(), -1),
      s_(n_agents, 0.0) {}

double CbbaAgent::Score() const { return PathScore(spec_, p_, *tasks_, settings_->scoring, settings_->min_distance_m); }

bool CbbaAgent::Beats(double bid_a, int agent_a, double bid_b, int agent_b) const {
  // Larger bid wins; equal bids go to the lower agent index; no agent loses to nobody.
  if (agent_b < 0) return agent_a >= 0 && bid_a > 0.0;
  if (agent_a < 0) return false;
  return bid_a > bid_b || (bid_a == bid_b && agent_a < agent_b);
}

bool CbbaAgent::BuildBundle() {
  bool changed = false;
  const int nt = static_cast<int>(tasks_->size());
  std::vector<bool> in_path(nt, false);
  for (int j : p_) in_path[j] = true;
  while (static_cast<int>(b_.size()) < settings_->max_tasks) {  // Algorithm 2 line 3
    const double base = Score();
    int best_j = -1;
    Insertion best;
    double best_bid = 0.0;
    for (int j = 0; j < nt; ++j) {
      if (in_path[j]) continue;
      const Insertion ins = BestInsertion(spec_, p_, j, *tasks_, *settings_, base);
      if (!(ins.marginal > 0.0)) continue;
      const double bid = settings_->bid_warping && !bids_.empty() ? std::min(ins.marginal, bids_.back()) : ins.marginal;
      if (!Beats(bid, index_, y_[j], z_[j])) continue;  // not biddable
      // Largest (warped) bid, then largest marginal score, then lower task index.
      if (bid > best_bid || (bid == best_bid && ins.marginal > best.marginal)) {
        best = ins;
        best_j = j;
        best_bid = bid;
      }
    }
    if (best_j < 0) break;
    b_.push_back(best_j);                                  // b <- b (+)_end J
    p_.insert(p_.begin() + best.position, best_j);         // p <- p (+)_n J
    bids_.push_back(best_bid);
    y_[best_j] = best_bid;
    z_[best_j] = index_;
    in_path[best_j] = true;
    changed = true;
  }
  return changed;
}

CbbaMessage CbbaAgent::Message() const { return CbbaMessage{index_, y_, z_, s_}; }

void CbbaAgent::Update(int j, const CbbaMessage& m) {
  y_[j] = m.y[j];
  z_[j] = m.z[j];
}

void CbbaAgent::Reset(int j) {
  y_[j] = 0.0;
  z_[j] = -1;
}

void CbbaAgent::Receive(const CbbaMessage& msg, double now) {
  const int i = index_, k = msg.sender;
  const int nt = static_cast<int>(tasks_->size());
  for (int j = 0; j < nt; ++j) {
    const int zk = msg.z[j], zi = z_[j];
    const double yk = msg.y[j], yi = y_[j];
    // Newer information about agent a: the sender heard from a later than we did.
    auto newer = [&](int a) { return msg.s[a] > s_[a]; };
    if (zk == k) {  // sender thinks it wins
      if (zi == i) {
        if (Beats(yk, k, yi, i)) Update(j, msg);  // rule 1
      } else if (zi == k) {
        Update(j, msg);  // rule 2
      } else if (zi >= 0) {
        if (newer(zi) || Beats(yk, k, yi, zi)) Update(j, msg);  // rule 3
      } else {
        Update(j, msg);  // rule 4
      }
    } else if (zk == i) {  // sender thinks the receiver wins
      if (zi == i) {
        // rule 5: leave
      } else if (zi == k) {
        Reset(j);  // rule 6
      } else if (zi >= 0) {
        if (newer(zi)) Reset(j);  // rule 7
      }  // rule 8: leave
    } else if (zk >= 0) {  // sender thinks a third agent m = zk wins
      const int mm = zk;
      if (zi == i) {
        if (newer(mm) && Beats(yk, mm, yi, i)) Update(j, msg);  // rule 9
      } else if (zi == k) {
        if (newer(mm)) Update(j, msg);  // rule 10
        else Reset(j);
      } else if (zi == mm) {
        if (newer(mm)) Update(j, msg);  // rule 11
      } else if (zi >= 0) {  // rule 12: receiver thinks n = zi
        const int nn = zi;
        if (newer(mm) && newer(nn)) Update(j, msg);
        else if (newer(mm) && Beats(yk, mm, yi, nn)) Update(j, msg);
        else if (newer(nn) && s_[mm] > msg.s[mm]) Reset(j);
      } else {
        if (newer(mm)) Update(j, msg);  // rule 13
      }
    } else {  // sender thinks nobody wins
      if (zi == i) {
        // rule 14: leave
      } else if (zi == k) {
        Update(j, msg);  // rule 15
      } else if (zi >= 0) {
        if (newer(zi)) Update(j, msg);  // rule 16
      }  // rule 17: leave
    }
  }
  // Timestamps: direct contact with k now, relayed information otherwise.
  for (size_t a = 0; a < s_.size(); ++a)
    if (static_cast<int>(a) != i) s_[a] = std::max(s_[a], msg.s[a]);
  s_[k] = now;
  ReleaseOutbid();
}

void CbbaAgent::ReleaseOutbid() {
  size_t cut = b_.size();
  for (size_t n = 0; n < b_.size(); ++n) {
    if (z_[b_[n]] != index_) {
      cut = n;
      break;
    }
  }
  if (cut == b_.size()) return;
  for (size_t n = cut + 1; n < b_.size(); ++n) Reset(b_[n]);  // tasks added after the outbid one
  for (size_t n = cut; n < b_.size(); ++n) p_.erase(std::find(p_.begin(), p_.end(), b_[n]));
  b_.resize(cut);
  bids_.resize(cut);
}

void CbbaAgent::ForgetAgent(int k) {
  for (size_t j = 0; j < z_.size(); ++j)
    if (z_[j] == k) Reset(static_cast<int>(j));
}

CbbaNetwork CbbaNetwork::Full(int n) {
  std::vector<std::vector<bool>> a(n, std::vector<bool>(n, true));
  for (int i = 0; i < n; ++i) a[i][i] = false;
  return Adjacency(std::move(a));
}

CbbaNetwork CbbaNetwork::Range(const std::vector<CbbaAgentSpec>& agents, double range_m) {
  if (!(range_m > 0) || !std::isfinite(range_m)) throw PlannerError("CBBA network: range must be a positive number");
  const int n = static_cast<int>(agents.size());
  std::vector<std::vector<bool>> a(n, std::vector<bool>(n, false));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      a[i][j] = i != j && (agents[i].position - agents[j].position).norm() <= range_m;
  return Adjacency(std::move(a));
}

CbbaNetwork CbbaNetwork::Adjacency(std::vector<std::vector<bool>> adjacency) {
  const size_t n = adjacency.size();
  for (size_t i = 0; i < n; ++i) {
    if (adjacency[i].size() != n) throw PlannerError("CBBA network: adjacency must be square");
    if (adjacency[i][i]) throw PlannerError("CBBA network: adjacency diagonal must be zero");
    for (size_t j = 0; j < n; ++j)
      if (adjacency[i][j] != adjacency[j][i]) throw PlannerError("CBBA network: adjacency must be symmetric");
  }
  CbbaNetwork net;
  net.adj_ = std::move(adjacency);
  net.alive_.assign(n, true);
  return net;
}

int CbbaNetwork::Diameter() const {
  const int n = size();
  int diameter = 0, first = -1;
  for (int s = 0; s < n; ++s) {
    if (!alive_[s]) continue;
    if (first < 0) first = s;
    std::vector<int> dist(n, -1);
    std::deque<int> q{s};
    dist[s] = 0;
    while (!q.empty()) {
      const int u = q.front();
      q.pop_front();
      for (int v = 0; v < n; ++v) {
        if (Linked(u, v) && dist[v] < 0) {
          dist[v] = dist[u] + 1;
          q.push_back(v);
        }
      }
    }
    for (int v = 0; v < n; ++v) {
      if (!alive_[v]) continue;
      if (dist[v] < 0) return -1;
      diameter = std::max(diameter, dist[v]);
    }
  }
  return diameter;
}

namespace {

CbbaResult Collect(const std::vector<CbbaAgent>& agents, const CbbaNetwork* net) {
  CbbaResult r;
  int view = -1;
  for (size_t i = 0; i < agents.size(); ++i) {
    const bool alive = !net || net->Alive(static_cast<int>(i));
    r.bundles.push_back(alive ? agents[i].bundle() : std::vector<int>{});
    r.paths.push_back(alive ? agents[i].path() : std::vector<int>{});
    r.scores.push_back(alive ? agents[i].Score() : 0.0);
    r.total_score += r.scores.back();
    if (alive && view < 0) view = static_cast<int>(i);
  }
  r.agreed = true;
  if (view >= 0) {
    r.winners = agents[view].winners();
    r.winning_bids = agents[view].winning_bids();
    for (size_t i = 0; i < agents.size(); ++i) {
      if (net && !net->Alive(static_cast<int>(i))) continue;
      if (agents[i].winners() != r.winners || agents[i].winning_bids() != r.winning_bids) r.agreed = false;
    }
  }
  return r;
}

}  // namespace

CbbaResult RunCbba(const std::vector<CbbaAgentSpec>& specs, const std::vector<CbbaTaskSpec>& tasks,
                   const CbbaSettings& settings, CbbaNetwork network, Rng& rng,
                   const std::vector<std::pair<int, int>>& removals) {
  Validate(specs, tasks, settings);
  const int n = static_cast<int>(specs.size());
  if (network.size() != n) throw PlannerError("CBBA: the network must have one node per agent");
  if (!(network.message_loss >= 0.0 && network.message_loss < 1.0)) {
    throw PlannerError("CBBA: message loss must be in [0, 1)");
  }
  std::vector<CbbaAgent> agents;
  agents.reserve(n);
  for (int i = 0; i < n; ++i) agents.emplace_back(i, specs[i], &tasks, &settings, n);

  const int nt = static_cast<int>(tasks.size());
  const int n_min = std::max(1, std::min(settings.max_tasks * n, nt));
  const int D = std::max(1, network.Diameter());
  const int max_rounds = settings.max_rounds > 0 ? settings.max_rounds : 4 * n_min * D + 10;
  int quiet_needed = settings.quiet_rounds > 0 ? settings.quiet_rounds : D;
  if (network.message_loss > 0.0 && settings.quiet_rounds <= 0) quiet_needed = std::max(D, n) + 2;

  int last_removal = 0;
  for (const auto& rm : removals) last_removal = std::max(last_removal, rm.first);
  CbbaResult r;
  int quiet = 0;
  std::vector<CbbaMessage> inbox;
  for (int round = 1; round <= max_rounds + last_removal; ++round) {
    bool removed = false;
    for (const auto& [at, k] : removals) {
      if (at == round && k >= 0 && k < n && network.Alive(k)) {
        network.Remove(k);
        for (int i = 0; i < n; ++i)
          if (network.Alive(i)) agents[i].ForgetAgent(k);
        removed = true;
      }
    }
    std::vector<std::vector<int>> before_z(n);
    std::vector<std::vector<double>> before_y(n);
    for (int i = 0; i < n; ++i) {
      before_z[i] = agents[i].winners();
      before_y[i] = agents[i].winning_bids();
    }
    for (int i = 0; i < n; ++i)  // Phase 1
      if (network.Alive(i)) agents[i].BuildBundle();
    std::vector<CbbaMessage> sent(n);
    for (int i = 0; i < n; ++i)
      if (network.Alive(i)) sent[i] = agents[i].Message();
    for (int i = 0; i < n; ++i) {  // Phase 2: every agent hears its neighbours' messages of this round
      if (!network.Alive(i)) continue;
      for (int k = 0; k < n; ++k) {
        if (!network.Linked(k, i)) continue;
        ++r.messages_sent;
        if (network.message_loss > 0.0 && rng.Bernoulli(network.message_loss)) continue;
        agents[i].Receive(sent[k], static_cast<double>(round));
      }
    }
    bool changed = removed;
    for (int i = 0; i < n && !changed; ++i) {
      if (!network.Alive(i)) continue;
      changed = agents[i].winners() != before_z[i] || agents[i].winning_bids() != before_y[i];
    }
    r.rounds = round;
    quiet = changed ? 0 : quiet + 1;
    if (quiet >= quiet_needed && round >= last_removal) {
      r.converged = true;
      break;
    }
  }
  CbbaResult out = Collect(agents, &network);
  out.rounds = r.rounds;
  out.messages_sent = r.messages_sent;
  out.converged = r.converged;
  return out;
}

CbbaResult SequentialGreedy(const std::vector<CbbaAgentSpec>& specs, const std::vector<CbbaTaskSpec>& tasks,
                            const CbbaSettings& settings) {
  Validate(specs, tasks, settings);
  const int n = static_cast<int>(specs.size()), nt = static_cast<int>(tasks.size());
  std::vector<std::vector<int>> bundles(n), paths(n);
  std::vector<double> last_bid(n, std::numeric_limits<double>::infinity());
  std::vector<int> winner(nt, -1);
  std::vector<double> bid_of(nt, 0.0);
  for (;;) {
    // Fleet-wide best (warped bid, then lower agent, then larger marginal
    // score, then lower task): the order in which CBBA's bids settle.
    int bi = -1, bj = -1, bpos = 0;
    double best_bid = 0.0, best_c = 0.0;
    for (int i = 0; i < n; ++i) {
      if (static_cast<int>(bundles[i].size()) >= settings.max_tasks) continue;
      const double base = PathScore(specs[i], paths[i], tasks, settings.scoring, settings.min_distance_m);
      for (int j = 0; j < nt; ++j) {
        if (winner[j] >= 0) continue;
        const Insertion ins = BestInsertion(specs[i], paths[i], j, tasks, settings, base);
        if (!(ins.marginal > 0.0)) continue;
        const double bid = settings.bid_warping ? std::min(ins.marginal, last_bid[i]) : ins.marginal;
        const bool better = bid > best_bid || (bid == best_bid && bi == i && ins.marginal > best_c);
        if (better) {
          best_bid = bid;
          best_c = ins.marginal;
          bi = i;
          bj = j;
          bpos = ins.position;
        }
      }
    }
    if (bi < 0) break;
    bundles[bi].push_back(bj);
    paths[bi].insert(paths[bi].begin() + bpos, bj);
    last_bid[bi] = best_bid;
    winner[bj] = bi;
    bid_of[bj] = best_bid;
  }
  CbbaResult r;
  r.bundles = bundles;
  r.paths = paths;
  for (int i = 0; i < n; ++i) {
    r.scores.push_back(PathScore(specs[i], paths[i], tasks, settings.scoring, settings.min_distance_m));
    r.total_score += r.scores.back();
  }
  r.winners = winner;
  r.winning_bids = bid_of;
  r.converged = r.agreed = true;
  return r;
}

}  // namespace mrsim::planners
