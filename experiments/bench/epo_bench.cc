// EPO scenario (thesis Sect. 3.3): episodes per second (World with point robots,
// EpoTeam, sim::RunEpisode; sim/epo_scenario.h).
#include <benchmark/benchmark.h>

#include "sim/epo_scenario.h"

namespace {

using namespace mrsim;

// One episode of the 30 km battlefield (5 UGVs, 20 threats, CBBA re-runs,
// engagement every 1 s) with the scoring matrix chosen by the argument:
// 0 = ones (distance only), 1 = the thesis's M*.
void BM_EpoEpisode(benchmark::State& state) {
  const sim::EpoEpisodeRunner runner(sim::EpoScenarioParams{}, 1);
  Eigen::Matrix3d M = Eigen::Matrix3d::Ones();
  if (state.range(0) == 1) M << 3.48517, 0, 0, 0.464493, 4.23875, 0, 3.15284, 4.93702, 9.29547;
  int n = 0;
  long steps = 0;
  for (auto _ : state) {
    const sim::EpoEpisodeResult r = runner.Run(M, 0, n++ % 1000);
    steps += r.steps;
    benchmark::DoNotOptimize(r.survivability);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["episodes_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["steps_per_episode"] = static_cast<double>(steps) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_EpoEpisode)->Name("EpoEpisode")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
