// Planner benchmarks. Thesis reference:
// Table 4.3 (VMCPSO 0.076 / 0.107 / 0.167 s for S = 100 / 200 / 300) and
// Table 4.4 (GPP + LPP 0.05 s), Core i7 2.9 GHz laptop.
#include <benchmark/benchmark.h>

#include <numbers>

#include "experiments/plan_problem.h"
#include "planners/cbba.h"
#include "planners/dec_vmcpso.h"
#include "planners/ray_path.h"

namespace {

using namespace mrsim;

const experiments::PlanProblem& Urban13() {
  static const experiments::PlanProblem p =
      experiments::LoadPlanProblem(MRSIM_SOURCE_DIR "/experiments/problems/urban13_rendezvous.json");
  return p;
}

// One VMCPSO optimisation, Table 4.2 cost (4.31): N = 24, M = 4, 150
// iterations, Algorithm 5 as printed (no polish, no grid-path guess).
void BM_Vmcpso(benchmark::State& state) {
  const auto& pp = Urban13();
  planners::VmcpsoOptions o = pp.options;
  o.particles = static_cast<int>(state.range(0));
  o.polish_iterations = 0;
  o.path_guess = false;
  o.exact_terminal = false;  // every iteration runs: a fixed amount of work
  o.stop_cost = -1;
  const planners::Lgl lgl = planners::MakeLgl(o.nodes);
  std::uint64_t seed = 1;
  double cost = 0;
  long evals = 0;
  for (auto _ : state) {
    planners::Rng rng(seed++);
    const planners::PlanResult r = planners::PlanVmcpso(pp.problem, o, lgl, rng);
    cost += r.cost;
    evals += r.evaluations;
    benchmark::DoNotOptimize(r.cost);
  }
  state.counters["J_mean"] = cost / static_cast<double>(state.iterations());
  state.counters["evals_per_s"] = benchmark::Counter(static_cast<double>(evals), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Vmcpso)->Name("Vmcpso")->Arg(100)->Arg(200)->Arg(300)->Unit(benchmark::kMillisecond);

// The same problem with `mrsim plan`'s defaults (docs/planner_reliability.md):
// S = 160, the 30-step polish of gBest, the grid-path guess and exact
// terminal conditions; range(0) = 0 leaves the exact terminal conditions
// out (the defaults before them).
void BM_VmcpsoPlanDefaults(benchmark::State& state) {
  const auto& pp = Urban13();
  planners::VmcpsoOptions o = pp.options;
  const auto& d = experiments::kPlanDefaults;
  o.particles = d.particles;
  o.polish_iterations = d.polish_iterations;
  o.path_guess = d.path_guess;
  o.exact_terminal = state.range(0) != 0 && d.exact_terminal;
  o.stop_cost = state.range(0) != 0 ? d.stop_cost : -1.0;
  o.pinned_attempts = d.pinned_attempts;
  o.fallback_restarts = d.fallback_restarts;
  o.local_iterations = d.local_iterations;
  const planners::Lgl lgl = planners::MakeLgl(o.nodes);
  std::uint64_t seed = 1;
  double cost = 0;
  for (auto _ : state) {
    planners::Rng rng(seed++);
    const planners::PlanResult r = planners::PlanVmcpso(pp.problem, o, lgl, rng);
    cost += r.cost;
    benchmark::DoNotOptimize(r.cost);
  }
  state.counters["J_mean"] = cost / static_cast<double>(state.iterations());
}
BENCHMARK(BM_VmcpsoPlanDefaults)->Name("VmcpsoPlanDefaults")->ArgName("exact")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// One ray chain of the second pinned attempt's guesses
// (docs/planner_reliability.md, "Ray-chain guesses") on the same problem:
// N = 24, 48 samples per free ray, the urban13 safe circles, the last five
// nodes pinned on the approach line, t_f = t_d.
void BM_RayPathLambdas(benchmark::State& state) {
  const auto& pp = Urban13();
  const planners::VmcpsoProblem& p = pp.problem;
  const planners::Lgl lgl = planners::MakeLgl(pp.options.nodes);
  planners::VmcGeometry g;
  g.start = p.start;
  g.goal = p.goal;
  g.t0_s = p.t0_s;
  g.reference = p.reference_point ? *p.reference_point
                                  : planners::HeadingReferencePoint(p.start, p.goal, *p.cost.arrival_heading_rad);
  std::vector<std::pair<int, double>> pinned;
  const int n = p.cost.weights.angle_nodes;
  if (const auto lam = planners::ApproachLineLambdas(lgl, g, *p.cost.arrival_heading_rad, n))
    for (int j = 0; j < n; ++j) pinned.emplace_back(lgl.N - n + j, (*lam)(j));
  planners::RayPathOptions o;
  o.samples = 48;
  // The planner's range with the default amplitude (vmcpso.h): 1 +- L / d_r.
  const double half = (g.goal - g.start).norm() / (0.5 * (g.start + g.goal) - g.reference).norm();
  o.lambda_lo = 1.0 - half;
  o.lambda_hi = 1.0 + half;
  const double duration = *p.cost.arrival_time_s - p.t0_s;
  for (auto _ : state) {
    const Eigen::VectorXd lambda = planners::RayPathLambdas(lgl, g, duration, p.cost.v_max_mps, p.cost.w_max_radps,
                                                            p.cost.obstacles, pinned, o);
    benchmark::DoNotOptimize(lambda.data());
  }
  state.counters["pinned"] = static_cast<double>(pinned.size());
}
BENCHMARK(BM_RayPathLambdas)->Name("RayPathLambdas")->Unit(benchmark::kMillisecond);

// One GPP + LPP planning step for one robot (N = 9, M = 2, S = 50, 100 iterations).
void BM_GppLpp(benchmark::State& state) {
  const auto& pp = Urban13();
  planners::CostSpec base = pp.problem.cost;
  base.arrival_time_s.reset();
  base.arrival_heading_rad.reset();
  planners::MovingTargetOptions mo;
  std::uint64_t seed = 1;
  long evals = 0;
  for (auto _ : state) {
    planners::MovingTargetPlanner planner(mo, base, {{20.0, 0.0}}, seed++);
    const auto plans = planner.Step(0.0, {{-1.0, -0.7, 0.0}}, {{1.0, 1.0}, {-0.043, 0.0}});
    evals += plans[0].global.evaluations + (plans[0].target_in_reach ? 0 : plans[0].local.evaluations);
    benchmark::DoNotOptimize(plans[0].local.cost);
  }
  state.counters["evals_per_s"] = benchmark::Counter(static_cast<double>(evals), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GppLpp)->Name("GppLpp")->Unit(benchmark::kMillisecond);

// One CBBA auction to convergence on a fully connected network, L_t = 3,
// random positions on a 30 km square and the thesis's M*.
void BM_Cbba(benchmark::State& state) {
  const int n_agents = static_cast<int>(state.range(0)), n_tasks = static_cast<int>(state.range(1));
  planners::Rng gen(42);
  std::vector<planners::CbbaAgentSpec> agents;
  std::vector<planners::CbbaTaskSpec> tasks;
  for (int i = 0; i < n_agents; ++i)
    agents.push_back({i, 1 + static_cast<int>(gen.UniformInt(3)), {gen.Uniform(0, 3e4), gen.Uniform(0, 3e4)}});
  for (int j = 0; j < n_tasks; ++j)
    tasks.push_back({j, 1 + static_cast<int>(gen.UniformInt(3)), {gen.Uniform(0, 3e4), gen.Uniform(0, 3e4)}});
  planners::CbbaSettings s;
  s.max_tasks = 3;
  s.scoring << 3.48517, 0, 0, 0.464493, 4.23875, 0, 3.15284, 4.93702, 9.29547;
  int rounds = 0;
  for (auto _ : state) {
    planners::Rng rng(1);
    const planners::CbbaResult r = planners::RunCbba(agents, tasks, s, planners::CbbaNetwork::Full(n_agents), rng);
    rounds = r.rounds;
    benchmark::DoNotOptimize(r.total_score);
  }
  state.counters["rounds"] = rounds;
}
BENCHMARK(BM_Cbba)->Name("Cbba")->Args({6, 20})->Args({20, 100})->Args({100, 1000})->Unit(benchmark::kMicrosecond);

}  // namespace
