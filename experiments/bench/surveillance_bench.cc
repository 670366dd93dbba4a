// Surveillance benchmarks: one threat-map update (2.10)–(2.11), one
// camera detection pass over the 20 threats of worlds/surveillance.world
// (frustum, range, FCL line of sight), the observed-cell marking of one camera,
// and one Bullet step of the world's two UAVs (control + physics).
#include <benchmark/benchmark.h>

#include "planners/rng.h"
#include "planners/threat_map.h"
#include "sim/c2.h"
#include "sim/camera.h"
#include "sim/geometry.h"
#include "sim/uav.h"
#include "sim/world_file.h"

namespace {

using namespace mrsim;

const sim::WorldDef& World() {
  static const sim::WorldDef def = sim::LoadWorldFile(MRSIM_SOURCE_DIR "/worlds/surveillance.world");
  return def;
}

// A camera 1.2 m above (x, y) looking straight down, image up = +x.
Eigen::Isometry3d Nadir(double x, double y) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() << 0, 0, 1, 0, 1, 0, -1, 0, 0;  // columns: x_C = -z_W, y_C = +y_W, z_C = +x_W
  X.translation() = Eigen::Vector3d(x, y, 1.2);
  return X;
}

void BM_ThreatMapUpdate(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  planners::ThreatMap map(Eigen::Vector2d(-2, -2), Eigen::Vector2d(2, 2), n, n);
  planners::CellMask obs = planners::CellMask::Constant(n, n, false);
  obs.block(0, 0, n / 3, n / 2).setConstant(true);  // one camera footprint's share
  std::vector<planners::ThreatEstimate> known;
  for (const auto& t : World().threats) known.push_back({t.position_m.head<2>(), 0.15});
  for (auto _ : state) {
    map.Update(obs, known);
    benchmark::DoNotOptimize(map.p().data());
  }
}
BENCHMARK(BM_ThreatMapUpdate)->Arg(40)->Arg(100)->Unit(benchmark::kMicrosecond);

void BM_CameraDetect20Threats(benchmark::State& state) {
  const sim::WorldDef& def = World();
  const sim::Geometry geometry(def);
  const sim::CameraSensor cam(def.uavs.at(0).camera);
  planners::Rng rng(1);
  std::vector<sim::Detection> out;
  const Eigen::Isometry3d X = Nadir(0.3, -0.5);
  for (auto _ : state) {
    out.clear();
    cam.Detect(X, def.threats, {}, geometry, rng, &out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["detected"] = static_cast<double>(out.size());
}
BENCHMARK(BM_CameraDetect20Threats)->Unit(benchmark::kMicrosecond);

void BM_CameraMarkObserved40x40(benchmark::State& state) {
  const sim::WorldDef& def = World();
  const sim::Geometry geometry(def);
  const sim::CameraSensor cam(def.uavs.at(0).camera);
  sim::C2Vehicle c2(def);
  planners::CellMask obs = c2.EmptyMask();
  const Eigen::Isometry3d X = Nadir(0.3, -0.5);
  for (auto _ : state) {
    obs.setConstant(false);
    cam.MarkObserved(X, c2.threat_map(), geometry, &obs);
    benchmark::DoNotOptimize(obs.data());
  }
  state.counters["cells"] = static_cast<double>(obs.count());
}
BENCHMARK(BM_CameraMarkObserved40x40)->Unit(benchmark::kMicrosecond);

void BM_UavStepTwoUavs(benchmark::State& state) {
  sim::UavSim sim(World());
  for (auto _ : state) sim.Step();
  state.counters["rtf"] = benchmark::Counter(sim.dt_s(), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_UavStepTwoUavs)->Unit(benchmark::kMicrosecond);

}  // namespace
