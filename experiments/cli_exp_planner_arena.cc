// `mrsim exp planner-arena`: every planner of the registry on generated
// single-robot problems, planned, checked and executed in Bullet (or
// kinematic) physics; results.csv, medians.md and box plots per measure
// (docs/planners.md "Planner arena").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/plan_problem.h"
#include "experiments/planner_arena.h"
#include "experiments/planner_support.h"
#include "experiments/run_support.h"
#include "planners/rng.h"
#include "planners/team/path_tracking.h"
#include "sim/episode.h"
#include "sim/error.h"
#include "sim/world.h"
#include "sim/world_generator.h"

namespace mrsim::experiments {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRad2Deg = 180.0 / kPi;

// Generator constants (docs/planners.md).
constexpr double kArenaM = 2.0;
constexpr double kBorderM = 0.15;
constexpr double kFreeMarginM = 0.04;  // beyond the safe distance
constexpr double kMinSeparationM = 1.0;
constexpr int kMaxDraws = 100000;

Eigen::Vector2d FreePoint(const sim::Model& model, planners::Rng& rng, const Eigen::Vector2d* away_from) {
  const planners::SdfGrid& sdf = model.planner_sdf();
  const Eigen::Vector2d lo = model.def().arena_min_m.array() + kBorderM;
  const Eigen::Vector2d hi = model.def().arena_max_m.array() - kBorderM;
  for (int k = 0; k < kMaxDraws; ++k) {
    const Eigen::Vector2d p(rng.Uniform(lo.x(), hi.x()), rng.Uniform(lo.y(), hi.y()));
    if (sdf.Margin(p.x(), p.y()) < kFreeMarginM) continue;
    if (away_from && (p - *away_from).norm() < kMinSeparationM) continue;
    return p;
  }
  throw sim::SimError("planner arena: no free point found in " + std::to_string(kMaxDraws) + " draws");
}

struct ArenaOptions {
  std::string out;
  int worlds = 20;
  int seeds = 5;
  std::uint64_t first_world = 10001;
  std::vector<std::string> planners;  // empty: every registered planner
  sim::PhysicsBackend physics = sim::PhysicsBackend::kBullet;
  bool plots = true;
};

ArenaOptions ParseArenaArgs(const Args& args) {
  static const char* kUsage =
      "usage: mrsim exp planner-arena --out DIR [--worlds K] [--seeds S] [--planners a,b,...]\n"
      "                               [--physics bullet|kinematic] [--first-world W] [--no-plots]\n"
      "K generated worlds x S problems each; every planner plans each problem, the checked plan is\n"
      "driven through the Kanayama controller. Writes DIR/results.csv (a row per planner and problem, as\n"
      "it goes), DIR/medians.md and DIR/planner_arena.png (docs/planners.md).\n"
      "  --out DIR          output folder (required)\n"
      "  --worlds K         generated worlds (default 20)\n"
      "  --seeds S          problems per world (default 5)\n"
      "  --first-world W    seed of the first world (default 10001, the held-out range)\n"
      "  --planners LIST    comma-separated names (default: every registered planner)\n"
      "  --physics P        bullet (default) or kinematic\n"
      "  --no-plots         no planner_arena.png\n";
  ArenaOptions o;
  ArgCursor cur(args, kUsage);
  while (cur.Next()) {
    const std::string& a = cur.arg();
    if (a == "--out") {
      o.out = cur.Value();
    } else if (a == "--worlds") {
      o.worlds = cur.PositiveInt();
    } else if (a == "--seeds") {
      o.seeds = cur.PositiveInt();
    } else if (a == "--first-world") {
      o.first_world = ParseSeed(a, cur.Value());
    } else if (a == "--planners") {
      o.planners = cur.Names();
      if (o.planners.empty()) throw InputError("--planners: expected names separated by commas");
    } else if (a == "--physics") {
      o.physics = ParsePhysicsFlag(a, cur.Value());
    } else if (a == "--no-plots") {
      o.plots = false;
    } else {
      cur.Unknown();
    }
  }
  if (o.out.empty()) throw InputError(std::string("missing --out DIR\n") + kUsage);
  return o;
}

std::string Num(bool ok, double v) {
  if (!ok) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// CSV field: quoted when it holds a comma or a quote.
std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return q + "\"";
}

}  // namespace

