// The integrated engagement mission (thesis Sect. 5.1, 5.5): one episode on
// sim::RunEpisode, and `mrsim run`'s outputs for it (docs/engagement.md).
#include "experiments/engagement_mission.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "experiments/cli.h"
#include "experiments/marl_weights.h"
#include "experiments/missions.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "render/world_scene.h"
#include "planners/marl/learned_policy.h"

namespace mrsim::experiments {

using planners::team::Option;
using nlohmann::json;

Eigen::Matrix3d DefaultEngagementScoring() {
  Eigen::Matrix3d m;
  m << 9.95, 0.00, 6.24, 5.19, 4.63, 1.33, 0.00, 5.51, 9.98;
  return m;
}

bool IsEngagementWorld(const sim::WorldDef& def) {
  return !def.ugvs.empty() && !def.threats.empty() && def.mission.goal_m && def.mission.duration_s &&
         def.mission.rendezvous.empty();
}

namespace {

constexpr std::uint64_t kBehaviourStream = 3000;
constexpr std::uint64_t kTeamStream = 2000;
/// Weapons and sensors at 5 cm, below every obstacle top of the generated
/// worlds (0.15 m and up): line of sight is the planar view the team's
/// visibility maps compute (docs/engagement.md).
constexpr double kWeaponHeightM = 0.05;

planners::team::EngagementRules Rules(const sim::EngagementDef& e) {
  planners::team::EngagementRules r;
  r.ugv_kill = e.ugv_kill;
  r.threat_kill = e.threat_kill;
  for (int k = 0; k < 3; ++k) {
    r.ugv_range_m[k] = e.ugv_types[k].attack_range_m;
    r.threat_range_m[k] = e.threat_types[k].attack_range_m;
  }
  return r;
}

// Option time, detection times and the end of the episode (one side gone).
class EngagementTally final : public sim::EpisodeObserver {
 public:
  EngagementTally(const sim::World& world, const planners::team::EngagementTeam& team, double control_dt)
      : team_(team), dt_(control_dt), seconds_(world.ugv_count()), detected_(world.threat_count(), -1.0) {}
  void Observe(const sim::World& world, const sim::EpisodeFrame& f) override {
    if (f.t_s > 0)
      for (int i = 0; i < world.ugv_count(); ++i)
        if (world.status(world.ugv(i)).S) seconds_[i][static_cast<int>(team_.option(i)) - 1] += dt_;
    if (world.c2())
      for (const sim::KnownThreat& k : world.c2()->known_threats())
        if (k.truth >= 0 && detected_[k.truth] < 0) detected_[k.truth] = k.first_seen_s;
  }
  bool Done(const sim::World& world, const sim::EpisodeFrame&) override {
    bool robots = false, threats = false;
    for (int i = 0; i < world.ugv_count(); ++i) robots = robots || world.status(world.ugv(i)).S;
    for (int j = 0; j < world.threat_count(); ++j) threats = threats || world.status(world.threat(j)).S;
    return !robots || !threats;
  }
  const planners::team::EngagementTeam& team_;
  double dt_;
  std::vector<std::array<double, planners::team::kOptionCount>> seconds_;
  std::vector<double> detected_;
};

}  // namespace

EngagementEpisode::EngagementEpisode(std::shared_ptr<const sim::Model> model, const EngagementSettings& settings)
    : model_(std::move(model)), settings_(settings) {
  const sim::WorldDef& def = model_->def();
  if (!IsEngagementWorld(def))
    throw InputError(def.source_file + ": not an engagement world (needs UGVs, threats, a goal and a duration)");
  mission_time_s_ = *def.mission.duration_s;
  if (settings_.mission_time_s) {
    if (!(*settings_.mission_time_s > 0)) throw InputError("mission time must be > 0");
    mission_time_s_ = *settings_.mission_time_s;
  }
  scoring_ = DefaultEngagementScoring();
  if (def.mission.scoring_matrix)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) scoring_(r, c) = (*def.mission.scoring_matrix)[r][c];
  if (settings_.scoring) scoring_ = *settings_.scoring;
  const int n = static_cast<int>(model_->ugvs().size());
  if (settings_.behaviour) {
    chooser_ = settings_.behaviour;
  } else if (IsWeightsFile(settings_.policy)) {
    // A learned policy (5.52) from `mrsim exp marl`'s weights.json.
    std::vector<MarlRobotWeights> w = ReadMarlWeights(settings_.policy);
    if (static_cast<int>(w.size()) != n)
      throw InputError(settings_.policy + ": weights for " + std::to_string(w.size()) + " robots, the world has " +
                       std::to_string(n) + " UGVs");
    std::vector<Eigen::VectorXd> weights;
    for (MarlRobotWeights& r : w) weights.push_back(std::move(r.weights));
    planners::marl::FeatureScaling scaling;
    scaling.arena_diagonal_m = arena_diagonal_m();
    scaling.mission_time_s = mission_time_s_;
    scaling.type_scale = MarlWeightsTypeScale(settings_.policy);
    behaviour_ = std::make_unique<planners::marl::LearnedPolicy>(std::move(weights), scaling);
  } else {
    behaviour_ = planners::team::MakeBehaviourPolicy(
        settings_.policy, planners::Rng::Derive(settings_.seed, {kBehaviourStream}).NextU64(), n);
    if (!behaviour_)
      throw InputError("--policy: expected rule, fixed:1 .. fixed:5, random or a weights FILE.json, got \"" +
                       settings_.policy + "\"");
  }
  if (!chooser_) chooser_ = behaviour_.get();
  if (settings_.wrap_behaviour) chooser_ = settings_.wrap_behaviour(chooser_);
  sim::WorldOptions wo;
  wo.physics = settings_.physics;
  wo.c2 = true;
  wo.engagement = true;
  wo.engagement_options.robots_fire_only_at_preferred = true;
  // Units see enemies up to 1.25 x the longest attack range: an attack needs
  // the target in the attacker's own range and sight, so it never depends on
  // this; only the V feature does (docs/engagement.md).
  double longest = 0;
  for (int k = 0; k < 3; ++k)
    longest = std::max({longest, def.mission.engagement.ugv_types[k].attack_range_m,
                        def.mission.engagement.threat_types[k].attack_range_m});
  wo.engagement_options.vision_range_m = 1.25 * longest;
  wo.weapon_height_m = kWeaponHeightM;
  world_ = std::make_unique<sim::World>(model_, wo, settings_.seed);

