// `mrsim exp vmcpso-table`: the thesis's Table 4.2 (terminal time and angle
// problem (4.31), nine (t_d, gamma_d) cases on the urban13 arena, Table 4.1
// settings), each case planned with VMCPSO (Algorithm 5) and then executed:
// one e-puck of worlds/urban13.world driven in Bullet (or kinematic) physics
// through the Kanayama controller on the plan's exact PathReference. Also
// Table 4.3 (planning time against S) and the data of Fig. 4.4 (c, d).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <sstream>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/episode_farm.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "planners/tracking.h"
#include "planners/vmcpso.h"
#include "sim/episode.h"
#include "sim/model.h"
#include "sim/world.h"

namespace mrsim::experiments {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct TableOptions {
  std::string out;
  int seeds = 1;
  sim::PhysicsBackend physics = sim::PhysicsBackend::kBullet;
  std::string problem = MRSIM_SOURCE_DIR "/experiments/problems/urban13_min_time.json";
  std::string world = MRSIM_SOURCE_DIR "/worlds/urban13.world";
  int iterations = 0;  // 0: the problem's (Table 4.1: 150)
  int timing_repeats = 5;
  bool plots = true;
  bool mpi = false;
  // Decision: arrival = the robot's base origin within 1 cm of the goal
  // (a fifth of the e-puck's radius); the planned arrival uses the same rule.
  double arrival_radius_m = 0.01;
};

TableOptions ParseTableArgs(const Args& args) {
  static const char* kUsage =
      "usage: mrsim exp vmcpso-table --out DIR [--seeds K] [--physics bullet|kinematic]\n"
      "                              [--iterations N] [--timing-repeats R] [--no-plots]\n"
      "                              [--problem FILE.json] [--world FILE.world] [--mpi]\n"
      "Table 4.2's nine (t_d, gamma_d) cases planned with VMCPSO and executed with Kanayama tracking;\n"
      "writes DIR/results.csv, DIR/planning_times.csv, DIR/convergence.csv, DIR/particles.csv,\n"
      "DIR/paths.csv, DIR/plans/*.json and PNG plots (docs/vmcpso_table.md).\n"
      "  --out DIR            output folder (required)\n"
      "  --seeds K            seeds 1..K of every case (default 1)\n"
      "  --physics P          bullet (default) or kinematic\n"
      "  --iterations N       PSO iterations (default: the problem's, Table 4.1: 150)\n"
      "  --timing-repeats R   Table 4.3: the nine cases timed R times for S = 100, 200, 300 (default 5)\n"
      "  --no-plots           CSV and JSON only\n"
      "  --problem FILE       the problem (default experiments/problems/urban13_min_time.json)\n"
      "  --world FILE         the world the plans are driven in (default worlds/urban13.world)\n"
      "  --mpi                under mpirun: the cases (case x seed) are dealt to the ranks, one at a\n"
      "                       time each; rank 0 writes the outputs and times Table 4.3 (docs/mpi.md)\n";
  TableOptions o;
  ArgCursor w(args, kUsage);
  while (w.Next()) {
    const std::string& a = w.arg();
    if (a == "--out") o.out = w.Value();
    else if (a == "--seeds") o.seeds = w.PositiveInt();
    else if (a == "--physics") o.physics = ParsePhysicsFlag(a, w.Value());
    else if (a == "--iterations") o.iterations = w.PositiveInt();
    else if (a == "--timing-repeats") o.timing_repeats = w.PositiveInt();
    else if (a == "--problem") o.problem = w.Value();
    else if (a == "--world") o.world = w.Value();
    else if (a == "--no-plots") o.plots = false;
    else if (a == "--mpi") o.mpi = true;
    else w.Unknown();
  }
  if (o.out.empty()) throw InputError(std::string("missing --out DIR\n") + kUsage);
  return o;
}

// The planning problem of one Table 4.2 case: the urban13 problem file
// (Table 4.1, R_obs = 0.16 m) with (4.31)'s t_d and gamma_d. Like
// experiments/scripts/table42.py, the file's minimum-time reference point is
// dropped for the heading-aware default (docs/decisions.md, "Reference point").
PlanProblem CaseProblem(const TableOptions& o, double td, double gamma_deg, int particles) {
  PlanProblem p = LoadPlanProblem(o.problem);
  p.problem.reference_point.reset();
  p.problem.cost.arrival_time_s = td;
  p.problem.cost.arrival_heading_rad = gamma_deg * kDeg;
  if (o.iterations > 0) p.options.iterations = o.iterations;
  if (particles > 0) p.options.particles = particles;
  return p;
}

struct Sample {
  double t, x, y, theta;
};

// Position at time t on the executed samples (linear interpolation, clamped).
Eigen::Vector2d ExecutedAt(const std::vector<Sample>& s, double t) {
  if (t <= s.front().t) return {s.front().x, s.front().y};
  for (size_t k = 1; k < s.size(); ++k) {
    if (s[k].t >= t) {
      const double f = (t - s[k - 1].t) / (s[k].t - s[k - 1].t);
      return {s[k - 1].x + f * (s[k].x - s[k - 1].x), s[k - 1].y + f * (s[k].y - s[k - 1].y)};
    }
  }
  return {s.back().x, s.back().y};
}

// Executes `plan` with the world's e-puck placed at the start, facing the
// plan's initial heading, through the Kanayama controller on the plan's exact
// reference; appends the executed path to `paths`.
struct Execution {
  ArrivalDetector arrival;
  sim::EpisodeResult episode;
  double gamma_sum_deg = std::nan("");  // (4.31)'s angle term on the executed path
};

Execution Execute(const TableOptions& opt, const sim::Model& model, const PlanProblem& pp,
                  const planners::PlanResult& plan, double td, double g, int c, int seed, std::ostringstream& paths) {
  sim::WorldDef def = model.def();
  const planners::PathReference ref(plan.info);
  const planners::DesiredState d0 = ref.At(ref.t0());
  def.ugvs[0].pose.xyz_m.x() = pp.problem.start.x();
  def.ugvs[0].pose.xyz_m.y() = pp.problem.start.y();
  def.ugvs[0].pose.rpy_rad = {0, 0, d0.theta};
  sim::WorldOptions wo;
  wo.physics = opt.physics;
  wo.uavs = false;  // one e-puck: the world's UAVs (if any) play no part
  sim::World sim_world(sim::Model::Compile(def, model.assets()), wo, static_cast<std::uint64_t>(seed));
  planners::KanayamaGains gains;
  gains.v_max_mps = pp.problem.cost.v_max_mps;
  gains.w_max_radps = pp.problem.cost.w_max_radps;
  const Eigen::Vector2d goal = pp.problem.goal;
  Execution ex{ArrivalDetector(opt.arrival_radius_m), {}};
  ArrivalDetector& arrival = ex.arrival;
  std::vector<Sample> samples;
  planners::team::FunctionPolicy controller([&](const planners::team::Observation& obs) {
    planners::team::Commands u;
    u.ugvs.resize(obs.ugvs.size());
    if (!arrival.arrived()) {
      const Eigen::Vector2d vw = planners::KanayamaControl(obs.ugvs[0].pose, ref.At(obs.t_s), gains);
      u.ugvs[0] = {vw(0), vw(1)};
    }
    return u;
  });
  auto observe = [&](const sim::World&, const sim::EpisodeFrame& f) {
    const double t = f.t_s;
    const planners::Pose2& p = f.ugvs[0].pose;
    samples.push_back({t, p.x, p.y, p.theta});
    const planners::DesiredState d = ref.At(t);
    char row[200];
    std::snprintf(row, sizeof row, "%d,%d,%.3f,%.5f,%.5f,%.5f,%.5f,%.5f\n", c, seed, t, p.x, p.y, p.theta, d.x, d.y);
    paths << row;
    arrival.Update(t, std::hypot(p.x - goal.x(), p.y - goal.y()), p.theta);
  };
  sim::FunctionObserver observer(observe, [&](const sim::World&, const sim::EpisodeFrame&) { return arrival.arrived(); });
  sim::EpisodeOptions eo;
  eo.control_dt_s = 0.05;
  eo.duration_s = std::max(td, plan.info.tf_s) + 10.0;
  sim::EpisodeObserver* observers[] = {&observer};
  ex.episode = sim::RunEpisode(sim_world, controller, eo, observers);

  // (4.31)'s sum_{k=N-5}^{N-1} |gamma_err(k)| on the executed path: the
  // robot's positions at the planned node times t_est(k), x(N) = where it arrived.
  if (arrival.arrived()) {
    const Eigen::Index N = plan.path.t.size() - 1;
    const int m = std::min<int>(pp.problem.cost.weights.angle_nodes, static_cast<int>(N));
    planners::VmcPath tail;
    tail.t.resize(m + 1);
    tail.x.resize(m + 1);
    tail.y.resize(m + 1);
    for (int i = 0; i < m; ++i) {
      const Eigen::Vector2d q = ExecutedAt(samples, plan.path.t(N - m + i));
      tail.t(i) = plan.path.t(N - m + i);
      tail.x(i) = q.x();
      tail.y(i) = q.y();
    }
    const Eigen::Vector2d qa = ExecutedAt(samples, arrival.time_s());
    tail.t(m) = arrival.time_s();
    tail.x(m) = qa.x();
    tail.y(m) = qa.y();
    ex.gamma_sum_deg = planners::TerminalAngleError(tail, g * kDeg, m) / kDeg;
  }
  return ex;
}

}  // namespace

