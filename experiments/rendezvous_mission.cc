// The stationary rendezvous mission of `mrsim run` (thesis Sect. 4.4): the
// world's robots plan with Dec-VMCPSO (planners/team/rendezvous.h), are
// driven in Bullet (or kinematic) physics through the tracking controller,
// measured, and optionally filmed.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "experiments/missions.h"
#include "experiments/planner_support.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "planners/team/path_tracking.h"
#include "planners/team/rendezvous.h"
#include "experiments/film.h"
#include "render/world_scene.h"
#include "sim/episode.h"
#include "sim/world.h"

namespace mrsim::experiments {
namespace {

using nlohmann::json;
constexpr double kRad2Deg = 180.0 / std::numbers::pi;

// One arrival per UGV, at a stationary target; the episode's duration.
struct Mission {
  std::vector<planners::team::RendezvousRobot> robots;
  std::vector<std::string> names;
  double duration_s = 0;
};

Mission ReadMission(const sim::Model& model, const StationaryRendezvousRun& run) {
  const std::string& world = run.world;
  const sim::WorldDef& def = model.def();
  Mission m;
  std::map<std::string, const sim::RendezvousDef*> targets;
  for (const auto& r : def.mission.rendezvous) targets[r.name] = &r;
  m.duration_s = def.mission.duration_s.value_or(0.0);
  for (const sim::UgvModel& u : model.ugvs()) {
    const sim::ArrivalDef* arrival = FindArrival(def, u.def.name);
    if (!arrival) throw InputError(world + ": <mrsim:mission>: no <mrsim:arrival> for robot " + u.def.name);
    const auto t = targets.find(arrival->target);
    if (t == targets.end()) throw InputError(world + ": <mrsim:arrival>: unknown target " + arrival->target);
    planners::team::RendezvousRobot r;
    r.target = t->second->position_m;
    r.arrival_time_s = arrival->time_s;
    r.arrival_heading_rad = arrival->heading_rad;
    r.v_max_mps = u.def.v_max_mps;
    r.w_max_radps = u.def.w_max_radps;
    m.robots.push_back(r);
    m.names.push_back(u.def.name);
    m.duration_s = std::max(m.duration_s, arrival->time_s.value_or(0.0) + 15.0);
  }
  if (m.duration_s <= 0) m.duration_s = 60.0;
  if (run.duration_s) m.duration_s = *run.duration_s;
  CheckSnapshotTimes(run.snapshots, m.duration_s);
  return m;
}

planners::team::RendezvousOptions TeamOptions(const StationaryRendezvousRun& run) {
  planners::team::RendezvousOptions ro;
  // (4.31) plus the teammate term of (4.30) as a separation penalty
  // (docs/rendezvous.md): robots planned earlier are moving obstacles that the
  // later ones keep kSeparationM from at every instant, and the buildings'
  // margin holds between the nodes too. Robots stop 15 cm short of the
  // common target on their arrival heading, so the three stand-off points
  // are 11.5 cm apart when the headings differ by 45°.
  ro.weights.C0 = 100.0;
  ro.weights.risk_model = planners::CostWeights::RiskModel::kSeparation;
  ro.weights.separation_m = kSeparationM;
  ro.weights.dense_obstacles = true;
  ro.standoff_m = 0.15;
  // Best of four swarms per robot (one swarm of Table 4.1 misses the 19.5 s
  // arrival by seconds on some seeds), and the planning order of least total
  // J: the later robot of a crossing pair gives way (docs/rendezvous.md).
  ro.vmcpso.restarts = 4;
  ro.search_planning_order = true;
  // The later robot of the crossing pair then trails the earlier one by about
  // the separation and arrives 0.3-1.3 s late (a VMC path can pass a point
  // later only by arriving later, for a given reference point): the pair
  // refinement re-plans it on re-timed reference points and then both robots
  // with one joint swarm (RefineConflictingPairs).
  // --no-refine-pairs: Dec-VMCPSO alone (Algorithm 8 with the order search).
  ro.refine_pairs = run.refine_pairs;
  ro.jobs = run.jobs;
  ro.arrival_radius_m = ro.standoff_m + 0.003;
  return ro;
}

// What the outputs read of a team's plans: Dec-VMCPSO's (DecVmcpsoPlans) or
// a TrajectoryPlanner's time-stamped paths (TrackedPlans).
class TeamPlans {
 public:
  virtual ~TeamPlans() = default;
  virtual bool planned() const = 0;
  /// The reference robot i tracks at time t.
  virtual planners::DesiredState Desired(int i, double t) const = 0;
  /// Robot i's planned path, 101 points from its start to its end.
  virtual std::vector<Eigen::Vector3d> Polyline(int i) const = 0;
  /// Where robot i's path ends.
  virtual Eigen::Vector2d Goal(int i) const = 0;
};

class DecVmcpsoPlans final : public TeamPlans {
 public:
  explicit DecVmcpsoPlans(const planners::team::RendezvousTeam& team) : team_(team) {}
  bool planned() const override { return !team_.plans().empty(); }
  planners::DesiredState Desired(int i, double t) const override { return team_.Desired(i, t); }
  std::vector<Eigen::Vector3d> Polyline(int i) const override {
    const planners::PathReference ref(team_.plans()[i].info);
    std::vector<Eigen::Vector3d> out;
    for (int k = 0; k <= 100; ++k) {
      const planners::DesiredState d = ref.At(ref.t0() + (ref.tf() - ref.t0()) * k / 100);
      out.emplace_back(d.x, d.y, 0.002);
    }
    return out;
  }
  Eigen::Vector2d Goal(int i) const override { return team_.goal(i); }