  planners::team::EngagementTeamOptions to;
  to.scoring = scoring_;
  to.rules = Rules(def.mission.engagement);
  to.goal_m = def.mission.goal_m;
  to.jobs = settings_.jobs;
  to.weights.risk_model = planners::CostWeights::RiskModel::kSeparation;
  to.weights.separation_m = kSeparationM;
  to.weights.dense_obstacles = true;
  std::vector<double> v_max, w_max;
  for (const sim::UgvModel& u : model_->ugvs()) {
    v_max.push_back(u.def.v_max_mps);
    w_max.push_back(u.def.w_max_radps);
  }
  team_ = std::make_unique<planners::team::EngagementTeam>(
      &model_->planner_sdf(), def.arena_min_m, def.arena_max_m, to, chooser_, v_max, w_max,
      planners::Rng::Derive(settings_.seed, {kTeamStream}).NextU64());
  if (world_->uav_count() > 0) patrol_ = std::make_unique<planners::team::UavPatrol>(MakeUavPatrol(*model_, world_->dt_s()));
}

EngagementEpisode::~EngagementEpisode() = default;

double EngagementEpisode::arena_diagonal_m() const {
  const sim::WorldDef& def = model_->def();
  return (def.arena_max_m - def.arena_min_m).head<2>().norm();
}

