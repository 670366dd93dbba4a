#include "sim/engagement.h"

#include <cmath>
#include <string>

namespace mrsim::sim {
namespace {

void CheckProbability(double p, const std::string& what) {
  if (!(p >= 0.0 && p <= 1.0)) throw SimError("engagement: " + what + " must be a probability in [0, 1], got " + std::to_string(p));
}

void CheckTypeDef(const EngagementTypeDef& t, const std::string& what) {
  if (!(t.attack_range_m >= 0.0) || !std::isfinite(t.attack_range_m))
    throw SimError("engagement: " + what + " attack range must be finite and >= 0");
  if (!(t.cooldown_s >= 0.0) || !std::isfinite(t.cooldown_s))
    throw SimError("engagement: " + what + " cooldown must be finite and >= 0");
}

void CheckType(int type) {
  if (type < 1 || type > 3) throw SimError("engagement: unit type must be 1..3, got " + std::to_string(type));
}

}  // namespace

Engagement::Engagement(const EngagementDef& def, const Geometry& geometry, EngagementOptions options)
    : def_(def), geometry_(&geometry), options_(std::move(options)) {
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      CheckProbability(def_.ugv_kill[a][b], "ugv_kill[" + std::to_string(a) + "][" + std::to_string(b) + "]");
      CheckProbability(def_.threat_kill[a][b], "threat_kill[" + std::to_string(a) + "][" + std::to_string(b) + "]");
    }
    CheckTypeDef(def_.ugv_types[a], "UGV type " + std::to_string(a + 1));
    CheckTypeDef(def_.threat_types[a], "threat type " + std::to_string(a + 1));
  }
  if (!(options_.vision_range_m >= 0.0)) throw SimError("engagement: vision range must be >= 0");
}

double Engagement::KillProbability(Side attacker_side, int attacker_type, int target_type) const {
  CheckType(attacker_type);
  CheckType(target_type);
  // Table 2.1 is indexed [robot][threat], Table 2.2 [threat][robot].
  return attacker_side == Side::kRobot ? def_.ugv_kill[attacker_type - 1][target_type - 1]
                                       : def_.threat_kill[attacker_type - 1][target_type - 1];
}

double Engagement::AttackRange(Side side, int type) const {
  CheckType(type);
  return side == Side::kRobot ? def_.ugv_types[type - 1].attack_range_m : def_.threat_types[type - 1].attack_range_m;
}

double Engagement::Cooldown(Side side, int type) const {
  CheckType(type);
  return side == Side::kRobot ? def_.ugv_types[type - 1].cooldown_s : def_.threat_types[type - 1].cooldown_s;
}

bool Engagement::LineOfSight(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return geometry_->LineOfSight(a, b, options_.los_ignore);
}

void SightCache::Fit(size_t robots, size_t threats, bool open_sky) {
  open_sky_ = open_sky;
  if (robots_ == static_cast<int>(robots) && threats_ == static_cast<int>(threats) && !from_robot_.empty()) return;
  robots_ = static_cast<int>(robots);
  threats_ = static_cast<int>(threats);
  from_robot_.assign(robots * threats, Entry{});
  from_threat_.assign(robots * threats, Entry{});
}

bool Engagement::Sight(Side side, int from, const EngagementUnit& a, int to, const EngagementUnit& b,
                       SightCache* memo) const {
  if (memo->open_sky_) return true;  // no obstacle: Geometry::LineOfSight would answer true
  SightCache::Entry& e = side == Side::kRobot ? memo->from_robot_[static_cast<size_t>(from) * memo->threats_ + to]
                                              : memo->from_threat_[static_cast<size_t>(from) * memo->robots_ + to];
  if (e.answer < 0 || e.a != a.p_W || e.b != b.p_W) {
    e.a = a.p_W;
    e.b = b.p_W;
    e.answer = LineOfSight(a.p_W, b.p_W) ? 1 : 0;
  }
  return e.answer == 1;
}

bool Engagement::InRangeAndSight(Side side, int me, const std::vector<EngagementUnit>& mine,
                                 const std::vector<EngagementUnit>& enemies, int enemy, SightCache* memo) const {
  const EngagementUnit& u = mine[me];
  const EngagementUnit& e = enemies[enemy];
  const double r = AttackRange(side, u.type);
  if ((e.p_W - u.p_W).squaredNorm() > r * r) return false;
  return Sight(side, me, u, enemy, e, memo);
}

void Engagement::UpdateStatus(double t_s, std::vector<EngagementUnit>& robots,
                              std::vector<EngagementUnit>& threats) const {
  SightCache memo;
  memo.Fit(robots.size(), threats.size(), geometry_->obstacle_count() == 0);
  UpdateStatus(t_s, robots, threats, &memo);
}

