// `mrsim run WORLD`: the rendezvous mission of a world file (thesis Sect. 4.4),
// planned with Dec-VMCPSO, driven in Bullet (or kinematic) physics through the
// tracking controller, measured, and optionally filmed.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>
#include <thread>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "planners/team/rendezvous.h"
#include "render/image.h"
#include "render/recorder.h"
#include "render/renderer.h"
#include "sim/episode.h"
#include "sim/world_file.h"

namespace mrsim::experiments {
namespace {

using nlohmann::json;
constexpr double kRad2Deg = 180.0 / std::numbers::pi;

struct Options {
  std::string world;
  std::uint64_t seed = 1;
  std::string out = "out/run";
  std::string video;
  sim::PhysicsBackend physics = sim::PhysicsBackend::kBullet;
  std::vector<double> snapshots;
  bool refine_pairs = true;
  int jobs = std::max(1u, std::thread::hardware_concurrency());
};

Options ParseArgs(const Args& args) {
  static const char* kUsage =
      "usage: mrsim run WORLD [--seed N] [--out DIR] [--video FILE.mp4] [--physics bullet|kinematic]\n"
      "                 [--snapshots T1,T2,...] [--no-refine-pairs] [--jobs N]\n"
      "Plans the world's rendezvous mission with Dec-VMCPSO, drives the UGVs through the tracking\n"
      "controller and writes DIR/summary.json and DIR/trajectory.csv (README). --jobs: planning threads\n"
      "(default: the cores; the results do not depend on it).\n";
  Options o;
  ArgCursor cur(args, kUsage);
  while (cur.Next()) {
    const std::string& a = cur.arg();
    if (a == "--seed") {
      o.seed = ParseSeed("--seed", cur.Value());
    } else if (a == "--out") {
      o.out = cur.Value();
    } else if (a == "--video") {
      o.video = cur.Value();
    } else if (a == "--physics") {
      o.physics = ParsePhysicsFlag("--physics", cur.Value());
    } else if (a == "--no-refine-pairs") {
      o.refine_pairs = false;
    } else if (a == "--jobs") {
      o.jobs = cur.PositiveInt();
    } else if (a == "--snapshots") {
      std::stringstream ss(cur.Value());
      std::string item;
      while (std::getline(ss, item, ',')) {
        char* end = nullptr;
        const double t = std::strtod(item.c_str(), &end);
        if (item.empty() || *end != '\0' || !std::isfinite(t) || t < 0) {
          throw InputError("--snapshots: expected times in seconds separated by commas, got \"" + item + "\"");
        }
        o.snapshots.push_back(t);
      }
    } else {
      cur.Positional(&o.world, "run", "world file");
    }
  }
  cur.Require(o.world, "WORLD");
  return o;
}

}  // namespace

int RunRunCommand(const Args& args) {
  const Options opt = ParseArgs(args);
  const auto wall0 = std::chrono::steady_clock::now();
  const sim::WorldDef def = sim::LoadWorldFile(opt.world);
  std::unique_ptr<sim::Physics> physics = sim::MakePhysics(opt.physics, def);
  const int n = physics->ugv_count();
  if (n == 0) throw InputError(opt.world + ": the world has no UGVs");

  // The mission: one arrival per UGV, at a stationary rendezvous target.
  std::map<std::string, const sim::RendezvousDef*> targets;
  for (const auto& r : def.mission.rendezvous) targets[r.name] = &r;
  std::map<std::string, const sim::UgvDef*> ugv_defs;
  for (const auto& u : def.ugvs) ugv_defs[u.name] = &u;
  std::vector<planners::team::RendezvousRobot> robots(n);
  std::vector<std::string> names(n);
  double duration = def.mission.duration_s.value_or(0.0);
  for (int i = 0; i < n; ++i) {
    names[i] = physics->ugv_name(physics->ugv(i));
    const sim::ArrivalDef* arrival = nullptr;
    for (const auto& a : def.mission.arrivals)
      if (a.robot == names[i]) arrival = &a;
    if (!arrival) throw InputError(opt.world + ": <mrsim:mission>: no <mrsim:arrival> for robot " + names[i]);
    const auto t = targets.find(arrival->target);
    if (t == targets.end()) throw InputError(opt.world + ": <mrsim:arrival>: unknown target " + arrival->target);
    if (t->second->velocity_mps.norm() > 0) {
      // A moving target: the GPP/LPP loop of Sect. 4.3.2 (`mrsim exp
      // moving-target`, README), with this command's options.
      Args mt = {"--world", opt.world, "--out", opt.out, "--seed", std::to_string(opt.seed), "--physics",
                 sim::PhysicsBackendName(opt.physics), "--no-plots"};
      if (!opt.video.empty()) mt.insert(mt.end(), {"--video", opt.video});
      return RunExpMovingTarget(mt);
    }
    robots[i].target = t->second->position_m;
    robots[i].arrival_time_s = arrival->time_s;
    robots[i].arrival_heading_rad = arrival->heading_rad;
    robots[i].v_max_mps = ugv_defs.at(names[i])->v_max_mps;
    robots[i].w_max_radps = ugv_defs.at(names[i])->w_max_radps;
    duration = std::max(duration, arrival->time_s.value_or(0.0) + 15.0);
  }
  if (duration <= 0) duration = 60.0;

  // Obstacles for the planners: the FCL signed distance on a 1 cm grid at
  // half the robot's height, safe distance 6 cm from every surface
  // (e-puck radius 3.5 cm + 2.5 cm margin).
  const sim::Geometry geometry(def);
  const planners::SdfGrid sdf = geometry.SampleSdf2d(def.arena_min_m, def.arena_max_m, 0.01, 0.025, 0.06);

  planners::team::RendezvousOptions ro;
  // (4.31) plus the teammate term of (4.30) as a separation penalty (README
  // "Rendezvous runs"): robots planned earlier are moving obstacles that the
  // later ones keep 8.5 cm (centre to centre, 1.5 cm between the 7 cm
  // bodies) from at every instant, and the buildings' margin holds between
  // the nodes too. Robots
  // stop 15 cm short of the common target on their arrival heading, so the
  // three stand-off points are 11.5 cm apart when the headings differ by 45°.
  ro.weights.C0 = 100.0;
  ro.weights.risk_model = planners::CostWeights::RiskModel::kSeparation;
  ro.weights.separation_m = 0.085;
  ro.weights.dense_obstacles = true;
  ro.standoff_m = 0.15;
  // Best of four swarms per robot (one swarm of Table 4.1 misses the 19.5 s
  // arrival by seconds on some seeds), and the planning order of least total
  // J: the later robot of a crossing pair gives way (README "Rendezvous runs").
  ro.vmcpso.restarts = 4;
  ro.search_planning_order = true;
  // The later robot of the crossing pair then trails the earlier one by about
  // the separation and arrives 0.3-1.3 s late (a VMC path can pass a point
  // later only by arriving later, for a given reference point): the pair
  // refinement re-plans it on re-timed reference points and then both robots
  // with one joint swarm (RefineConflictingPairs).
  // --no-refine-pairs: Dec-VMCPSO alone (Algorithm 8 with the order search).
  ro.refine_pairs = opt.refine_pairs;
  ro.jobs = opt.jobs;
  ro.arrival_radius_m = ro.standoff_m + 0.003;
  planners::team::RendezvousTeam team(robots, &sdf, ro, opt.seed);

  std::filesystem::create_directories(opt.out);
  std::ostringstream csv;
  csv << "t,robot,x,y,theta,v,w,x_d,y_d,theta_d\n";
  std::vector<ArrivalDetector> arrivals(n, ArrivalDetector(ro.arrival_radius_m));
  std::vector<std::vector<Eigen::Vector3d>> trails(n);
  double first_plan_ms = 0;
  bool planned = false;

  std::unique_ptr<render::EpisodeRecorder> recorder;
  std::unique_ptr<render::Renderer> still;
  std::vector<double> pending = opt.snapshots;
  std::sort(pending.begin(), pending.end());
  auto scene_at = [&](double t, const std::vector<sim::UgvState>& states) {
    render::SceneState s;
    s.time_s = t;
    const render::Rgba colors[] = {{0.85f, 0.1f, 0.1f, 1}, {0.1f, 0.6f, 0.1f, 1}, {0.1f, 0.2f, 0.85f, 1}};
    for (int i = 0; i < n; ++i) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation() = states[i].p_WB;
      X.linear() = states[i].R_WB.toRotationMatrix();
      s.robots.push_back({names[i], X, true});
      const render::Rgba c = colors[i % 3];
      if (!team.plans().empty()) {  // planned path (dashed) and executed trail (solid)
        const planners::PathReference ref(team.plans()[i].info);
        render::Polyline plan;
        for (int k = 0; k <= 100; ++k) {
          const planners::DesiredState d = ref.At(ref.t0() + (ref.tf() - ref.t0()) * k / 100);
          plan.points_m.emplace_back(d.x, d.y, 0.002);
        }
        plan.color = {c.r, c.g, c.b, 0.7f};
        plan.dashed = true;
        s.polylines.push_back(plan);
      }
      render::Polyline trail;
      trail.points_m = trails[i];
      trail.color = c;
      s.polylines.push_back(trail);
      render::Marker m;
      m.p_m = Eigen::Vector3d(team.goal(i).x(), team.goal(i).y(), 0.003);
      m.shape = render::MarkerShape::kTriangle;
      m.color = c;
      m.filled = false;
      m.size_px = 14;
      if (robots[i].arrival_heading_rad) m.heading_rad = *robots[i].arrival_heading_rad;
      s.markers.push_back(m);
    }
    return s;
  };
  if (!opt.video.empty()) {
    const auto parent = std::filesystem::path(opt.video).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    render::RecorderOptions rec;
    rec.video.fps = 20;
    recorder = std::make_unique<render::EpisodeRecorder>(def, opt.video, rec);
  }
  if (!pending.empty()) still = std::make_unique<render::Renderer>(def);