EngagementResult EngagementEpisode::Run(std::span<sim::EpisodeObserver* const> observers) {
  const auto t0 = std::chrono::steady_clock::now();
  TimedPolicy timed(*team_);
  planners::team::CombinedPolicy policy(&timed, patrol_.get());
  EngagementTally tally(*world_, *team_, settings_.control_dt_s);
  std::vector<sim::EpisodeObserver*> all{&tally};
  all.insert(all.end(), observers.begin(), observers.end());
  sim::EpisodeOptions eo;
  eo.control_dt_s = settings_.control_dt_s;
  eo.duration_s = mission_time_s_;
  const sim::EpisodeResult er = sim::RunEpisode(*world_, policy, eo, all);
  team_->FinalStep(world_->Observe());  // the last SMDP step's report (a learner's last rewards)

  EngagementResult r;
  r.end_time_s = er.end_time_s;
  r.physics_steps = er.physics_steps;
  r.planning_steps = team_->planning_steps();
  r.events = world_->events();
  r.decisions = team_->decisions();
  const sim::WorldDef& def = model_->def();
  int alive = 0, destroyed = 0;
  for (int i = 0; i < world_->ugv_count(); ++i) {
    EngagementRobotResult rr;
    rr.name = model_->ugvs()[i].def.name;
    rr.type = model_->ugvs()[i].def.type;
    rr.alive = world_->status(world_->ugv(i)).S;
    rr.option_seconds = tally.seconds_[i];
    rr.path_length_m = er.robots[i].path_length_m;
    rr.collisions = er.robots[i].collisions;
    alive += rr.alive;
    r.robots.push_back(rr);
  }
  for (int j = 0; j < world_->threat_count(); ++j) {
    EngagementThreatResult tr;
    tr.name = def.threats[j].name;
    tr.type = def.threats[j].type;
    tr.detected_at_s = tally.detected_[j];
    tr.destroyed = !world_->status(world_->threat(j)).S;
    destroyed += tr.destroyed;
    r.threats.push_back(tr);
  }
  for (const sim::EngagementEvent& e : r.events) {
    if (!e.killed) continue;
    if (e.attacker_side == sim::Side::kRobot) {
      ++r.robots[e.attacker].kills;
      if (r.threats[e.target].destroyed_at_s < 0) r.threats[e.target].destroyed_at_s = e.t_s;
    } else if (r.robots[e.target].destroyed_at_s < 0) {
      r.robots[e.target].destroyed_at_s = e.t_s;
    }
  }
  r.survival_rate = static_cast<double>(alive) / static_cast<double>(r.robots.size());
  r.destruction_rate = static_cast<double>(destroyed) / static_cast<double>(r.threats.size());
  r.planning_wall_s = timed.total_ms() / 1000.0;
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

sim::WorldDef GenerateEngagementScenario(std::uint64_t seed, sim::EngagementWorldOptions options) {
  const std::filesystem::path models = ModelsDir();
  options.mesh_paths.clear();
  for (const char* m : {"building_block.obj", "building_l.obj", "building_tower.obj"})
    options.mesh_paths.push_back((models / "meshes" / m).string());
  options.ugv_urdf_path = (models / "epuck.urdf").string();
  options.uav_urdf_path = (models / "quadrotor.urdf").string();
  planners::Rng rng = planners::Rng::Derive(seed, {0x656e67616765ULL});  // "engage"
  sim::WorldDef def = sim::GenerateEngagementWorld(options, rng);
  def.name = "engagement_seed" + std::to_string(seed);
  return def;
}

std::shared_ptr<const sim::Model> CompileEngagementScenario(std::uint64_t seed, const std::string& what) {
  try {
    return sim::Model::Compile(GenerateEngagementScenario(seed));
  } catch (const Error& e) {
    throw sim::SimError(what + " scenario (seed " + std::to_string(seed) + "): " + e.what());
  }
}

Eigen::Matrix3d ReadScoringMatrix(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the scoring matrix file");
  std::stringstream ss;
  ss << in.rdbuf();
  json j;
  try {
    j = json::parse(ss.str());
  } catch (const json::exception& e) {
    throw InputError(path + ": not JSON (" + e.what() + ")");
  }
  const json* m = nullptr;
  if (j.is_object() && j.contains("M_star")) m = &j["M_star"];
  if (j.is_object() && j.contains("scoring_matrix")) m = &j["scoring_matrix"];
  if (!m) throw InputError(path + ": expected a key \"M_star\" or \"scoring_matrix\" with a 3x3 matrix");
  if (!m->is_array() || m->size() != 3) throw InputError(path + ": the scoring matrix must be 3 rows of 3 numbers");
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r) {
    const json& row = (*m)[r];
    if (!row.is_array() || row.size() != 3) throw InputError(path + ": row " + std::to_string(r + 1) + " must have 3 numbers");
    for (int c = 0; c < 3; ++c) {
      if (!row[c].is_number() || !std::isfinite(row[c].get<double>()) || row[c].get<double>() < 0)
        throw InputError(path + ": entry (" + std::to_string(r + 1) + ", " + std::to_string(c + 1) +
                         ") must be a finite number >= 0");
      out(r, c) = row[c].get<double>();
    }
  }
  return out;
}

