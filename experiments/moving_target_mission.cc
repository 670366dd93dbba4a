// The moving-target rendezvous (thesis Sect. 4.3.2, Algorithm 8 with GPP/LPP
// and Algorithm 7, Figs. 4.7–4.8) of `mrsim exp moving-target` and of
// `mrsim run` on a world whose target moves: planners/team/moving_target.h
// plans and tracks, Bullet (or kinematic) physics drives, and this file
// measures, films and writes the outputs. Robots stop at a stand-off point
// short of the target on their arrival heading (three robots cannot share a point).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "experiments/missions.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "planners/team/moving_target.h"
#include "render/world_scene.h"
#include "sim/episode.h"
#include "sim/world.h"

namespace mrsim::experiments {
namespace {

using nlohmann::json;
constexpr double kRad2Deg = 180.0 / std::numbers::pi;

std::vector<planners::MovingTargetGoal> ReadGoals(const sim::Model& model, const MovingTargetRun& run) {
  const sim::WorldDef& def = model.def();
  if (model.ugvs().empty()) throw InputError(run.world + ": the world has no UGVs");
  if (def.mission.rendezvous.size() != 1)
    throw InputError(run.world + ": <mrsim:mission>: exactly one <mrsim:rendezvous> target expected");
  const sim::RendezvousDef& target = def.mission.rendezvous[0];
  std::vector<planners::MovingTargetGoal> goals;
  for (const sim::UgvModel& u : model.ugvs()) {
    const sim::ArrivalDef* arrival = FindArrival(def, u.def.name);
    if (!arrival || !arrival->time_s || !arrival->heading_rad || arrival->target != target.name) {
      throw InputError(run.world + ": <mrsim:mission>: robot " + u.def.name + " needs an <mrsim:arrival> at " +
                       target.name + " with <mrsim:time> and <mrsim:heading>");
    }
    planners::MovingTargetGoal g;
    g.arrival_time_s = *arrival->time_s;
    g.arrival_heading_rad = *arrival->heading_rad;
    g.standoff_m = run.standoff_m;
    goals.push_back(g);
  }
  return goals;
}

planners::team::MovingTargetTeamOptions TeamOptions(const sim::Model& model, const MovingTargetRun& run) {
  planners::team::MovingTargetTeamOptions o;
  planners::CostSpec& base = o.base;
  base.v_max_mps = model.ugvs()[0].def.v_max_mps;
  base.w_max_radps = model.ugvs()[0].def.w_max_radps;
  // Obstacles: the model's signed-distance grid (sim/model.h), as `mrsim run`.
  base.obstacles = &model.planner_sdf();
  // LPP's teammate term of (4.30) as the separation risk (as `mrsim run`):
  // centres kept kSeparationM apart at equal times along the dense path.
  base.weights.risk_model = planners::CostWeights::RiskModel::kSeparation;
  base.weights.separation_m = kSeparationM;
  base.weights.dense_obstacles = true;
  if (!run.thesis_loop) {
    // mrsim's settings of the loop (docs/moving_target.md; the
    // thesis's form is --thesis-loop). Measured (Bullet, seeds 1-5): with
    // the thesis's form the arrival spread was 0.69-3.04 s, a robot came in
    // 82 deg off its heading and two collided; with these settings (seeds
    // 1-8, Bullet and kinematic) the spread is at most 0.06 s.
    // - The arrival tangent counts in (4.31) (I_F = I_A): with N = 9 the
    //   chords alone left a hook of up to 10 deg in the last centimetres.
    // - The chords of (4.31) over the last 3 nodes, not 5: at the thesis's
    //   N = 24 nodes N-5..N-1 span the last 10 % of the path, at N = 9 they
    //   span its second half, and the robot arriving heading east then
    //   planned a 22-24 s way round instead of t_d = 20 s.
    // - The team agrees on one arrival time (the latest first global plan).
    // - A robot whose approach (the plan to the target) is on track keeps it
    //   instead of re-planning it from scratch every step.
    // - That approach carries the separation risk against all teammates.
    base.weights.I_F = base.weights.I_A;
    base.weights.angle_nodes = 3;
    o.planner.common_arrival_time = true;
    o.planner.commit_drift_m = 0.03;
    o.planner.risk_in_reach = true;
  }
  o.planning_period_s = run.planning_period_s;
  return o;
}

render::Polyline PlanLine(const planners::PlanResult& plan, render::Rgba color, bool dashed) {
  const planners::PathReference ref(plan.info);
  render::Polyline line;
  for (int k = 0; k <= 80; ++k) {
    const planners::DesiredState d = ref.At(ref.t0() + (ref.tf() - ref.t0()) * k / 80.0);
    line.points_m.emplace_back(d.x, d.y, 0.003);
  }
  line.color = color;
  line.dashed = dashed;
  line.width_px = dashed ? 2.0f : 2.5f;
  return line;
}

// Velocity and trajectory rows, arrivals (reported to the team), trails,
// video frames and snapshots; done, with a last snapshot, when all arrived.
class MovingTargetOutputs final : public sim::EpisodeObserver {
 public:
  MovingTargetOutputs(const sim::Model& model, const MovingTargetRun& run, planners::team::MovingTargetTeam& team,
                      const std::vector<planners::MovingTargetGoal>& goals)
      : run_(run), team_(team), goals_(goals), pending_(run.snapshots), film_(model, run.video, run.film, View()) {
    for (const sim::UgvModel& u : model.ugvs()) names_.push_back(u.def.name);
    arrivals_.assign(names_.size(), ArrivalDetector(run.standoff_m + run.arrival_slack_m));
    trails_.resize(names_.size());
    vel_ << "t,robot,v,w,v_cmd,w_cmd\n";
    traj_ << "t,robot,x,y,theta,x_d,y_d,target_x,target_y\n";
  }
  void ObserveStep(const sim::World& world) override {
    if (film_.Due(world.time_s())) film_.Capture(world.time_s(), Scene(world, world.time_s()));
  }

