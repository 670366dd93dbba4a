// `mrsim exp planner-reliability`: VMCPSO presets on generated held-out
// problems over several swarm seeds; per planner the share of runs within a
// relative tolerance of the best J found for their problem, the share within
// a time tolerance of t_d, and the plan times (docs/planner_reliability.md).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/episode_farm.h"
#include "experiments/plan_problem.h"
#include "experiments/planner_reliability.h"
#include "experiments/run_support.h"

namespace mrsim::experiments {
namespace {

struct ReliabilityOptions {
  std::string out;
  int problems = 50;
  int seeds = 10;
  std::uint64_t problem_seed = 1;
  std::vector<std::string> planners{"thesis", "previous", "default"};
  double rel_tol = 0.01;
  double time_tol_s = 0.05;
  double abs_tol = 0.05;
  int jobs = 1;
};

// Run `item` of the experiment: problem-major, then planner, then seed.
struct RunIndex {
  int problem, planner, seed_index;
};
RunIndex Decode(long item, int planners, int seeds) {
  return {static_cast<int>(item / (static_cast<long>(seeds) * planners)), static_cast<int>((item / seeds) % planners),
          static_cast<int>(item % seeds)};
}

// problems/pNNN.json, relative to --out.
std::string ProblemFile(int k) {
  char name[64];
  std::snprintf(name, sizeof name, "problems/p%03d.json", k);
  return name;
}

ReliabilityOptions ParseReliabilityArgs(const Args& args) {
  static const char* kUsage =
      "usage: mrsim exp planner-reliability --out DIR [--problems K] [--seeds S] [--problem-seed P]\n"
      "                                     [--planners A,B] [--rel-tol R] [--abs-tol A] [--time-tol T]\n"
      "                                     [--jobs J]\n"
      "VMCPSO presets on K generated problems (docs/planner_reliability.md), each planned with swarm\n"
      "seeds 1..S; a problem's reference is the best J of all its runs. Writes DIR/problems/*.json\n"
      "(`mrsim plan` inputs), DIR/runs.csv, DIR/summary.json and DIR/report.md.\n"
      "  --out DIR          output folder (required)\n"
      "  --problems K       problems 0..K-1 of the generator (default 50)\n"
      "  --seeds S          swarm seeds 1..S per problem and planner (default 10)\n"
      "  --problem-seed P   the generator's seed (default 1)\n"
      "  --planners LIST    presets: thesis (Algorithm 5: one swarm, no polish), default (mrsim plan's\n"
      "                     settings), previous (mrsim plan's settings without exact terminal\n"
      "                     conditions), swarm:S:I:R:P:G (the default with S particles, I iterations,\n"
      "                     R swarms, P polish steps, G 1 = grid-path guess), exact:A:F (the default\n"
      "                     with A pinned attempts and F swarms of the full search), local:L (the\n"
      "                     default with L iterations of the local swarm, 0 none), slide:B (the\n"
      "                     default with the slide along the safe radii on, 1, or off, 0); default\n"
      "                     thesis,previous,default\n"
      "  --rel-tol R        a run is within the reference when J <= (1 + R) J_ref (default 0.01)\n"
      "  --abs-tol A        also reported: J <= (1 + R) J_ref + A (default 0.05: 50 ms of t_err or 0.3 deg\n"
      "                     of (4.31)'s chord angles)\n"
      "  --time-tol T       and on time when |t_err| <= T seconds (default 0.05)\n"
      "  --jobs J           runs in parallel (default 1; plan times are wall times, so several jobs on\n"
      "                     a loaded machine lengthen them)\n";
  ReliabilityOptions o;
  ArgCursor w(args, kUsage);
  while (w.Next()) {
    const std::string& a = w.arg();
    if (a == "--out") o.out = w.Value();
    else if (a == "--problems") o.problems = w.PositiveInt();
    else if (a == "--seeds") o.seeds = w.PositiveInt();
    else if (a == "--problem-seed") o.problem_seed = ParseSeed(a, w.Value());
    else if (a == "--planners") o.planners = w.Names();
    else if (a == "--rel-tol") o.rel_tol = w.PositiveNumber(10.0);
    else if (a == "--time-tol") o.time_tol_s = w.PositiveNumber(1e6);
    else if (a == "--abs-tol") o.abs_tol = w.PositiveNumber(1e6);
    else if (a == "--jobs") o.jobs = w.PositiveInt();
    else w.Unknown();
  }
  if (o.out.empty()) throw InputError(std::string("missing --out DIR\n") + kUsage);
  if (o.planners.empty()) throw InputError("--planners: expected at least one preset");
  for (const std::string& p : o.planners)
    if (!ReliabilityPlanner::Known(p))
      throw InputError("--planners: unknown preset \"" + p + "\" (expected thesis, previous, default, swarm:S:I:R:P:G, exact:A:F, local:L or slide:B)");
  if (static_cast<double>(o.problems) * o.seeds * o.planners.size() > 1e6)
    throw InputError("--problems x --seeds x planners exceeds 1e6 runs");
  return o;
}

}  // namespace

int RunExpPlannerReliability(const Args& args) {
  const ReliabilityOptions o = ParseReliabilityArgs(args);
  namespace fs = std::filesystem;
  {
    std::error_code ec;
    fs::create_directories(fs::path(o.out) / "problems", ec);
    if (ec || !fs::is_directory(fs::path(o.out) / "problems"))
      throw InputError("--out: cannot create the folder " + (fs::path(o.out) / "problems").string() +
                       (ec ? ": " + ec.message() : std::string(" (a file is in the way)")));
  }

  // Each problem's file text, written once and parsed by every run of it.
  std::vector<std::string> texts;
  for (int k = 0; k < o.problems; ++k) {
    texts.push_back(GenerateReliabilityProblem(o.problem_seed, k).json.dump(2) + "\n");
    WriteFileAtomic((fs::path(o.out) / ProblemFile(k)).string(), texts.back());
  }
  const int P = static_cast<int>(o.planners.size());
  const long n = static_cast<long>(o.problems) * P * o.seeds;
  EpisodeFarm farm(/*mpi=*/false, o.jobs);
  const std::vector<std::string> bytes = farm.Map(n, [&](long item, int) {
    const RunIndex at = Decode(item, P, o.seeds);
    const std::string source = ProblemFile(at.problem);
    PlanProblem pp = ParsePlanProblem(texts[static_cast<size_t>(at.problem)], source);
    ReliabilityPlanner{o.planners[static_cast<size_t>(at.planner)]}.Apply(&pp.options);
    const nlohmann::json r = SolvePlanProblem(pp, static_cast<std::uint64_t>(at.seed_index + 1), source);
    FarmWriter fw;
    fw.Double(r.at("cost").get<double>());
    fw.Double(r.at("t_err_s").get<double>());
    fw.Int(r.at("feasible").get<bool>() ? 1 : 0);
    fw.Double(r.at("plan_time_ms").get<double>());
    fw.Int(r.at("evaluations").get<long>());
    return fw.bytes();
  });
  std::vector<ReliabilityRun> runs;
  std::ostringstream csv;
  csv << "problem,planner,seed,cost,t_err_s,feasible,plan_time_ms,evaluations\n";
  for (long item = 0; item < n; ++item) {
    FarmReader fr(bytes[static_cast<size_t>(item)]);
    const RunIndex at = Decode(item, P, o.seeds);
    ReliabilityRun r;
    r.seed = static_cast<std::uint64_t>(at.seed_index) + 1;
    r.planner = at.planner;
    r.problem = at.problem;
    r.cost = fr.Double();
    r.t_err_s = fr.Double();
    r.feasible = fr.Int() != 0;
    r.plan_time_ms = fr.Double();
    r.evaluations = static_cast<long>(fr.Int());
    runs.push_back(r);
    char row[256];
    std::snprintf(row, sizeof row, "%d,%s,%llu,%.9g,%.6f,%d,%.3f,%ld\n", r.problem,
                  o.planners[static_cast<size_t>(r.planner)].c_str(), static_cast<unsigned long long>(r.seed), r.cost,
                  r.t_err_s, r.feasible ? 1 : 0, r.plan_time_ms, r.evaluations);
    csv << row;
  }
  std::vector<double> ref;
  const std::vector<ReliabilitySummary> sum =
      SummariseReliability(runs, o.planners, o.problems, o.rel_tol, o.time_tol_s, o.abs_tol, &ref);

  nlohmann::json js;
  js["problems"] = o.problems;
  js["seeds"] = o.seeds;
  js["problem_seed"] = o.problem_seed;
  js["rel_tol"] = o.rel_tol;
  js["time_tol_s"] = o.time_tol_s;
  js["abs_tol"] = o.abs_tol;
  js["jobs"] = o.jobs;
  js["reference_cost"] = ref;
  std::ostringstream md;
  char line[512];
  std::snprintf(line, sizeof line,
                "# Planner reliability: %d problems (generator seed %llu) x %d seeds\n\n"
                "| planner | runs | J within %.3g %% of J_ref | ... or %.3g above | abs(t_err) <= %.3g s | feasible | "
                "median J/J_ref | worst J/J_ref | median plan [ms] | median evaluations |\n"
                "|---|---|---|---|---|---|---|---|---|---|\n",
                o.problems, static_cast<unsigned long long>(o.problem_seed), o.seeds, 100 * o.rel_tol, o.abs_tol,
                o.time_tol_s);
  md << line;
  for (const ReliabilitySummary& s : sum) {
    js["planners"][s.planner] = {{"runs", s.runs},
                                 {"within_cost", s.within_cost},
                                 {"within_cost_abs", s.within_cost_abs},
                                 {"within_time", s.within_time},
                                 {"feasible", s.feasible},
                                 {"median_plan_ms", s.median_plan_ms},
                                 {"median_cost_ratio", s.median_cost_ratio},
                                 {"worst_cost_ratio", s.worst_cost_ratio},
                                 {"median_evaluations", s.median_evaluations}};
    std::snprintf(line, sizeof line, "| %s | %d | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.4f | %.3g | %.1f | %.0f |\n",
                  s.planner.c_str(), s.runs, 100 * s.within_cost, 100 * s.within_cost_abs, 100 * s.within_time,
                  100 * s.feasible,
                  s.median_cost_ratio, s.worst_cost_ratio, s.median_plan_ms, s.median_evaluations);
    md << line;
  }
  WriteFileAtomic((fs::path(o.out) / "runs.csv").string(), csv.str());
  WriteFileAtomic((fs::path(o.out) / "summary.json").string(), js.dump(2) + "\n");
  WriteFileAtomic((fs::path(o.out) / "report.md").string(), md.str());
  std::cout << md.str();
  return 0;
}

}  // namespace mrsim::experiments