namespace {

render::Rgba OptionColor(Option o) {
  switch (o) {
    case Option::kEngagement: return {0.85f, 0.1f, 0.1f, 1};
    case Option::kConcealment: return {0.55f, 0.2f, 0.75f, 1};
    case Option::kMoveToTarget: return {1.0f, 0.55f, 0.0f, 1};
    case Option::kMoveToGoal: return {0.1f, 0.45f, 0.9f, 1};
    case Option::kStandby: return {0.45f, 0.45f, 0.45f, 1};
  }
  return {};
}

const char* OptionLetter(Option o) {
  static const char* k[] = {"E", "C", "T", "G", "S"};
  return k[static_cast<int>(o) - 1];
}

// Trajectory rows, video frames and snapshots of an engagement run.
class EngagementOutputs final : public sim::EpisodeObserver {
 public:
  EngagementOutputs(const sim::Model& model, const EngagementRun& run, const EngagementEpisode& episode)
      : run_(run), episode_(episode), pending_(run.snapshots), film_(model, run.video, run.film, View()) {
    std::sort(pending_.begin(), pending_.end());
    csv_ << "t,robot,x,y,theta,v,w,option,alive\n";
  }
  void ObserveStep(const sim::World& world) override {
    if (film_.Due(world.time_s())) film_.Capture(world.time_s(), Scene(world));
  }
  void Observe(const sim::World& world, const sim::EpisodeFrame& f) override {
    const planners::team::EngagementTeam& team = episode_.team();
    const long k = world.step_count();
    const long every = std::max(1L, std::lround(0.1 / world.dt_s()));
    if (k % every == 0)
      for (size_t i = 0; i < f.ugvs.size(); ++i) {
        const planners::Pose2& p = f.ugvs[i].pose;
        char row[256];
        std::snprintf(row, sizeof row, "%.3f,%s,%.5f,%.5f,%.5f,%.5f,%.5f,%s,%d\n", f.t_s,
                      world.name(world.ugv(static_cast<int>(i))).c_str(), p.x, p.y, p.theta, f.ugvs[i].v_mps,
                      f.ugvs[i].w_radps, planners::team::OptionName(team.option(static_cast<int>(i))),
                      world.status(world.ugv(static_cast<int>(i))).S ? 1 : 0);
        csv_ << row;
      }
    if (k == 0) ObserveStep(world);
    while (!pending_.empty() && f.t_s + 1e-9 >= pending_.front()) Snapshot(world);
  }
  void Close(const sim::World& world) {
    // Snapshots after the end (an early end) show the final state.
    while (!pending_.empty()) Snapshot(world);
    if (!film_.recording()) return;
    render::SceneState s = Scene(world);
    int alive = 0, destroyed = 0;
    for (int i = 0; i < world.ugv_count(); ++i) alive += world.status(world.ugv(i)).S ? 1 : 0;
    for (int j = 0; j < world.threat_count(); ++j) destroyed += world.status(world.threat(j)).S ? 0 : 1;
    char line[128];
    std::snprintf(line, sizeof line, "%d of %d robots survived", alive, world.ugv_count());
    s.hud.banner.push_back(line);
    std::snprintf(line, sizeof line, "%d of %d threats destroyed", destroyed, world.threat_count());
    s.hud.banner.push_back(line);
    film_.Finish(s);
  }
  std::string csv() const { return csv_.str(); }
  int frames() const { return film_.frame_count(); }