int RunExpVmcpsoTable(const Args& args) {
  const TableOptions opt = ParseTableArgs(args);
  EpisodeFarm farm(opt.mpi, 1);  // one case at a time per rank: plan_time_ms is a one-thread figure
  namespace fs = std::filesystem;
  if (farm.root()) fs::create_directories(fs::path(opt.out) / "plans");
  const std::shared_ptr<const sim::Model> model = LoadWorldModel(opt.world);
  const sim::WorldDef& world = model->def();
  if (world.ugvs.empty()) throw InputError(opt.world + ": the world has no UGVs (one e-puck expected)");

  const double tds[] = {20, 25, 30};
  const double gammas[] = {0, 45, 90};
  const int kParticleCase = 4;  // Fig. 4.4 (c): t_d = 25 s, gamma_d = 45 deg (urban13.world's cell)

  std::ostringstream results, conv, parts, paths;
  results << "case,seed,t_d_s,gamma_d_deg,planned_t_err_abs_s,planned_radius_t_err_abs_s,executed_t_err_abs_s,"
             "planned_gamma_err_sum_deg,executed_gamma_err_sum_deg,planned_heading_err_deg,"
             "executed_heading_err_deg,J,feasible,collisions,min_clearance_m,plan_time_ms,planned_tf_s,"
             "arrival_time_s\n";
  conv << "case,seed,t_d_s,gamma_d_deg,iteration,gbest\n";
  parts << "iteration,particle,pbest\n";
  paths << "case,seed,t,x,y,theta,x_d,y_d\n";

  // Item i: case c = i / seeds (gamma_d major, then t_d), seed i % seeds + 1;
  // its files' text and rows come back as the farm's bytes, in item order.
  const std::vector<std::string> farmed = farm.Map(9L * opt.seeds, [&](long item, int) {
    const int c = static_cast<int>(item / opt.seeds), seed = static_cast<int>(item % opt.seeds) + 1;
    const double g = gammas[c / 3], td = tds[c % 3];
    std::ostringstream results, conv, parts, paths;
    PlanProblem pp = CaseProblem(opt, td, g, 0);
    pp.options.record_particle_history = c == kParticleCase && seed == 1;
    planners::Rng rng(static_cast<std::uint64_t>(seed));  // as `mrsim plan --seed N`
    const auto t0 = std::chrono::steady_clock::now();
    const planners::PlanResult plan = planners::PlanVmcpso(pp.problem, pp.options, rng);
    const double plan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const std::string plan_json = PlanResultToJson(plan, plan_ms).dump(1) + "\n";
    for (size_t k = 0; k < plan.cost_history.size(); ++k)
      conv << c << ',' << seed << ',' << td << ',' << g << ',' << k << ',' << plan.cost_history[k] << '\n';
    for (Eigen::Index k = 0; k < plan.particle_history.rows(); ++k)
      for (Eigen::Index s = 0; s < plan.particle_history.cols(); ++s)
        parts << k << ',' << s << ',' << plan.particle_history(k, s) << '\n';

    const Execution ex = Execute(opt, *model, pp, plan, td, g, c, seed, paths);
    const ArrivalDetector& arrival = ex.arrival;
    const sim::EpisodeResult& er = ex.episode;
    const double exec_gamma_sum = ex.gamma_sum_deg;
    const planners::PathReference ref(plan.info);
    const Eigen::Vector2d goal = pp.problem.goal;
    const ArrivalDetector planned = PlannedArrival(ref, goal, opt.arrival_radius_m);
    auto num = [](bool ok, double v) {
      char b[32];
      std::snprintf(b, sizeof b, "%.6g", v);
      return ok ? std::string(b) : std::string("");
    };
    const bool arrived = arrival.arrived();
    results << c << ',' << seed << ',' << td << ',' << g << ',' << num(true, std::abs(*plan.t_err_s)) << ','
            << num(planned.arrived(), std::abs(td - planned.time_s())) << ','
            << num(arrived, std::abs(td - arrival.time_s())) << ','
            << num(true, *plan.gamma_err_sum_rad / kDeg) << ',' << num(arrived, exec_gamma_sum) << ','
            << num(true, *plan.heading_err_rad / kDeg) << ','
            << num(arrived, std::abs(planners::WrapAngle(g * kDeg - arrival.heading_rad())) / kDeg) << ','
            << num(true, plan.cost) << ',' << (plan.feasible() ? 1 : 0) << ',' << er.robots[0].collisions << ','
            << num(true, er.robots[0].min_clearance_m) << ',' << num(true, plan_ms) << ','
            << num(true, plan.info.tf_s) << ',' << num(arrived, arrival.time_s()) << '\n';
    std::cerr << "case " << c << " (t_d " << td << " s, gamma_d " << g << " deg) seed " << seed
              << ": planned |t_err| " << std::abs(*plan.t_err_s) << " s, executed "
              << (arrived ? std::to_string(std::abs(td - arrival.time_s())) + " s" : std::string("no arrival"))
              << ", J " << plan.cost << ", collisions " << er.robots[0].collisions << "\n";
    FarmWriter w;
    for (const std::string& t :
         {plan_json, results.str(), conv.str(), parts.str(), paths.str()})
      w.Text(t);
    return w.bytes();
  });
  if (!farm.root()) return 0;
  for (long item = 0; item < static_cast<long>(farmed.size()); ++item) {
    FarmReader in(farmed[static_cast<size_t>(item)]);
    char name[64];
    std::snprintf(name, sizeof name, "/plans/case%ld_seed%ld.json", item / opt.seeds, item % opt.seeds + 1);
    WriteFileAtomic(opt.out + name, in.Text());
    results << in.Text();
    conv << in.Text();
    parts << in.Text();
    paths << in.Text();
  }

  // Table 4.3: planning time against S, median over the nine cases x repeats.
  std::ostringstream times;
  times << "particles,plans,median_ms,min_ms,max_ms,thesis_ms\n";
  const double thesis_ms[] = {76, 107, 167};
  for (int si = 0; si < 3; ++si) {
    const int S = 100 * (si + 1);
    std::vector<double> ms;
    for (int r = 0; r < opt.timing_repeats; ++r) {
      for (double g : gammas) {
        for (double td : tds) {
          const PlanProblem pp = CaseProblem(opt, td, g, S);
          planners::Rng rng(static_cast<std::uint64_t>(r + 1));
          const auto t0 = std::chrono::steady_clock::now();
          planners::PlanVmcpso(pp.problem, pp.options, rng);
          ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
      }
    }
    times << S << ',' << ms.size() << ',' << Median(ms) << ',' << *std::min_element(ms.begin(), ms.end()) << ','
          << *std::max_element(ms.begin(), ms.end()) << ',' << thesis_ms[si] << '\n';
  }

  WriteFileAtomic(opt.out + "/results.csv", results.str());
  WriteFileAtomic(opt.out + "/planning_times.csv", times.str());
  WriteFileAtomic(opt.out + "/convergence.csv", conv.str());
  WriteFileAtomic(opt.out + "/particles.csv", parts.str());
  WriteFileAtomic(opt.out + "/paths.csv", paths.str());
  std::cout << results.str() << "\n" << times.str();
  if (opt.plots) RunPlotScript("vmcpso_table.py", {opt.out, opt.problem});
  return 0;
}

}  // namespace mrsim::experiments
