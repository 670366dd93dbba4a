#pragma once
/// @file
/// Videos and stills of episodes: a view (top, perspective, chase a robot,
/// or top and 3-D side by side), a frame size, a frame rate, a playback
/// speed and a held final frame, shared by every command that films
/// (docs/video.md).
///
/// - FrameComposer renders one frame of a SceneState in a ViewSpec: the top
///   view leaves a side panel for the legend, status and colour bars when the
///   frame is wide enough; the chase camera follows its robot with
///   exponential smoothing over simulated time; split renders the top view on
///   the left half and the 3-D view on the right.
/// - EpisodeRecorder adds the clock: frame k shows simulated time
///   t0 + k * speed / fps, so a video of an episode of duration T has
///   floor(T * fps / speed) + 1 frames, then the held final frame
///   (round(hold_s * fps) more frames) with the outcome.

#include <memory>
#include <string>

#include "render/renderer.h"
#include "render/video.h"

namespace mrsim::render {

enum class ViewKind { kTop, kPerspective, kChase, kSplit };

/// Which camera films: `robot` names the robot a chase view follows (and,
/// for split, the robot its 3-D half follows; empty: the perspective
/// overview).
struct ViewSpec {
  ViewKind kind = ViewKind::kTop;
  std::string robot;
};

/// Parses "top", "perspective", "chase:NAME", "split" or "split:NAME";
/// throws RenderError (kind kBadInput) saying what was expected.
ViewSpec ParseViewSpec(const std::string& text);
/// The text ParseViewSpec reads back.
std::string ViewSpecName(const ViewSpec& view);

/// The chase camera: `distance_m` behind the robot's smoothed heading and
/// `height_m` above its smoothed position, looking at a point `look_ahead_m`
/// ahead of it at the robot's height. Position and heading follow the robot
/// as first-order lags of time constants tau_position_s and tau_heading_s
/// over simulated time (each frame moves them a fraction 1 - exp(-dt / tau)
/// of the way, dt the simulated time since the previous frame), so that the
/// view does not shake with the robot's small heading corrections. Lengths of
/// 0 scale with the robot: distance 12, height 10 and look-ahead 5 robot
/// radii, at least 0.4, 0.3 and 0.15 m (an e-puck: 0.42 m behind, 0.35 m
/// up, looking 30 degrees down at a point 0.18 m ahead).
struct ChaseOptions {
  double distance_m = 0;
  double height_m = 0;
  double look_ahead_m = 0;
  double tau_position_s = 0.4;
  double tau_heading_s = 0.8;
  double fov_y_rad = 0.9;
};

/// A chase camera's smoothed state (ChaseOptions).
class ChaseFilter {
 public:
  explicit ChaseFilter(const ChaseOptions& options = {}) : options_(options) {}
  /// Moves the filter to the robot pose X_WB seen at time t_s (the first
  /// call, or a call with t_s not after the previous one, jumps to it) and
  /// returns the camera. robot_radius_m scales lengths left at 0.
  Camera Update(const Eigen::Isometry3d& X_WB, double t_s, double robot_radius_m);
  const Eigen::Vector3d& position() const { return p_; }
  /// Smoothed heading [rad] (world frame, from +x towards +y).
  double heading_rad() const;

 private:
  ChaseOptions options_;
  bool started_ = false;
  double t_ = 0;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d h_ = Eigen::Vector2d::UnitX();
};

/// Renders frames of one size in one view.
class FrameComposer {
 public:
  /// `renderer` is borrowed. Throws RenderError (kBadInput) if the view
  /// follows a robot the renderer does not know, or the size is outside
  /// 16..8192 (split: the width at least 32).
  FrameComposer(Renderer& renderer, const ViewSpec& view, int width, int height, const ChaseOptions& chase = {});

  /// Renders `state` (its time_s drives the chase smoothing). The top view
  /// (and the top half of split) gets the side panel when there is room
  /// (its HudLayout::panel_left_px is set here); the 3-D half of split gets
  /// the legend, status and banner, the top half the clock and the note.
  const Image& Compose(const SceneState& state);

  int width() const { return width_; }
  int height() const { return height_; }
  const ViewSpec& view() const { return view_; }
  /// The camera of the last frame's main view (the 3-D half for split).
  const Camera& camera() const { return camera_; }

 private:
  void RenderView(bool top, const SceneState& state, int w, int h, Image* out, HudLayout layout);

  Renderer& renderer_;
  ViewSpec view_;
  int width_, height_;
  int follow_ = -1;  // renderer index of the followed robot
  ChaseFilter chase_;
  Camera camera_;
  Image frame_, left_, right_;
};

struct RecorderOptions {
  int width = 1280;
  int height = 720;
  ViewSpec view;
  VideoOptions video;  ///< fps (default 30), quality, ffmpeg program.
  /// Simulated seconds per video second (1: real time). When not 1 the
  /// frames say so ("speed 5x").
  double speed = 1;
  /// The final frame is held this long [s] (at least one frame).
  double hold_s = 1.5;
  ChaseOptions chase;
  RendererOptions renderer;
};

/// Checks the values of `options` (size 16..8192, fps in (0, 240], speed in
/// (0, 1000], hold in [0, 10]); throws RenderError (kBadInput) naming the field.
void CheckRecorderOptions(const RecorderOptions& options);

class EpisodeRecorder {
 public:
  /// Builds the renderer for `world` and starts ffmpeg writing `path`.
  /// Throws RenderError (no ffmpeg, GL failure, bad options, unknown chase
  /// robot) or sim::FileError.
  EpisodeRecorder(const sim::Model& world, const std::string& path, const RecorderOptions& options = {});
  /// As above for a WorldDef, compiled on the spot (its files are read).
  EpisodeRecorder(const sim::WorldDef& world, const std::string& path, const RecorderOptions& options = {});
  ~EpisodeRecorder();

  /// True when simulated time t_s has reached the next frame's time (the
  /// first call starts the clock: always true).
  bool Due(double t_s) const;
  /// Renders `state` once and appends it for every frame time up to t_s not
  /// yet filmed (one, normally; none if !Due(t_s)).
  void Capture(double t_s, const SceneState& state);
  /// Appends `state` as one frame now, outside the clock.
  void AddFrame(const SceneState& state);
  /// Holds `final_state` (with its hud.banner, the outcome) for hold_s and
  /// finishes the file.
  void Finish(const SceneState& final_state);
  /// Finishes the file without a held frame (see VideoWriter::Close).
  void Close();

  int frame_count() const;
  /// Frames the held final frame adds: max(1, round(hold_s * fps)).
  int hold_frames() const;
  const RecorderOptions& options() const { return options_; }
  /// The camera of the last frame (the 3-D half for split).
  const Camera& camera() const { return composer_->camera(); }
  Renderer& renderer() { return *renderer_; }

 private:
  void Append(const SceneState& state, int copies);

  RecorderOptions options_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<FrameComposer> composer_;
  std::unique_ptr<VideoWriter> video_;
  bool started_ = false;
  double t0_ = 0;
  long next_ = 0;  // index of the next frame time
  SceneState noted_;
};

}  // namespace mrsim::render