 private:
  // The next pending snapshot, of the world as it is now.
  void Snapshot(const sim::World& world) {
    char name[64];
    std::snprintf(name, sizeof name, "/snapshot_t%05.1f.png", pending_.front());
    film_.Snapshot(Scene(world), run_.out + name);
    pending_.erase(pending_.begin());
  }
  // Twenty threats' range circles would hide the maps: off.
  static render::RendererOptions View() {
    render::RendererOptions o;
    o.threat_ranges = false;
    return o;
  }
  // Figs 5.3-5.9: the threat map and the common visibility map under the
  // scene, robots ringed in their option's colour, CBBA paths, UAV
  // footprints, destroyed threats crossed out, a line for each recent attack.
  render::SceneState Scene(const sim::World& world) const {
    const planners::team::EngagementTeam& team = episode_.team();
    render::WorldSceneOptions so;
    so.threat_map = so.known_threats = so.footprints = true;
    render::SceneState s = render::SceneFromWorld(world, so);
    for (render::ScalarGrid& grid : s.grids) {
      grid.alpha = 0.5f;
      grid.color_bar = false;
    }
    const planners::SdfGrid& g = team.visibility().grid();
    render::ScalarGrid hidden;
    hidden.min_m = g.origin();
    hidden.max_m = g.origin() + g.cell() * Eigen::Vector2d(g.nx(), g.ny());
    hidden.nx = g.nx();
    hidden.ny = g.ny();
    hidden.values.resize(team.visibility().common().size());
    for (size_t c = 0; c < hidden.values.size(); ++c)
      hidden.values[c] = team.visibility().common()[c] ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    hidden.lo = 0;
    hidden.hi = 1;
    hidden.colormap = render::ColorMapKind::kGray;
    hidden.alpha = 0.35f;
    hidden.z_m = 0.0015;
    hidden.color_bar = false;
    s.grids.push_back(hidden);
    std::vector<Eigen::Vector2d> known;
    if (world.c2())
      for (const sim::KnownThreat& k : world.c2()->known_threats()) known.push_back(k.p_m);
    for (int i = 0; i < world.ugv_count(); ++i) {
      const sim::UgvState st = world.state(world.ugv(i));
      const bool alive = world.status(world.ugv(i)).S;
      const Option o = team.option(i);
      render::Circle ring;
      ring.center_m = Eigen::Vector3d(st.pose.x, st.pose.y, 0.004);
      ring.radius_m = 0.06;
      ring.color = alive ? OptionColor(o) : render::Rgba{0.2f, 0.2f, 0.2f, 1};
      ring.width_px = 3;
      s.circles.push_back(ring);
      if (!alive) continue;
      render::Label l;
      l.p_m = ring.center_m;
      l.text = OptionLetter(o);
      l.color = OptionColor(o);
      l.scale = 2;
      s.labels.push_back(l);
      render::Polyline path;  // robot -> its CBBA path
      path.points_m.emplace_back(st.pose.x, st.pose.y, 0.004);
      for (int id : team.cbba_path(i))
        if (id >= 0 && id < static_cast<int>(known.size())) path.points_m.emplace_back(known[id].x(), known[id].y(), 0.004);
      const render::Rgba c = render::RobotColor(i);
      path.color = {c.r, c.g, c.b, 0.8f};
      path.dashed = true;
      path.width_px = 1.5f;
      if (path.points_m.size() > 1) s.polylines.push_back(path);
      if (const planners::PlanResult* plan = team.plan(i)) {
        const planners::PathReference ref(plan->info);
        render::Polyline pl;
        for (int q = 0; q <= 40; ++q) {
          const planners::DesiredState d = ref.At(ref.t0() + (ref.tf() - ref.t0()) * q / 40);
          pl.points_m.emplace_back(d.x, d.y, 0.003);
        }
        pl.color = {OptionColor(o).r, OptionColor(o).g, OptionColor(o).b, 0.6f};
        pl.width_px = 1.5f;
        s.polylines.push_back(pl);
      }
    }
    for (int j = 0; j < world.threat_count(); ++j)
      if (!world.status(world.threat(j)).S) {
        render::Marker m;
        m.p_m = Eigen::Vector3d(world.def(world.threat(j)).position_m.x(), world.def(world.threat(j)).position_m.y(), 0.006);
        m.shape = render::MarkerShape::kCross;
        m.color = {0.1f, 0.1f, 0.1f, 1};
        m.size_px = 22;
        s.markers.push_back(m);
      }
    const double t = world.time_s();
    for (auto e = world.events().rbegin(); e != world.events().rend() && e->t_s > t - 0.6; ++e) {
      render::Polyline shot;
      shot.points_m = {e->attacker_p_m, e->target_p_m};
      shot.color = e->attacker_side == sim::Side::kRobot ? render::Rgba{0.0f, 0.6f, 1.0f, 1} : render::Rgba{1, 0.1f, 0.1f, 1};
      shot.width_px = e->killed ? 4.0f : 2.0f;
      s.polylines.push_back(shot);
    }
    s.hud.legend = Legend(world.model());
    for (int i = 0; i < world.ugv_count(); ++i) {
      const std::string& name = world.name(world.ugv(i));
      if (!world.status(world.ugv(i)).S) {
        s.hud.status.push_back({name + "  destroyed", render::RobotColor(i)});
        continue;
      }
      const Option o = team.option(i);
      s.hud.status.push_back({name + "  " + OptionLetter(o) + " " + planners::team::OptionName(o), render::RobotColor(i)});
    }
    return s;
  }
  // Options (the rings' colours), plans, threat states and shots.
  static std::vector<render::LegendEntry> Legend(const sim::Model& model) {
    using render::LegendSymbol;
    using render::MarkerShape;
    std::vector<render::LegendEntry> l;
    for (int k = 1; k <= planners::team::kOptionCount; ++k) {
      const Option o = static_cast<Option>(k);
      l.push_back({std::string(OptionLetter(o)) + " " + planners::team::OptionName(o), OptionColor(o),
                   LegendSymbol::kMarker, MarkerShape::kDisc, false});
    }
    const render::Rgba grey{0.3f, 0.3f, 0.3f, 1};
    l.push_back({"CBBA path", grey, LegendSymbol::kDashedLine, MarkerShape::kDisc, true});
    l.push_back({"planned path", grey, LegendSymbol::kLine, MarkerShape::kDisc, true});
    const char* kinds[] = {"threat of type 1", "threat of type 2", "threat of type 3"};
    const render::Rgba threat_colors[] = {{0.95f, 0.55f, 0.1f, 1}, {0.6f, 0.25f, 0.75f, 1}, {0.55f, 0.08f, 0.12f, 1}};
    for (int k = 0; k < 3; ++k) l.push_back({kinds[k], threat_colors[k], LegendSymbol::kMarker, MarkerShape::kTriangle, true});
    l.push_back({"known threat (small x)", {0.05f, 0.05f, 0.05f, 1}, LegendSymbol::kMarker, MarkerShape::kCross, true});
    l.push_back({"false alarm", {0.9f, 0.0f, 0.9f, 1}, LegendSymbol::kMarker, MarkerShape::kCross, true});
    l.push_back({"destroyed (large x)", {0.1f, 0.1f, 0.1f, 1}, LegendSymbol::kMarker, MarkerShape::kCross, true});
    l.push_back({"robot shoots", {0.0f, 0.6f, 1.0f, 1}, LegendSymbol::kLine, MarkerShape::kDisc, true});
    l.push_back({"threat shoots", {1, 0.1f, 0.1f, 1}, LegendSymbol::kLine, MarkerShape::kDisc, true});
    for (const render::LegendEntry& e : TypeLegend(model)) l.push_back(e);
    return l;
  }