  const double control_dt = 0.05;
  auto controller = [&](double t, const std::vector<sim::UgvState>& states) {
    std::vector<planners::Pose2> poses(n);
    for (int i = 0; i < n; ++i) poses[i] = states[i].pose;
    const auto c0 = std::chrono::steady_clock::now();
    const std::vector<planners::team::Command> cmd = team.Act(t, poses);
    if (!planned) {
      first_plan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count();
      planned = true;
    }
    sim::UgvCommands out(n);
    for (int i = 0; i < n; ++i) out[i] = {cmd[i].v_mps, cmd[i].w_radps};
    return out;
  };
  auto observer = [&](double t, const std::vector<sim::UgvState>& states, const sim::UgvCommands&) {
    for (int i = 0; i < n; ++i) {
      const planners::Pose2& p = states[i].pose;
      trails[i].emplace_back(p.x, p.y, 0.002);
      const planners::DesiredState d = team.plans().empty() ? planners::DesiredState{p.x, p.y, p.theta, 0, 0}
                                                           : team.Desired(i, t);
      char row[256];
      std::snprintf(row, sizeof row, "%.3f,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", t, names[i].c_str(), p.x, p.y,
                    p.theta, states[i].v_mps, states[i].w_radps, d.x, d.y, d.theta);
      csv << row;
      arrivals[i].Update(t, (Eigen::Vector2d(p.x, p.y) - robots[i].target).norm(), p.theta);
    }
    if (recorder) recorder->AddFrame(scene_at(t, states));
    while (still && !pending.empty() && t + 1e-9 >= pending.front()) {
      const render::Image img = still->Render(still->TopView(), scene_at(t, states), 800, 800);
      char name[64];
      std::snprintf(name, sizeof name, "/snapshot_t%05.1f.png", pending.front());
      render::WritePng(img, opt.out + name);
      pending.erase(pending.begin());
    }
  };
  auto done = [&](double, const std::vector<sim::UgvState>&) {
    for (int i = 0; i < n; ++i)
      if (!arrivals[i].arrived()) return false;
    return pending.empty();
  };
  sim::EpisodeOptions eo;
  eo.control_dt_s = control_dt;
  eo.duration_s = duration;
  const sim::EpisodeResult er = sim::RunEpisode(*physics, geometry, eo, controller, observer, done);
  if (recorder) recorder->Close();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  json summary;
  summary["world"] = opt.world;
  summary["seed"] = opt.seed;
  summary["physics"] = sim::PhysicsBackendName(opt.physics);
  summary["arrival_radius_m"] = ro.arrival_radius_m;
  summary["standoff_m"] = ro.standoff_m;
  summary["sim_time_s"] = er.end_time_s;
  summary["wall_time_s"] = wall;
  summary["real_time_factor"] = er.end_time_s / wall;
  summary["replans"] = team.replans();
  summary["refine_pairs"] = opt.refine_pairs;
  summary["planning_order"] = json::array();
  for (int i : team.planning_order()) summary["planning_order"].push_back(names[i]);
  summary["robots"] = json::array();
  for (int i = 0; i < n; ++i) {
    const planners::PlanResult& p = team.first_plans()[i];
    json r;
    r["name"] = names[i];
    const ArrivalDetector& ex = arrivals[i];
    const ArrivalDetector plan_arrival = PlannedArrival(planners::PathReference(p.info), robots[i].target, ro.arrival_radius_m);
    const std::optional<double>& td = robots[i].arrival_time_s;
    const std::optional<double>& gd = robots[i].arrival_heading_rad;
    auto time_or_null = [](const ArrivalDetector& a) { return a.arrived() ? json(a.time_s()) : json(nullptr); };
    auto t_err = [&](const ArrivalDetector& a) { return td && a.arrived() ? json(*td - a.time_s()) : json(nullptr); };
    auto heading_err = [&](const ArrivalDetector& a) {
      return gd && a.arrived() ? json(std::abs(planners::WrapAngle(*gd - a.heading_rad())) * kRad2Deg) : json(nullptr);
    };
    r["arrival_time_s"] = time_or_null(ex);
    r["planned_arrival_time_s"] = time_or_null(plan_arrival);
    r["t_err_planned_s"] = t_err(plan_arrival);
    r["t_err_executed_s"] = t_err(ex);
    r["t_err_plan_terminal_s"] = p.t_err_s ? json(*p.t_err_s) : json(nullptr);
    r["heading_err_planned_deg"] = heading_err(plan_arrival);
    r["heading_err_executed_deg"] = heading_err(ex);
    r["min_clearance_m"] = er.robots[i].min_clearance_m;
    r["min_robot_distance_m"] = er.robots[i].min_robot_distance_m;
    r["collisions"] = er.robots[i].collisions;
    r["path_length_m"] = er.robots[i].path_length_m;
    r["plan_time_ms"] = first_plan_ms;
    r["plan_feasible"] = p.feasible();
    summary["robots"].push_back(r);
  }
  WriteFileAtomic(opt.out + "/trajectory.csv", csv.str());
  WriteFileAtomic(opt.out + "/summary.json", summary.dump(2) + "\n");
  std::cout << summary.dump(2) << "\n";
  return 0;
}

}  // namespace mrsim::experiments
