#pragma once
/// @file
/// The video and snapshot options every filming command shares (--view,
/// --size, --fps, --speed, --hold; docs/video.md), their one parser, the
/// output checks made before any planning, and Film: the recorder and the
/// snapshot renderer of one episode.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/cli_args.h"
#include "render/recorder.h"
#include "render/renderer.h"
#include "sim/model.h"

namespace mrsim::experiments {

/// What --view, --size, --fps, --speed and --hold said.
struct FilmSettings {
  render::ViewSpec view;
  int width = 1280, height = 720;
  bool size_given = false;
  double fps = 30;
  double speed = 1;   ///< Simulated seconds per video second.
  double hold_s = 1.5;
};

/// The usage lines of the flags ParseFilmFlag reads.
extern const char* const kFilmUsage;

/// --view or --size at the cursor: reads its value into *settings and
/// returns true; another argument: false. A bad value throws InputError
/// naming the flag and what was expected (exit 2).
bool ParseViewFlag(ArgCursor& cur, FilmSettings* settings);
/// As ParseViewFlag, and also --fps, --speed and --hold.
bool ParseFilmFlag(ArgCursor& cur, FilmSettings* settings);

/// Before any planning: `video` (if not empty) ends in .mp4, is not a
/// folder, its folder exists or can be made and is writable, and ffmpeg is
/// installed; `out_dir` (if not empty) can be made and written; the robot a
/// chase or split view follows is in `model`. Throws InputError naming the
/// flag (or RenderError, exit 1, when ffmpeg is missing).
void CheckFilmOutputs(const std::string& video, const std::string& out_dir, const FilmSettings& settings,
                      const sim::Model& model);

/// The recorder options of `settings` with `renderer` options.
render::RecorderOptions RecorderOptionsOf(const FilmSettings& settings, const render::RendererOptions& renderer = {});

/// summary.json's "video": file, view, size, fps, speed and frame counts.
nlohmann::json VideoSummary(const std::string& video, const FilmSettings& settings, int frames);

/// A robot's status line while it heads for an arrival at t_d (optional):
/// "ugv1  t_d 19.5 s: 4.2 s to go" (or "... 1.3 s late"), once arrived
/// "ugv1  arrived 19.47 s, t_err +0.03 s" (t_err = t_d - arrival time).
std::string ArrivalStatus(const std::string& name, std::optional<double> t_d_s, bool arrived, double arrival_s,
                          double now_s);

/// Legend entries for the robot types of `model` (the outline shapes).
std::vector<render::LegendEntry> TypeLegend(const sim::Model& model);

/// An episode's video (if a path is given) and snapshots, in the settings'
/// view and size.
class Film {
 public:
  /// Starts the video at `video` (none if empty). Snapshots use a renderer
  /// of their own, made on the first one. `renderer` sets both.
  Film(const sim::Model& model, const std::string& video, const FilmSettings& settings,
       const render::RendererOptions& renderer = {});
  ~Film();

  bool recording() const { return recorder_ != nullptr; }
  /// True when the video wants a frame at simulated time t_s.
  bool Due(double t_s) const { return recorder_ && recorder_->Due(t_s); }
  /// Films `state` for the frame times up to t_s (see EpisodeRecorder::Capture).
  void Capture(double t_s, const render::SceneState& state);
  /// Writes a snapshot PNG of `state` at `path`.
  void Snapshot(const render::SceneState& state, const std::string& path);
  /// Holds `final_state` (with its banner) and finishes the video.
  void Finish(const render::SceneState& final_state);
  int frame_count() const { return recorder_ ? recorder_->frame_count() : 0; }

 private:
  const sim::Model& model_;
  FilmSettings settings_;
  render::RendererOptions renderer_options_;
  std::unique_ptr<render::EpisodeRecorder> recorder_;
  std::unique_ptr<render::Renderer> still_renderer_;
  std::unique_ptr<render::FrameComposer> still_;
};

}  // namespace mrsim::experiments
