// Visibility-map benchmarks. Goals: one 200 x 200 map <= 0.3 ms and >= 50x
// faster than brute-force FCL ray casting of the same map at the agreement
// criterion of docs/visibility.md (counters speedup, speedup_outline and
// agreement_outline on VisibilityBruteForce); the common map over 20 threats.
// Two methods: the sampled sweep with its edge refinement
// (planners/visibility.h) and the exact outline shadows
// (planners/outline_visibility.h).
// All on the urban13 arena (2 m x 2 m): cell 0.01 m -> 200 x 200,
// 0.005 m -> 400 x 400, in the plane z = 0.025 m.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "planners/rng.h"
#include "planners/outline_visibility.h"
#include "planners/visibility.h"
#include "sim/geometry.h"
#include "sim/visibility_reference.h"
#include "sim/world_file.h"

namespace {

using namespace mrsim;

constexpr double kPlaneZ = 0.025;
const Eigen::Vector2d kVantage(0.3, 0.3);  // a street crossing of urban13

struct Urban13 {
  sim::WorldDef def = sim::LoadWorldFile(MRSIM_SOURCE_DIR "/worlds/urban13.world");
  sim::Geometry geometry{def};
  planners::SdfGrid Grid(int n) const {
    return geometry.SampleSdf2d(def.arena_min_m, def.arena_max_m, (def.arena_max_m.x() - def.arena_min_m.x()) / n,
                                kPlaneZ, 0.06);
  }
};

const Urban13& World() {
  static const Urban13 w;
  return w;
}

// urban_mesh (3 m x 3 m, twelve mesh buildings) from its first threat: cell
// 0.01 m -> 300 x 300.
struct UrbanMesh {
  sim::WorldDef def = sim::LoadWorldFile(MRSIM_SOURCE_DIR "/worlds/urban_mesh.world");
  sim::Geometry geometry{def};
  Eigen::Vector2d vantage = def.threats.at(0).position_m.head<2>();
  planners::SdfGrid grid = geometry.SampleSdf2d(def.arena_min_m, def.arena_max_m, 0.01, kPlaneZ, 0.06);
  planners::PlanarOutline outline = geometry.Outline(kPlaneZ);
};

const UrbanMesh& MeshWorld() {
  static const UrbanMesh w;
  return w;
}

// Median wall time [s] of 21 calls of f.
template <class F>
double MedianSeconds(const F& f) {
  std::vector<double> s;
  for (int k = 0; k < 21; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(s.begin(), s.begin() + 10, s.end());
  return s[10];
}

// FCL ray casting of the map of `grid` from `vantage`, timed by `state`;
// counters `speedup` (sweep) and `speedup_outline`: its mean time over the
// median of 21 maps by each method, and each map's agreement with it.
void RunAgainstFcl(benchmark::State& state, const sim::Geometry& geometry, const planners::SdfGrid& grid,
                   const planners::PlanarOutline& outline, const Eigen::Vector2d& vantage) {
  planners::VisibilityMap m, mo;
  const double sweep_s = MedianSeconds([&] { planners::ComputeVisibility(grid, vantage, &m); });
  const double outline_s =
      MedianSeconds([&] { planners::ComputeOutlineVisibility(outline, planners::LayoutOf(grid), vantage, &mo); });
  double total_s = 0;
  sim::VisibilityAgreement a, ao;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto exact = sim::ExactVisibility(geometry, grid, vantage, kPlaneZ);
    total_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    a = sim::CompareVisibility(exact, m.visible, m.nx, m.ny);
    ao = sim::CompareVisibility(exact, mo.visible, mo.nx, mo.ny);
  }
  const double per = total_s / static_cast<double>(state.iterations());
  state.counters["speedup"] = per / sweep_s;
  state.counters["speedup_outline"] = per / outline_s;
  state.counters["agreement"] = a.fraction();
  state.counters["agreement_outline"] = ao.fraction();
}

// One urban_mesh map: arg 0 the refined sweep, 1 the outline.
void BM_VisibilityUrbanMesh(benchmark::State& state) {
  const UrbanMesh& w = MeshWorld();
  planners::VisibilityMap m;
  for (auto _ : state) {
    if (state.range(0) == 1)
      planners::ComputeOutlineVisibility(w.outline, planners::LayoutOf(w.grid), w.vantage, &m);
    else
      planners::ComputeVisibility(w.grid, w.vantage, &m);
    benchmark::DoNotOptimize(m.visible.data());
  }
  state.counters["segments"] = static_cast<double>(w.outline.segments.size());
}
BENCHMARK(BM_VisibilityUrbanMesh)
    ->Name("VisibilityUrbanMesh")
    ->ArgName("outline")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond);

// FCL ray casting of the same urban_mesh map (counters as VisibilityBruteForce).
void BM_VisibilityUrbanMeshBruteForce(benchmark::State& state) {
  const UrbanMesh& w = MeshWorld();
  RunAgainstFcl(state, w.geometry, w.grid, w.outline, w.vantage);
}
BENCHMARK(BM_VisibilityUrbanMeshBruteForce)->Name("VisibilityUrbanMeshBruteForce")->Unit(benchmark::kMillisecond);

