#include "planners/team/epo_team.h"

#include <cmath>

#include "planners/error.h"
#include "planners/team/assignment.h"

namespace mrsim::planners::team {

EpoTeam::EpoTeam(EpoTeamOptions options) : options_(std::move(options)) {
  for (double r : options_.attack_range_m)
    if (!(std::isfinite(r) && r >= 0)) throw PlannerError("EPO team: attack ranges must be finite and >= 0");
  if (!(options_.standoff_fraction > 0 && options_.standoff_fraction <= 1))
    throw PlannerError("EPO team: standoff_fraction must be in (0, 1]");
  if (!(std::isfinite(options_.speed_mps) && options_.speed_mps >= 0))
    throw PlannerError("EPO team: speed_mps must be finite and >= 0");
  if (!options_.goal_m.allFinite()) throw PlannerError("EPO team: the goal must be finite");
}

std::vector<std::vector<int>> EpoTeam::Assign(const Observation& obs) const {
  std::vector<std::vector<int>> paths = AssignThreats(obs.ugvs, obs.known_threats, options_.cbba);
  for (auto& path : paths)
    for (int& t : path) t = obs.known_threats[t].id;
  return paths;
}

Commands EpoTeam::Act(const Observation& obs) {
  const size_t nu = obs.ugvs.size(), nt = obs.known_threats.size();
  // A loss since the last call (units only die): re-auction (Sect. 3.1).
  bool lost = robot_alive_.size() != nu || threat_alive_.size() != nt;
  bool robots_left = false, threats_left = false;
  robot_alive_.resize(nu);
  threat_alive_.resize(nt);
  for (size_t i = 0; i < nu; ++i) {
    lost = lost || robot_alive_[i] != obs.ugvs[i].alive;
    robot_alive_[i] = obs.ugvs[i].alive;
    robots_left = robots_left || obs.ugvs[i].alive;
  }
  for (size_t j = 0; j < nt; ++j) {
    lost = lost || threat_alive_[j] != obs.known_threats[j].alive;
    threat_alive_[j] = obs.known_threats[j].alive;
    threats_left = threats_left || obs.known_threats[j].alive;
  }
  if (auctions_ == 0 || (lost && robots_left && threats_left)) {
    const std::vector<std::vector<int>> paths = Assign(obs);
    targets_.resize(nu);
    for (size_t i = 0; i < nu; ++i) targets_[i] = paths[i].empty() ? -1 : paths[i].front();
    ++auctions_;
  }
  commands_.ugvs.resize(nu);
  for (size_t i = 0; i < nu; ++i) {
    Command& c = commands_.ugvs[i];
    c = Command{};  // hold
    c.fire_at = -1;
    if (!obs.ugvs[i].alive) continue;
    if (obs.ugvs[i].type < 1 || obs.ugvs[i].type > 3) throw PlannerError("EPO team: robot types must be 1..3");
    const int t = targets_[i];
    c.fire_at = t;
    // The target's entry: threat ids are indices (see the file comment), else search.
    const ThreatObservation* target = nullptr;
    if (t >= 0 && static_cast<size_t>(t) < nt && obs.known_threats[t].id == t) target = &obs.known_threats[t];
    for (size_t j = 0; t >= 0 && !target && j < nt; ++j)
      if (obs.known_threats[j].id == t) target = &obs.known_threats[j];
    if (target && target->alive) {
      c.goal_m = target->p_m;
      c.stop_m = options_.standoff_fraction * options_.attack_range_m[obs.ugvs[i].type - 1];
      c.v_mps = options_.speed_mps;
    } else if (options_.idle_to_goal) {
      c.goal_m = options_.goal_m;
      c.stop_m = 0.0;
      c.v_mps = options_.speed_mps;
    }
  }
  return commands_;
}

}  // namespace mrsim::planners::team
