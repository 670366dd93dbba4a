// Rendering benchmarks: urban_mesh with 6 robots, every view of
// render::FrameComposer with 4x MSAA. Goals: the top view >= 200 frames/s
// at 320x240 and >= 150 at 640x480, split >= 60 at 1280x720 (reference:
// PyBullet's CPU TinyRenderer ~374 frames/s at 100x100). Counter fps =
// frames per wall second (llvmpipe renders on worker threads, so wall time,
// not CPU time). docs/video.md has the figures.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "render/recorder.h"
#include "render/renderer.h"
#include "render/video.h"
#include "sim/world_file.h"

namespace {

using namespace mrsim;

// urban_mesh with its UGVs copied up to six, 0.25 m apart.
sim::WorldDef SixRobots() {
  sim::WorldDef def = sim::LoadWorldFile(MRSIM_SOURCE_DIR "/worlds/urban_mesh.world");
  const size_t n = def.ugvs.size();
  for (size_t k = 0; def.ugvs.size() < 6 && n > 0; ++k) {
    sim::UgvDef u = def.ugvs[k % n];
    u.name += "_copy" + std::to_string(k);
    u.type = static_cast<int>(k % 3) + 1;
    u.pose.xyz_m.y() += 0.25 * static_cast<double>(k + 1);
    def.ugvs.push_back(u);
  }
  return def;
}

// Frame i: every robot moved along a circle, with a trail behind it.
render::SceneState Frame(const sim::WorldDef& def, int i) {
  render::SceneState s;
  s.time_s = i * 0.05;
  for (size_t k = 0; k < def.ugvs.size(); ++k) {
    render::RobotPose p;
    p.name = def.ugvs[k].name;
    const double a = 0.05 * i + static_cast<double>(k);
    p.X_WB = sim::ToIsometry(def.ugvs[k].pose);
    p.X_WB.translation() += Eigen::Vector3d(0.1 * std::cos(a), 0.1 * std::sin(a), 0);
    p.X_WB.linear() = Eigen::AngleAxisd(a + 1.57, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.robots.push_back(p);
    render::Polyline trail;
    trail.color = render::RobotTypeColor(def.ugvs[k].type);
    for (int j = 0; j < 30; ++j) {
      const double b = a - 0.05 * j;
      trail.points_m.push_back(sim::ToIsometry(def.ugvs[k].pose).translation() +
                               Eigen::Vector3d(0.1 * std::cos(b), 0.1 * std::sin(b), 0.005));
    }
    s.polylines.push_back(trail);
  }
  return s;
}

// Frames of `view` at range(0) x range(1) through render::FrameComposer, as
// the filming commands make them (legend and status in the HUD).
void RenderView(benchmark::State& state, const char* view, int msaa) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const sim::WorldDef def = SixRobots();
  render::RendererOptions o;
  o.msaa_samples = msaa;
  render::Renderer r(def, o);
  render::FrameComposer composer(r, render::ParseViewSpec(view), w, h);
  std::vector<render::SceneState> frames;
  for (int i = 0; i < 16; ++i) {
    frames.push_back(Frame(def, i));
    frames.back().hud.legend = {{"planned path", {0.3f, 0.3f, 0.3f, 1}, render::LegendSymbol::kDashedLine},
                                {"executed path", {0.3f, 0.3f, 0.3f, 1}, render::LegendSymbol::kLine}};
    for (size_t k = 0; k < def.ugvs.size(); ++k)
      frames.back().hud.status.push_back({def.ugvs[k].name + "  t_d 19.5 s: 11.5 s to go", render::RobotColor(static_cast<int>(k))});
  }
  for (int i = 0; i < 3; ++i) composer.Compose(frames[0]);  // warm-up (shader compile, FBO)
  size_t i = 0;
  for (auto _ : state) {
    const render::Image& image = composer.Compose(frames[i++ & 15]);
    benchmark::DoNotOptimize(image.rgb.data());
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["robots"] = static_cast<double>(def.ugvs.size() + def.uavs.size());
  state.counters["static_tris"] = static_cast<double>(r.static_triangle_count());
}

// 4x MSAA, as videos and stills are made.
void BM_RenderTop(benchmark::State& state) { RenderView(state, "top", 4); }
void BM_RenderPerspective(benchmark::State& state) { RenderView(state, "perspective", 4); }
void BM_RenderChase(benchmark::State& state) { RenderView(state, "chase:ugv1", 4); }
void BM_RenderSplit(benchmark::State& state) { RenderView(state, "split", 4); }
void BM_RenderTopNoMsaa(benchmark::State& state) { RenderView(state, "top", 0); }
void BM_RenderPerspectiveNoMsaa(benchmark::State& state) { RenderView(state, "perspective", 0); }
#define MRSIM_SIZES ->Args({320, 240})->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(BM_RenderTop)->Name("RenderTop") MRSIM_SIZES;
BENCHMARK(BM_RenderPerspective)->Name("RenderPerspective") MRSIM_SIZES;
BENCHMARK(BM_RenderChase)->Name("RenderChase") MRSIM_SIZES;
BENCHMARK(BM_RenderSplit)->Name("RenderSplit") MRSIM_SIZES;
BENCHMARK(BM_RenderTopNoMsaa)->Name("RenderTopNoMsaa") MRSIM_SIZES;
BENCHMARK(BM_RenderPerspectiveNoMsaa)->Name("RenderPerspectiveNoMsaa") MRSIM_SIZES;
#undef MRSIM_SIZES

// Video encode throughput: one iteration writes a whole 60-frame MP4 (ffmpeg
// start, 60 frames, finish) from pre-rendered frames; fps counts frames.
void BM_EncodeVideo(benchmark::State& state) {
  if (render::FindFfmpeg().empty()) {
    state.SkipWithError("ffmpeg not installed");
    return;
  }
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const sim::WorldDef def = SixRobots();
  render::Renderer r(def);
  const render::Camera cam = r.PerspectiveView(static_cast<double>(w) / h);
  std::vector<render::Image> frames;
  for (int i = 0; i < 8; ++i) frames.push_back(r.Render(cam, Frame(def, i * 4), w, h));
  const std::string path = (std::filesystem::temp_directory_path() / "mrsim_bench_video.mp4").string();
  constexpr int kFrames = 60;
  for (auto _ : state) {
    render::VideoWriter v(path, w, h);
    for (int i = 0; i < kFrames; ++i) v.AddFrame(frames[i & 7]);
    v.Close();
  }
  std::filesystem::remove(path);
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kFrames, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EncodeVideo)->Name("EncodeVideo")->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond)->UseRealTime();

// Render + encode, as `mrsim run --video` does (top view, 1280 x 720, 60 frames).
void BM_RecordEpisode(benchmark::State& state) {
  if (render::FindFfmpeg().empty()) {
    state.SkipWithError("ffmpeg not installed");
    return;
  }
  const sim::WorldDef def = SixRobots();
  std::vector<render::SceneState> frames;
  for (int i = 0; i < 60; ++i) frames.push_back(Frame(def, i));
  const std::string path = (std::filesystem::temp_directory_path() / "mrsim_bench_episode.mp4").string();
  for (auto _ : state) {
    render::EpisodeRecorder rec(def, path);
    for (const auto& f : frames) rec.AddFrame(f);
    rec.Close();
  }
  std::filesystem::remove(path);
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 60, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RecordEpisode)->Name("RecordEpisode")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