  void Observe(const sim::World& world, const sim::EpisodeFrame& f) override {
    const double t = f.t_s;
    const Eigen::Vector2d tp = Target(world, t);
    target_trail_.emplace_back(tp.x(), tp.y(), 0.002);
    for (size_t i = 0; i < names_.size(); ++i) {
      const planners::Pose2& p = f.ugvs[i].pose;
      trails_[i].emplace_back(p.x, p.y, 0.002);
      const planners::team::Command cmd = i < f.commands.ugvs.size() ? f.commands.ugvs[i] : planners::team::Command{};
      char row[256];
      std::snprintf(row, sizeof row, "%.3f,%s,%.6f,%.6f,%.6f,%.6f\n", t, names_[i].c_str(), f.ugvs[i].v_mps,
                    f.ugvs[i].w_radps, cmd.v_mps, cmd.w_radps);
      vel_ << row;
      const auto& ref = team_.reference(static_cast<int>(i));
      const planners::DesiredState d = ref ? ref->At(t) : planners::DesiredState{p.x, p.y, p.theta, 0, 0};
      std::snprintf(row, sizeof row, "%.3f,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", t, names_[i].c_str(), p.x, p.y,
                    p.theta, d.x, d.y, tp.x(), tp.y());
      traj_ << row;
      if (arrivals_[i].Update(t, std::hypot(p.x - tp.x(), p.y - tp.y()), p.theta)) team_.MarkArrived(static_cast<int>(i));
    }
    if (world.step_count() == 0) ObserveStep(world);
    while (!pending_.empty() && t + 1e-9 >= pending_.front()) {
      Snapshot(world, t, pending_.front());
      pending_.erase(pending_.begin());
    }
  }
  bool Done(const sim::World& world, const sim::EpisodeFrame& f) override {
    if (team_.any_active()) return false;
    Snapshot(world, f.t_s, f.t_s);  // everyone arrived: a last snapshot with the final positions
    pending_.clear();
    return true;
  }
  /// Holds the last frame with the outcome and finishes the video.
  void Close(const sim::World& world) {
    if (!film_.recording()) return;
    render::SceneState s = Scene(world, world.time_s());
    int arrived = 0;
    double lo = 1e300, hi = -1e300;
    for (const ArrivalDetector& a : arrivals_)
      if (a.arrived()) {
        ++arrived;
        lo = std::min(lo, a.time_s());
        hi = std::max(hi, a.time_s());
      }
    char line[128];
    std::snprintf(line, sizeof line, "%d of %zu robots met the target", arrived, arrivals_.size());
    s.hud.banner.push_back(line);
    if (arrived > 1) {
      std::snprintf(line, sizeof line, "arrivals within %.2f s", hi - lo);
      s.hud.banner.push_back(line);
    }
    film_.Finish(s);
  }
  int frames() const { return film_.frame_count(); }
  const std::vector<ArrivalDetector>& arrivals() const { return arrivals_; }
  const std::vector<std::string>& snapshot_files() const { return snapshot_files_; }
  const std::vector<std::string>& names() const { return names_; }
  std::string velocities() const { return vel_.str(); }
  std::string trajectory() const { return traj_.str(); }

