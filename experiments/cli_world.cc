// `mrsim world check|info|generate`.
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <set>
#include <iostream>
#include <nlohmann/json.hpp>

#include "experiments/cli.h"
#include "experiments/engagement_mission.h"
#include "experiments/run_support.h"
#include "experiments/plan_problem.h"
#include "planners/rng.h"
#include "sim/error.h"
#include "sim/geometry.h"
#include "sim/input_file.h"
#include "sim/parse.h"
#include "sim/world_file.h"
#include "sim/world_generator.h"
#include "sim/world_validate.h"

namespace mrsim::experiments {

namespace {

namespace fs = std::filesystem;

const char* kWorldUsage =
    "usage: mrsim world check FILE...      validate world (or URDF) files; one\n"
    "                                      FILE:LINE: element: message per problem\n"
    "       mrsim world info FILE          JSON summary: bounds, counts\n"
    "       mrsim world generate --seed N --size WxH --buildings K\n"
    "                            [--mesh-fraction F] -o FILE\n"
    "                                      generate an urban world (same seed, same file)\n"
    "       mrsim world generate --mission engagement --seed N [--size WxH] [--ugvs K] [--threats K]\n"
    "                            [--obstacles K] [--duration S] -o FILE\n"
    "                                      a random engagement scenario (thesis Sect. 5.5; README)\n"
    "       mrsim world render FILE -o IMAGE.png [--view V] [--size WxH] (see mrsim world render --help)\n"
    "                                      draw a world offscreen (render --help)\n"
    "The format is documented in worlds/README.md.\n";

int Check(const Args& files) {
  if (files.empty()) throw InputError(std::string("world check: missing FILE\n") + kWorldUsage);
  bool ok = true;
  for (const auto& f : files) {
    std::vector<sim::Diagnostic> warnings;
    const auto diags = sim::CheckFile(f, &warnings);
    for (const auto& d : diags) std::cerr << d.ToString() << "\n";
    for (const auto& d : warnings) std::cerr << d.ToString() << "\n";  // Warnings do not fail the check.
    ok = ok && diags.empty();
  }
  return ok ? 0 : 2;
}

int Info(const Args& args) {
  if (args.size() != 1) throw InputError(std::string("world info takes one FILE\n") + kWorldUsage);
  const sim::WorldDef def = sim::LoadWorldFile(args[0]);
  Eigen::AlignedBox3d box;
  box.setEmpty();
  std::set<std::string> models;
  for (const auto& o : def.obstacles) {
    box.extend(sim::ObstacleBounds(o));
    models.insert(o.name);
  }
  nlohmann::json j;
  j["file"] = args[0];
  j["name"] = def.name;
  j["bounds"] = {{"min", {def.arena_min_m.x(), def.arena_min_m.y()}}, {"max", {def.arena_max_m.x(), def.arena_max_m.y()}}};
  if (!box.isEmpty())
    j["obstacle_bounds"] = {{"min", {box.min().x(), box.min().y(), box.min().z()}},
                            {"max", {box.max().x(), box.max().y(), box.max().z()}}};
  else
    j["obstacle_bounds"] = nullptr;
  j["dt_s"] = def.dt_s;
  j["obstacle_models"] = models.size();
  j["obstacle_shapes"] = def.obstacles.size();
  j["obstacles"] = models.size();
  j["ugvs"] = def.ugvs.size();
  j["uavs"] = def.uavs.size();
  j["robots"] = def.ugvs.size() + def.uavs.size();
  j["threats"] = def.threats.size();
  j["rendezvous"] = def.mission.rendezvous.size();
  std::cout << j.dump(2) << "\n";
  return 0;
}

int WriteGenerated(sim::WorldDef def, const std::string& out);

int Generate(const Args& args) {
  std::optional<unsigned long long> seed;
  std::optional<std::pair<double, double>> size;
  std::optional<int> buildings;
  double mesh_fraction = 0;
  std::string out, mission;
  sim::EngagementWorldOptions eo;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw InputError(a + ": missing value");
      return args[++i];
    };
    if (a == "--seed") {
      seed = ParseSeed("--seed", value());
    } else if (a == "--size") {
      const std::string v = value();
      const auto x = v.find('x');
      const auto w = x == std::string::npos ? std::nullopt : sim::ParseFinite(std::string_view(v).substr(0, x));
      const auto h = x == std::string::npos ? std::nullopt : sim::ParseFinite(std::string_view(v).substr(x + 1));
      if (!w || !h || *w < 0.5 || *h < 0.5 || *w > 1e4 || *h > 1e4)
        throw InputError("--size: expected WxH in metres, each in [0.5, 10000], got \"" + v + "\"");
      size = {*w, *h};
    } else if (a == "--buildings") {
      const std::string v = value();
      const auto k = sim::ParseInteger(v);
      if (!k || *k < 0 || *k > 100000) throw InputError("--buildings: expected an integer in [0, 100000], got \"" + v + "\"");
      buildings = static_cast<int>(*k);
    } else if (a == "--mesh-fraction") {
      const std::string v = value();
      const auto f = sim::ParseFinite(v);
      if (!f || *f < 0 || *f > 1) throw InputError("--mesh-fraction: expected a number in [0, 1], got \"" + v + "\"");
      mesh_fraction = *f;
    } else if (a == "-o" || a == "--output") {
      out = value();
    } else if (a == "--mission") {
      mission = value();
      if (mission != "engagement") throw InputError("--mission: expected engagement, got \"" + mission + "\"");
    } else if (a == "--ugvs" || a == "--threats" || a == "--obstacles") {
      const std::string v = value();
      const auto k = sim::ParseInteger(v);
      const long max = a == "--ugvs" ? 64 : 500;
      if (!k || *k < (a == "--ugvs" ? 1 : 0) || *k > max)
        throw InputError(a + ": expected an integer in [" + (a == "--ugvs" ? "1" : "0") + ", " + std::to_string(max) +
                         "], got \"" + v + "\"");
      if (a == "--ugvs") {
        // Types (1, 1, 2, 2, 3, 3) as in Sect. 5.5, repeated.
        eo.ugv_types.clear();
        for (long i = 0; i < *k; ++i) eo.ugv_types.push_back(1 + static_cast<int>((i * 3) / std::max(3L, *k)) % 3);
      } else {
        (a == "--threats" ? eo.threats : eo.obstacles) = static_cast<int>(*k);
      }
    } else if (a == "--duration") {
      const std::string v = value();
      const auto d = sim::ParseFinite(v);
      if (!d || *d <= 0 || *d > 1e5) throw InputError("--duration: expected seconds in (0, 1e5], got \"" + v + "\"");
      eo.mission_time_s = *d;
    } else {
      throw InputError("world generate: unknown argument " + a + "\n" + kWorldUsage);
    }
  }
  if (mission == "engagement") {
    if (!seed || out.empty()) throw InputError(std::string("world generate --mission engagement needs --seed and -o\n") + kWorldUsage);
    if (size) {
      if (size->first < 1 || size->second < 1 || size->first > 100 || size->second > 100)
        throw InputError("--size: an engagement arena is 1 to 100 m per side");
      eo.width_m = size->first;
      eo.height_m = size->second;
    }
    return WriteGenerated(experiments::GenerateEngagementScenario(*seed, eo), out);
  }
  if (!seed || !size || !buildings || out.empty())
    throw InputError(std::string("world generate needs --seed, --size, --buildings and -o\n") + kWorldUsage);
  // About 700 bytes of SDF per building: refuse before generating what
  // cannot fit in a world file.
  if (static_cast<double>(*buildings) * 700.0 > static_cast<double>(sim::kMaxWorldFileBytes))
    throw InputError("--buildings: " + std::to_string(*buildings) + " buildings make a world file larger than " +
                     sim::SizeText(sim::kMaxWorldFileBytes) + " (at least 700 bytes each; at most about 95000)");
  sim::UrbanWorldOptions o;
  o.width_m = size->first;
  o.height_m = size->second;
  o.buildings = *buildings;
  o.mesh_fraction = mesh_fraction;
  const fs::path models = ModelsDir();
  for (const char* m : {"building_block.obj", "building_l.obj", "building_tower.obj"})
    o.mesh_paths.push_back((models / "meshes" / m).string());
  o.ugv_urdf_path = (models / "epuck.urdf").string();
  planners::Rng rng = planners::Rng::Derive(*seed, {0x776f726c64ULL});  // "world"
  sim::WorldDef def = sim::GenerateUrbanWorld(o, rng);
  def.name = "urban_seed" + std::to_string(*seed);
  return WriteGenerated(std::move(def), out);
}