ArenaProblem GenerateArenaProblem(std::uint64_t world_seed, int seed, const std::string& models_dir) {
  planners::Rng wrng = planners::Rng::Derive(world_seed, {0});
  sim::UrbanWorldOptions o;
  o.width_m = o.height_m = kArenaM;
  o.buildings = 6 + static_cast<int>(wrng.UniformInt(8));
  o.ugv_urdf_path = (std::filesystem::path(models_dir) / "epuck.urdf").string();
  sim::WorldDef def = sim::GenerateUrbanWorld(o, wrng);
  if (def.ugvs.size() != 1) throw sim::SimError("planner arena: the generated world must hold one UGV");
  const std::shared_ptr<const sim::Model> base = sim::Model::Compile(def);

  ArenaProblem p;
  p.world_seed = world_seed;
  p.seed = seed;
  planners::Rng rng = planners::Rng::Derive(world_seed, {1, static_cast<std::uint64_t>(seed)});
  const Eigen::Vector2d s = FreePoint(*base, rng, nullptr);
  p.start = {s.x(), s.y(), rng.Uniform(-kPi, kPi)};
  p.goal = FreePoint(*base, rng, &s);
  p.arrival_heading_rad = rng.Uniform(-kPi, kPi);
  p.arrival_time_s = rng.Uniform(1.5, 2.2) * (p.goal - s).norm() / def.ugvs[0].v_max_mps;
  p.planner_seed = planners::Rng::Derive(world_seed, {2, static_cast<std::uint64_t>(seed)}).NextU64();
  def.ugvs[0].pose.xyz_m.x() = s.x();
  def.ugvs[0].pose.xyz_m.y() = s.y();
  def.ugvs[0].pose.rpy_rad = {0, 0, p.start.theta};
  p.model = sim::Model::Compile(def, base->assets());
  return p;
}

ArenaResult RunArenaProblem(const ArenaProblem& problem, planners::TrajectoryPlanner& planner,
                            sim::PhysicsBackend physics, double standoff_m) {
  const sim::Model& model = *problem.model;
  const double arrival_radius_m = standoff_m + 0.003;
  const Eigen::Vector2d target =
      problem.goal +
      standoff_m * Eigen::Vector2d(std::cos(problem.arrival_heading_rad), std::sin(problem.arrival_heading_rad));
  const sim::UgvModel& ugv = model.ugvs()[0];
  const planners::TrajectoryRequest request =
      MakeTrajectoryRequest(model, ugv, problem.start, problem.goal, problem.arrival_time_s,
                            problem.arrival_heading_rad, problem.planner_seed);
  TimedPlan tp = PlanTimed(planner, request);
  ArenaResult r;
  r.plan_time_ms = tp.plan_time_ms;
  r.plan_ok = tp.plan.ok;
  r.failure = tp.plan.failure;
  if (!r.plan_ok) return r;
  const planners::TimedPath& path = tp.plan.path;
  r.planned_length_m = path.Length();
  const double td = problem.arrival_time_s, gd = problem.arrival_heading_rad;
  const ArrivalDetector planned = PlannedArrival(path, target, arrival_radius_m);
  r.planned_arrival = planned.arrived();
  if (planned.arrived()) {
    r.planned_t_err_abs_s = std::abs(td - planned.time_s());
    r.planned_heading_err_deg = std::abs(planners::WrapAngle(gd - planned.heading_rad())) * kRad2Deg;
  }

  sim::WorldOptions wo;
  wo.physics = physics;
  wo.uavs = false;
  sim::World world(problem.model, wo, static_cast<std::uint64_t>(problem.seed));
  planners::team::PathTrackingTeam team({{path, target, request.limits}}, arrival_radius_m);
  ArrivalDetector executed(arrival_radius_m);
  sim::FunctionObserver observer(
      [&](const sim::World&, const sim::EpisodeFrame& f) {
        const planners::Pose2& q = f.ugvs[0].pose;
        executed.Update(f.t_s, std::hypot(q.x - target.x(), q.y - target.y()), q.theta);
      },
      [&](const sim::World&, const sim::EpisodeFrame&) { return executed.arrived(); });
  sim::EpisodeOptions eo;
  eo.control_dt_s = 0.05;
  eo.duration_s = std::max(td, path.tf()) + 10.0;
  sim::EpisodeObserver* observers[] = {&observer};
  const sim::EpisodeResult er = sim::RunEpisode(world, team, eo, observers);
  r.executed_arrival = executed.arrived();
  if (executed.arrived()) {
    r.executed_t_err_abs_s = std::abs(td - executed.time_s());
    r.executed_heading_err_deg = std::abs(planners::WrapAngle(gd - executed.heading_rad())) * kRad2Deg;
  }
  r.collisions = er.robots[0].collisions;
  r.min_clearance_m = er.robots[0].min_clearance_m;
  return r;
}