 private:
  static Eigen::Vector2d Target(const sim::World& world, double t) {
    const sim::RendezvousDef& r = world.model().def().mission.rendezvous[0];
    return r.position_m + r.velocity_mps * t;
  }
  // The world's target marker sits at its t = 0 position; Scene draws the moving one.
  static render::RendererOptions View() {
    render::RendererOptions o;
    o.mission = false;
    return o;
  }
  render::SceneState Scene(const sim::World& world, double t) const {
    render::SceneState s = render::SceneFromWorld(world);
    s.time_s = t;
    for (size_t i = 0; i < names_.size(); ++i) {
      const render::Rgba c = render::RobotColor(static_cast<int>(i));
      const ArrivalDetector& a = arrivals_[i];
      s.hud.status.push_back({ArrivalStatus(names_[i], goals_[i].arrival_time_s, a.arrived(), a.arrived() ? a.time_s() : 0.0, t), c});
      const planners::GppLppPlan& plan = team_.plan(static_cast<int>(i));
      if (plan.planned) {  // global plan dashed, local plan solid (Fig. 4.8)
        s.polylines.push_back(PlanLine(plan.global, {c.r, c.g, c.b, 0.55f}, true));
        s.polylines.push_back(PlanLine(plan.local, {c.r * 0.6f, c.g * 0.6f, c.b * 0.6f, 1}, false));
      }
      render::Polyline trail;
      trail.points_m = trails_[i];
      trail.color = {c.r, c.g, c.b, 0.8f};
      trail.width_px = 1.5f;
      s.polylines.push_back(trail);
    }
    render::Polyline tt;
    tt.points_m = target_trail_;
    tt.color = {0.1f, 0.1f, 0.1f, 0.8f};
    s.polylines.push_back(tt);
    render::Marker m;
    const Eigen::Vector2d p = Target(world, t);
    m.p_m = Eigen::Vector3d(p.x(), p.y(), 0.004);
    m.shape = render::MarkerShape::kDiamond;
    m.color = {0.9f, 0.55f, 0.0f, 1};
    m.size_px = 14;
    m.label = "target";
    s.markers.push_back(m);
    using render::LegendSymbol;
    using render::MarkerShape;
    const render::Rgba grey{0.3f, 0.3f, 0.3f, 1};
    s.hud.legend = {{"global plan (GPP)", grey, LegendSymbol::kDashedLine, MarkerShape::kDisc, true},
                    {"local plan (LPP)", {0.15f, 0.15f, 0.15f, 1}, LegendSymbol::kLine, MarkerShape::kDisc, true},
                    {"executed path", {0.55f, 0.55f, 0.55f, 1}, LegendSymbol::kLine, MarkerShape::kDisc, true},
                    {"moving target", m.color, LegendSymbol::kMarker, MarkerShape::kDiamond, true},
                    {"target's path", tt.color, LegendSymbol::kLine, MarkerShape::kDisc, true}};
    for (const render::LegendEntry& e : TypeLegend(world.model())) s.hud.legend.push_back(e);
    return s;
  }
  void Snapshot(const sim::World& world, double t, double label_t) {
    char name[64];
    std::snprintf(name, sizeof name, "snapshot_t%04.1f.png", label_t);
    film_.Snapshot(Scene(world, t), run_.out + "/" + name);
    snapshot_files_.push_back(name);
  }

