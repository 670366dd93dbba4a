#include "sim/epo_scenario.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

namespace mrsim::sim {

EngagementDef EpoScenarioParams::DefaultEpoEngagement() {
  EngagementDef e;  // Tables 2.1, 2.2 and the cooldowns of Table 2.3
  // A UGV outranges exactly the threat types it can destroy (Table 2.1:
  // U_k kills T_1..T_k) and type 3 reaches farthest (Sect. 5.5); the threats
  // it cannot destroy outrange it.
  e.ugv_types[0].attack_range_m = 6000.0;
  e.ugv_types[1].attack_range_m = 9000.0;
  e.ugv_types[2].attack_range_m = 12000.0;
  e.threat_types[0].attack_range_m = 5500.0;
  e.threat_types[1].attack_range_m = 8500.0;
  e.threat_types[2].attack_range_m = 11500.0;
  return e;
}

void ValidateEpoScenario(const EpoScenarioParams& p) {
  auto fail = [](const std::string& what) { throw SimError("EPO scenario: " + what); };
  if (!p.arena_min_m.allFinite() || !p.arena_max_m.allFinite() || !(p.arena_max_m.array() > p.arena_min_m.array()).all())
    fail("the arena must be a finite, non-empty rectangle");
  if (p.robot_types.empty()) fail("at least one robot is needed");
  if (p.robot_starts_m.size() != p.robot_types.size()) fail("robot_starts_m needs one start per robot type");
  for (int k : p.robot_types)
    if (k < 1 || k > 3) fail("robot types must be 1..3");
  for (const auto& s : p.robot_starts_m)
    if (!s.allFinite()) fail("robot starts must be finite");
  if (!p.goal_m.allFinite()) fail("the goal must be finite");
  if (p.threat_count < 0) fail("threat_count must be >= 0");
  if (!(p.start_clearance_m >= 0) || !std::isfinite(p.start_clearance_m)) fail("start_clearance_m must be finite and >= 0");
  if (!(p.robot_speed_mps > 0) || !std::isfinite(p.robot_speed_mps)) fail("robot_speed_mps must be positive");
  if (!(p.dt_s > 0) || !std::isfinite(p.dt_s)) fail("dt_s must be positive");
  if (!(p.mission_time_s > 0) || !std::isfinite(p.mission_time_s)) fail("mission_time_s must be positive");
  if (!(p.standoff_fraction > 0 && p.standoff_fraction <= 1)) fail("standoff_fraction must be in (0, 1]");
  if (p.max_tasks < 1) fail("max_tasks must be >= 1");
  if (!std::isfinite(p.weapon_height_m)) fail("weapon_height_m must be finite");
}

EpoInitialCondition SampleEpoInitialCondition(const EpoScenarioParams& p, planners::Rng& rng) {
  EpoInitialCondition ic;
  const double c2 = p.start_clearance_m * p.start_clearance_m;
  for (int j = 0; j < p.threat_count; ++j) {
    ic.threat_types.push_back(1 + static_cast<int>(rng.UniformInt(3)));
    Eigen::Vector2d q;
    for (int attempt = 0;; ++attempt) {
      q = Eigen::Vector2d(rng.Uniform(p.arena_min_m.x(), p.arena_max_m.x()), rng.Uniform(p.arena_min_m.y(), p.arena_max_m.y()));
      bool clear = true;
      for (const auto& s : p.robot_starts_m) clear = clear && (q - s).squaredNorm() >= c2;
      if (clear) break;
      if (attempt > 100000) throw SimError("EPO scenario: start_clearance_m leaves no room for threats");
    }
    ic.threat_positions_m.push_back(q);
  }
  return ic;
}

const char* EpoEndReasonName(EpoEndReason r) {
  switch (r) {
    case EpoEndReason::kRobotsGone: return "robots_gone";
    case EpoEndReason::kThreatsGone: return "threats_gone";
    case EpoEndReason::kMissionTime: return "mission_time";
    case EpoEndReason::kQuiescent: return "quiescent";
  }
  return "?";
}

std::vector<std::vector<int>> EpoAssign(const EpoScenarioParams& p, const EpoInitialCondition& ic,
                                        const std::vector<Eigen::Vector2d>& robot_positions_m,
                                        const std::vector<bool>& robot_alive, const std::vector<bool>& threat_alive,
                                        const Eigen::Matrix3d& scoring) {
  const int nu = static_cast<int>(p.robot_types.size());
  std::vector<planners::CbbaAgentSpec> agents;
  std::vector<int> agent_robot;
  for (int i = 0; i < nu; ++i) {
    if (!robot_alive[i]) continue;
    agents.push_back({i, p.robot_types[i], robot_positions_m[i]});
    agent_robot.push_back(i);
  }
  std::vector<planners::CbbaTaskSpec> tasks;
  std::vector<int> task_threat;
  for (size_t j = 0; j < ic.threat_types.size(); ++j) {
    if (!threat_alive[j]) continue;
    tasks.push_back({static_cast<int>(j), ic.threat_types[j], ic.threat_positions_m[j]});
    task_threat.push_back(static_cast<int>(j));
  }
  std::vector<std::vector<int>> paths(nu);
  if (agents.empty() || tasks.empty()) return paths;
  planners::CbbaSettings settings;
  settings.max_tasks = p.max_tasks;
  settings.scoring = scoring;
  // Fully connected, lossless (Sect. 2.2): the auction draws nothing random.
  planners::Rng unused(0);
  const planners::CbbaResult r =
      planners::RunCbba(agents, tasks, settings, planners::CbbaNetwork::Full(static_cast<int>(agents.size())), unused);
  for (size_t a = 0; a < agents.size(); ++a)
    for (int t : r.paths[a]) paths[agent_robot[a]].push_back(task_threat[t]);
  return paths;
}

EpoEpisodeResult RunEpoEpisode(const EpoScenarioParams& p, const EpoInitialCondition& ic,
                               const Eigen::Matrix3d& scoring, const Engagement& engagement, planners::Rng& rng,
                               bool log_events) {
  const int nu = static_cast<int>(p.robot_types.size());
  const int nt = static_cast<int>(ic.threat_types.size());
  if (static_cast<int>(ic.threat_positions_m.size()) != nt) throw SimError("EPO scenario: inconsistent initial condition");
  const double h = p.weapon_height_m;
  std::vector<EngagementUnit> robots(nu), threats(nt);
  std::vector<Eigen::Vector2d> pos(p.robot_starts_m);
  for (int i = 0; i < nu; ++i) {
    robots[i].type = p.robot_types[i];
    robots[i].p_W = Eigen::Vector3d(pos[i].x(), pos[i].y(), h);
  }
  for (int j = 0; j < nt; ++j) {
    threats[j].type = ic.threat_types[j];
    threats[j].p_W = Eigen::Vector3d(ic.threat_positions_m[j].x(), ic.threat_positions_m[j].y(), h);
  }
  double longest_cooldown = 0;
  for (int k = 1; k <= 3; ++k)
    longest_cooldown = std::max({longest_cooldown, engagement.Cooldown(Side::kRobot, k), engagement.Cooldown(Side::kThreat, k)});

  EpoEpisodeResult res;
  std::vector<int> target(nu, -1);
  std::vector<bool> robot_alive(nu, true), threat_alive(nt, true);
  // Shots are always logged (a shot is activity); kept only if asked for.
  std::vector<EngagementEvent> step_log;
  // Sect. 3.1: the live robots auction the live threats; each heads for the
  // first task of its path.
  auto assign = [&] {
    const auto paths = EpoAssign(p, ic, pos, robot_alive, threat_alive, scoring);
    for (int i = 0; i < nu; ++i) target[i] = paths[i].empty() ? -1 : paths[i].front();
    ++res.cbba_runs;
  };
  assign();
  int robots_left = nu, threats_left = nt;
  double last_activity_s = 0.0;
  const double step_m = p.robot_speed_mps * p.dt_s;
  double t = 0.0;
  res.end_reason = EpoEndReason::kMissionTime;
  for (long step = 0;; ++step) {
    t = static_cast<double>(step) * p.dt_s;  // no accumulated rounding
    if (robots_left == 0 || threats_left == 0) {
      res.end_reason = robots_left == 0 ? EpoEndReason::kRobotsGone : EpoEndReason::kThreatsGone;
      break;
    }
    if (t > p.mission_time_s) {
      res.end_reason = EpoEndReason::kMissionTime;
      break;
    }
    if (t - last_activity_s > longest_cooldown + 2.0 * p.dt_s) {
      res.end_reason = EpoEndReason::kQuiescent;
      break;
    }
    step_log.clear();
    const int destroyed = engagement.Step(t, robots, threats, rng, &step_log, target);
    if (!step_log.empty()) last_activity_s = t;
    if (log_events) res.events.insert(res.events.end(), step_log.begin(), step_log.end());
    if (destroyed > 0) {
      for (int i = 0; i < nu; ++i)
        if (robot_alive[i] && !robots[i].status.S) robot_alive[i] = false, --robots_left;
      for (int j = 0; j < nt; ++j)
        if (threat_alive[j] && !threats[j].status.S) threat_alive[j] = false, ++res.threats_destroyed, --threats_left;
      if (robots_left > 0 && threats_left > 0) assign();  // re-auction after every loss
    }
    // Kinematics: straight to the first task's stand-off point, else to the goal.
    for (int i = 0; i < nu; ++i) {
      if (!robot_alive[i]) continue;
      Eigen::Vector2d aim;
      double stop_m;
      if (target[i] >= 0 && threat_alive[target[i]]) {
        aim = ic.threat_positions_m[target[i]];
        stop_m = p.standoff_fraction * engagement.AttackRange(Side::kRobot, p.robot_types[i]);
      } else if (p.idle_to_goal) {
        aim = p.goal_m;
        stop_m = 0.0;
      } else {
        continue;
      }
      const Eigen::Vector2d d = aim - pos[i];
      const double dist = d.norm();
      const double move = std::min(step_m, dist - stop_m);
      if (move > 1e-9) {
        pos[i] += d * (move / dist);
        robots[i].p_W.head<2>() = pos[i];
        last_activity_s = t;
      }
    }
  }
  res.steps = static_cast<long>(std::lround(t / p.dt_s));
  res.end_time_s = t;
  res.survivors = robots_left;
  res.robot_alive = robot_alive;
  res.survivability = static_cast<double>(robots_left) / nu;
  return res;
}

EpoEpisodeRunner::EpoEpisodeRunner(EpoScenarioParams params, std::uint64_t seed) : params_(std::move(params)), seed_(seed) {
  ValidateEpoScenario(params_);
  WorldDef world;  // the open battlefield of Sect. 3.3: no obstacles
  world.arena_min_m = params_.arena_min_m;
  world.arena_max_m = params_.arena_max_m;
  geometry_ = std::make_unique<Geometry>(world);
  EngagementOptions options;
  options.robots_fire_only_at_preferred = params_.robots_engage_only_target;
  engagement_ = std::make_unique<Engagement>(params_.engagement, *geometry_, options);
}

EpoInitialCondition EpoEpisodeRunner::InitialCondition(std::uint64_t stream, int n) const {
  planners::Rng rng = planners::Rng::Derive(seed_, {stream, static_cast<std::uint64_t>(n), 0});
  return SampleEpoInitialCondition(params_, rng);
}

EpoEpisodeResult EpoEpisodeRunner::Run(const Eigen::Matrix3d& scoring, std::uint64_t stream, int n,
                                       bool log_events) const {
  const EpoInitialCondition ic = InitialCondition(stream, n);
  planners::Rng kills = planners::Rng::Derive(seed_, {stream, static_cast<std::uint64_t>(n), 1});
  return RunEpoEpisode(params_, ic, scoring, *engagement_, kills, log_events);
}

}  // namespace mrsim::sim
