#include "sim/epo_scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "sim/episode.h"
#include "sim/model.h"
#include "sim/point_physics.h"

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

WorldDef EpoWorldDef(const EpoScenarioParams& p, const EpoInitialCondition& ic) {
  if (ic.threat_positions_m.size() != ic.threat_types.size()) throw SimError("EPO scenario: inconsistent initial condition");
  if (p.robot_starts_m.size() != p.robot_types.size()) throw SimError("EPO scenario: robot_starts_m needs one start per robot type");
  WorldDef def;  // the open battlefield of Sect. 3.3: no obstacles
  def.name = "epo";
  def.arena_min_m = p.arena_min_m;
  def.arena_max_m = p.arena_max_m;
  def.dt_s = p.dt_s;
  def.mission.goal_m = p.goal_m;
  def.mission.duration_s = p.mission_time_s;
  def.mission.engagement = p.engagement;
  for (size_t i = 0; i < p.robot_types.size(); ++i) {
    UgvDef u;
    char name[32];
    std::snprintf(name, sizeof name, "ugv%04zu", i);  // canonical (name) order = index
    u.name = name;
    u.type = p.robot_types[i];
    u.pose.xyz_m = Eigen::Vector3d(p.robot_starts_m[i].x(), p.robot_starts_m[i].y(), 0.0);
    u.v_max_mps = p.robot_speed_mps;
    def.ugvs.push_back(u);
  }
  for (size_t j = 0; j < ic.threat_types.size(); ++j) {
    ThreatDef t;
    t.name = "threat" + std::to_string(j);
    t.type = ic.threat_types[j];
    t.position_m = Eigen::Vector3d(ic.threat_positions_m[j].x(), ic.threat_positions_m[j].y(), 0.0);
    def.threats.push_back(t);
  }
  return def;
}

WorldOptions EpoWorldOptions(const EpoScenarioParams& p) {
  WorldOptions o;
  o.physics = PhysicsBackend::kPoint;
  o.uavs = false;
  o.c2 = false;
  o.engagement = true;
  o.engagement_options.robots_fire_only_at_preferred = p.robots_engage_only_target;
  o.engagement_until_s = p.mission_time_s;
  o.observe_all_threats = true;
  o.weapon_height_m = p.weapon_height_m;
  return o;
}

planners::team::EpoTeamOptions EpoTeamOptionsFor(const EpoScenarioParams& p, const Eigen::Matrix3d& scoring,
                                                 const Engagement& engagement) {
  planners::team::EpoTeamOptions o;
  o.cbba.max_tasks = p.max_tasks;
  o.cbba.scoring = scoring;
  for (int k = 1; k <= 3; ++k) o.attack_range_m[k - 1] = engagement.AttackRange(Side::kRobot, k);
  o.standoff_fraction = p.standoff_fraction;
  o.speed_mps = p.robot_speed_mps;
  o.goal_m = p.goal_m;
  o.idle_to_goal = p.idle_to_goal;
  return o;
}

namespace {

// The end conditions as an observer. The scenario checks them at every t
// before the engagement at t; the World engages at the end of its step, so
// when the observer sees time t the engagement at t has already run. It
// therefore judges the state before that engagement — the counts it saw one
// step earlier, the shots of the engagement one step earlier and the moves of
// the step just taken (both dated at the step's start, as the moves are
// decided then). Skipping the engagement at t after a stop changes nothing
// the result holds: with one side gone or after a quiescent stretch nobody
// can fire, and past the mission time the World does not engage
// (WorldOptions::engagement_until_s).
class EpoEndObserver final : public EpisodeObserver {
 public:
  // `world` before the engagement at t = 0.
  EpoEndObserver(const World& world, const EpoScenarioParams& p, double longest_cooldown)
      : p_(p), quiet_s_(longest_cooldown + 2.0 * p.dt_s), physics_(dynamic_cast<const PointPhysics*>(world.physics())) {
    if (!physics_) throw SimError("EPO scenario: the world needs the point backend");
    Count(world, &robots_before_, &threats_before_);
  }
  void Observe(const World& world, const EpisodeFrame&) override {
    const long k = world.step_count();
    if (k > 0 && (physics_->moved_count() > 0 || shot_before_)) last_activity_s_ = static_cast<double>(k - 1) * p_.dt_s;
    const double t = static_cast<double>(k) * p_.dt_s;
    if (!done_) {
      if (robots_before_ == 0 || threats_before_ == 0) {
        reason_ = robots_before_ == 0 ? EpoEndReason::kRobotsGone : EpoEndReason::kThreatsGone;
        done_ = true;
      } else if (t > p_.mission_time_s) {
        reason_ = EpoEndReason::kMissionTime;
        done_ = true;
      } else if (t - last_activity_s_ > quiet_s_) {
        reason_ = EpoEndReason::kQuiescent;
        done_ = true;
      }
    }
    const std::vector<EngagementEvent>& events = world.events();
    shot_before_ = events.size() != events_seen_;
    bool killed = false;
    for (size_t e = events_seen_; e < events.size(); ++e) killed = killed || events[e].killed;
    events_seen_ = events.size();
    killed_ = killed;
    if (killed) Count(world, &robots_before_, &threats_before_);  // only kills change the counts
  }
  bool Done(const World&, const EpisodeFrame&) override { return done_; }
  // The opening engagement runs only if no side is gone at t = 0.
  bool gone() const { return robots_before_ == 0 || threats_before_ == 0; }
  // The latest engagement destroyed a unit: the team must act (re-auction, new targets).
  bool killed() const { return killed_; }
  EpoEndReason reason() const { return reason_; }