  const EngagementRun& run_;
  const EngagementEpisode& episode_;
  std::vector<double> pending_;
  std::ostringstream csv_;
  Film film_;
};

json SummaryJson(const EngagementRun& run, const EngagementEpisode& ep, const EngagementResult& r) {
  json j;
  j["world"] = run.world;
  j["seed"] = run.settings.seed;
  j["physics"] = run.settings.physics == sim::PhysicsBackend::kBullet ? "bullet" : "kinematic";
  j["policy"] = run.settings.policy;
  j["survival_rate"] = r.survival_rate;
  j["destruction_rate"] = r.destruction_rate;
  j["sum"] = r.survival_rate + r.destruction_rate;
  j["mission_time_s"] = ep.mission_time_s();
  j["end_time_s"] = r.end_time_s;
  j["attacks"] = r.events.size();
  j["decisions"] = r.decisions.size();
  j["planning_steps"] = r.planning_steps;
  // The World's state hash at the end (16 hex digits): the episode's
  // fingerprint, which the Python bindings' tests compare (docs/python.md).
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(ep.world().state_hash()));
  j["state_hash"] = hash;
  j["scoring_matrix"] = json::array();
  for (int a = 0; a < 3; ++a) j["scoring_matrix"].push_back({ep.scoring()(a, 0), ep.scoring()(a, 1), ep.scoring()(a, 2)});
  for (const EngagementRobotResult& rr : r.robots) {
    json o;
    for (int k = 0; k < planners::team::kOptionCount; ++k)
      o[planners::team::OptionName(static_cast<Option>(k + 1))] = rr.option_seconds[k];
    j["robots"].push_back({{"name", rr.name}, {"type", rr.type}, {"alive", rr.alive},
                           {"destroyed_at_s", rr.destroyed_at_s < 0 ? json(nullptr) : json(rr.destroyed_at_s)},
                           {"kills", rr.kills}, {"option_seconds", o}, {"path_length_m", rr.path_length_m},
                           {"collisions", rr.collisions}});
  }
  for (const EngagementThreatResult& t : r.threats)
    j["threats"].push_back({{"name", t.name}, {"type", t.type},
                            {"detected_at_s", t.detected_at_s < 0 ? json(nullptr) : json(t.detected_at_s)},
                            {"destroyed", t.destroyed},
                            {"destroyed_at_s", t.destroyed_at_s < 0 ? json(nullptr) : json(t.destroyed_at_s)}});
  j["wall_time_s"] = r.wall_time_s;
  j["timing"] = {{"team_s", r.planning_wall_s}, {"realtime_factor", r.end_time_s / std::max(r.wall_time_s, 1e-9)}};
  return j;
}

