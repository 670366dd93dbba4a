// Simulation benchmarks. Goals: Bullet 100 e-pucks >= 30x real
// time, 1000 >= 2x (one core); kinematic 10 000 robots >= 2x; >= 1e6 line-of-sight
// queries/s on urban_mesh. Counter rtf = simulated s per CPU s (Google
// Benchmark divides rate counters by CPU time).
#include <benchmark/benchmark.h>

#include <cmath>

#include "planners/rng.h"
#include "sim/geometry.h"
#include "sim/physics.h"
#include "sim/world_file.h"

namespace {

using namespace mrsim;

// n e-pucks on a square grid 0.25 m apart, each driving a circle of 5 cm
// radius (v = 0.05 m/s, w = 1 rad/s) so that they never meet; with
// obstacles, a 6 cm box sits in the middle of every grid cell (3 cm clear of
// every circle).
sim::WorldDef Crowd(int n, bool obstacles) {
  sim::WorldDef def;
  const int side = static_cast<int>(std::ceil(std::sqrt(n)));
  const double pitch = 0.25;
  def.arena_min_m = Eigen::Vector2d(-0.5, -0.5);
  def.arena_max_m = Eigen::Vector2d(side * pitch + 0.5, side * pitch + 0.5);
  for (int k = 0; k < n; ++k) {
    sim::UgvDef u;
    char name[16];
    std::snprintf(name, sizeof name, "r%05d", k);
    u.name = name;
    u.urdf_path = MRSIM_SOURCE_DIR "/models/epuck.urdf";
    u.pose.xyz_m = Eigen::Vector3d((k % side) * pitch, (k / side) * pitch, 0);
    def.ugvs.push_back(u);
    if (obstacles) {
      sim::ObstacleDef b;
      b.name = std::string("b") + name;
      b.box_size_m = Eigen::Vector3d(0.06, 0.06, 0.1);
      b.X_WS.translation() = u.pose.xyz_m + Eigen::Vector3d(pitch / 2, pitch / 2, 0.05);
      def.obstacles.push_back(b);
    }
  }
  return def;
}

void Step(benchmark::State& state, sim::PhysicsBackend backend, bool obstacles) {
  const int n = static_cast<int>(state.range(0));
  auto p = sim::MakePhysics(backend, Crowd(n, obstacles));
  for (int i = 0; i < p->ugv_count(); ++i) p->SetCommand(p->ugv(i), 0.05, 1.0);
  for (int k = 0; k < 20; ++k) p->Step();
  for (auto _ : state) p->Step();
  state.counters["rtf"] = benchmark::Counter(p->dt_s() * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["robots"] = n;
  state.counters["dt_s"] = p->dt_s();
}

void BM_StepBullet(benchmark::State& state) { Step(state, sim::PhysicsBackend::kBullet, false); }
BENCHMARK(BM_StepBullet)->Name("StepBullet")->Arg(6)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_StepKinematic(benchmark::State& state) { Step(state, sim::PhysicsBackend::kKinematic, true); }
BENCHMARK(BM_StepKinematic)->Name("StepKinematic")->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

// Random segments between points of the town (street level to 1.5 m).
void BM_LineOfSight(benchmark::State& state) {
  const sim::WorldDef def = sim::LoadWorldFile(MRSIM_SOURCE_DIR "/worlds/urban_mesh.world");
  const sim::Geometry g(def);
  planners::Rng rng(1);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> q(4096);
  for (auto& [a, b] : q) {
    a = Eigen::Vector3d(rng.Uniform(-1.5, 1.5), rng.Uniform(-1.5, 1.5), rng.Uniform(0.02, 1.5));
    b = Eigen::Vector3d(rng.Uniform(-1.5, 1.5), rng.Uniform(-1.5, 1.5), rng.Uniform(0.02, 1.5));
  }
  size_t i = 0;
  long visible = 0;
  for (auto _ : state) {
    const auto& [a, b] = q[i++ & 4095];
    visible += g.LineOfSight(a, b);
  }
  state.counters["queries_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["visible_fraction"] = static_cast<double>(visible) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_LineOfSight)->Name("LineOfSight");

}  // namespace
