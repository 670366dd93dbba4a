#include "experiments/visibility_maps.h"

#include <cctype>
#include <filesystem>
#include <set>

#include "experiments/json_input.h"
#include "experiments/plan_problem.h"
#include "render/image.h"
#include "render/renderer.h"

namespace mrsim::experiments {

std::vector<VisibilityThreat> WorldThreats(const sim::WorldDef& world) {
  std::vector<VisibilityThreat> out;
  for (const auto& t : world.threats) out.push_back({t, true});
  return out;
}

std::vector<VisibilityThreat> LoadVisibilityThreats(const std::string& path) {
  const nlohmann::json j = ParseJsonText(ReadTextFile(path), path);
  const Reader r(path);
  if (!j.is_object()) r.Fail("(top level)", "expected an object with \"threats\"");
  r.OnlyKeys(j, {"threats", "comment"}, "");
  const auto& list = r.Required(j, "threats");
  if (!list.is_array() || list.empty()) r.Fail("threats", "expected a non-empty array");
  std::vector<VisibilityThreat> out;
  std::set<std::string> names;
  for (size_t k = 0; k < list.size(); ++k) {
    const std::string where = "threats[" + std::to_string(k) + "]";
    const auto& t = list[k];
    if (!t.is_object()) r.Fail(where, "expected an object");
    r.OnlyKeys(t, {"name", "type", "position", "alive"}, where + ".");
    VisibilityThreat v;
    v.def.name = "threat" + std::to_string(k + 1);
    if (t.contains("name")) {
      if (!t["name"].is_string() || t["name"].get<std::string>().empty()) r.Fail(where + ".name", "expected a non-empty string");
      v.def.name = t["name"].get<std::string>();
    }
    if (!names.insert(v.def.name).second) r.Fail(where + ".name", "duplicate threat name \"" + v.def.name + "\"");
    if (t.contains("type")) {
      v.def.type = r.Integer(t["type"], where + ".type", 1);
      if (v.def.type > 3) r.Fail(where + ".type", "expected 1, 2 or 3");
    }
    const Eigen::Vector2d p = r.Point(r.Required(t, "position"), where + ".position");
    v.def.position_m = Eigen::Vector3d(p.x(), p.y(), 0);
    v.def.source = {path, 0};
    if (t.contains("alive")) {
      if (!t["alive"].is_boolean()) r.Fail(where + ".alive", "expected true or false");
      v.alive = t["alive"].get<bool>();
    }
    out.push_back(std::move(v));
  }
  return out;
}

const char* VisibilityMethodName(VisibilityMethod method) {
  return method == VisibilityMethod::kOutline ? "outline" : "sweep";
}

std::optional<VisibilityMethod> VisibilityMethodFromName(std::string_view name) {
  for (const VisibilityMethod m : {VisibilityMethod::kOutline, VisibilityMethod::kSweep})
    if (name == VisibilityMethodName(m)) return m;
  return std::nullopt;
}

void ComputeThreatMap(const ThreatVisibility& vis, const Eigen::Vector2d& vantage_m, planners::VisibilityMap* out) {
  if (vis.method == VisibilityMethod::kOutline)
    planners::ComputeOutlineVisibility(vis.outline, vis.layout, vantage_m, out);
  else if (vis.sdf)
    planners::ComputeVisibility(*vis.sdf, vantage_m, out);
  else
    throw InputError("visibility maps: the sweep needs the sampled distance grid");
}

ThreatVisibility ComputeThreatVisibility(const sim::Geometry& geometry, const sim::WorldDef& world,
                                         const std::vector<VisibilityThreat>& threats,
                                         const VisibilityGridOptions& options) {
  if (threats.empty()) throw InputError("visibility maps: no threats (the world has none; give a threats file)");
  for (const auto& t : threats) {
    const Eigen::Vector2d p = t.def.position_m.head<2>();
    if (!p.allFinite() || (p.array() < world.arena_min_m.array()).any() || (p.array() > world.arena_max_m.array()).any())
      throw InputError((t.def.source.file.empty() ? world.source_file : t.def.source.file) + ": threat \"" +
                       t.def.name + "\" at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) +
                       ") is outside the arena");
  }
  ThreatVisibility out;
  out.layout = planners::CoveringLayout(world.arena_min_m, world.arena_max_m, options.cell_m);
  if (options.method == VisibilityMethod::kSweep)
    out.sdf = geometry.SampleSdf2d(world.arena_min_m, world.arena_max_m, options.cell_m, options.z_m, 0.06);
  out.outline = geometry.Outline(options.z_m);
  out.method = options.method;
  out.maps.resize(threats.size());
  for (size_t j = 0; j < threats.size(); ++j) {
    ComputeThreatMap(out, threats[j].def.position_m.head<2>(), &out.maps[j]);
    std::vector<int>().swap(out.maps[j].work);  // the kept maps need no scratch (4 bytes a cell)
    out.alive.push_back(threats[j].alive ? 1 : 0);
  }
  planners::CommonVisibility(out.maps, out.alive, &out.common);
  return out;
}

namespace {

// A file-name-safe version of a threat name.
std::string FileStem(const std::string& name) {
  std::string s = name;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) c = '_';
  return s;
}

render::ScalarGrid MapGrid(const planners::VisibilityMap& layout, const std::vector<std::uint8_t>& visible) {
  render::ScalarGrid g;
  g.min_m = layout.origin_m;
  g.max_m = layout.origin_m + layout.cell_m * Eigen::Vector2d(layout.nx, layout.ny);
  g.nx = layout.nx;
  g.ny = layout.ny;
  g.values.assign(visible.begin(), visible.end());
  g.lo = 0;
  g.hi = 1;
  g.colormap = render::ColorMapKind::kGray;  // Fig. 2.7: black invisible, white visible
  g.alpha = 1;
  g.color_bar = false;
  return g;
}

}  // namespace

