#include "render/recorder.h"

#include "render/error.h"

namespace mrsim::render {

ViewKind ParseViewKind(const std::string& name) {
  if (name == "top") return ViewKind::kTop;
  if (name == "perspective") return ViewKind::kPerspective;
  throw RenderError("view: expected top or perspective, got \"" + name + "\"");
}

EpisodeRecorder::EpisodeRecorder(const sim::WorldDef& world, const std::string& path, const RecorderOptions& options)
    : EpisodeRecorder(*sim::Model::Compile(world), path, options) {}

EpisodeRecorder::EpisodeRecorder(const sim::Model& world, const std::string& path, const RecorderOptions& options)
    : frame_(options.width, options.height) {
  renderer_ = std::make_unique<Renderer>(world, options.renderer);
  camera_ = options.view == ViewKind::kTop ? renderer_->TopView() : renderer_->PerspectiveView(static_cast<double>(options.width) / options.height);
  video_ = std::make_unique<VideoWriter>(path, options.width, options.height, options.video);
}

EpisodeRecorder::~EpisodeRecorder() = default;

void EpisodeRecorder::AddFrame(const SceneState& state) { AddFrame(state, camera_); }

void EpisodeRecorder::AddFrame(const SceneState& state, const Camera& camera) {
  renderer_->RenderInto(camera, state, &frame_);
  video_->AddFrame(frame_);
}

void EpisodeRecorder::Close() { video_->Close(); }

int EpisodeRecorder::frame_count() const { return video_->frame_count(); }

}  // namespace mrsim::render
