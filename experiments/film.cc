#include "experiments/film.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "render/error.h"
#include "render/image.h"
#include "render/video.h"

namespace mrsim::experiments {

const char* const kFilmUsage =
    "Video and snapshots (docs/video.md):\n"
    "  --view V     top (default), perspective, chase:ROBOT (a camera following ROBOT),\n"
    "               split (top view and the perspective view side by side) or split:ROBOT\n"
    "               (top view and the chase camera)\n"
    "  --size WxH   frame size in pixels, 16..8192 each (default 1280x720)\n"
    "  --fps F      video frames per second, (0, 240] (default 30)\n"
    "  --speed S    simulated seconds per video second, (0, 1000] (default 1, real time;\n"
    "               other speeds are written on the frames)\n"
    "  --hold S     seconds the final frame (the outcome) is held, [0, 10] (default 1.5)\n";

namespace {

namespace fs = std::filesystem;

// A number of the whole text, finite.
bool ParseNumber(const std::string& text, double* x) {
  if (text.empty()) return false;
  char* end = nullptr;
  *x = std::strtod(text.c_str(), &end);
  return *end == '\0' && std::isfinite(*x);
}

}  // namespace

bool ParseViewFlag(ArgCursor& cur, FilmSettings* s) {
  const std::string flag = cur.arg();
  if (flag == "--view") {
    const std::string& v = cur.Value();
    try {
      s->view = render::ParseViewSpec(v);
    } catch (const render::RenderError& e) {
      throw InputError("--view: " + std::string(e.what()));
    }
    return true;
  }
  if (flag == "--size") {
    const std::string& v = cur.Value();
    const auto x = v.find('x');
    int w = 0, h = 0;
    auto dim = [](const std::string& t, int* out) {
      if (t.empty() || t.size() > 5 || !std::all_of(t.begin(), t.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
        return false;
      *out = std::stoi(t);
      return *out >= 16 && *out <= 8192;
    };
    if (x == std::string::npos || !dim(v.substr(0, x), &w) || !dim(v.substr(x + 1), &h))
      throw InputError("--size: expected WxH with integers in 16..8192 (e.g. 1280x720), got \"" + v + "\"");
    s->width = w;
    s->height = h;
    s->size_given = true;
    return true;
  }
  return false;
}

bool ParseFilmFlag(ArgCursor& cur, FilmSettings* s) {
  if (ParseViewFlag(cur, s)) return true;
  const std::string flag = cur.arg();
  auto number = [&](double lo, bool lo_open, double hi, const char* what) {
    const std::string& v = cur.Value();
    std::string t = v;
    if (flag == "--speed" && !t.empty() && (t.back() == 'x' || t.back() == 'X')) t.pop_back();
    double x = 0;
    if (!ParseNumber(t, &x) || (lo_open ? !(x > lo) : !(x >= lo)) || x > hi)
      throw InputError(flag + ": expected " + what + ", got \"" + v + "\"");
    return x;
  };
  if (flag == "--fps") {
    s->fps = number(0, true, 240, "frames per second in (0, 240]");
  } else if (flag == "--speed") {
    s->speed = number(0, true, 1000, "a playback speed in (0, 1000] (1 = real time)");
  } else if (flag == "--hold") {
    s->hold_s = number(0, false, 10, "seconds in [0, 10]");
  } else {
    return false;
  }
  return true;
}

void CheckFilmOutputs(const std::string& video, const std::string& out_dir, const FilmSettings& settings,
                      const sim::Model& model) {
  auto writable_dir = [](const std::string& flag, const fs::path& dir) {
    std::error_code ec;
    if (!dir.empty()) {
      fs::create_directories(dir, ec);
      if (ec) throw InputError(flag + ": cannot create the folder " + dir.string() + ": " + ec.message());
      if (!fs::is_directory(dir)) throw InputError(flag + ": " + dir.string() + " is not a folder");
    }
    const fs::path d = dir.empty() ? fs::path(".") : dir;
    if (::access(d.c_str(), W_OK) != 0) throw InputError(flag + ": cannot write into the folder " + d.string());
  };
  if (!out_dir.empty()) writable_dir("--out", out_dir);
  if (!video.empty()) {
    std::string ext = fs::path(video).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".mp4") throw InputError("--video: expected a file name ending in .mp4, got \"" + video + "\"");
    if (fs::is_directory(video)) throw InputError("--video: " + video + " is a folder");
    writable_dir("--video", fs::path(video).parent_path());
    if (render::FindFfmpeg().empty())
      throw render::RenderError("--video: ffmpeg not found; install the Debian package ffmpeg (make deps) or set MRSIM_FFMPEG");
  }
  if (!settings.view.robot.empty()) {
    bool found = model.FindUgv(settings.view.robot) >= 0;
    std::string names;
    for (const sim::UgvModel& u : model.ugvs()) names += (names.empty() ? "" : ", ") + u.def.name;
    for (const sim::UavDef& u : model.uavs()) {
      found = found || u.name == settings.view.robot;
      names += (names.empty() ? "" : ", ") + u.name;
    }
    if (!found)
      throw InputError("--view " + render::ViewSpecName(settings.view) + ": no robot \"" + settings.view.robot +
                       "\" in the world (robots: " + (names.empty() ? "none" : names) + ")");
  }
}

render::RecorderOptions RecorderOptionsOf(const FilmSettings& s, const render::RendererOptions& renderer) {
  render::RecorderOptions o;
  o.width = s.width;
  o.height = s.height;
  o.view = s.view;
  o.video.fps = s.fps;
  o.speed = s.speed;
  o.hold_s = s.hold_s;
  o.renderer = renderer;
  o.renderer.msaa_samples = std::max(o.renderer.msaa_samples, 4);  // 4x MSAA (docs/video.md "Speed")
  return o;
}

nlohmann::json VideoSummary(const std::string& video, const FilmSettings& s, int frames) {
  return {{"file", video},
          {"view", render::ViewSpecName(s.view)},
          {"width", s.width},
          {"height", s.height},
          {"fps", s.fps},
          {"speed", s.speed},
          {"hold_s", s.hold_s},
          {"frames", frames}};
}

std::string ArrivalStatus(const std::string& name, std::optional<double> t_d, bool arrived, double arrival_s,
                          double now_s) {
  char buf[128];
  auto tidy = [](double x) { return std::abs(x) < 0.005 ? 0.0 : x; };  // no "-0.00"
  if (arrived) {
    if (t_d) std::snprintf(buf, sizeof buf, "%s  arrived %.2f s, t_err %+.2f s", name.c_str(), arrival_s, tidy(*t_d - arrival_s));
    else std::snprintf(buf, sizeof buf, "%s  arrived %.2f s", name.c_str(), arrival_s);
  } else if (t_d) {
    const double left = *t_d - now_s;
    if (left >= 0) std::snprintf(buf, sizeof buf, "%s  t_d %.1f s: %.1f s to go", name.c_str(), *t_d, left);
    else std::snprintf(buf, sizeof buf, "%s  t_d %.1f s: %.1f s late", name.c_str(), *t_d, -left);
  } else {
    std::snprintf(buf, sizeof buf, "%s  on its way", name.c_str());
  }
  return buf;
}

std::vector<render::LegendEntry> TypeLegend(const sim::Model& model) {
  std::vector<int> types;
  for (const sim::UgvModel& u : model.ugvs()) types.push_back(u.def.type);
  for (const sim::UavDef& u : model.uavs()) types.push_back(u.type);
  std::sort(types.begin(), types.end());
  types.erase(std::unique(types.begin(), types.end()), types.end());
  std::vector<render::LegendEntry> out;
  for (int t : types) {
    render::LegendEntry e;
    e.text = "robot of type " + std::to_string(t);
    e.color = render::Rgba{0.3f, 0.3f, 0.3f, 1};
    e.symbol = render::LegendSymbol::kMarker;
    e.shape = render::RobotTypeShape(t);
    e.filled = false;
    out.push_back(e);
  }
  return out;
}

Film::Film(const sim::Model& model, const std::string& video, const FilmSettings& settings,
           const render::RendererOptions& renderer)
    : model_(model), settings_(settings), renderer_options_(renderer) {
  if (video.empty()) return;
  const fs::path parent = fs::path(video).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  recorder_ = std::make_unique<render::EpisodeRecorder>(model, video, RecorderOptionsOf(settings, renderer));
}

Film::~Film() = default;

void Film::Capture(double t_s, const render::SceneState& state) {
  if (recorder_) recorder_->Capture(t_s, state);
}

void Film::Snapshot(const render::SceneState& state, const std::string& path) {
  if (!still_) {
    render::RendererOptions o = renderer_options_;
    o.msaa_samples = std::max(o.msaa_samples, 4);
    still_renderer_ = std::make_unique<render::Renderer>(model_, o);
    still_ = std::make_unique<render::FrameComposer>(*still_renderer_, settings_.view, settings_.width, settings_.height);
  }
  render::WritePng(still_->Compose(state), path);
}

void Film::Finish(const render::SceneState& final_state) {
  if (recorder_) recorder_->Finish(final_state);
}

}  // namespace mrsim::experiments