std::vector<std::string> WriteVisibilityPngs(const sim::Model& model, const std::vector<VisibilityThreat>& threats,
                                             const ThreatVisibility& maps, const std::string& dir, int size_px) {
  const sim::WorldDef& world = model.def();
  if (maps.maps.size() != threats.size())
    throw InputError("WriteVisibilityPngs: " + std::to_string(threats.size()) + " threats but " +
                     std::to_string(maps.maps.size()) + " maps");
  // Draw the given threats in place of the world's; robots are left out.
  sim::WorldDef scene = world;
  scene.ugvs.clear();
  scene.uavs.clear();
  scene.threats.clear();
  for (const auto& t : threats) scene.threats.push_back(t.def);
  scene.mission.rendezvous.clear();
  scene.mission.arrivals.clear();
  render::RendererOptions ro;
  ro.msaa_samples = 4;
  ro.threat_ranges = false;
  ro.mission = false;
  ro.grid = false;
  render::Renderer renderer(*sim::Model::Compile(scene, model.assets()), ro);
  const render::Camera camera = renderer.TopView();
  std::filesystem::create_directories(dir);
  render::SceneState base;
  for (const auto& t : threats)
    if (!t.alive) base.destroyed.push_back(t.def.name);
  std::vector<std::string> written;
  std::set<std::string> stems = {"common"};
  auto write = [&](const render::SceneState& s, const std::string& stem) {
    const std::string path = dir + "/visibility_" + stem + ".png";
    render::WritePng(renderer.Render(camera, s, size_px, size_px), path);
    written.push_back(path);
  };
  for (size_t j = 0; j < threats.size(); ++j) {
    render::SceneState s = base;
    s.grids.push_back(MapGrid(maps.maps[j], maps.maps[j].visible));
    render::Circle ring;
    ring.center_m = threats[j].def.position_m;
    ring.radius_m = 2.5 * maps.layout.cell_m;
    ring.color = {0.9f, 0.1f, 0.1f, 1};
    ring.width_px = 3;
    s.circles.push_back(ring);
    render::Label label;
    label.p_m = threats[j].def.position_m;
    label.text = threats[j].def.name + (threats[j].alive ? "" : " (destroyed)");
    s.labels.push_back(label);
    std::string stem = FileStem(threats[j].def.name);
    if (!stems.insert(stem).second) {
      stem += '_';
      stem += std::to_string(j + 1);
    }
    stems.insert(stem);
    write(s, stem);
  }
  render::SceneState s = base;
  s.grids.push_back(MapGrid(maps.maps[0], maps.common));
  write(s, "common");
  return written;
}

std::vector<std::string> WriteVisibilityPngs(const sim::Model& model, const std::vector<VisibilityThreat>& threats,
                                             const std::string& dir, const VisibilityGridOptions& options) {
  const sim::Geometry geometry(model);
  return WriteVisibilityPngs(model, threats, ComputeThreatVisibility(geometry, model.def(), threats, options), dir);
}

}  // namespace mrsim::experiments