  const MovingTargetRun& run_;
  planners::team::MovingTargetTeam& team_;
  const std::vector<planners::MovingTargetGoal>& goals_;
  std::vector<std::string> names_;
  std::vector<double> pending_;
  std::vector<std::string> snapshot_files_;
  std::vector<ArrivalDetector> arrivals_;
  std::vector<std::vector<Eigen::Vector3d>> trails_;
  std::vector<Eigen::Vector3d> target_trail_;
  std::ostringstream vel_, traj_;
  Film film_;
};

json RobotSummary(int i, const std::vector<planners::MovingTargetGoal>& goals, const planners::team::MovingTargetTeam& team,
                  const MovingTargetOutputs& out, const sim::RobotMetrics& metrics, const sim::RendezvousDef& target,
                  double arrival_radius, double plan_ms_total) {
  const planners::MovingTargetGoal& goal = goals[i];
  const double agreed = team.planner().goals()[i].arrival_time_s;
  const ArrivalDetector& a = out.arrivals()[i];
  const planners::GppLppPlan& plan = team.plan(i);
  json r;
  r["name"] = out.names()[i];
  r["t_d_s"] = goal.arrival_time_s;
  r["agreed_arrival_time_s"] = agreed;
  r["gamma_d_deg"] = goal.arrival_heading_rad * kRad2Deg;
  const bool ok = a.arrived();
  r["arrival_time_s"] = ok ? json(a.time_s()) : json(nullptr);
  r["t_err_abs_s"] = ok ? json(std::abs(goal.arrival_time_s - a.time_s())) : json(nullptr);
  r["t_err_agreed_abs_s"] = ok ? json(std::abs(agreed - a.time_s())) : json(nullptr);
  const double he = std::abs(planners::WrapAngle(goal.arrival_heading_rad - a.heading_rad())) * kRad2Deg;
  r["heading_err_deg"] = ok ? json(he) : json(nullptr);
  // GPP's terminal time at t = 0 (to the predicted stand-off point, no obstacles).
  r["first_global_tf_s"] = team.first_global(i).info.tf_s;
  r["replans"] = team.replans(i);
  r["last_replan_time_s"] = team.last_replan_time_s(i);
  r["last_plan_tf_s"] = plan.local.info.tf_s;
  r["last_plan_target_in_reach"] = plan.target_in_reach;
  r["last_plan_heading_err_deg"] = plan.local.heading_err_rad ? json(*plan.local.heading_err_rad * kRad2Deg) : json(nullptr);
  // t_d - arrival time (positive: early) and the heading error, executed and
  // planned (the same arrival rule on the local plan the robot last took);
  // plan_time_ms: the team's total.
  auto target_at = [&](double t) -> Eigen::Vector2d { return target.position_m + target.velocity_mps * t; };
  const ArrivalDetector planned = PlannedArrival(planners::PathReference(plan.local.info), target_at, arrival_radius);
  r["t_err_executed_s"] = ok ? json(goal.arrival_time_s - a.time_s()) : json(nullptr);
  r["t_err_planned_s"] = planned.arrived() ? json(goal.arrival_time_s - planned.time_s()) : json(nullptr);
  r["heading_err_executed_deg"] = r["heading_err_deg"];
  r["heading_err_planned_deg"] =
      planned.arrived() ? json(std::abs(planners::WrapAngle(goal.arrival_heading_rad - planned.heading_rad())) * kRad2Deg)
                        : json(nullptr);
  r["plan_time_ms"] = plan_ms_total;
  r["collisions"] = metrics.collisions;
  r["min_robot_distance_m"] = metrics.min_robot_distance_m;
  r["min_clearance_m"] = metrics.min_clearance_m;
  r["path_length_m"] = metrics.path_length_m;
  return r;
}

}  // namespace

int RunMovingTargetMission(const std::shared_ptr<const sim::Model>& model, const MovingTargetRun& run) {
  const auto wall0 = std::chrono::steady_clock::now();
  const std::vector<planners::MovingTargetGoal> goals = ReadGoals(*model, run);
  double t_d_max = 0;
  for (const auto& g : goals) t_d_max = std::max(t_d_max, g.arrival_time_s);
  std::vector<planners::KanayamaGains> gains(goals.size());
  for (size_t i = 0; i < gains.size(); ++i) {
    gains[i].v_max_mps = model->ugvs()[i].def.v_max_mps;
    gains[i].w_max_radps = model->ugvs()[i].def.w_max_radps;
  }
  planners::team::MovingTargetTeam team(TeamOptions(*model, run), goals, gains, run.seed);
  double plan_ms_total = 0;  // wall time of the planning steps
  planners::team::FunctionPolicy timed([&](const planners::team::Observation& obs) {
    const int steps = team.planning_steps();
    const auto c0 = std::chrono::steady_clock::now();
    planners::team::Commands c = team.Act(obs);
    if (team.planning_steps() != steps)
      plan_ms_total += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count();
    return c;
  });

  sim::EpisodeOptions eo;
  eo.control_dt_s = 0.05;
  eo.duration_s = run.duration_s.value_or(model->def().mission.duration_s.value_or(t_d_max + 15.0));
  MovingTargetRun shots = run;
  if (run.snapshots_given) {
    CheckSnapshotTimes(run.snapshots, eo.duration_s);
  } else {
    std::erase_if(shots.snapshots, [&](double t) { return t > eo.duration_s; });
  }

  sim::WorldOptions wo;
  wo.physics = run.physics;
  sim::World world(model, wo, run.seed);
  std::filesystem::create_directories(run.out);
  MovingTargetOutputs outputs(*model, shots, team, goals);
  sim::EpisodeObserver* observers[] = {&outputs};
  const sim::EpisodeResult er = sim::RunEpisode(world, timed, eo, observers);
  outputs.Close(world);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  const double arrival_radius = run.standoff_m + run.arrival_slack_m;
  const int steps = team.planning_steps();
  json summary;
  summary["world"] = run.world;
  summary["seed"] = run.seed;
  summary["physics"] = sim::PhysicsBackendName(run.physics);
  summary["standoff_m"] = run.standoff_m;
  summary["arrival_radius_m"] = arrival_radius;
  summary["planning_period_s"] = run.planning_period_s;
  summary["thesis_loop"] = run.thesis_loop;
  summary["planning_steps"] = steps;
  summary["sim_time_s"] = er.end_time_s;
  summary["wall_time_s"] = wall;
  summary["real_time_factor"] = er.end_time_s / wall;
  summary["plan_time_per_step_ms"] = steps ? plan_ms_total / steps : 0.0;
  summary["snapshots"] = outputs.snapshot_files();
  if (!run.video.empty()) summary["video"] = VideoSummary(run.video, run.film, outputs.frames());
  summary["robots"] = json::array();
  double t_min = 1e300, t_max = -1e300, worst_heading = 0;
  bool all = true;
  int collisions = 0;
  for (int i = 0; i < static_cast<int>(goals.size()); ++i) {
    const json r = RobotSummary(i, goals, team, outputs, er.robots[i], model->def().mission.rendezvous[0],
                                arrival_radius, plan_ms_total);
    const ArrivalDetector& a = outputs.arrivals()[i];
    all = all && a.arrived();
    if (a.arrived()) {
      t_min = std::min(t_min, a.time_s());
      t_max = std::max(t_max, a.time_s());
      worst_heading = std::max(worst_heading, r["heading_err_deg"].get<double>());
    }
    collisions += er.robots[i].collisions;
    summary["robots"].push_back(r);
  }
  summary["all_arrived"] = all;
  summary["arrival_spread_s"] = all ? json(t_max - t_min) : json(nullptr);
  summary["max_heading_err_deg"] = all ? json(worst_heading) : json(nullptr);
  summary["collisions"] = collisions;
  const bool success = MarkRendezvousOutcome(&summary, eo.duration_s);
  WriteFileAtomic(run.out + "/velocities.csv", outputs.velocities());
  WriteFileAtomic(run.out + "/trajectory.csv", outputs.trajectory());
  WriteFileAtomic(run.out + "/summary.json", summary.dump(2) + "\n");
  std::cout << summary.dump(2) << "\n";
  if (run.plots) RunPlotScript("moving_target.py", {run.out});
  return OutcomeExitCode(summary, success);
}

}  // namespace mrsim::experiments