// Arg 1: VisibilityOptions::refine_edges (0: plain Algorithm 1); counter
// `refined` = cells the edge refinement traced.
void BM_VisibilitySweep(benchmark::State& state) {
  const planners::SdfGrid sdf = World().Grid(static_cast<int>(state.range(0)));
  planners::VisibilityOptions options;
  options.refine_edges = state.range(1) != 0;
  planners::VisibilityMap m;
  planners::ComputeVisibility(sdf, kVantage, &m, options);
  for (auto _ : state) {
    planners::ComputeVisibility(sdf, kVantage, &m, options);
    benchmark::DoNotOptimize(m.visible.data());
  }
  state.counters["cells"] = static_cast<double>(m.nx) * m.ny;
  state.counters["refined"] = static_cast<double>(std::count(m.refined.begin(), m.refined.end(), 1));
}
BENCHMARK(BM_VisibilitySweep)
    ->Name("VisibilitySweep")
    ->ArgNames({"n", "refine"})
    ->Args({200, 1})
    ->Args({400, 1})
    ->Args({200, 0})
    ->Args({400, 0})
    ->Unit(benchmark::kMicrosecond);

// One map from the obstacles' outline in the plane (exact shadows); the
// outline is cut once per world (ObstacleOutline below).
void BM_VisibilityOutline(benchmark::State& state) {
  const planners::SdfGrid sdf = World().Grid(static_cast<int>(state.range(0)));
  const planners::PlanarOutline outline = World().geometry.Outline(kPlaneZ);
  planners::VisibilityMap m;
  planners::ComputeOutlineVisibility(outline, planners::LayoutOf(sdf), kVantage, &m);
  for (auto _ : state) {
    planners::ComputeOutlineVisibility(outline, planners::LayoutOf(sdf), kVantage, &m);
    benchmark::DoNotOptimize(m.visible.data());
  }
  state.counters["cells"] = static_cast<double>(m.nx) * m.ny;
  state.counters["segments"] = static_cast<double>(outline.segments.size());
}
BENCHMARK(BM_VisibilityOutline)->Name("VisibilityOutline")->ArgName("n")->Arg(200)->Arg(400)->Unit(benchmark::kMicrosecond);

// Cutting urban13's obstacles by the plane (once per world and plane).
void BM_ObstacleOutline(benchmark::State& state) {
  for (auto _ : state) {
    const planners::PlanarOutline outline = World().geometry.Outline(kPlaneZ);
    benchmark::DoNotOptimize(outline.segments.data());
  }
}
BENCHMARK(BM_ObstacleOutline)->Name("ObstacleOutline")->Unit(benchmark::kMicrosecond);

// The same map by FCL line of sight from every cell centre (RunAgainstFcl's
// counters).
void BM_VisibilityBruteForce(benchmark::State& state) {
  RunAgainstFcl(state, World().geometry, World().Grid(static_cast<int>(state.range(0))),
                World().geometry.Outline(kPlaneZ), kVantage);
}
BENCHMARK(BM_VisibilityBruteForce)->Name("VisibilityBruteForce")->Arg(200)->Arg(400)->Unit(benchmark::kMillisecond);

// 20 threats at random street positions: 20 maps + the common map (2.15).
// CommonVisibility20: sweeps; CommonVisibilityOutline20: outline maps.
template <bool kOutline>
void BM_CommonVisibility20(benchmark::State& state) {
  const planners::SdfGrid sdf = World().Grid(static_cast<int>(state.range(0)));
  const planners::PlanarOutline outline = World().geometry.Outline(kPlaneZ);
  planners::Rng rng(7);
  std::vector<Eigen::Vector2d> threats;
  while (threats.size() < 20) {
    const Eigen::Vector2d p(rng.Uniform(-0.95, 0.95), rng.Uniform(-0.95, 0.95));
    if (sdf.Distance(p.x(), p.y()) > 0.05) threats.push_back(p);
  }
  std::vector<planners::VisibilityMap> maps(threats.size());
  const std::vector<std::uint8_t> alive(threats.size(), 1);
  std::vector<std::uint8_t> common;
  for (auto _ : state) {
    for (size_t j = 0; j < threats.size(); ++j) {
      if constexpr (kOutline)
        planners::ComputeOutlineVisibility(outline, planners::LayoutOf(sdf), threats[j], &maps[j]);
      else
        planners::ComputeVisibility(sdf, threats[j], &maps[j]);
    }
    planners::CommonVisibility(maps, alive, &common);
    benchmark::DoNotOptimize(common.data());
  }
}
BENCHMARK(BM_CommonVisibility20<false>)->Name("CommonVisibility20")->Arg(200)->Arg(400)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CommonVisibility20<true>)
    ->Name("CommonVisibilityOutline20")
    ->Arg(200)
    ->Arg(400)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
