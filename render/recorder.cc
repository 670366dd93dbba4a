#include "render/recorder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "render/error.h"

namespace mrsim::render {

ViewSpec ParseViewSpec(const std::string& text) {
  const auto colon = text.find(':');
  const std::string head = text.substr(0, colon);
  const std::string name = colon == std::string::npos ? std::string() : text.substr(colon + 1);
  ViewSpec v;
  v.robot = name;
  if (head == "top" && colon == std::string::npos) v.kind = ViewKind::kTop;
  else if (head == "perspective" && colon == std::string::npos) v.kind = ViewKind::kPerspective;
  else if (head == "chase" && !name.empty()) v.kind = ViewKind::kChase;
  else if (head == "split" && (colon == std::string::npos || !name.empty())) v.kind = ViewKind::kSplit;
  else
    throw RenderError("expected top, perspective, chase:ROBOT, split or split:ROBOT, got \"" + text + "\"",
                      Error::Kind::kBadInput);
  return v;
}

std::string ViewSpecName(const ViewSpec& view) {
  switch (view.kind) {
    case ViewKind::kTop: return "top";
    case ViewKind::kPerspective: return "perspective";
    case ViewKind::kChase: return "chase:" + view.robot;
    case ViewKind::kSplit: return view.robot.empty() ? "split" : "split:" + view.robot;
  }
  return "top";
}

double ChaseFilter::heading_rad() const { return std::atan2(h_.y(), h_.x()); }

Camera ChaseFilter::Update(const Eigen::Isometry3d& X_WB, double t_s, double robot_radius_m) {
  const Eigen::Vector3d p = X_WB.translation();
  Eigen::Vector2d h = X_WB.linear().col(0).head<2>();
  if (!p.allFinite() || !std::isfinite(t_s)) throw RenderError("ChaseFilter::Update: non-finite pose or time");
  h = h.norm() > 1e-9 ? Eigen::Vector2d(h.normalized()) : h_;
  if (!started_ || !(t_s > t_)) {
    if (!started_) {
      p_ = p;
      h_ = h;
    }
    started_ = true;
  } else {
    const double dt = t_s - t_;
    const double ap = 1 - std::exp(-dt / std::max(1e-6, options_.tau_position_s));
    const double ah = 1 - std::exp(-dt / std::max(1e-6, options_.tau_heading_s));
    p_ += ap * (p - p_);
    const Eigen::Vector2d mixed = h_ + ah * (h - h_);
    // A half turn in one step leaves the mix at zero: keep the old heading.
    if (mixed.norm() > 1e-6) h_ = mixed.normalized();
  }
  t_ = std::max(t_, t_s);
  const double r = std::max(robot_radius_m, 1e-3);
  const double distance = options_.distance_m > 0 ? options_.distance_m : std::max(0.4, 12 * r);
  const double height = options_.height_m > 0 ? options_.height_m : std::max(0.3, 10 * r);
  const double ahead = options_.look_ahead_m > 0 ? options_.look_ahead_m : std::max(0.15, 5 * r);
  const Eigen::Vector3d hd(h_.x(), h_.y(), 0);
  Camera c = LookAtCamera(p_ - distance * hd + Eigen::Vector3d(0, 0, height), p_ + ahead * hd, options_.fov_y_rad);
  c.near_m = 0.01;
  c.far_m = 100;
  return c;
}

FrameComposer::FrameComposer(Renderer& renderer, const ViewSpec& view, int width, int height, const ChaseOptions& chase)
    : renderer_(renderer), view_(view), width_(width), height_(height), chase_(chase) {
  const int min_w = view.kind == ViewKind::kSplit ? 32 : 16;
  if (width < min_w || height < 16 || width > 8192 || height > 8192)
    throw RenderError("frame size " + std::to_string(width) + "x" + std::to_string(height) + " is outside " +
                          std::to_string(min_w) + "..8192 x 16..8192",
                      Error::Kind::kBadInput);
  if (!view.robot.empty()) {
    follow_ = renderer.FindRobot(view.robot);
    if (follow_ < 0)
      throw RenderError("view " + ViewSpecName(view) + ": no robot \"" + view.robot + "\" in the world (robots: " +
                            renderer.RobotNames() + ")",
                        Error::Kind::kBadInput);
  }
  // The camera before the first frame: the main view of an empty state.
  float panel = -1;
  switch (view.kind) {
    case ViewKind::kTop: camera_ = renderer.TopView(width, height, &panel); break;
    case ViewKind::kPerspective: camera_ = renderer.PerspectiveView(static_cast<double>(width) / height); break;
    case ViewKind::kChase:
    case ViewKind::kSplit:
      camera_ = follow_ >= 0 ? ChaseFilter(chase).Update(renderer.RobotPoseIn({}, follow_), 0, renderer.robot_radius_m(follow_))
                             : renderer.PerspectiveView(static_cast<double>(width / 2) / height);
      break;
  }
  frame_ = Image(width, height);
  if (view.kind == ViewKind::kSplit) {
    left_ = Image(width / 2, height);
    right_ = Image(width / 2, height);
  }
}

void FrameComposer::RenderView(bool top, const SceneState& state, int w, int h, Image* out, HudLayout layout) {
  if (top) {
    float panel = -1;
    const Camera cam = renderer_.TopView(w, h, &panel);
    if (view_.kind != ViewKind::kSplit) camera_ = cam;
    layout.panel_left_px = panel;
    renderer_.RenderInto(cam, state, out, layout);
    return;
  }
  if (follow_ >= 0) {
    const double t = std::isfinite(state.time_s) ? state.time_s : 0.0;
    camera_ = chase_.Update(renderer_.RobotPoseIn(state, follow_), t, renderer_.robot_radius_m(follow_));
  } else {
    camera_ = renderer_.PerspectiveView(static_cast<double>(w) / h);
  }
  renderer_.RenderInto(camera_, state, out, layout);
}

const Image& FrameComposer::Compose(const SceneState& state) {
  switch (view_.kind) {
    case ViewKind::kTop: RenderView(true, state, width_, height_, &frame_, {}); break;
    case ViewKind::kPerspective:
    case ViewKind::kChase: RenderView(false, state, width_, height_, &frame_, {}); break;
    case ViewKind::kSplit: {
      // Left: the top view with the labels and the time; right: the 3-D
      // view with the legend, status and banner.
      const int wl = width_ / 2, wr = wl;  // equal halves (one framebuffer size); an odd column joins the seam
      HudLayout left;
      left.legend = left.status = left.banner = left.color_bars = false;
      HudLayout right;
      right.clock = right.note = false;
      RenderView(true, state, wl, height_, &left_, left);
      RenderView(false, state, wr, height_, &right_, right);
      for (int y = 0; y < height_; ++y) {
        std::memcpy(frame_.pixel(0, y), left_.pixel(0, y), static_cast<size_t>(wl) * 3);
        std::memcpy(frame_.pixel(wl, y), right_.pixel(0, y), static_cast<size_t>(wr) * 3);
      }
      // A dark seam between the halves.
      for (int y = 0; y < height_; ++y)
        for (int x : {wl - 1, wl, width_ - 1}) {
          if (x == width_ - 1 && wl + wr == width_) continue;
          std::uint8_t* p = frame_.pixel(x, y);
          p[0] = p[1] = p[2] = 40;
        }
      break;
    }
  }
  return frame_;
}

void CheckRecorderOptions(const RecorderOptions& o) {
  auto bad = [](const std::string& what) { throw RenderError(what, Error::Kind::kBadInput); };
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    bad("video size " + std::to_string(o.width) + "x" + std::to_string(o.height) + ": expected 16..8192 each");
  if (!(std::isfinite(o.video.fps) && o.video.fps > 0 && o.video.fps <= 240))
    bad("video fps " + std::to_string(o.video.fps) + ": expected a number in (0, 240]");
  if (!(std::isfinite(o.speed) && o.speed > 0 && o.speed <= 1000))
    bad("video speed " + std::to_string(o.speed) + ": expected a number in (0, 1000]");
  if (!(std::isfinite(o.hold_s) && o.hold_s >= 0 && o.hold_s <= 10))
    bad("video hold " + std::to_string(o.hold_s) + " s: expected [0, 10]");
}

EpisodeRecorder::EpisodeRecorder(const sim::WorldDef& world, const std::string& path, const RecorderOptions& options)
    : EpisodeRecorder(*sim::Model::Compile(world), path, options) {}

EpisodeRecorder::EpisodeRecorder(const sim::Model& world, const std::string& path, const RecorderOptions& options)
    : options_(options) {
  CheckRecorderOptions(options);
  renderer_ = std::make_unique<Renderer>(world, options.renderer);
  composer_ = std::make_unique<FrameComposer>(*renderer_, options.view, options.width, options.height, options.chase);
  video_ = std::make_unique<VideoWriter>(path, options.width, options.height, options.video);
}

EpisodeRecorder::~EpisodeRecorder() = default;

bool EpisodeRecorder::Due(double t_s) const {
  if (!started_) return true;
  return t_s + 1e-9 >= t0_ + static_cast<double>(next_) * options_.speed / options_.video.fps;
}

void EpisodeRecorder::Append(const SceneState& state, int copies) {
  if (copies <= 0) return;
  const SceneState* s = &state;
  if (options_.speed != 1) {
    noted_ = state;
    char buf[48];
    std::snprintf(buf, sizeof buf, "speed %gx", options_.speed);
    noted_.hud.note = noted_.hud.note.empty() ? std::string(buf) : std::string(buf) + ", " + noted_.hud.note;
    s = &noted_;
  }
  const Image& frame = composer_->Compose(*s);
  for (int i = 0; i < copies; ++i) video_->AddFrame(frame);
}

void EpisodeRecorder::Capture(double t_s, const SceneState& state) {
  if (!std::isfinite(t_s)) throw RenderError("EpisodeRecorder::Capture: non-finite time");
  if (!started_) {
    started_ = true;
    t0_ = t_s;
  }
  int copies = 0;
  while (t_s + 1e-9 >= t0_ + static_cast<double>(next_) * options_.speed / options_.video.fps) {
    ++next_;
    ++copies;
  }
  Append(state, copies);
}

void EpisodeRecorder::AddFrame(const SceneState& state) { Append(state, 1); }

int EpisodeRecorder::hold_frames() const {
  return std::max(1, static_cast<int>(std::lround(options_.hold_s * options_.video.fps)));
}

void EpisodeRecorder::Finish(const SceneState& final_state) {
  Append(final_state, hold_frames());
  video_->Close();
}

void EpisodeRecorder::Close() { video_->Close(); }

int EpisodeRecorder::frame_count() const { return video_->frame_count(); }

}  // namespace mrsim::render