int RunExpPlannerArena(const Args& args) {
  ArenaOptions opt = ParseArenaArgs(args);
  const planners::PlannerRegistry registry = DefaultPlannerRegistry();
  if (opt.planners.empty()) opt.planners = registry.Names();
  std::vector<std::unique_ptr<planners::TrajectoryPlanner>> planners;
  for (const std::string& n : opt.planners) planners.push_back(MakePlanner(registry, n, "--planners"));
  std::filesystem::create_directories(opt.out);
  const std::string csv_path = opt.out + "/results.csv";
  std::ofstream csv(csv_path, std::ios::trunc);
  if (!csv) throw InputError(csv_path + ": cannot write");
  csv << "planner,world,world_seed,seed,start_x_m,start_y_m,start_heading_deg,goal_x_m,goal_y_m,t_d_s,gamma_d_deg,success,plan_ok,failure,plan_time_ms,planned_length_m,"
         "planned_t_err_abs_s,executed_t_err_abs_s,planned_heading_err_deg,executed_heading_err_deg,arrived,"
         "collisions,min_clearance_m\n"
      << std::flush;
  std::map<std::string, std::vector<ArenaResult>> by_planner;
  const std::string models = ModelsDir();
  for (int w = 0; w < opt.worlds; ++w) {
    const std::uint64_t world_seed = opt.first_world + static_cast<std::uint64_t>(w);
    for (int s = 1; s <= opt.seeds; ++s) {
      const ArenaProblem problem = GenerateArenaProblem(world_seed, s, models);
      for (size_t k = 0; k < planners.size(); ++k) {
        const ArenaResult r = RunArenaProblem(problem, *planners[k], opt.physics);
        by_planner[opt.planners[k]].push_back(r);
        const bool a = r.executed_arrival;
        csv << opt.planners[k] << ',' << w << ',' << world_seed << ',' << s << ',' << Num(true, problem.start.x) << ','
            << Num(true, problem.start.y) << ',' << Num(true, problem.start.theta * kRad2Deg) << ','
            << Num(true, problem.goal.x()) << ',' << Num(true, problem.goal.y()) << ',' << Num(true, problem.arrival_time_s)
            << ',' << Num(true, problem.arrival_heading_rad * kRad2Deg) << ',' << (r.success() ? 1 : 0) << ','
            << (r.plan_ok ? 1 : 0) << ',' << CsvField(r.failure) << ',' << Num(true, r.plan_time_ms) << ','
            << Num(r.plan_ok, r.planned_length_m) << ',' << Num(r.planned_arrival, r.planned_t_err_abs_s) << ','
            << Num(a, r.executed_t_err_abs_s) << ',' << Num(r.planned_arrival, r.planned_heading_err_deg) << ','
            << Num(a, r.executed_heading_err_deg) << ',' << (a ? 1 : 0) << ',' << Num(r.plan_ok, r.collisions) << ','
            << Num(r.plan_ok, r.min_clearance_m) << '\n'
            << std::flush;
        std::cerr << "world " << world_seed << " seed " << s << " " << opt.planners[k] << ": "
                  << (r.plan_ok ? (r.success() ? "success" : a ? "arrived with collisions" : "no arrival")
                                : "plan failed (" + r.failure + ")")
                  << ", plan " << static_cast<long>(r.plan_time_ms) << " ms\n";
      }
    }
  }
  // Medians over the rows where each measure exists (a plan, an arrival).
  std::ostringstream md;
  md << "| planner | success | plan time [ms] | planned length [m] | planned abs t_err [s] | executed abs t_err [s] | "
        "planned heading err [deg] | executed heading err [deg] | collisions | min clearance [m] |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& name : opt.planners) {
    const std::vector<ArenaResult>& rs = by_planner[name];
    std::vector<double> tms, len, pte, ete, phe, ehe, col, clr;
    int ok = 0;
    for (const ArenaResult& r : rs) {
      ok += r.success();
      tms.push_back(r.plan_time_ms);
      if (r.plan_ok) {
        len.push_back(r.planned_length_m);
        col.push_back(r.collisions);
        clr.push_back(r.min_clearance_m);
      }
      if (r.planned_arrival) {
        pte.push_back(r.planned_t_err_abs_s);
        phe.push_back(r.planned_heading_err_deg);
      }
      if (r.executed_arrival) {
        ete.push_back(r.executed_t_err_abs_s);
        ehe.push_back(r.executed_heading_err_deg);
      }
    }
    char row[512];
    std::snprintf(row, sizeof row, "| %s | %d/%zu | %.0f | %.3f | %.3f | %.3f | %.1f | %.1f | %.0f | %.3f |\n",
                  name.c_str(), ok, rs.size(), Median(tms), Median(len), Median(pte), Median(ete), Median(phe),
                  Median(ehe), Median(col), Median(clr));
    md << row;
  }
  WriteFileAtomic(opt.out + "/medians.md", md.str());
  std::cout << md.str();
  if (opt.plots) RunPlotScript("planner_arena.py", {csv_path, opt.out + "/planner_arena.png"});
  return 0;
}

}  // namespace mrsim::experiments
