// `mrsim world render FILE -o IMAGE.png [--view top|perspective] [--size WxH]`.
#include <iostream>
#include <string>

#include "experiments/cli.h"
#include "experiments/plan_problem.h"
#include "render/image.h"
#include "render/recorder.h"
#include "render/renderer.h"
#include "sim/parse.h"
#include "sim/world_file.h"

namespace mrsim::experiments {

namespace {

const char* kRenderUsage =
    "usage: mrsim world render FILE -o IMAGE.png [--view top|perspective] [--size WxH]\n"
    "                          [--time T] [--no-labels] [--msaa N]\n"
    "  Draws the world (obstacles, robots coloured by type, UAVs, threats with\n"
    "  attack ranges, mission markers) offscreen with OSMesa and writes a PNG.\n"
    "  --view   top (orthographic map, default) or perspective (overview)\n"
    "  --size   image size in pixels (default 800x800 top, 1024x768 perspective)\n"
    "  --time   show this time stamp [s] and move rendezvous targets to it (default: none, t = 0)\n"
    "  --msaa   anti-aliasing samples, 0 to 8 (default 4)\n"
    "  --no-labels   no robot name labels (default: labelled)\n"
    "  -o, --output  the PNG to write (required)\n";

int ParseDimension(const std::string& text, const std::string& whole) {
  const auto v = sim::ParseInteger(text);
  if (!v || *v < 16 || *v > 8192)
    throw InputError("--size: expected WxH with integers in [16, 8192], got \"" + whole + "\"");
  return static_cast<int>(*v);
}

}  // namespace

int RunWorldRenderCommand(const Args& args) {
  std::string file, out;
  render::ViewKind view = render::ViewKind::kTop;
  int width = 0, height = 0;
  double time_s = std::numeric_limits<double>::quiet_NaN();
  render::RendererOptions options;
  options.msaa_samples = 4;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw InputError("world render: " + a + ": missing value");
      return args[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << kRenderUsage;
      return 0;
    } else if (a == "-o" || a == "--output") {
      out = value();
    } else if (a == "--view") {
      const std::string v = value();
      if (v == "top") view = render::ViewKind::kTop;
      else if (v == "perspective") view = render::ViewKind::kPerspective;
      else throw InputError("--view: expected top or perspective, got \"" + v + "\"");
    } else if (a == "--size") {
      const std::string v = value();
      const auto x = v.find('x');
      if (x == std::string::npos) throw InputError("--size: expected WxH, got \"" + v + "\"");
      width = ParseDimension(v.substr(0, x), v);
      height = ParseDimension(v.substr(x + 1), v);
    } else if (a == "--time") {
      const std::string v = value();
      const auto t = sim::ParseFinite(v);
      if (!t || *t < 0) throw InputError("--time: expected a non-negative number of seconds, got \"" + v + "\"");
      time_s = *t;
    } else if (a == "--msaa") {
      const std::string v = value();
      const auto n = sim::ParseInteger(v);
      if (!n || *n < 0 || *n > 8) throw InputError("--msaa: expected an integer in [0, 8], got \"" + v + "\"");
      options.msaa_samples = static_cast<int>(*n);
    } else if (a == "--no-labels") {
      options.robot_labels = false;
    } else if (!a.empty() && a[0] == '-') {
      throw InputError("world render: unknown option " + a + "\n" + kRenderUsage);
    } else if (file.empty()) {
      file = a;
    } else {
      throw InputError("world render takes one FILE, got \"" + file + "\" and \"" + a + "\"\n" + kRenderUsage);
    }
  }
  if (file.empty() || out.empty()) throw InputError(std::string("world render needs FILE and -o IMAGE.png\n") + kRenderUsage);
  if (width == 0) {
    width = view == render::ViewKind::kTop ? 800 : 1024;
    height = view == render::ViewKind::kTop ? 800 : 768;
  }
  const sim::WorldDef def = sim::LoadWorldFile(file);
  render::Renderer renderer(def, options);
  const render::Camera camera =
      view == render::ViewKind::kTop ? renderer.TopView() : renderer.PerspectiveView(static_cast<double>(width) / height);
  render::SceneState state;
  state.time_s = time_s;
  render::WritePng(renderer.Render(camera, state, width, height), out);
  return 0;
}

}  // namespace mrsim::experiments
