// `mrsim exp moving-target`: the thesis's moving-target rendezvous (Sect.
// 4.3.2, Algorithm 8 with GPP/LPP and Algorithm 7, Figs. 4.7–4.8). Every
// planning period the robots that have not arrived plan a global path
// (4.31) to the target's predicted position and a local path (4.30) to the
// boundary point of Algorithm 7 (or (4.31) once the target is in reach); each
// tracks its local plan's exact reference with the Kanayama controller in
// Bullet (or kinematic) physics. Robots stop at a stand-off point short of
// the target on their arrival heading (three robots cannot share a point).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "planners/dec_vmcpso.h"
#include "render/image.h"
#include "render/recorder.h"
#include "render/renderer.h"
#include "sim/episode.h"
#include "sim/world_file.h"

namespace mrsim::experiments {
namespace {

constexpr double kRad2Deg = 180.0 / std::numbers::pi;

struct MovingOptions {
  std::string out;
  std::string world = MRSIM_SOURCE_DIR "/worlds/rendezvous_moving.world";
  std::string video;
  std::uint64_t seed = 1;
  sim::PhysicsBackend physics = sim::PhysicsBackend::kBullet;
  bool plots = true;
  bool thesis_loop = false;  // the loop exactly as Algorithms 7-8 print it
  // Decision: re-plan every 0.5 s (the thesis gives Table 4.4's 0.05 s per
  // step but not the period); Sect. 4.3.2's N = 9, M = 2, S = 50, 100 iterations.
  double planning_period_s = 0.5;
  // Decision: stop 0.15 m short of the target on the arrival heading (as
  // `mrsim run` does for the stationary rendezvous): the stand-off points of
  // headings 45 deg apart are 0.115 m apart, more than the 0.07 m e-puck
  // diameter. Arrival = centre within standoff + 3 mm of the moving target.
  double standoff_m = 0.15;
  double arrival_slack_m = 0.003;
  std::vector<double> snapshots{0, 5, 10, 15, 20};
};

MovingOptions ParseMovingArgs(const Args& args) {
  static const char* kUsage =
      "usage: mrsim exp moving-target --out DIR [--world FILE] [--video FILE.mp4] [--seed N]\n"
      "                               [--physics bullet|kinematic] [--planning-period S] [--no-plots]\n"
      "                               [--thesis-loop]\n"
      "Sect. 4.3.2: three robots meet a moving target with GPP/LPP re-planned every 0.5 s and Kanayama\n"
      "tracking; writes DIR/summary.json, DIR/velocities.csv, DIR/trajectory.csv, snapshots and plots\n"
      "(README \"mrsim exp moving-target\"). --thesis-loop: Algorithms 7-8 exactly as printed, without\n"
      "mrsim's agreed arrival time, plan commitment, teammate risk and terminal-tangent term.\n";
  MovingOptions o;
  ArgCursor w(args, kUsage);
  while (w.Next()) {
    const std::string& a = w.arg();
    if (a == "--out") o.out = w.Value();
    else if (a == "--world") o.world = w.Value();
    else if (a == "--video") o.video = w.Value();
    else if (a == "--seed") o.seed = ParseSeed(a, w.Value());
    else if (a == "--physics") o.physics = ParsePhysicsFlag(a, w.Value());
    else if (a == "--no-plots") o.plots = false;
    else if (a == "--thesis-loop") o.thesis_loop = true;
    else if (a == "--planning-period") o.planning_period_s = w.PositiveNumber();
    else w.Unknown();
  }
  if (o.out.empty()) throw InputError(std::string("missing --out DIR\n") + kUsage);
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

}  // namespace

int RunExpMovingTarget(const Args& args) {
  const MovingOptions opt = ParseMovingArgs(args);
  const auto wall0 = std::chrono::steady_clock::now();
  MissionWorld mw = LoadMissionWorld(opt.world, opt.physics);
  const sim::WorldDef& def = mw.def;
  sim::Physics& physics = *mw.physics;
  const std::vector<std::string>& names = mw.names;
  const int n = static_cast<int>(names.size());
  if (def.mission.rendezvous.size() != 1)
    throw InputError(opt.world + ": <mrsim:mission>: exactly one <mrsim:rendezvous> target expected");
  const sim::RendezvousDef& target = def.mission.rendezvous[0];

  std::map<std::string, const sim::UgvDef*> ugv_defs;
  for (const auto& u : def.ugvs) ugv_defs[u.name] = &u;
  std::vector<planners::MovingTargetGoal> goals(n);
  for (int i = 0; i < n; ++i) {
    const sim::ArrivalDef* arrival = FindArrival(def, names[i]);
    if (!arrival || !arrival->time_s || !arrival->heading_rad || arrival->target != target.name) {
      throw InputError(opt.world + ": <mrsim:mission>: robot " + names[i] + " needs an <mrsim:arrival> at " +
                       target.name + " with <mrsim:time> and <mrsim:heading>");
    }
    goals[i].arrival_time_s = *arrival->time_s;
    goals[i].arrival_heading_rad = *arrival->heading_rad;
    goals[i].standoff_m = opt.standoff_m;
  }
  double t_d_max = 0;
  for (const auto& g : goals) t_d_max = std::max(t_d_max, g.arrival_time_s);
  const double duration = def.mission.duration_s.value_or(t_d_max + 15.0);

  // Obstacles: the FCL signed distance on a 1 cm grid at half the robot's
  // height with a 6 cm safe distance (e-puck radius 3.5 cm + 2.5 cm), as `mrsim run`.
  const sim::Geometry geometry(def);
  const planners::SdfGrid sdf = geometry.SampleSdf2d(def.arena_min_m, def.arena_max_m, 0.01, 0.025, 0.06);
  planners::CostSpec base;
  base.v_max_mps = ugv_defs.at(names[0])->v_max_mps;
  base.w_max_radps = ugv_defs.at(names[0])->w_max_radps;
  base.obstacles = &sdf;
  // LPP's teammate term of (4.30) as the separation risk (as `mrsim run`):
  // centres kept 8.5 cm apart at equal times along the dense path.
  base.weights.risk_model = planners::CostWeights::RiskModel::kSeparation;
  base.weights.separation_m = 0.085;
  base.weights.dense_obstacles = true;
  planners::MovingTargetOptions mo;
  if (!opt.thesis_loop) {
    // mrsim's settings of the loop (README "mrsim exp moving-target"; the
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
    mo.common_arrival_time = true;
    mo.commit_drift_m = 0.03;
    mo.risk_in_reach = true;
  }
  planners::MovingTargetPlanner planner(mo, base, goals, opt.seed);

  auto target_at = [&](double t) -> Eigen::Vector2d { return target.position_m + target.velocity_mps * t; };
  const double arrival_radius = opt.standoff_m + opt.arrival_slack_m;
  std::vector<ArrivalDetector> arrivals(n, ArrivalDetector(arrival_radius));
  std::vector<bool> active(n, true);
  std::vector<planners::GppLppPlan> plans(n);
  std::vector<planners::PlanResult> first_global(n);  // GPP at t = 0: the plan the robots set out with
  std::vector<std::optional<planners::PathReference>> refs(n);
  std::vector<std::vector<Eigen::Vector3d>> trails(n);
  std::vector<Eigen::Vector3d> target_trail;
  double next_plan_t = 0;
  std::vector<int> replans(n, 0);
  std::vector<double> last_replan_t(n, 0.0);
  int steps = 0;
  double plan_ms_total = 0;
  const double control_dt = 0.05;

  std::ostringstream vel, traj;
  vel << "t,robot,v,w,v_cmd,w_cmd\n";
  traj << "t,robot,x,y,theta,x_d,y_d,target_x,target_y\n";

  auto scene_at = [&](double t, const std::vector<sim::UgvState>& states) {
    render::SceneState s;
    s.time_s = t;
    for (int i = 0; i < n; ++i) {
      s.robots.push_back(ScenePose(names[i], states[i]));
      const render::Rgba c = RobotColor(i);
      if (plans[i].planned) {  // global plan dashed, local plan solid (Fig. 4.8)
        s.polylines.push_back(PlanLine(plans[i].global, {c.r, c.g, c.b, 0.55f}, true));
        s.polylines.push_back(PlanLine(plans[i].local, {c.r * 0.6f, c.g * 0.6f, c.b * 0.6f, 1}, false));
      }
      render::Polyline trail;
      trail.points_m = trails[i];
      trail.color = {c.r, c.g, c.b, 0.8f};
      trail.width_px = 1.5f;
      s.polylines.push_back(trail);
    }
    render::Polyline tt;
    tt.points_m = target_trail;
    tt.color = {0.1f, 0.1f, 0.1f, 0.8f};
    s.polylines.push_back(tt);
    render::Marker m;
    const Eigen::Vector2d p = target_at(t);
    m.p_m = Eigen::Vector3d(p.x(), p.y(), 0.004);
    m.shape = render::MarkerShape::kDiamond;
    m.color = {0.9f, 0.55f, 0.0f, 1};
    m.size_px = 14;
    m.label = "target";
    s.markers.push_back(m);
    return s;
  };
  std::unique_ptr<render::EpisodeRecorder> recorder;
  if (!opt.video.empty()) recorder = MakeRecorder(def, opt.video, false);
  std::filesystem::create_directories(opt.out);
  render::RendererOptions ro;
  ro.mission = false;  // the world's target marker sits at its t = 0 position; scene_at draws the moving one
  std::unique_ptr<render::Renderer> still = std::make_unique<render::Renderer>(def, ro);
  std::vector<double> pending = opt.snapshots;
  std::vector<std::string> snapshot_files;
  auto snapshot = [&](double t, const std::vector<sim::UgvState>& states, double label_t) {
    const render::Image img = still->Render(still->TopView(), scene_at(t, states), 800, 800);
    char name[64];
    std::snprintf(name, sizeof name, "snapshot_t%04.1f.png", label_t);
    render::WritePng(img, opt.out + "/" + name);
    snapshot_files.push_back(name);
  };

  auto controller = [&](double t, const std::vector<sim::UgvState>& states) {
    std::vector<planners::Pose2> poses(n);
    for (int i = 0; i < n; ++i) poses[i] = states[i].pose;
    if (t + 1e-9 >= next_plan_t && std::count(active.begin(), active.end(), true) > 0) {
      const planners::TargetState ts{target_at(t), target.velocity_mps};
      const auto c0 = std::chrono::steady_clock::now();
      const std::vector<bool> act = active;
      const std::vector<planners::GppLppPlan> step = planner.Step(t, poses, ts, &act);
      plan_ms_total += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count();
      for (int i = 0; i < n; ++i) {
        if (!step[i].planned) continue;
        if (!plans[i].planned) first_global[i] = step[i].global;
        plans[i] = step[i];
        if (step[i].replanned) {  // a kept plan keeps its reference
          ++replans[i];
          last_replan_t[i] = t;
          refs[i].emplace(plans[i].local.info);
        }
      }
      ++steps;
      next_plan_t += opt.planning_period_s;
    }
    sim::UgvCommands out(n, {0.0, 0.0});
    for (int i = 0; i < n; ++i) {
      if (!active[i] || !refs[i]) continue;  // arrived robots stop
      planners::KanayamaGains g;
      g.v_max_mps = ugv_defs.at(names[i])->v_max_mps;
      g.w_max_radps = ugv_defs.at(names[i])->w_max_radps;
      const Eigen::Vector2d u = planners::KanayamaControl(poses[i], refs[i]->At(t), g);
      out[i] = {u(0), u(1)};
    }
    return out;
  };
  auto observer = [&](double t, const std::vector<sim::UgvState>& states, const sim::UgvCommands& cmd) {
    const Eigen::Vector2d tp = target_at(t);
    target_trail.emplace_back(tp.x(), tp.y(), 0.002);
    for (int i = 0; i < n; ++i) {
      const planners::Pose2& p = states[i].pose;
      trails[i].emplace_back(p.x, p.y, 0.002);
      char row[256];
      std::snprintf(row, sizeof row, "%.3f,%s,%.6f,%.6f,%.6f,%.6f\n", t, names[i].c_str(), states[i].v_mps,
                    states[i].w_radps, cmd[i].first, cmd[i].second);
      vel << row;
      const planners::DesiredState d = refs[i] ? refs[i]->At(t) : planners::DesiredState{p.x, p.y, p.theta, 0, 0};
      std::snprintf(row, sizeof row, "%.3f,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", t, names[i].c_str(), p.x, p.y,
                    p.theta, d.x, d.y, tp.x(), tp.y());
      traj << row;
      if (arrivals[i].Update(t, std::hypot(p.x - tp.x(), p.y - tp.y()), p.theta)) active[i] = false;
    }
    if (recorder) recorder->AddFrame(scene_at(t, states));
    while (!pending.empty() && t + 1e-9 >= pending.front()) {
      snapshot(t, states, pending.front());
      pending.erase(pending.begin());
    }
  };
  auto done = [&](double t, const std::vector<sim::UgvState>& states) {
    if (std::count(active.begin(), active.end(), true) > 0) return false;
    // Everyone arrived: a last snapshot with the final positions.
    snapshot(t, states, t);
    pending.clear();
    return true;
  };
  sim::EpisodeOptions eo;
  eo.control_dt_s = control_dt;
  eo.duration_s = duration;
  const sim::EpisodeResult er = sim::RunEpisode(physics, geometry, eo, controller, observer, done);
  if (recorder) recorder->Close();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  using nlohmann::json;
  json summary;
  summary["world"] = opt.world;
  summary["seed"] = opt.seed;
  summary["physics"] = sim::PhysicsBackendName(opt.physics);
  summary["standoff_m"] = opt.standoff_m;
  summary["arrival_radius_m"] = arrival_radius;
  summary["planning_period_s"] = opt.planning_period_s;
  summary["thesis_loop"] = opt.thesis_loop;
  summary["planning_steps"] = steps;
  summary["sim_time_s"] = er.end_time_s;
  summary["wall_time_s"] = wall;
  summary["real_time_factor"] = er.end_time_s / wall;
  summary["plan_time_per_step_ms"] = steps ? plan_ms_total / steps : 0.0;
  summary["snapshots"] = snapshot_files;
  summary["robots"] = json::array();
  double t_min = 1e300, t_max = -1e300;
  bool all = true;
  int collisions = 0;
  double worst_heading = 0;
  for (int i = 0; i < n; ++i) {
    json r;
    r["name"] = names[i];
    r["t_d_s"] = goals[i].arrival_time_s;
    r["agreed_arrival_time_s"] = planner.goals()[i].arrival_time_s;
    r["gamma_d_deg"] = goals[i].arrival_heading_rad * kRad2Deg;
    const bool ok = arrivals[i].arrived();
    all = all && ok;
    r["arrival_time_s"] = ok ? json(arrivals[i].time_s()) : json(nullptr);
    r["t_err_abs_s"] = ok ? json(std::abs(goals[i].arrival_time_s - arrivals[i].time_s())) : json(nullptr);
    r["t_err_agreed_abs_s"] =
        ok ? json(std::abs(planner.goals()[i].arrival_time_s - arrivals[i].time_s())) : json(nullptr);
    const double he = std::abs(planners::WrapAngle(goals[i].arrival_heading_rad - arrivals[i].heading_rad())) * kRad2Deg;
    r["heading_err_deg"] = ok ? json(he) : json(nullptr);
    // GPP's terminal time at t = 0 (to the predicted stand-off point, no obstacles).
    r["first_global_tf_s"] = first_global[i].info.tf_s;
    r["replans"] = replans[i];
    r["last_replan_time_s"] = last_replan_t[i];
    r["last_plan_tf_s"] = plans[i].local.info.tf_s;
    r["last_plan_target_in_reach"] = plans[i].target_in_reach;
    r["last_plan_heading_err_deg"] =
        plans[i].local.heading_err_rad ? json(*plans[i].local.heading_err_rad * kRad2Deg) : json(nullptr);
    // The run-summary fields: t_d - arrival time (positive: early)
    // and the heading error, executed and planned (the same arrival rule on
    // the local plan the robot last took); plan_time_ms: the team's total.
    const ArrivalDetector planned = PlannedArrival(planners::PathReference(plans[i].local.info), target_at, arrival_radius);
    r["t_err_executed_s"] = ok ? json(goals[i].arrival_time_s - arrivals[i].time_s()) : json(nullptr);
    r["t_err_planned_s"] = planned.arrived() ? json(goals[i].arrival_time_s - planned.time_s()) : json(nullptr);
    r["heading_err_executed_deg"] = r["heading_err_deg"];
    r["heading_err_planned_deg"] =
        planned.arrived()
            ? json(std::abs(planners::WrapAngle(goals[i].arrival_heading_rad - planned.heading_rad())) * kRad2Deg)
            : json(nullptr);
    r["plan_time_ms"] = plan_ms_total;
    r["collisions"] = er.robots[i].collisions;
    r["min_robot_distance_m"] = er.robots[i].min_robot_distance_m;
    r["min_clearance_m"] = er.robots[i].min_clearance_m;
    r["path_length_m"] = er.robots[i].path_length_m;
    if (ok) {
      t_min = std::min(t_min, arrivals[i].time_s());
      t_max = std::max(t_max, arrivals[i].time_s());
      worst_heading = std::max(worst_heading, he);
    }
    collisions += er.robots[i].collisions;
    summary["robots"].push_back(r);
  }
  summary["all_arrived"] = all;
  summary["arrival_spread_s"] = all ? json(t_max - t_min) : json(nullptr);
  summary["max_heading_err_deg"] = all ? json(worst_heading) : json(nullptr);
  summary["collisions"] = collisions;
  WriteFileAtomic(opt.out + "/velocities.csv", vel.str());
  WriteFileAtomic(opt.out + "/trajectory.csv", traj.str());
  WriteFileAtomic(opt.out + "/summary.json", summary.dump(2) + "\n");
  std::cout << summary.dump(2) << "\n";
  if (opt.plots) RunPlotScript("moving_target.py", {opt.out});
  return 0;
}

}  // namespace mrsim::experiments
