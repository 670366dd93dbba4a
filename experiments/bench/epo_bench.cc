// EPO scenario (thesis Sect. 3.3): episodes per second (World with point robots,
// EpoTeam, sim::RunEpisode; sim/epo_scenario.h).
#include <benchmark/benchmark.h>

#include "sim/epo_scenario.h"

namespace {

using namespace mrsim;

// Episodes of the 30 km battlefield (5 UGVs, 20 threats, CBBA re-runs,
// engagement every 1 s) with the scoring matrix chosen by the argument:
// 0 = ones (distance only), 1 = the thesis's M*. Episodes differ in length
// by an order of magnitude, so every iteration runs the same batch of
// kBatch episodes (0 .. kBatch - 1 of stream 0): the time per iteration
// does not depend on how many iterations the library chooses.
constexpr int kBatch = 50;

void BM_EpoEpisode(benchmark::State& state) {
  const sim::EpoEpisodeRunner runner(sim::EpoScenarioParams{}, 1);
  Eigen::Matrix3d M = Eigen::Matrix3d::Ones();
  if (state.range(0) == 1) M << 3.48517, 0, 0, 0.464493, 4.23875, 0, 3.15284, 4.93702, 9.29547;
  long steps = 0;
  for (auto _ : state) {
    for (int n = 0; n < kBatch; ++n) {
      const sim::EpoEpisodeResult r = runner.Run(M, 0, n);
      steps += r.steps;
      benchmark::DoNotOptimize(r.survivability);
    }
  }
  const double episodes = static_cast<double>(state.iterations()) * kBatch;
  state.SetItemsProcessed(static_cast<std::int64_t>(episodes));
  state.counters["episodes_per_s"] = benchmark::Counter(episodes, benchmark::Counter::kIsRate);
  state.counters["s_per_episode"] = benchmark::Counter(episodes, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["steps_per_episode"] = static_cast<double>(steps) / episodes;
}
BENCHMARK(BM_EpoEpisode)->Name("EpoEpisode")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
