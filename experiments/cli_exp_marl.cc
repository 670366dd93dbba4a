// `mrsim exp marl`: distributed MARL in the SMDP framework (thesis Sect.
// 5.3–5.5, Algorithm 11) on generated engagement scenarios: the robots learn
// their option values by cooperative GQ (diffusion over same-type robots,
// (5.51)) from the rewards (5.40)–(5.44), and the learned greedy policy
// (5.52) is compared with the hand-written ones on held-out scenarios
// (docs/learning.md, README "mrsim exp marl").
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/engagement_mission.h"
#include "experiments/marl_weights.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "planners/marl/learned_policy.h"
#include "planners/marl/team_learner.h"
#include "planners/parallel.h"

namespace mrsim::experiments {
namespace {

using nlohmann::json;
namespace marl = planners::marl;

const char* kUsage =
    "usage: mrsim exp marl --out DIR [--episodes N] [--heldout M] [--physics kinematic|bullet]\n"
    "                      [--jobs N] [--seed S] [--mission-time T]\n"
    "Learns the behaviour coordination of thesis Sect. 5.5 (Algorithm 11: cooperative GQ by\n"
    "diffusion over same-type robots) on N generated engagement scenarios (default 5000; episode n\n"
    "is `mrsim world generate --mission engagement --seed S+n-1`), then runs the learned greedy\n"
    "policy, rule, fixed:1 .. fixed:5 and random on M held-out scenarios (default 50; seeds\n"
    "S+1000000+m). Writes DIR/weights.json (for `mrsim run --policy`), DIR/learning.csv (one row\n"
    "per episode), DIR/heldout.json and heldout.md, and DIR/learning.png. --mission-time: overrides\n"
    "the scenarios' T_m [s].\n"
    "--jobs: threads for the held-out runs (training is sequential; results do not depend on it).\n"
    "Default physics: kinematic.\n";

constexpr std::uint64_t kHeldoutOffset = 1000000;
constexpr std::uint64_t kExploreStream = 4000;

struct Options {
  std::string out;
  int episodes = 5000;
  int heldout = 50;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::uint64_t seed = 1;
  sim::PhysicsBackend physics = sim::PhysicsBackend::kKinematic;
  std::optional<double> mission_time_s;
};

Options ParseArgs(const Args& args) {
  Options o;
  ArgCursor cur(args, kUsage);
  while (cur.Next()) {
    const std::string& a = cur.arg();
    if (a == "--out") {
      o.out = cur.Value();
    } else if (a == "--episodes") {
      o.episodes = cur.PositiveInt();
    } else if (a == "--heldout") {
      o.heldout = cur.PositiveInt();
    } else if (a == "--jobs") {
      o.jobs = cur.PositiveInt();
    } else if (a == "--seed") {
      o.seed = ParseSeed("--seed", cur.Value());
    } else if (a == "--physics") {
      o.physics = ParsePhysicsFlag("--physics", cur.Value());
    } else if (a == "--mission-time") {
      o.mission_time_s = cur.PositiveNumber(1e5);
    } else {
      throw InputError("exp marl: unknown argument " + a + "\n" + kUsage);
    }
  }
  if (o.out.empty()) throw InputError(std::string("exp marl needs --out DIR\n") + kUsage);
  if (o.heldout > 100000) throw InputError("--heldout: at most 100000");
  return o;
}

json Stats(const std::vector<double>& x) {
  const MeanCi s = MeanWithCi95(x);
  return {{"mean", s.mean}, {"sd", s.sd}, {"ci95", {s.lo, s.hi}}};
}

struct Outcome {
  double survival = 0, destruction = 0;
  std::array<double, planners::team::kOptionCount> option_seconds{};  ///< Summed over the robots.
};

}  // namespace

int RunExpMarl(const Args& args) {
  const Options o = ParseArgs(args);
  std::filesystem::create_directories(o.out);
  const auto t0 = std::chrono::steady_clock::now();
  marl::GqParams gq;
  marl::Exploration explore;
  std::unique_ptr<marl::TeamLearner> learner;
  std::vector<int> types;
  std::vector<std::string> names;
  std::ostringstream csv;
  csv << "episode,scenario_seed,epsilon,survival_rate,destruction_rate,sum,transitions,mean_abs_delta,reward_sum\n";
  // Training: sequential, episode n's updates before episode n + 1 starts.
  for (int n = 1; n <= o.episodes; ++n) {
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(n - 1);
    const std::shared_ptr<const sim::Model> model = CompileEngagementScenario(seed, "training episode " + std::to_string(n));
    std::vector<int> t;
    for (const sim::UgvModel& u : model->ugvs()) t.push_back(u.def.type);
    if (!learner) {
      types = t;
      for (const sim::UgvModel& u : model->ugvs()) names.push_back(u.def.name);
      learner = std::make_unique<marl::TeamLearner>(types, gq, explore);
    } else if (t != types) {
      throw sim::SimError("training scenario (seed " + std::to_string(seed) + "): robot types differ from episode 1's");
    }
    EngagementSettings es;
    es.seed = seed;
    es.physics = o.physics;
    es.behaviour = learner.get();
    es.mission_time_s = o.mission_time_s;
    EngagementEpisode ep(model, es);
    learner->BeginEpisode(n, {ep.arena_diagonal_m(), ep.mission_time_s()},
                          planners::Rng::Derive(o.seed, {kExploreStream, static_cast<std::uint64_t>(n)}).NextU64());
    const EngagementResult r = ep.Run();
    const marl::LearningStats st = learner->EndEpisode();
    char line[320];
    std::snprintf(line, sizeof line, "%d,%llu,%.6f,%.6f,%.6f,%.6f,%ld,%.9g,%.9g\n", n,
                  static_cast<unsigned long long>(seed), learner->epsilon(), r.survival_rate, r.destruction_rate,
                  r.survival_rate + r.destruction_rate, st.transitions, st.mean_abs_delta(), st.reward_sum);
    csv << line;
    if (n % 10 == 0 || n == o.episodes)
      std::fprintf(stderr, "exp marl: episode %d / %d (survival %.2f, destruction %.2f, mean |delta| %.3g)\n", n,
                   o.episodes, r.survival_rate, r.destruction_rate, st.mean_abs_delta());
  }
  WriteFileAtomic(o.out + "/learning.csv", csv.str());
  const std::vector<Eigen::VectorXd> weights = learner->Weights();
  std::vector<MarlRobotWeights> robots;
  for (size_t i = 0; i < weights.size(); ++i) robots.push_back({names[i], types[i], weights[i]});
  json training = {{"episodes", o.episodes},
                   {"seed", o.seed},
                   {"physics", o.physics == sim::PhysicsBackend::kBullet ? "bullet" : "kinematic"},
                   {"mission_time_s", o.mission_time_s ? json(*o.mission_time_s) : json(nullptr)},
                   {"method", marl::MethodName(gq.method)},
                   {"gamma", gq.gamma},
                   {"alpha0", gq.alpha0},
                   {"kappa", gq.kappa},
                   {"eta", gq.eta},
                   {"epsilon0", explore.epsilon0},
                   {"epsilon_decay", explore.decay},
                   {"epsilon_min", explore.epsilon_min},
                   {"cooperation", "diffusion over same-type robots (5.51)"}};
  json extra = {{"training", training},
                {"scaling", "distances / the arena diagonal, elapsed time / T_m of the world run"}};
  WriteFileAtomic(o.out + "/weights.json", MarlWeightsJson(robots, extra).dump(1) + "\n");
  const double train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Held-out: every (scenario, policy) pair is independent.
  const std::vector<std::string> policies{"learned", "rule", "fixed:1", "fixed:2", "fixed:3", "fixed:4", "fixed:5", "random"};
  const int np = static_cast<int>(policies.size());
  std::vector<std::vector<Outcome>> out(np, std::vector<Outcome>(o.heldout));
  planners::ParallelFor(static_cast<long>(o.heldout) * np, o.jobs, [&](long k, int) {
    const int m = static_cast<int>(k / np), p = static_cast<int>(k % np);
    const std::uint64_t seed = o.seed + kHeldoutOffset + static_cast<std::uint64_t>(m);
    const std::shared_ptr<const sim::Model> model = CompileEngagementScenario(seed, "held-out " + std::to_string(m));
    EngagementSettings es;
    es.seed = seed;
    es.physics = o.physics;
    es.mission_time_s = o.mission_time_s;
    es.policy = p == 0 ? "rule" : policies[p];
    std::unique_ptr<marl::LearnedPolicy> learned;
    if (p == 0) {
      if (model->ugvs().size() != weights.size())
        throw sim::SimError("held-out scenario (seed " + std::to_string(seed) + "): robot count differs from training");
      // The scaling of this scenario, as in training (EngagementEpisode's).
      const sim::WorldDef& def = model->def();
      learned = std::make_unique<marl::LearnedPolicy>(
          weights, marl::FeatureScaling{(def.arena_max_m - def.arena_min_m).norm(),
                                        o.mission_time_s.value_or(*def.mission.duration_s)});
      es.behaviour = learned.get();
    }
    EngagementEpisode ep(model, es);
    const EngagementResult r = ep.Run();
    Outcome& x = out[p][m];
    x.survival = r.survival_rate;
    x.destruction = r.destruction_rate;
    for (const EngagementRobotResult& robot : r.robots)
      for (int q = 0; q < planners::team::kOptionCount; ++q) x.option_seconds[q] += robot.option_seconds[q];
  });
  json h;
  h["scenarios"] = o.heldout;
  h["scenario_seeds"] = {o.seed + kHeldoutOffset, o.seed + kHeldoutOffset + o.heldout - 1};
  h["training_episodes"] = o.episodes;
  std::ostringstream table;
  table << "| policy | survival | destruction | sum |\n|---|---|---|---|\n";
  auto cell = [](const json& s) {
    char b[96];
    std::snprintf(b, sizeof b, "%.3f [%.3f, %.3f]", s["mean"].get<double>(), s["ci95"][0].get<double>(),
                  s["ci95"][1].get<double>());
    return std::string(b);
  };
  for (int p = 0; p < np; ++p) {
    std::vector<double> s, d, sum;
    for (const Outcome& x : out[p]) {
      s.push_back(x.survival);
      d.push_back(x.destruction);
      sum.push_back(x.survival + x.destruction);
    }
    h["policies"][policies[p]] = {{"survival", Stats(s)}, {"destruction", Stats(d)}, {"sum", Stats(sum)}};
    // The share of the live robots' time in each option (Fig. 5.10's question).
    std::array<double, planners::team::kOptionCount> t{};
    double total = 0;
    for (const Outcome& x : out[p])
      for (int q = 0; q < planners::team::kOptionCount; ++q) t[q] += x.option_seconds[q], total += x.option_seconds[q];
    for (int q = 0; q < planners::team::kOptionCount; ++q)
      h["policies"][policies[p]]["option_share"][planners::team::OptionName(static_cast<planners::team::Option>(q + 1))] =
          total > 0 ? t[q] / total : 0.0;
    table << "| " << policies[p] << " | " << cell(Stats(s)) << " | " << cell(Stats(d)) << " | " << cell(Stats(sum))
          << " |\n";
  }
  // Paired by scenario: learned - rule.
  std::vector<double> ds, dd, dsum;
  for (int m = 0; m < o.heldout; ++m) {
    ds.push_back(out[0][m].survival - out[1][m].survival);
    dd.push_back(out[0][m].destruction - out[1][m].destruction);
    dsum.push_back(ds.back() + dd.back());
  }
  h["learned_minus_rule"] = {{"survival", Stats(ds)}, {"destruction", Stats(dd)}, {"sum", Stats(dsum)}};
  table << "| learned - rule (paired) | " << cell(Stats(ds)) << " | " << cell(Stats(dd)) << " | " << cell(Stats(dsum))
        << " |\n";
  WriteFileAtomic(o.out + "/heldout.json", h.dump(2) + "\n");
  WriteFileAtomic(o.out + "/heldout.md", table.str());
  std::cout << table.str();
  RunPlotScript("marl_learning.py", {o.out + "/learning.csv", o.out + "/learning.png"});
  std::printf("exp marl: %d training episodes in %.1f s, %d held-out scenarios x %d policies in %.1f s total\n",
              o.episodes, train_s, o.heldout, np,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace mrsim::experiments
