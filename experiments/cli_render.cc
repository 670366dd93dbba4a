// `mrsim world render FILE -o IMAGE.png [--view V] [--size WxH]`.
#include <iostream>
#include <string>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/film.h"
#include "experiments/plan_problem.h"
#include "render/image.h"
#include "render/recorder.h"
#include "render/renderer.h"
#include "sim/model.h"
#include "sim/parse.h"

namespace mrsim::experiments {

namespace {

const char* kRenderUsage =
    "usage: mrsim world render FILE -o IMAGE.png [--view V] [--size WxH] [--time T] [--no-labels] [--msaa N]\n"
    "  Draws the world (obstacles, robots in their colours with their type's outline, UAVs,\n"
    "  threats with attack ranges, mission markers) offscreen with OSMesa and writes a PNG.\n"
    "  --view   top (orthographic map, default), perspective (overview), chase:ROBOT (behind\n"
    "           ROBOT), split or split:ROBOT (top view and a 3-D view side by side); docs/video.md\n"
    "  --size   image size WxH in pixels, 16..8192 each (default 800x800 top, 1024x768\n"
    "           perspective, 1280x720 chase and split)\n"
    "  --time   show this time stamp [s] and move rendezvous targets to it (default: none, t = 0)\n"
    "  --msaa   anti-aliasing samples, 0 to 8 (default 4)\n"
    "  --no-labels   no robot name labels (default: labelled)\n"
    "  -o, --output  the PNG to write (required)\n";

}  // namespace

int RunWorldRenderCommand(const Args& args) {
  std::string file, out;
  FilmSettings view;
  double time_s = std::numeric_limits<double>::quiet_NaN();
  render::RendererOptions options;
  options.msaa_samples = 4;
  ArgCursor cur(args, kRenderUsage);
  while (cur.Next()) {
    const std::string& a = cur.arg();
    if (a == "-o" || a == "--output") {
      out = cur.Value();
    } else if (ParseViewFlag(cur, &view)) {
    } else if (a == "--time") {
      const std::string v = cur.Value();
      const auto t = sim::ParseFinite(v);
      if (!t || *t < 0) throw InputError("--time: expected a non-negative number of seconds, got \"" + v + "\"");
      time_s = *t;
    } else if (a == "--msaa") {
      const std::string v = cur.Value();
      const auto n = sim::ParseInteger(v);
      if (!n || *n < 0 || *n > 8) throw InputError("--msaa: expected an integer in [0, 8], got \"" + v + "\"");
      options.msaa_samples = static_cast<int>(*n);
    } else if (a == "--no-labels") {
      options.robot_labels = false;
    } else {
      cur.Positional(&file, "world render", "FILE");
    }
  }
  if (file.empty() || out.empty()) throw InputError(std::string("world render needs FILE and -o IMAGE.png\n") + kRenderUsage);
  if (!view.size_given) {
    const bool top = view.view.kind == render::ViewKind::kTop, persp = view.view.kind == render::ViewKind::kPerspective;
    view.width = top ? 800 : persp ? 1024 : 1280;
    view.height = top ? 800 : persp ? 768 : 720;
  }
  const std::shared_ptr<const sim::Model> model = sim::Model::Load(file);
  CheckFilmOutputs("", "", view, *model);
  render::Renderer renderer(*model, options);
  render::FrameComposer composer(renderer, view.view, view.width, view.height);
  render::SceneState state;
  state.time_s = time_s;
  render::WritePng(composer.Compose(state), out);
  return 0;
}

}  // namespace mrsim::experiments