 private:
  const planners::team::RendezvousTeam& team_;
};

class TrackedPlans final : public TeamPlans {
 public:
  TrackedPlans(const planners::team::PathTrackingTeam& team, std::vector<Eigen::Vector2d> goals)
      : team_(team), goals_(std::move(goals)) {}
  bool planned() const override { return true; }
  planners::DesiredState Desired(int i, double t) const override { return team_.Desired(i, t); }
  std::vector<Eigen::Vector3d> Polyline(int i) const override {
    const planners::TimedPath& p = team_.robot(i).path;
    std::vector<Eigen::Vector3d> out;
    for (int k = 0; k <= 100; ++k) {
      const planners::DesiredState d = p.At(p.t0() + (p.tf() - p.t0()) * k / 100);
      out.emplace_back(d.x, d.y, 0.002);
    }
    return out;
  }
  Eigen::Vector2d Goal(int i) const override { return goals_[i]; }

 private:
  const planners::team::PathTrackingTeam& team_;
  std::vector<Eigen::Vector2d> goals_;
};

// The legend of a rendezvous frame (the robots' own colours draw each entry).
std::vector<render::LegendEntry> RendezvousLegend(const sim::Model& model) {
  const render::Rgba grey{0.3f, 0.3f, 0.3f, 1};
  std::vector<render::LegendEntry> l = {
      {"planned path", grey, render::LegendSymbol::kDashedLine, render::MarkerShape::kDisc, true},
      {"executed path", grey, render::LegendSymbol::kLine, render::MarkerShape::kDisc, true},
      {"stand-off point", grey, render::LegendSymbol::kMarker, render::MarkerShape::kTriangle, false},
      {"target", render::Rgba{0.1f, 0.75f, 0.8f, 1}, render::LegendSymbol::kMarker, render::MarkerShape::kTriangle, true}};
  for (const render::LegendEntry& e : TypeLegend(model)) l.push_back(e);
  return l;
}

std::string RobotStatus(const std::string& name, const std::optional<double>& t_d, const ArrivalDetector& a, double t) {
  return ArrivalStatus(name, t_d, a.arrived(), a.arrived() ? a.time_s() : 0.0, t);
}

// Trajectory rows, arrivals, trails, video frames and snapshots; done when
// every robot has arrived and every snapshot is taken.
class RendezvousOutputs final : public sim::EpisodeObserver {
 public:
  RendezvousOutputs(const sim::Model& model, const StationaryRendezvousRun& run, const Mission& mission,
                    const TeamPlans& team, double arrival_radius_m)
      : run_(run), mission_(mission), team_(team), pending_(run.snapshots), film_(model, run.video, run.film) {
    const int n = static_cast<int>(mission.names.size());
    arrivals_.assign(n, ArrivalDetector(arrival_radius_m));
    trails_.resize(n);
    csv_ << "t,robot,x,y,theta,v,w,x_d,y_d,theta_d\n";
    std::sort(pending_.begin(), pending_.end());
  }

