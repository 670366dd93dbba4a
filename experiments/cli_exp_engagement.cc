// `mrsim exp engagement-baselines`: the hand-written behaviour policies
// (rule, each fixed option, random) on the same generated engagement
// scenarios (thesis Sect. 5.5; common random numbers: scenario s has one
// world and one seed for every policy). Writes results.csv, table.md and a
// plot (docs/engagement_baselines.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/engagement_mission.h"
#include "experiments/episode_farm.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"

namespace mrsim::experiments {
namespace {

const char* kUsage =
    "usage: mrsim exp engagement-baselines --out DIR [--scenarios N] [--jobs N] [--seed S]\n"
    "                                      [--physics kinematic|bullet] [--policies P1,P2,...] [--mpi]\n"
    "Runs behaviour policies on N generated engagement scenarios: scenario s is\n"
    "`mrsim world generate --mission engagement --seed S+s`, run with seed S+s for every policy.\n"
    "Writes DIR/results.csv (one row per scenario and policy), DIR/table.md (mean survival,\n"
    "destruction and their sum with 95 % intervals) and DIR/baselines.png\n"
    "(docs/engagement_baselines.md).\n"
    "  --out DIR          output folder (required)\n"
    "  --scenarios N      generated scenarios, at most 100000 (default 200)\n"
    "  --seed S           first seed (default 1)\n"
    "  --physics P        kinematic (default) or bullet\n"
    "  --policies LIST    comma-separated (default rule,fixed:1,fixed:2,fixed:3,fixed:4,fixed:5,random)\n"
    "  --jobs N           worker threads (default: the cores; the results do not depend on it)\n"
    "  --mpi              under mpirun: the (scenario, policy) runs are dealt to the ranks (--jobs\n"
    "                     threads each), rank 0 writes the outputs (docs/mpi.md)\n";

struct Options {
  std::string out;
  int scenarios = 200;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::uint64_t seed = 1;
  sim::PhysicsBackend physics = sim::PhysicsBackend::kKinematic;
  std::vector<std::string> policies{"rule", "fixed:1", "fixed:2", "fixed:3", "fixed:4", "fixed:5", "random"};
  bool mpi = false;
};

Options ParseArgs(const Args& args) {
  Options o;
  ArgCursor cur(args, kUsage);
  while (cur.Next()) {
    const std::string& a = cur.arg();
    if (a == "--out") {
      o.out = cur.Value();
    } else if (a == "--scenarios") {
      o.scenarios = cur.PositiveInt();
    } else if (a == "--jobs") {
      o.jobs = cur.PositiveInt();
    } else if (a == "--seed") {
      o.seed = ParseSeed("--seed", cur.Value());
    } else if (a == "--physics") {
      o.physics = ParsePhysicsFlag("--physics", cur.Value());
    } else if (a == "--mpi") {
      o.mpi = true;
    } else if (a == "--policies") {
      o.policies.clear();
      std::stringstream ss(cur.Value());
      std::string p;
      while (std::getline(ss, p, ','))
        if (!p.empty()) o.policies.push_back(p);
      if (o.policies.empty()) throw InputError("--policies: expected a comma-separated list");
    } else {
      throw InputError("exp engagement-baselines: unknown argument " + a + "\n" + kUsage);
    }
  }
  if (o.out.empty()) throw InputError(std::string("exp engagement-baselines needs --out DIR\n") + kUsage);
  if (o.scenarios > 100000) throw InputError("--scenarios: at most 100000");
  for (const std::string& p : o.policies)
    if (!planners::team::MakeBehaviourPolicy(p, 0, 1))
      throw InputError("--policies: unknown policy \"" + p + "\" (rule, fixed:1 .. fixed:5, random)");
  return o;
}

struct Row {
  double survival = 0, destruction = 0, end_time = 0, wall = 0;
  int attacks = 0;
};


std::string Table(const Options& o, const std::vector<std::vector<Row>>& rows) {
  std::ostringstream t;
  t << "| policy | survival | destruction | sum |\n|---|---|---|---|\n";
  for (size_t p = 0; p < o.policies.size(); ++p) {
    std::vector<double> s, d, sum;
    for (const Row& r : rows[p]) {
      s.push_back(r.survival);
      d.push_back(r.destruction);
      sum.push_back(r.survival + r.destruction);
    }
    auto cell = [](const MeanCi& x) {
      char b[96];
      std::snprintf(b, sizeof b, "%.3f [%.3f, %.3f]", x.mean, x.lo, x.hi);
      return std::string(b);
    };
    t << "| " << o.policies[p] << " | " << cell(MeanWithCi95(s)) << " | " << cell(MeanWithCi95(d)) << " | " << cell(MeanWithCi95(sum))
      << " |\n";
  }
  return t.str();
}

}  // namespace

int RunExpEngagementBaselines(const Args& args) {
  const Options o = ParseArgs(args);
  EpisodeFarm farm(o.mpi, o.jobs);
  if (farm.root()) std::filesystem::create_directories(o.out);
  const int np = static_cast<int>(o.policies.size());
  std::vector<std::vector<Row>> rows(np, std::vector<Row>(o.scenarios));
  std::mutex progress;
  int done = 0;
  // Every (scenario, policy) pair is independent; each builds its own Model.
  const long total = static_cast<long>(o.scenarios) * np;
  const std::vector<std::string> farmed = farm.Map(total, [&](long k, int) {
    const int s = static_cast<int>(k / np), p = static_cast<int>(k % np);
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(s);
    const auto model = CompileEngagementScenario(seed, "baseline " + std::to_string(s));
    EngagementSettings es;
    es.seed = seed;
    es.physics = o.physics;
    es.policy = o.policies[p];
    EngagementEpisode ep(model, es);
    const EngagementResult r = ep.Run();
    FarmWriter w;
    for (double v : {r.survival_rate, r.destruction_rate, r.end_time_s, r.wall_time_s}) w.Double(v);
    w.Int(static_cast<std::int64_t>(r.events.size()));
    std::lock_guard<std::mutex> lock(progress);
    if (++done % 50 == 0 && farm.root())  // rank 0's share of the runs
      std::fprintf(stderr, "engagement-baselines: %d / %ld episodes\n", done, (total + farm.ranks() - 1) / farm.ranks());
    return w.bytes();
  });
  if (!farm.root()) return 0;
  for (long k = 0; k < static_cast<long>(farmed.size()); ++k) {
    FarmReader in(farmed[static_cast<size_t>(k)]);
    Row& row = rows[k % np][k / np];
    row.survival = in.Double();
    row.destruction = in.Double();
    row.end_time = in.Double();
    row.wall = in.Double();
    row.attacks = static_cast<int>(in.Int());
  }
  std::ostringstream csv;
  csv << "scenario,seed,policy,survival_rate,destruction_rate,sum,end_time_s,attacks,wall_time_s\n";
  for (int s = 0; s < o.scenarios; ++s)
    for (int p = 0; p < np; ++p) {
      const Row& r = rows[p][s];
      char line[256];
      std::snprintf(line, sizeof line, "%d,%llu,%s,%.6f,%.6f,%.6f,%.3f,%d,%.3f\n", s,
                    static_cast<unsigned long long>(o.seed + s), o.policies[p].c_str(), r.survival, r.destruction,
                    r.survival + r.destruction, r.end_time, r.attacks, r.wall);
      csv << line;
    }
  WriteFileAtomic(o.out + "/results.csv", csv.str());
  const std::string table = Table(o, rows);
  WriteFileAtomic(o.out + "/table.md", table);
  std::cout << table;
  RunPlotScript("engagement_baselines.py", {o.out + "/results.csv", o.out + "/baselines.png"});
  return 0;
}

}  // namespace mrsim::experiments