std::string EventsCsv(const sim::World& world, const EngagementResult& r) {
  std::ostringstream o;
  o << "t_s,attacker_side,attacker,target,attacker_x,attacker_y,target_x,target_y,distance_m,p_kill,killed\n";
  for (const sim::EngagementEvent& e : r.events) {
    const bool robot = e.attacker_side == sim::Side::kRobot;
    const std::string a = robot ? world.name(world.ugv(e.attacker)) : world.def(world.threat(e.attacker)).name;
    const std::string t = robot ? world.def(world.threat(e.target)).name : world.name(world.ugv(e.target));
    char row[320];
    std::snprintf(row, sizeof row, "%.3f,%s,%s,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f,%d\n", e.t_s, robot ? "robot" : "threat",
                  a.c_str(), t.c_str(), e.attacker_p_m.x(), e.attacker_p_m.y(), e.target_p_m.x(), e.target_p_m.y(),
                  (e.attacker_p_m - e.target_p_m).norm(), e.p_kill, e.killed ? 1 : 0);
    o << row;
  }
  return o.str();
}

std::string OptionsCsv(const sim::World& world, const EngagementResult& r) {
  std::ostringstream o;
  o << "t_s,robot,option\n";
  for (const planners::team::OptionDecision& d : r.decisions) {
    char row[160];
    std::snprintf(row, sizeof row, "%.3f,%s,%s\n", d.t_s, world.name(world.ugv(d.robot)).c_str(),
                  planners::team::OptionName(d.option));
    o << row;
  }
  return o.str();
}

}  // namespace

int RunEngagementMission(const std::shared_ptr<const sim::Model>& model, const EngagementRun& run) {
  EngagementEpisode episode(model, run.settings);
  CheckSnapshotTimes(run.snapshots, episode.mission_time_s());
  std::filesystem::create_directories(run.out);
  EngagementOutputs outputs(*model, run, episode);
  sim::EpisodeObserver* obs[] = {&outputs};
  const EngagementResult r = episode.Run(obs);
  outputs.Close(episode.world());
  WriteFileAtomic(run.out + "/trajectory.csv", outputs.csv());
  WriteFileAtomic(run.out + "/events.csv", EventsCsv(episode.world(), r));
  WriteFileAtomic(run.out + "/options.csv", OptionsCsv(episode.world(), r));
  json summary = SummaryJson(run, episode, r);
  if (!run.video.empty()) summary["video"] = VideoSummary(run.video, run.film, outputs.frames());
  WriteFileAtomic(run.out + "/summary.json", summary.dump(2) + "\n");
  std::printf("engagement %s (%s, policy %s, seed %llu): survival %.3f, destruction %.3f, %zu attacks, "
              "%.1f s simulated in %.1f s\n",
              run.world.c_str(), run.settings.physics == sim::PhysicsBackend::kBullet ? "bullet" : "kinematic",
              run.settings.policy.c_str(), static_cast<unsigned long long>(run.settings.seed), r.survival_rate,
              r.destruction_rate, r.events.size(), r.end_time_s, r.wall_time_s);
  return 0;
}

}  // namespace mrsim::experiments