// Writes a generated world, refusing before writing what the loader would refuse.
int WriteGenerated(sim::WorldDef def, const std::string& out) {
  const fs::path out_dir = fs::path(out).parent_path();
  const std::string text = sim::WorldToSdf(def, out_dir.empty() ? "." : out_dir.string());
  // Refuse, before writing, a world the loader would refuse.
  if (text.size() > sim::kMaxWorldFileBytes)
    throw InputError("world generate: the world would be " + std::to_string(text.size() >> 20) +
                     " MiB, more than the world-file limit of " + sim::SizeText(sim::kMaxWorldFileBytes) +
                     ": use fewer --buildings");
  std::vector<sim::Diagnostic> errors;
  def.source_file = out;
  sim::ValidateWorld(def, &errors, nullptr);
  if (!errors.empty()) throw sim::FileError(std::move(errors));
  sim::WriteFileAtomic(out, text);
  return 0;
}

}  // namespace

int RunWorldCommand(const Args& args) {
  if (args.empty()) throw InputError(std::string("world: missing subcommand\n") + kWorldUsage);
  const std::string sub = args[0];
  const Args rest(args.begin() + 1, args.end());
  if (sub == "render") return RunWorldRenderCommand(rest);
  for (const auto& a : rest)
    if (a == "--help" || a == "-h") {
      std::cout << kWorldUsage;
      return 0;
    }
  if (sub == "--help" || sub == "-h") {
    std::cout << kWorldUsage;
    return 0;
  }
  if (sub == "check") return Check(rest);
  if (sub == "info") return Info(rest);
  if (sub == "generate") return Generate(rest);
  throw InputError("world: unknown subcommand \"" + sub + "\"\n" + kWorldUsage);
}

}  // namespace mrsim::experiments
