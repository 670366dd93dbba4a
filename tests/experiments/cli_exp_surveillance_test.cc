// `mrsim exp surveillance`: outputs, replay with the same seed, bad input exit 2.
#include "experiments/cli.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "tests/experiments/cli_runner.h"

namespace mrsim::experiments {
namespace {

namespace fs = std::filesystem;
using test::Mrsim;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(CliExpSurveillance, WritesStatisticsAndMapsAndReplaysWithTheSameSeed) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_surv_" + std::to_string(getpid()));
  const std::string world = MRSIM_SOURCE_DIR "/worlds/surveillance.world";
  const auto a = Mrsim("exp surveillance " + world + " --duration 20 --seed 5 --out " + (dir / "a").string());
  ASSERT_EQ(a.code, 0) << a.err;
  const auto b = Mrsim("exp surveillance " + world + " --duration 20 --seed 5 --out " + (dir / "b").string());
  ASSERT_EQ(b.code, 0) << b.err;
  const nlohmann::json s = nlohmann::json::parse(Slurp(dir / "a" / "summary.json"));
  const auto& d = s["detection"];
  EXPECT_EQ(d["true_threats"], 20);
  EXPECT_EQ(d["detected"].get<int>() + d["missed"].get<int>(), 20);
  EXPECT_GT(d["detected"].get<int>(), 0);
  EXPECT_EQ(s["uavs"].size(), 2u);
  EXPECT_NEAR(s["threat_map"]["sum"].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(s["threat_map"]["updates"], 20);
  for (const char* f : {"uav_track.csv", "threat_map_t020.png", "camera_uav1_t020.png", "camera_uav2_t020.png"})
    EXPECT_TRUE(fs::exists(dir / "a" / f)) << f;
  // The files agree with the summary and with each other: one detections.csv
  // row per detection, its `truth` column (threat index, -1 a false alarm)
  // counted per threat in threats.csv.
  const auto detections = test::ReadCsv(dir / "a" / "detections.csv");
  const auto threats = test::ReadCsv(dir / "a" / "threats.csv");
  ASSERT_EQ(threats.size(), 20u);
  EXPECT_EQ(static_cast<int>(detections.size()), d["detections_total"].get<int>());
  std::vector<int> per_threat(20, 0);
  int false_alarms = 0;
  for (const auto& row : detections) {
    const int truth = std::stoi(row.at("truth"));
    if (truth < 0) ++false_alarms;
    else ++per_threat.at(truth);
  }
  EXPECT_EQ(false_alarms, d["false_detections"].get<int>());
  int detected = 0;
  for (size_t k = 0; k < threats.size(); ++k) {
    EXPECT_EQ(std::stoi(threats[k].at("detections")), per_threat[k]) << threats[k].at("name");
    EXPECT_EQ(threats[k].at("detected") == "1", per_threat[k] > 0) << threats[k].at("name");
    detected += threats[k].at("detected") == "1";
  }
  EXPECT_EQ(detected, d["detected"].get<int>());
  // The threat map after the last update: grid rows x cols, normalised (2.11),
  // its largest cell the summary's max (6 significant digits in the CSV).
  std::ifstream map_csv(dir / "a" / "threat_map_t020.csv");
  std::string line;
  int rows = 0;
  double sum = 0, max = 0;
  while (std::getline(map_csv, line)) {
    std::istringstream cells(line);
    std::string cell;
    int cols = 0;
    while (std::getline(cells, cell, ',')) {
      const double p = std::strtod(cell.c_str(), nullptr);  // subnormal cells: no out_of_range
      EXPECT_GE(p, 0.0);
      sum += p;
      max = std::max(max, p);
      ++cols;
    }
    EXPECT_EQ(cols, s["grid"]["cols"].get<int>());
    ++rows;
  }
  EXPECT_EQ(rows, s["grid"]["rows"].get<int>());
  EXPECT_NEAR(sum, 1.0, 1e-5);
  EXPECT_NEAR(max, s["threat_map"]["max"].get<double>(), 1e-5 * max);
  // Same seed: the same detections, row for row.
  EXPECT_EQ(Slurp(dir / "a" / "detections.csv"), Slurp(dir / "b" / "detections.csv"));
  EXPECT_EQ(Slurp(dir / "a" / "threats.csv"), Slurp(dir / "b" / "threats.csv"));
  fs::remove_all(dir);
}

TEST(CliExpSurveillance, BadInputExitsTwo) {
  EXPECT_EQ(Mrsim("exp").code, 2);
  EXPECT_EQ(Mrsim("exp nosuch").code, 2);
  EXPECT_EQ(Mrsim("exp surveillance").code, 2);
  EXPECT_EQ(Mrsim("exp surveillance " MRSIM_SOURCE_DIR "/worlds/surveillance.world --grid 0x5").code, 2);
  EXPECT_EQ(Mrsim("exp surveillance " MRSIM_SOURCE_DIR "/worlds/surveillance.world --duration -1").code, 2);
  // A world without UAVs.
  const auto r = Mrsim("exp surveillance " MRSIM_SOURCE_DIR "/worlds/urban13.world --duration 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no UAVs"), std::string::npos) << r.err;
  // A camera value out of range: file:line in the message.
  const std::string bad = test::WriteTemp(
      "bad_camera.world",
      "<?xml version=\"1.0\"?>\n<sdf version=\"1.9\" xmlns:mrsim=\"https://mrsim.dev/sdf/1\">\n<world name=\"w\">\n"
      "<include><uri>" MRSIM_SOURCE_DIR "/models/quadrotor.urdf</uri><name>u</name>\n"
      "<mrsim:uav><mrsim:waypoint>0.5 0.5</mrsim:waypoint><mrsim:camera>\n"
      "<mrsim:fov>4</mrsim:fov></mrsim:camera></mrsim:uav></include>\n</world>\n</sdf>\n");
  const auto c = Mrsim("exp surveillance " + bad);
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("bad_camera.world:6: <mrsim:camera><mrsim:fov>"), std::string::npos) << c.err;
}

}  // namespace
}  // namespace mrsim::experiments