  void Observe(const sim::World& world, const sim::EpisodeFrame& f) override {
    const double t = f.t_s;
    for (size_t i = 0; i < f.ugvs.size(); ++i) {
      const planners::Pose2& p = f.ugvs[i].pose;
      trails_[i].emplace_back(p.x, p.y, 0.002);
      const planners::DesiredState d = !team_.planned() ? planners::DesiredState{p.x, p.y, p.theta, 0, 0}
                                                        : team_.Desired(static_cast<int>(i), t);
      char row[256];
      std::snprintf(row, sizeof row, "%.3f,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", t,
                    mission_.names[i].c_str(), p.x, p.y, p.theta, f.ugvs[i].v_mps, f.ugvs[i].w_radps, d.x, d.y, d.theta);
      csv_ << row;
      arrivals_[i].Update(t, (Eigen::Vector2d(p.x, p.y) - mission_.robots[i].target).norm(), p.theta);
    }
    ObserveStep(world);
    while (!pending_.empty() && t + 1e-9 >= pending_.front()) {
      char name[64];
      std::snprintf(name, sizeof name, "/snapshot_t%05.1f.png", pending_.front());
      film_.Snapshot(Scene(world), run_.out + name);
      pending_.erase(pending_.begin());
    }
  }
  void ObserveStep(const sim::World& world) override {
    if (film_.Due(world.time_s())) film_.Capture(world.time_s(), Scene(world));
  }
  bool Done(const sim::World&, const sim::EpisodeFrame&) override {
    for (const ArrivalDetector& a : arrivals_)
      if (!a.arrived()) return false;
    return pending_.empty();
  }
  /// Holds the last frame with the outcome and finishes the video.
  void Close(const sim::World& world) {
    if (!film_.recording()) return;
    render::SceneState s = Scene(world);
    int arrived = 0;
    double worst = 0;
    bool timed = false;
    for (size_t i = 0; i < arrivals_.size(); ++i) {
      if (!arrivals_[i].arrived()) continue;
      ++arrived;
      if (const auto& td = mission_.robots[i].arrival_time_s) {
        worst = std::max(worst, std::abs(*td - arrivals_[i].time_s()));
        timed = true;
      }
    }
    char line[128];
    std::snprintf(line, sizeof line, "%d of %zu robots arrived", arrived, arrivals_.size());
    s.hud.banner.push_back(line);
    if (timed) {
      std::snprintf(line, sizeof line, "largest |t_err| %.2f s", worst);
      s.hud.banner.push_back(line);
    }
    film_.Finish(s);
  }
  const std::vector<ArrivalDetector>& arrivals() const { return arrivals_; }
  std::string csv() const { return csv_.str(); }
  int frames() const { return film_.frame_count(); }

 private:
  // The world, each robot's planned path (dashed), executed trail and
  // stand-off point in its colour; the legend and each robot's status.
  render::SceneState Scene(const sim::World& world) const {
    render::SceneState s = render::SceneFromWorld(world);
    const double t = world.time_s();
    for (size_t i = 0; i < trails_.size(); ++i) {
      const render::Rgba c = render::RobotColor(static_cast<int>(i));
      if (team_.planned()) {
        render::Polyline plan;
        plan.points_m = team_.Polyline(static_cast<int>(i));
        plan.color = {c.r, c.g, c.b, 0.7f};
        plan.dashed = true;
        s.polylines.push_back(plan);
      }
      render::Polyline trail;
      trail.points_m = trails_[i];
      trail.color = c;
      trail.width_px = 2.5f;
      s.polylines.push_back(trail);
      render::Marker m;
      m.p_m = Eigen::Vector3d(team_.Goal(static_cast<int>(i)).x(), team_.Goal(static_cast<int>(i)).y(), 0.003);
      m.shape = render::MarkerShape::kTriangle;
      m.color = c;
      m.filled = false;
      m.size_px = 14;
      if (mission_.robots[i].arrival_heading_rad) m.heading_rad = *mission_.robots[i].arrival_heading_rad;
      s.markers.push_back(m);
      s.hud.status.push_back({RobotStatus(mission_.names[i], mission_.robots[i].arrival_time_s, arrivals_[i], t), c});
    }
    s.hud.legend = RendezvousLegend(world.model());
    return s;
  }