 private:
  static void Count(const World& world, int* robots, int* threats) {
    *robots = *threats = 0;
    for (int i = 0; i < world.ugv_count(); ++i) *robots += world.status(world.ugv(i)).S;
    for (int j = 0; j < world.threat_count(); ++j) *threats += world.status(world.threat(j)).S;
  }

  const EpoScenarioParams& p_;
  double quiet_s_;
  const PointPhysics* physics_;
  int robots_before_ = 0, threats_before_ = 0;
  bool shot_before_ = false;
  size_t events_seen_ = 0;
  double last_activity_s_ = 0.0;
  bool done_ = false;
  bool killed_ = false;
  EpoEndReason reason_ = EpoEndReason::kMissionTime;
};

}  // namespace

EpoEpisodeResult RunEpoEpisode(const EpoScenarioParams& p, const EpoInitialCondition& ic,
                               const Eigen::Matrix3d& scoring, const Engagement& engagement, planners::Rng& rng,
                               bool log_events) {
  WorldOptions options = EpoWorldOptions(p);
  options.engagement_rules = &engagement;
  options.engagement_rng = &rng;
  World world(Model::Compile(EpoWorldDef(p, ic)), options, 0);
  planners::team::EpoTeam team(EpoTeamOptionsFor(p, scoring, engagement));
  double longest_cooldown = 0;
  for (int k = 1; k <= 3; ++k)
    longest_cooldown = std::max({longest_cooldown, engagement.Cooldown(Side::kRobot, k), engagement.Cooldown(Side::kThreat, k)});
  EpoEndObserver end(world, p, longest_cooldown);
  // t = 0: the first auction, then the engagement before anyone moves.
  world.Apply(team.Act(world.Observe()));
  if (!end.gone()) world.EngageNow();
  EpisodeOptions eo;
  eo.control_dt_s = p.dt_s;
  eo.duration_s = p.mission_time_s + 2.0 * p.dt_s;  // the observer ends it first
  eo.metrics = false;
  eo.measure = false;  // the observer reads the World
  // The team's go-to commands and targets change only after a loss (the
  // World holds them in between), so it acts only then.
  eo.act_if = [&end](const World&) { return end.killed(); };
  EpisodeObserver* const observers[] = {&end};
  RunEpisode(world, team, eo, observers);

  EpoEpisodeResult res;
  const int nu = world.ugv_count();
  res.robot_alive.resize(nu);
  for (int i = 0; i < nu; ++i) {
    res.robot_alive[i] = world.status(world.ugv(i)).S;
    res.survivors += res.robot_alive[i] ? 1 : 0;
  }
  for (int j = 0; j < world.threat_count(); ++j) res.threats_destroyed += world.status(world.threat(j)).S ? 0 : 1;
  res.end_time_s = world.time_s();
  res.steps = static_cast<long>(std::lround(res.end_time_s / p.dt_s));
  res.end_reason = end.reason();
  res.cbba_runs = team.auctions();
  res.survivability = static_cast<double>(res.survivors) / nu;
  if (log_events) res.events = world.events();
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
