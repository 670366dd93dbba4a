// `mrsim exp visibility` end to end: PNGs, agreement.json, errors.
#include "experiments/visibility_maps.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/experiments/cli_runner.h"
#include "experiments/plan_problem.h"

namespace mrsim::experiments {
namespace {

namespace fs = std::filesystem;
using test::Mrsim;
using test::WriteTemp;

bool IsPng(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(8, '\0');
  in.read(head.data(), 8);
  return in && head == "\x89PNG\r\n\x1a\n";
}

TEST(CliExpVisibility, WritesPngsAndAgreementForTheWorldsThreats) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_vis_" + std::to_string(getpid()));
  const auto r = Mrsim("exp visibility " MRSIM_SOURCE_DIR "/worlds/urban_mesh.world --cell 0.02 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "agreement.json"));
  EXPECT_EQ(j["nx"], 150);  // 3 m arena / 0.02 m
  EXPECT_EQ(j["ny"], 150);
  ASSERT_EQ(j["threats"].size(), 3u);
  for (const auto& t : j["threats"]) {
    EXPECT_EQ(t["cells"], 150 * 150);
    EXPECT_EQ(t["agree"].get<long>() + t["disagree"].get<long>(), 150 * 150);
    EXPECT_GE(t["agreement"].get<double>(), 0.99);
    EXPECT_GT(t["visible_fraction"].get<double>(), 0.05);
    EXPECT_LT(t["visible_fraction"].get<double>(), 0.95);
  }
  EXPECT_GE(j["common"]["agreement"].get<double>(), 0.99);
  EXPECT_EQ(j["method"], "outline");
  EXPECT_GT(j["outline_segments"].get<long>(), 12 * 4);  // twelve buildings, at least four walls each
  ASSERT_EQ(j["pngs"].size(), 4u);
  for (const char* name : {"visibility_threat1.png", "visibility_threat2.png", "visibility_threat3.png",
                           "visibility_common.png"})
    EXPECT_TRUE(IsPng((dir / name).string())) << name;
  fs::remove_all(dir);
}

TEST(CliExpVisibility, ThreatsFileGivesVantagePointsAndAliveFlags) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_vis_file_" + std::to_string(getpid()));
  const std::string threats = WriteTemp("vis_threats.json", R"({"threats": [
      {"name": "a", "position": [0.3, 0.3]},
      {"name": "b", "type": 3, "position": [-0.45, -0.45], "alive": false}]})");
  const auto r = Mrsim("exp visibility " MRSIM_SOURCE_DIR "/worlds/urban13.world --cell 0.02 --threats " + threats +
                       " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "agreement.json"));
  ASSERT_EQ(j["threats"].size(), 2u);
  EXPECT_EQ(j["threats"][1]["alive"], false);
  EXPECT_EQ(j["threats"][1]["type"], 3);
  // (2.15) with b destroyed: the common map is a's map, so it hides what a cannot see.
  EXPECT_NEAR(j["common_hidden_fraction"].get<double>(), 1 - j["threats"][0]["visible_fraction"].get<double>(), 1e-12);
  EXPECT_TRUE(IsPng((dir / "visibility_a.png").string()));
  EXPECT_TRUE(IsPng((dir / "visibility_b.png").string()));
  fs::remove_all(dir);
}

TEST(CliExpVisibility, BothMethodsAgreeWithFcl) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_vis_methods_" + std::to_string(getpid()));
  nlohmann::json j[2];
  const char* methods[2] = {"outline", "sweep"};
  for (int k = 0; k < 2; ++k) {
    const auto r = Mrsim("exp visibility " MRSIM_SOURCE_DIR "/worlds/urban13.world --threats " MRSIM_SOURCE_DIR
                         "/experiments/problems/urban13_threats.json --cell 0.02 --method " +
                         std::string(methods[k]) + " --out " + (dir / methods[k]).string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find(std::string("the ") + methods[k] + " maps agree"), std::string::npos) << r.out;
    j[k] = nlohmann::json::parse(std::ifstream(dir / methods[k] / "agreement.json"));
    EXPECT_EQ(j[k]["method"], methods[k]);
    EXPECT_GE(j[k]["total"]["agreement"].get<double>(), 0.99) << methods[k];
  }
  EXPECT_EQ(j[0]["total"]["off_boundary_disagree"], 0);
  // The outline is exact up to FCL's line-of-sight capsule: it disagrees less.
  EXPECT_LT(j[0]["total"]["disagree"].get<long>(), j[1]["total"]["disagree"].get<long>());
  const auto bad = Mrsim("exp visibility " MRSIM_SOURCE_DIR "/worlds/urban13.world --method exact --out " +
                         (dir / "bad").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--method: expected outline or sweep"), std::string::npos) << bad.err;
  fs::remove_all(dir);
}

TEST(CliExpVisibility, BadInputExitsTwoWithAMessage) {
  const std::string world = MRSIM_SOURCE_DIR "/worlds/urban13.world";
  const std::string out = " --out " + ::testing::TempDir() + "/mrsim_vis_bad";
  auto r = Mrsim("exp visibility " + world + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no threats"), std::string::npos) << r.err;
  r = Mrsim("exp visibility " + world + " --cell -1" + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--cell"), std::string::npos) << r.err;
  const std::string outside = WriteTemp("vis_outside.json", R"({"threats": [{"position": [5, 0]}]})");
  r = Mrsim("exp visibility " + world + " --threats " + outside + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("outside the arena"), std::string::npos) << r.err;
  const std::string typo = WriteTemp("vis_typo.json", R"({"threats": [{"positon": [0, 0]}]})");
  r = Mrsim("exp visibility " + world + " --threats " + typo + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("threats[0].positon"), std::string::npos) << r.err;
  r = Mrsim("exp nosuch");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown experiment"), std::string::npos) << r.err;
  EXPECT_EQ(Mrsim("exp --help").code, 0);
  EXPECT_EQ(Mrsim("exp visibility --help").code, 0);
}

TEST(VisibilityThreats, LoaderChecksFields) {
  const std::string dup = WriteTemp("vis_dup.json", R"({"threats": [{"name": "t", "position": [0, 0]},
                                                                  {"name": "t", "position": [1, 0]}]})");
  EXPECT_THROW(LoadVisibilityThreats(dup), InputError);
  const std::string bad_type = WriteTemp("vis_type.json", R"({"threats": [{"type": 4, "position": [0, 0]}]})");
  EXPECT_THROW(LoadVisibilityThreats(bad_type), InputError);
  const std::string ok = WriteTemp("vis_ok.json", R"({"threats": [{"position": [0.25, -0.5], "alive": false}]})");
  const auto t = LoadVisibilityThreats(ok);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].def.name, "threat1");
  EXPECT_EQ(t[0].def.type, 1);
  EXPECT_FALSE(t[0].alive);
  EXPECT_DOUBLE_EQ(t[0].def.position_m.x(), 0.25);
  EXPECT_DOUBLE_EQ(t[0].def.position_m.y(), -0.5);
}

}  // namespace
}  // namespace mrsim::experiments