  const StationaryRendezvousRun& run_;
  const Mission& mission_;
  const TeamPlans& team_;
  std::vector<double> pending_;
  std::vector<ArrivalDetector> arrivals_;
  std::vector<std::vector<Eigen::Vector3d>> trails_;
  std::ostringstream csv_;
  Film film_;
};

// One robot's summary entry: planned and executed arrival, errors, safety.
// planned: the arrival rule on the planned path; plan_t_err: the planner's own t_d - t_f.
json RobotSummary(const std::string& name, const planners::team::RendezvousRobot& robot,
                  const ArrivalDetector& planned, std::optional<double> plan_t_err, const ArrivalDetector& executed,
                  const sim::RobotMetrics& metrics) {
  const std::optional<double>& td = robot.arrival_time_s;
  const std::optional<double>& gd = robot.arrival_heading_rad;
  auto time_or_null = [](const ArrivalDetector& a) { return a.arrived() ? json(a.time_s()) : json(nullptr); };
  auto t_err = [&](const ArrivalDetector& a) { return td && a.arrived() ? json(*td - a.time_s()) : json(nullptr); };
  auto heading_err = [&](const ArrivalDetector& a) {
    return gd && a.arrived() ? json(std::abs(planners::WrapAngle(*gd - a.heading_rad())) * kRad2Deg) : json(nullptr);
  };
  json r;
  r["name"] = name;
  r["arrival_time_s"] = time_or_null(executed);
  r["planned_arrival_time_s"] = time_or_null(planned);
  r["t_err_planned_s"] = t_err(planned);
  r["t_err_executed_s"] = t_err(executed);
  r["t_err_plan_terminal_s"] = plan_t_err ? json(*plan_t_err) : json(nullptr);
  r["heading_err_planned_deg"] = heading_err(planned);
  r["heading_err_executed_deg"] = heading_err(executed);
  r["min_clearance_m"] = metrics.min_clearance_m;
  r["min_robot_distance_m"] = metrics.min_robot_distance_m;
  r["collisions"] = metrics.collisions;
  r["path_length_m"] = metrics.path_length_m;
  return r;
}

// Drives `policy` (whose plans `plans` shows) in the run's world, writes
// trajectory.csv and summary.json: the common fields here, the team's from
// team_fields after the episode, each robot's entry from
// robot_summary(i, executed arrival, metrics).
int DriveAndSummarize(const std::shared_ptr<const sim::Model>& model, const StationaryRendezvousRun& run,
                      const Mission& mission, const planners::team::RendezvousOptions& ro,
                      planners::team::TeamPolicy& policy, const TeamPlans& plans,
                      std::chrono::steady_clock::time_point wall0, const std::function<void(json*)>& team_fields,
                      const std::function<json(int, const ArrivalDetector&, const sim::RobotMetrics&)>& robot_summary) {
  sim::WorldOptions wo;
  wo.physics = run.physics;
  sim::World world(model, wo, run.seed);
  std::filesystem::create_directories(run.out);
  RendezvousOutputs outputs(*model, run, mission, plans, ro.arrival_radius_m);
  sim::EpisodeOptions eo;
  eo.control_dt_s = 0.05;
  eo.duration_s = mission.duration_s;
  sim::EpisodeObserver* observers[] = {&outputs};
  const sim::EpisodeResult er = sim::RunEpisode(world, policy, eo, observers);
  outputs.Close(world);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  json summary;
  team_fields(&summary);
  summary["world"] = run.world;
  summary["seed"] = run.seed;
  summary["physics"] = sim::PhysicsBackendName(run.physics);
  summary["arrival_radius_m"] = ro.arrival_radius_m;
  summary["standoff_m"] = ro.standoff_m;
  summary["sim_time_s"] = er.end_time_s;
  summary["wall_time_s"] = wall;
  summary["real_time_factor"] = er.end_time_s / wall;
  summary["duration_s"] = mission.duration_s;
  if (!run.video.empty())
    summary["video"] = VideoSummary(run.video, run.film, outputs.frames());
  summary["robots"] = json::array();
  for (size_t i = 0; i < mission.names.size(); ++i)
    summary["robots"].push_back(robot_summary(static_cast<int>(i), outputs.arrivals()[i], er.robots[i]));
  const bool success = MarkRendezvousOutcome(&summary, mission.duration_s);
  WriteFileAtomic(run.out + "/trajectory.csv", outputs.csv());
  WriteFileAtomic(run.out + "/summary.json", summary.dump(2) + "\n");
  std::cout << summary.dump(2) << "\n";
  return OutcomeExitCode(summary, success);
}

// Planner calls per robot before the plan that comes closest to clear of
// the robots planned before it is taken (planners::PlanClearOfTeammates).
constexpr int kSeparationAttempts = 16;

// `mrsim run WORLD --planner NAME`: the robots plan one after the other, in
// name order, with the named TrajectoryPlanner from the initial pose to the
// stand-off point (t_d and gamma_d of its <mrsim:arrival>), each keeping
// kSeparationM from the paths of the robots before it; then the same
// tracking, arrival rule and measurements as the Dec-VMCPSO team.

int RunPlannedRendezvous(const std::shared_ptr<const sim::Model>& model, const StationaryRendezvousRun& run) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Mission mission = ReadMission(*model, run);
  const planners::team::RendezvousOptions ro = TeamOptions(run);
  const planners::PlannerRegistry fallback = run.registry ? planners::PlannerRegistry() : DefaultPlannerRegistry();
  const planners::PlannerRegistry& registry = run.registry ? *run.registry : fallback;
  std::unique_ptr<planners::TrajectoryPlanner> planner = MakePlanner(registry, run.planner, "--planner");
  std::vector<planners::team::TrackedRobot> tracked;
  std::vector<Eigen::Vector2d> goals;
  std::vector<double> closest;
  std::vector<int> attempts;
  double plan_ms = 0;
  for (size_t i = 0; i < mission.robots.size(); ++i) {
    const planners::team::RendezvousRobot& r = mission.robots[i];
    const sim::UgvModel& ugv = model->ugvs()[i];
    const planners::Pose2 start{ugv.def.pose.xyz_m.x(), ugv.def.pose.xyz_m.y(), ugv.def.pose.rpy_rad.z()};
    Eigen::Vector2d goal = r.target;  // the stand-off point, as the Dec-VMCPSO team aims at
    if (r.arrival_heading_rad)
      goal -= ro.standoff_m * Eigen::Vector2d(std::cos(*r.arrival_heading_rad), std::sin(*r.arrival_heading_rad));
    const std::uint64_t seed = planners::Rng::Derive(run.seed, {static_cast<std::uint64_t>(i)}).NextU64();
    const planners::TrajectoryRequest request =
        MakeTrajectoryRequest(*model, ugv, start, goal, r.arrival_time_s, r.arrival_heading_rad, seed);
    // Prioritised planning: robot i keeps clear of the paths of robots 0 .. i-1.
    std::vector<planners::TimedPath> earlier;
    for (const planners::team::TrackedRobot& t : tracked) earlier.push_back(t.path);
    const auto t0 = std::chrono::steady_clock::now();
    planners::SeparatedPlan sp =
        planners::PlanClearOfTeammates(*planner, request, earlier, kSeparationM, kSeparationAttempts);
    plan_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!sp.plan.ok) {
      throw Error("planner \"" + run.planner + "\" failed for robot " + mission.names[i] + ": " + sp.plan.failure,
                  Error::Kind::kRuntime);
    }
    if (sp.closest_m < kSeparationM)
      std::cerr << "mrsim run: warning: robot " << mission.names[i] << ": no plan of " << sp.attempts
                << " keeps " << kSeparationM << " m from the robots planned before; the best comes within "
                << sp.closest_m << " m\n";
    closest.push_back(sp.closest_m);
    attempts.push_back(sp.attempts);
    tracked.push_back({std::move(sp.plan.path), r.target, {r.v_max_mps, r.w_max_radps}});
    goals.push_back(goal);
  }
  planners::team::PathTrackingTeam team(tracked, ro.arrival_radius_m, ro.gains);
  const TrackedPlans plans(team, goals);
  auto team_fields = [&](json* summary) {
    (*summary)["planner"] = run.planner;
    (*summary)["replans"] = 0;
    (*summary)["refine_pairs"] = false;
    (*summary)["planning_order_searched"] = false;
    (*summary)["planning_order"] = mission.names;
  };
  return DriveAndSummarize(
      model, run, mission, ro, team, plans, wall0, team_fields,
      [&](int i, const ArrivalDetector& executed, const sim::RobotMetrics& metrics) {
        const planners::TimedPath& path = team.robot(i).path;
        const planners::team::RendezvousRobot& r = mission.robots[i];
        std::optional<double> t_err;
        if (r.arrival_time_s) t_err.emplace(r.arrival_time_s.value() - path.tf());
        json j = RobotSummary(mission.names[i], r, PlannedArrival(path, r.target, ro.arrival_radius_m), t_err, executed,
                              metrics);
        j["plan_time_ms"] = plan_ms;
        j["plan_feasible"] = true;  // CheckTrajectory passed
        j["plan_attempts"] = attempts[i];
        if (std::isfinite(closest[i])) j["plan_closest_earlier_robot_m"] = closest[i];
        return j;
      });
}

}  // namespace

