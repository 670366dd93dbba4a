// `mrsim exp visibility WORLD --out DIR [--cell M] [--threats FILE] [--method outline|sweep]`:
// the threat visibility maps of Sect. 2.4 on the world's grid (exact outline
// shadows or the thesis's sweep), drawn like Fig. 2.7, and checked against
// exact FCL ray casting.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "experiments/cli.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "experiments/visibility_maps.h"
#include "sim/parse.h"
#include "sim/visibility_reference.h"
#include "sim/model.h"
#include "sim/world_file.h"

namespace mrsim::experiments {

namespace {

const char* kUsage =
    "usage: mrsim exp visibility WORLD [--out DIR] [--cell M] [--threats FILE] [--method outline|sweep]\n"
    "  Computes one visibility map per threat (Sect. 2.4) and the common map (2.15)\n"
    "  on the world's arena, in the plane z = 0.025 m, and compares each with exact\n"
    "  ray casting (FCL line of sight from every cell centre to the threat).\n"
    "  Writes DIR/visibility_<threat>.png, DIR/visibility_common.png (black hidden,\n"
    "  white visible) and DIR/agreement.json.\n"
    "  --out      output folder (default out/visibility)\n"
    "  --cell     grid cell size in metres (default 0.01)\n"
    "  --method   outline: exact shadows of the obstacles cut by the plane (default);\n"
    "             sweep: Algorithm 1 on the sampled distance grid, edges refined\n"
    "  --threats  JSON file {\"threats\": [{\"name\", \"type\", \"position\": [x, y], \"alive\"}]}\n"
    "             (default: the world's threats)\n"
    "  (docs/visibility.md)\n";

double Ms(std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

nlohmann::json AgreementJson(const sim::VisibilityAgreement& a) {
  return {{"cells", a.cells},
          {"agree", a.agree},
          {"agreement", a.fraction()},
          {"disagree", a.disagree},
          {"false_visible", a.false_visible},
          {"off_boundary_disagree", a.off_boundary}};
}

}  // namespace

int RunExpVisibilityCommand(const Args& args) {
  std::string world_file, out = "out/visibility", threats_file;
  VisibilityGridOptions grid;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw InputError("exp visibility: " + a + ": missing value\n" + kUsage);
      return args[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--out") {
      out = value();
    } else if (a == "--threats") {
      threats_file = value();
    } else if (a == "--method") {
      const std::string v = value();
      const auto method = VisibilityMethodFromName(v);
      if (!method) throw InputError("--method: expected outline or sweep, got \"" + v + "\"");
      grid.method = *method;
    } else if (a == "--cell") {
      const std::string v = value();
      const auto h = sim::ParseFinite(v);
      if (!h || *h < 1e-4 || *h > 1) throw InputError("--cell: expected a cell size in [0.0001, 1] m, got \"" + v + "\"");
      grid.cell_m = *h;
    } else if (!a.empty() && a[0] == '-') {
      throw InputError("exp visibility: unknown option " + a + "\n" + kUsage);
    } else if (world_file.empty()) {
      world_file = a;
    } else {
      throw InputError("exp visibility takes one WORLD, got \"" + world_file + "\" and \"" + a + "\"\n" + kUsage);
    }
  }
  if (world_file.empty()) throw InputError(std::string("exp visibility needs a WORLD file\n") + kUsage);
  const std::shared_ptr<const sim::Model> model = LoadWorldModel(world_file);
  const sim::WorldDef& world = model->def();
  const std::vector<VisibilityThreat> threats =
      threats_file.empty() ? WorldThreats(world) : LoadVisibilityThreats(threats_file);
  if (threats.empty())
    throw InputError(world_file + ": the world has no threats; give vantage points with --threats FILE\n" + kUsage);
  const double extent = (world.arena_max_m - world.arena_min_m).maxCoeff();
  if (extent / grid.cell_m > 4000)
    throw InputError("--cell: " + std::to_string(grid.cell_m) + " m gives more than 4000 cells across the arena");

  const sim::Geometry geometry(*model);
  const ThreatVisibility vis = ComputeThreatVisibility(geometry, world, threats, grid);
  const auto& layout = vis.maps[0];

  nlohmann::json per_threat = nlohmann::json::array();
  sim::VisibilityAgreement total;
  std::vector<std::uint8_t> exact_common(vis.common.size(), 0);
  planners::VisibilityMap scratch;
  for (size_t j = 0; j < threats.size(); ++j) {
    const Eigen::Vector2d p = threats[j].def.position_m.head<2>();
    const auto t0 = std::chrono::steady_clock::now();
    ComputeThreatMap(vis, p, &scratch);
    const auto t1 = std::chrono::steady_clock::now();
    const auto exact = sim::ExactVisibility(geometry, vis.layout, p, grid.z_m);
    const auto t2 = std::chrono::steady_clock::now();
    const sim::VisibilityAgreement a = sim::CompareVisibility(exact, vis.maps[j].visible, layout.nx, layout.ny);
    total += a;
    if (threats[j].alive)
      for (size_t k = 0; k < exact.size(); ++k) exact_common[k] |= exact[k];
    long visible = 0;
    for (auto v : vis.maps[j].visible) visible += v;
    nlohmann::json e = AgreementJson(a);
    e["name"] = threats[j].def.name;
    e["type"] = threats[j].def.type;
    e["position"] = {p.x(), p.y()};
    e["alive"] = threats[j].alive;
    e["visible_fraction"] = static_cast<double>(visible) / static_cast<double>(a.cells);
    e["map_ms"] = Ms(t1 - t0);
    e["exact_ms"] = Ms(t2 - t1);
    per_threat.push_back(e);
  }
  const sim::VisibilityAgreement common = sim::CompareVisibility(exact_common, vis.common, layout.nx, layout.ny);
  long hidden = 0;
  for (auto v : vis.common) hidden += v == 0;

  const auto pngs = WriteVisibilityPngs(*model, threats, vis, out);
  nlohmann::json summary = {
      {"world", world_file},
      {"method", VisibilityMethodName(grid.method)},
      {"cell_m", grid.cell_m},
      {"outline_segments", vis.outline.segments.size()},
      {"outline_discs", vis.outline.discs.size()},
      {"plane_z_m", grid.z_m},
      {"nx", layout.nx},
      {"ny", layout.ny},
      {"cells", static_cast<long>(layout.nx) * layout.ny},
      {"threats", per_threat},
      {"total", AgreementJson(total)},
      {"common", AgreementJson(common)},
      {"common_hidden_fraction", static_cast<double>(hidden) / static_cast<double>(common.cells)},
      {"pngs", pngs},
  };
  sim::WriteFileAtomic(out + "/agreement.json", summary.dump(2) + "\n");
  std::printf("%s: %d x %d cells of %.4g m, %zu threats: the %s maps agree with FCL on %.3f %% of cells "
              "(%ld disagree, %ld off shadow boundaries); common map %.3f %%\n",
              world_file.c_str(), layout.nx, layout.ny, grid.cell_m, threats.size(),
              VisibilityMethodName(grid.method), 100 * total.fraction(),
              total.disagree, total.off_boundary, 100 * common.fraction());
  return 0;
}

}  // namespace mrsim::experiments
