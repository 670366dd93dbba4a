// The integrated engagement mission (thesis Ch. 5) on worlds/engagement.world:
// one whole episode (60 s of mission time, planning included) on one core,
// kinematic (argument 0) or Bullet (1) physics. The counter realtime_x is
// simulated seconds per wall second; team_share the part of the wall time
// spent in the ground team (CBBA, decisions, visibility maps, Dec-VMCPSO,
// tracking).
#include <benchmark/benchmark.h>

#include "experiments/engagement_mission.h"

namespace {

using namespace mrsim;

void BM_EngagementEpisode(benchmark::State& state) {
  const auto model = sim::Model::Load(std::string(MRSIM_SOURCE_DIR) + "/worlds/engagement.world");
  model->planner_sdf();  // sampled once per Model, outside the timing
  double sim_s = 0, wall_s = 0, team_s = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    experiments::EngagementSettings s;
    s.physics = state.range(0) == 0 ? sim::PhysicsBackend::kKinematic : sim::PhysicsBackend::kBullet;
    s.seed = seed++;
    experiments::EngagementEpisode ep(model, s);
    const experiments::EngagementResult r = ep.Run();
    sim_s += r.end_time_s;
    wall_s += r.wall_time_s;
    team_s += r.planning_wall_s;
    benchmark::DoNotOptimize(r.survival_rate);
  }
  state.counters["realtime_x"] = sim_s / wall_s;
  state.counters["team_share"] = team_s / wall_s;
  state.counters["sim_s_per_episode"] = sim_s / static_cast<double>(state.iterations());
}
BENCHMARK(BM_EngagementEpisode)->Name("EngagementEpisode")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