int RunStationaryRendezvous(const std::shared_ptr<const sim::Model>& model, const StationaryRendezvousRun& run) {
  if (!run.planner.empty()) return RunPlannedRendezvous(model, run);
  const auto wall0 = std::chrono::steady_clock::now();
  const Mission mission = ReadMission(*model, run);
  const planners::team::RendezvousOptions ro = TeamOptions(run);
  // Obstacles for the planners: the model's signed-distance grid (sim/model.h).
  planners::team::RendezvousTeam team(mission.robots, &model->planner_sdf(), ro, run.seed);
  TimedPolicy timed(team);
  const DecVmcpsoPlans plans(team);
  const bool order_searched = mission.robots.size() <= planners::team::kMaxOrderSearchRobots;
  if (!order_searched)
    std::cerr << "mrsim run: note: " << mission.robots.size()
              << " robots: the planning-order search covers teams of up to " << planners::team::kMaxOrderSearchRobots
              << " robots; planning in the UGVs' name order\n";
  auto team_fields = [&](json* summary) {
    (*summary)["replans"] = team.replans();
    (*summary)["refine_pairs"] = run.refine_pairs;
    (*summary)["planning_order_searched"] = order_searched;
    (*summary)["planning_order"] = json::array();
    for (int i : team.planning_order()) (*summary)["planning_order"].push_back(mission.names[i]);
  };
  return DriveAndSummarize(
      model, run, mission, ro, timed, plans, wall0, team_fields,
      [&](int i, const ArrivalDetector& executed, const sim::RobotMetrics& metrics) {
        const planners::PlanResult& p = team.first_plans()[i];
        const planners::team::RendezvousRobot& r = mission.robots[i];
        json j = RobotSummary(mission.names[i], r,
                              PlannedArrival(planners::PathReference(p.info), r.target, ro.arrival_radius_m), p.t_err_s,
                              executed, metrics);
        j["plan_time_ms"] = timed.first_call_ms();
        j["plan_feasible"] = p.feasible();
        return j;
      });
}

}  // namespace mrsim::experiments
