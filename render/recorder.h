#pragma once
/// @file
/// An episode recorder: a Renderer, a camera choice and a VideoWriter in one
/// object, for `mrsim run --video FILE.mp4`. The caller fills one SceneState
/// per frame (robot poses, trails, ...) and calls AddFrame.

#include <memory>
#include <string>

#include "render/renderer.h"
#include "render/video.h"

namespace mrsim::render {

enum class ViewKind { kTop, kPerspective };

/// Parses "top" or "perspective"; throws RenderError otherwise.
ViewKind ParseViewKind(const std::string& name);

struct RecorderOptions {
  int width = 640;
  int height = 480;
  ViewKind view = ViewKind::kTop;
  VideoOptions video;       ///< fps, quality, ffmpeg program.
  RendererOptions renderer;
};

class EpisodeRecorder {
 public:
  /// Builds the renderer for `world` and starts ffmpeg writing `path`.
  /// Throws RenderError (no ffmpeg, GL failure) or sim::FileError.
  EpisodeRecorder(const sim::Model& world, const std::string& path, const RecorderOptions& options = {});
  /// As above for a WorldDef, compiled on the spot (its files are read).
  EpisodeRecorder(const sim::WorldDef& world, const std::string& path, const RecorderOptions& options = {});
  ~EpisodeRecorder();

  /// Renders `state` with the recorder's camera and appends it to the video.
  void AddFrame(const SceneState& state);
  /// As AddFrame with another camera (e.g. a ChaseCamera per frame).
  void AddFrame(const SceneState& state, const Camera& camera);
  /// Finishes the file (see VideoWriter::Close).
  void Close();

  int frame_count() const;
  const Camera& camera() const { return camera_; }
  Renderer& renderer() { return *renderer_; }

 private:
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<VideoWriter> video_;
  Camera camera_;
  Image frame_;
};

}  // namespace mrsim::render
