#include "sim/world_generator.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sim/geometry.h"
#include "sim/world_file.h"

namespace mrsim::sim {
namespace {

namespace fs = std::filesystem;

UrbanWorldOptions Options(int k, double f) {
  UrbanWorldOptions o;
  o.width_m = 4;
  o.height_m = 3;
  o.buildings = k;
  o.mesh_fraction = f;
  for (const char* m : {"building_block.obj", "building_l.obj", "building_tower.obj"})
    o.mesh_paths.push_back((fs::path(MRSIM_SOURCE_DIR) / "models" / "meshes" / m).string());
  o.ugv_urdf_path = MRSIM_SOURCE_DIR "/models/epuck.urdf";
  return o;
}

std::string Generate(std::uint64_t seed, const std::string& dir) {
  planners::Rng rng(seed);
  return WorldToSdf(GenerateUrbanWorld(Options(20, 0.3), rng), dir);
}

TEST(WorldGenerator, SameSeedSameFile) {
  const std::string dir = fs::temp_directory_path().string();
  EXPECT_EQ(Generate(7, dir), Generate(7, dir));
  EXPECT_NE(Generate(7, dir), Generate(8, dir));
}

TEST(WorldGenerator, EveryGeneratedWorldPassesCheck) {
  const fs::path dir = fs::temp_directory_path() / "mrsim_gen";
  fs::create_directories(dir);
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    std::string file = std::to_string(seed);
    file.append(".world");
    const std::string path = (dir / file).string();
    WriteFileAtomic(path, Generate(seed, dir.string()));
    const auto diags = CheckFile(path);
    EXPECT_TRUE(diags.empty()) << seed << ": " << (diags.empty() ? std::string() : diags[0].ToString());
  }
}

TEST(WorldGenerator, KeepsStreetsAndTheStartFree) {
  planners::Rng rng(3);
  const WorldDef def = GenerateUrbanWorld(Options(20, 0.5), rng);
  ASSERT_EQ(def.obstacles.size(), 20u);
  int meshes = 0;
  for (const auto& o : def.obstacles) meshes += o.shape == ShapeKind::kMesh;
  EXPECT_GT(meshes, 2);
  EXPECT_LT(meshes, 18);
  const Geometry g(def);
  // The outer street (0.3 m wide) is free along its middle line at robot height.
  EXPECT_GT(g.SignedDistance({-1.85, 0, 0.02}), 0.1);
  EXPECT_GT(g.SignedDistance({0, 1.35, 0.02}), 0.1);
  EXPECT_TRUE(g.LineOfSight({-1.85, -1.35, 0.02}, {1.85, -1.35, 0.02}));
}

TEST(WorldGenerator, RejectsImpossibleRequests) {
  planners::Rng rng(1);
  EXPECT_THROW(GenerateUrbanWorld(Options(100000, 0), rng), SimError);
  EXPECT_THROW(GenerateUrbanWorld(Options(5, 1.5), rng), SimError);
}

}  // namespace
}  // namespace mrsim::sim
