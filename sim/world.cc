#include "sim/world.h"

#include <cmath>

#include "sim/error.h"

namespace mrsim::sim {

World::World(std::shared_ptr<const Model> model, const WorldOptions& options, std::uint64_t seed)
    : model_(std::move(model)), options_(options), seed_(seed) {
  if (!model_) throw SimError("world: no model");
  geometry_ = std::make_unique<Geometry>(*model_);
  Build();
}

World::~World() = default;

void World::Reset(std::uint64_t seed) {
  seed_ = seed;
  Build();
}

void World::Build() {
  sight_.Clear();
  const WorldDef& def = model_->def();
  generation_ = internal::NextGeneration();
  steps_ = 0;
  physics_.reset();
  uavs_.reset();
  c2_.reset();
  cameras_.clear();
  camera_rngs_.clear();
  pass_ = CameraPass{};
  passed_this_step_ = false;
  events_.clear();
  dt_ = options_.physics_options.dt_s > 0 ? options_.physics_options.dt_s : def.dt_s;
  if (options_.ugvs) physics_ = MakePhysics(options_.physics, *model_, options_.physics_options);
  if (options_.uavs && !model_->uavs().empty()) {
    uavs_ = std::make_unique<UavSim>(*model_, dt_, options_.uav_control);
    for (int i = 0; i < uavs_->uav_count(); ++i) {
      cameras_.emplace_back(uavs_->uav_def(i).camera);
      camera_rngs_.push_back(planners::Rng::Derive(seed_, {static_cast<std::uint64_t>(i)}));
    }
    if (options_.c2 && !def.threats.empty()) {
      c2_ = std::make_unique<C2Vehicle>(def, options_.c2_options);
      c2_every_ = std::max(1L, std::lround(options_.c2_options.period_s / dt_));
      pass_.observed = c2_->EmptyMask();
    }
  }
  // Engagement state: every unit alive and ready; robots at their start.
  robot_units_.assign(model_->ugvs().size(), EngagementUnit{});
  robot_targets_.assign(model_->ugvs().size(), -1);
  robot_kills_.assign(model_->ugvs().size(), 0);
  for (size_t i = 0; i < robot_units_.size(); ++i) {
    const UgvDef& u = model_->ugvs()[i].def;
    robot_units_[i].type = u.type;
    robot_units_[i].p_W = Eigen::Vector3d(u.pose.xyz_m.x(), u.pose.xyz_m.y(), options_.weapon_height_m);
  }
  threat_units_.assign(def.threats.size(), EngagementUnit{});
  for (size_t j = 0; j < threat_units_.size(); ++j) {
    threat_units_[j].type = def.threats[j].type;
    threat_units_[j].p_W = Eigen::Vector3d(def.threats[j].position_m.x(), def.threats[j].position_m.y(),
                                           options_.weapon_height_m);
  }
  engagement_.reset();
  kill_rng_.reset();
  if (options_.engagement) {
    engagement_ = std::make_unique<Engagement>(def.mission.engagement, *geometry_, options_.engagement_options);
    kill_rng_.emplace(planners::Rng::Derive(seed_, {kEngagementStream}));
  }
  rules_ = options_.engagement_rules && engagement_ ? options_.engagement_rules : engagement_.get();
  kills_ = options_.engagement_rng && engagement_ ? options_.engagement_rng : (kill_rng_ ? &*kill_rng_ : nullptr);
}

double World::time_s() const {
  // The subsystems' own clocks (accumulated steps), which earlier outputs used.
  if (physics_) return physics_->time_s();
  if (uavs_) return uavs_->time_s();
  return static_cast<double>(steps_) * dt_;
}

void World::Step() {
  if (physics_) physics_->Step();
  if (uavs_) uavs_->Step();
  ++steps_;
  passed_this_step_ = false;
  if (c2_ && steps_ % c2_every_ == 0) CameraPassAndC2();
  if (engagement_ && time_s() <= options_.engagement_until_s) Engage();
}

void World::CameraPassAndC2() {
  // The UAVs' camera pass and the C2 update (Sect. 2.2.1).
  const WorldDef& def = model_->def();
  const double t = uavs_->time_s();
  pass_.t_s = t;
  pass_.detections.clear();
  pass_.detection_uav.clear();
  pass_.observed.setConstant(false);
  // Destroyed threats are not reported (an empty list: all alive).
  std::unique_ptr<bool[]> alive;
  std::span<const bool> alive_span;
  for (size_t j = 0; j < threat_units_.size(); ++j)
    if (!threat_units_[j].status.S) {
      alive = std::make_unique<bool[]>(threat_units_.size());
      for (size_t k = 0; k < threat_units_.size(); ++k) alive[k] = threat_units_[k].status.S;
      alive_span = std::span<const bool>(alive.get(), threat_units_.size());
      break;
    }
  for (int i = 0; i < uavs_->uav_count(); ++i) {
    const Eigen::Isometry3d X_WC = uavs_->camera_pose(i);
    cameras_[i].Detect(X_WC, def.threats, alive_span, *geometry_, camera_rngs_[i], &pass_.detections);
    pass_.detection_uav.resize(pass_.detections.size(), i);
    cameras_[i].MarkObserved(X_WC, c2_->threat_map(), *geometry_, &pass_.observed);
  }
  c2_->Update(t, pass_.detections, pass_.observed);
  passed_this_step_ = true;
}

void World::Engage() {
  if (physics_)
    for (size_t i = 0; i < robot_units_.size(); ++i) {
      robot_units_[i].p_W.head<2>() = physics_->ugv_xy(physics_->ugv(static_cast<int>(i)));
    }
  const size_t first_event = events_.size();
  const int destroyed =
      rules_->Step(time_s(), robot_units_, threat_units_, *kills_, &events_, robot_targets_, {}, &sight_);
  if (destroyed == 0) return;
  for (size_t e = first_event; e < events_.size(); ++e)
    if (events_[e].killed && events_[e].attacker_side == Side::kRobot) ++robot_kills_[events_[e].attacker];
  for (size_t i = 0; i < robot_units_.size(); ++i)
    if (!robot_units_[i].status.S && physics_) physics_->SetCommand(physics_->ugv(static_cast<int>(i)), 0, 0);
  if (c2_)
    for (size_t k = 0; k < c2_->known_threats().size(); ++k) {
      const KnownThreat& kt = c2_->known_threats()[k];
      // The C2 learns of a kill by its robots (the attacker reports it).
      if (kt.truth >= 0 && kt.alive && !threat_units_[kt.truth].status.S) c2_->SetAlive(static_cast<int>(k), false);
    }
}

std::uint32_t World::CheckId(std::uint32_t index, std::uint32_t generation, int count, const char* what) const {
  if (generation != generation_ || index >= static_cast<std::uint32_t>(count))
    throw SimError(std::string("world: ") + what + " id " + std::to_string(index) + " is not valid in this world");
  return index;
}

int World::ugv_count() const { return static_cast<int>(model_->ugvs().size()); }
RobotId World::ugv(int i) const {
  if (i < 0 || i >= ugv_count()) throw SimError("world: UGV index " + std::to_string(i) + " out of range");
  return {static_cast<std::uint32_t>(i), generation_};
}
const std::string& World::name(RobotId id) const { return def(id).name; }
const UgvDef& World::def(RobotId id) const {
  return model_->ugvs()[CheckId(id.index, id.generation, ugv_count(), "robot")].def;
}
UgvState World::state(RobotId id) const {
  const std::uint32_t i = CheckId(id.index, id.generation, ugv_count(), "robot");
  if (!physics_) {
    const UgvDef& u = model_->ugvs()[i].def;
    UgvState s;
    s.pose = {u.pose.xyz_m.x(), u.pose.xyz_m.y(), u.pose.rpy_rad.z()};
    s.p_WB = u.pose.xyz_m;
    s.R_WB = Eigen::Quaterniond(ToIsometry(u.pose).linear());
    return s;
  }
  return physics_->ugv_state(physics_->ugv(static_cast<int>(i)));
}
void World::SetCommand(RobotId id, double v_mps, double w_radps) {
  const std::uint32_t i = CheckId(id.index, id.generation, ugv_count(), "robot");
  if (!physics_) return;
  if (!robot_units_[i].status.S) v_mps = w_radps = 0;
  physics_->SetCommand(physics_->ugv(static_cast<int>(i)), v_mps, w_radps);
}

int World::uav_count() const { return uavs_ ? uavs_->uav_count() : 0; }
UavId World::uav(int i) const {
  if (i < 0 || i >= uav_count()) throw SimError("world: UAV index " + std::to_string(i) + " out of range");
  return {static_cast<std::uint32_t>(i), generation_};
}
const std::string& World::name(UavId id) const {
  return uavs_->uav_name(static_cast<int>(CheckId(id.index, id.generation, uav_count(), "UAV")));
}
UavState World::state(UavId id) const {
  return uavs_->state(static_cast<int>(CheckId(id.index, id.generation, uav_count(), "UAV")));
}
Eigen::Isometry3d World::camera_pose(UavId id) const {
  return uavs_->camera_pose(static_cast<int>(CheckId(id.index, id.generation, uav_count(), "UAV")));
}
const CameraSensor& World::camera(UavId id) const { return cameras_[CheckId(id.index, id.generation, uav_count(), "UAV")]; }
void World::SetReference(UavId id, const planners::UavTrajectoryState& desired, double u_radps) {
  uavs_->SetReference(static_cast<int>(CheckId(id.index, id.generation, uav_count(), "UAV")), desired, u_radps);
}

int World::threat_count() const { return static_cast<int>(model_->def().threats.size()); }
ThreatId World::threat(int i) const {
  if (i < 0 || i >= threat_count()) throw SimError("world: threat index " + std::to_string(i) + " out of range");
  return {static_cast<std::uint32_t>(i), generation_};
}
const ThreatDef& World::def(ThreatId id) const {
  return model_->def().threats[CheckId(id.index, id.generation, threat_count(), "threat")];
}

const AttackStatus& World::status(RobotId id) const {
  return robot_units_[CheckId(id.index, id.generation, ugv_count(), "robot")].status;
}
const AttackStatus& World::status(ThreatId id) const {
  return threat_units_[CheckId(id.index, id.generation, threat_count(), "threat")].status;
}
void World::SetEngagementTarget(RobotId id, int threat_index) {
  const std::uint32_t i = CheckId(id.index, id.generation, ugv_count(), "robot");
  if (threat_index < -1 || threat_index >= threat_count()) throw SimError("world: engagement target out of range");
  robot_targets_[i] = threat_index;
}
void World::EngageNow() {
  if (!engagement_) throw SimError("world: EngageNow needs the engagement option");
  Engage();
}
void World::SetGoal(RobotId id, const Eigen::Vector2d& goal_m, double stop_m) {
  const std::uint32_t i = CheckId(id.index, id.generation, ugv_count(), "robot");
  if (physics_ && robot_units_[i].status.S) physics_->SetGoal(physics_->ugv(static_cast<int>(i)), goal_m, stop_m);
}
void World::Destroy(RobotId id) {
  const std::uint32_t i = CheckId(id.index, id.generation, ugv_count(), "robot");
  robot_units_[i].status.S = false;
  if (physics_) physics_->SetCommand(physics_->ugv(static_cast<int>(i)), 0, 0);
}
void World::Destroy(ThreatId id) { threat_units_[CheckId(id.index, id.generation, threat_count(), "threat")].status.S = false; }

std::uint64_t World::state_hash() const {
  internal::Hasher h;
  h.Add(static_cast<std::uint64_t>(steps_));
  h.Add(physics_ ? physics_->state_hash() : 0);
  h.Add(uavs_ ? uavs_->state_hash() : 0);
  if (c2_) {
    const planners::ThreatMap& map = c2_->threat_map();
    for (int r = 0; r < map.rows(); ++r)
      for (int c = 0; c < map.cols(); ++c) h.Add(map.p()(r, c));
    h.Add(static_cast<std::uint64_t>(c2_->known_threats().size()));
    for (const KnownThreat& k : c2_->known_threats()) {
      h.Add(k.p_m.x());
      h.Add(k.p_m.y());
      h.Add(static_cast<std::uint64_t>(k.type) | (static_cast<std::uint64_t>(k.alive) << 8) |
            (static_cast<std::uint64_t>(k.dismissed) << 9));
      h.Add(static_cast<std::uint64_t>(k.detections));
    }
  }
  auto add_units = [&](const std::vector<EngagementUnit>& units) {
    for (const EngagementUnit& u : units) {
      h.Add(static_cast<std::uint64_t>(u.status.W) | (static_cast<std::uint64_t>(u.status.A) << 1) |
            (static_cast<std::uint64_t>(u.status.S) << 2) | (static_cast<std::uint64_t>(u.status.V) << 3));
      h.Add(std::isfinite(u.status.t_attack_s) ? u.status.t_attack_s : -1.0);
    }
  };
  add_units(robot_units_);
  add_units(threat_units_);
  for (int t : robot_targets_) h.Add(static_cast<std::uint64_t>(t + 1));
  h.Add(static_cast<std::uint64_t>(events_.size()));
  return h.value();
}

planners::team::Observation World::Observe() const {
  planners::team::Observation obs;
  obs.t_s = time_s();
  obs.ugvs.resize(ugv_count());
  for (int i = 0; i < ugv_count(); ++i) {
    const UgvState s = state(ugv(i));
    const AttackStatus& st = robot_units_[i].status;
    obs.ugvs[i] = {s.pose, s.v_mps, s.w_radps, model_->ugvs()[i].def.type, st.S, st.W, st.A, st.V, robot_kills_[i]};
  }
  for (int i = 0; i < uav_count(); ++i) {
    const UavState s = uavs_->state(i);
    const Eigen::Vector3d x = s.X_WB.linear().col(0);
    obs.uavs.push_back({s.X_WB.translation(), std::atan2(x.y(), x.x())});
  }
  for (const RendezvousDef& r : model_->def().mission.rendezvous)
    obs.targets.push_back({r.position_m + r.velocity_mps * obs.t_s, r.velocity_mps});
  if (c2_) {
    obs.threat_map = &c2_->threat_map();
    const auto& known = c2_->known_threats();
    for (size_t k = 0; k < known.size(); ++k)
      if (!known[k].dismissed) obs.known_threats.push_back({static_cast<int>(k), known[k].p_m, known[k].type, known[k].alive});
  } else if (options_.observe_all_threats) {
    const std::vector<ThreatDef>& threats = model_->def().threats;
    obs.known_threats.reserve(threats.size());
    for (size_t j = 0; j < threats.size(); ++j)
      obs.known_threats.push_back({static_cast<int>(j), threats[j].position_m.head<2>(), threats[j].type, threat_units_[j].status.S});
  }
  return obs;
}

void World::Apply(const planners::team::Commands& commands) {
  if (!commands.ugvs.empty()) {
    if (static_cast<int>(commands.ugvs.size()) != ugv_count())
      throw SimError("world: the policy must return one command per UGV");
    for (int i = 0; i < ugv_count(); ++i) SetCommand(ugv(i), commands.ugvs[i].v_mps, commands.ugvs[i].w_radps);
    if (options_.physics == PhysicsBackend::kPoint)
      for (int i = 0; i < ugv_count(); ++i) SetGoal(ugv(i), commands.ugvs[i].goal_m, commands.ugvs[i].stop_m);
    // Fire control: the threat a robot may fire at, as the team knows it
    // (a known-threat id with a C2 vehicle, else a threat index); a false
    // alarm or kHoldFire holds fire, kKeepFire changes nothing.
    if (engagement_)
      for (int i = 0; i < ugv_count(); ++i) {
        const int id = commands.ugvs[i].fire_at;
        if (id == planners::team::Command::kKeepFire) continue;
        int truth = -1;
        if (id >= 0 && c2_) {
          if (id >= static_cast<int>(c2_->known_threats().size())) throw SimError("world: fire_at names no known threat");
          truth = c2_->known_threats()[id].truth;
        } else if (id >= 0) {
          truth = id;
        }
        SetEngagementTarget(ugv(i), truth);
      }
  }
  if (!commands.uavs.empty()) {
    if (static_cast<int>(commands.uavs.size()) != uav_count())
      throw SimError("world: the policy must return one command per UAV");
    for (int i = 0; i < uav_count(); ++i) SetReference(uav(i), commands.uavs[i].s, commands.uavs[i].u_radps);
  }
}

}  // namespace mrsim::sim