void Engagement::UpdateStatus(double t_s, std::vector<EngagementUnit>& robots, std::vector<EngagementUnit>& threats,
                              SightCache* memo) const {
  const double vis2 = options_.vision_range_m * options_.vision_range_m;
  const bool vision_all = std::isinf(options_.vision_range_m);
  // The live units of each side, once per call: dead ones are skipped below.
  auto gather = [](const std::vector<EngagementUnit>& units, std::vector<int>* live) {
    live->clear();
    for (int k = 0; k < static_cast<int>(units.size()); ++k)
      if (units[k].status.S) live->push_back(k);
  };
  gather(robots, &memo->live_robots_);
  gather(threats, &memo->live_threats_);
  auto update = [&](Side side, std::vector<EngagementUnit>& mine, const std::vector<EngagementUnit>& enemies) {
    const Side other = side == Side::kRobot ? Side::kThreat : Side::kRobot;
    const char* side_name = side == Side::kRobot ? "robot" : "threat";
    for (int i = 0; i < static_cast<int>(mine.size()); ++i) {
      EngagementUnit& u = mine[i];
      if (!u.status.S) {
        u.status.W = u.status.A = u.status.V = false;
        continue;
      }
      // Checked here once per unit: without obstacles no line-of-sight query
      // (which checks its points) is made.
      if (!u.p_W.allFinite())
        throw SimError(std::string("engagement: ") + side_name + " " + std::to_string(i) + " position is not finite");
      u.status.W = !(t_s - u.status.t_attack_s > Cooldown(side, u.type));  // (2.9)
      const double range = AttackRange(side, u.type);
      const double range2 = range * range;
      bool in_attack = false, visible = false;
      for (int j : side == Side::kRobot ? memo->live_threats_ : memo->live_robots_) {
        const EngagementUnit& e = enemies[j];
        const double d2 = (e.p_W - u.p_W).squaredNorm();
        // A: an enemy within my attack range and in sight from me.
        if (!in_attack && !(d2 > range2) && Sight(side, i, u, j, e, memo)) in_attack = true;
        // V: an enemy within vision range that sees me.
        if (!visible && (vision_all || d2 <= vis2) && Sight(other, j, e, i, u, memo)) visible = true;
        if (in_attack && visible) break;
      }
      u.status.A = in_attack;
      u.status.V = visible;
    }
  };
  update(Side::kRobot, robots, threats);
  update(Side::kThreat, threats, robots);
}

int Engagement::ChooseTarget(Side side, int i, const std::vector<EngagementUnit>& mine,
                             const std::vector<EngagementUnit>& enemies, int preferred, bool only_preferred,
                             SightCache* memo) const {
  const EngagementUnit& me = mine[i];
  auto eligible = [&](int j) {
    const EngagementUnit& e = enemies[j];
    return e.status.S && e.status.V && KillProbability(side, me.type, e.type) > 0.0 &&
           InRangeAndSight(side, i, mine, enemies, j, memo);
  };
  if (preferred >= 0 && preferred < static_cast<int>(enemies.size()) && eligible(preferred)) return preferred;
  if (only_preferred) return -1;
  int best = -1;
  double best_mu = 0.0, best_d2 = 0.0;
  for (int j = 0; j < static_cast<int>(enemies.size()); ++j) {
    if (!eligible(j)) continue;
    const double mu = KillProbability(side, me.type, enemies[j].type);
    const double d2 = (enemies[j].p_W - me.p_W).squaredNorm();
    if (best < 0 || mu > best_mu || (mu == best_mu && d2 < best_d2)) {
      best = j;
      best_mu = mu;
      best_d2 = d2;
    }
  }
  return best;
}

int Engagement::Step(double t_s, std::vector<EngagementUnit>& robots, std::vector<EngagementUnit>& threats,
                     planners::Rng& rng, std::vector<EngagementEvent>* log, const std::vector<int>& robot_targets,
                     const std::vector<int>& threat_targets, SightCache* sight) const {
  SightCache local;
  SightCache& memo = sight ? *sight : local;
  memo.Fit(robots.size(), threats.size(), geometry_->obstacle_count() == 0);
  UpdateStatus(t_s, robots, threats, &memo);
  struct Shot {
    Side side;
    int attacker, target;
    double mu;
  };
  std::vector<Shot> shots;
  auto aim = [&](Side side, std::vector<EngagementUnit>& mine, const std::vector<EngagementUnit>& enemies,
                 const std::vector<int>& preferred) {
    for (int i = 0; i < static_cast<int>(mine.size()); ++i) {
      EngagementUnit& u = mine[i];
      if (!u.status.S || u.status.W || !u.status.A) continue;  // (2.7)/(2.8): S = 1, W = 0, A = 1
      const int pref = i < static_cast<int>(preferred.size()) ? preferred[i] : -1;
      const int j = ChooseTarget(side, i, mine, enemies, pref,
                                 side == Side::kRobot && options_.robots_fire_only_at_preferred, &memo);
      if (j < 0) continue;
      shots.push_back({side, i, j, KillProbability(side, u.type, enemies[j].type)});
    }
  };
  aim(Side::kRobot, robots, threats, robot_targets);
  aim(Side::kThreat, threats, robots, threat_targets);

  int destroyed = 0;
  std::vector<std::pair<Side, int>> kills;
  for (const Shot& s : shots) {
    std::vector<EngagementUnit>& mine = s.side == Side::kRobot ? robots : threats;
    mine[s.attacker].status.t_attack_s = t_s;  // t_a <- t (2.9)
    mine[s.attacker].status.W = true;
    const bool killed = rng.Bernoulli(s.mu);  // Bern(S_j = 0 | mu): P(S -> 0) = mu
    if (killed) kills.emplace_back(s.side, s.target);
    if (log) {
      const std::vector<EngagementUnit>& theirs = s.side == Side::kRobot ? threats : robots;
      log->push_back({t_s, s.side, s.attacker, s.target, s.mu, killed, mine[s.attacker].p_W, theirs[s.target].p_W});
    }
  }
  for (const auto& [side, target] : kills) {
    EngagementUnit& victim = side == Side::kRobot ? threats[target] : robots[target];
    if (victim.status.S) {
      victim.status.S = false;
      victim.status.W = victim.status.A = victim.status.V = false;
      ++destroyed;
    }
  }
  return destroyed;
}

}  // namespace mrsim::sim
