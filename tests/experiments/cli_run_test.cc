#include "experiments/cli.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace mrsim::experiments {
namespace {

namespace fs = std::filesystem;

int Mrsim(const std::string& args) {
  const std::string cmd = std::string(MRSIM_BINARY_DIR) + "/mrsim " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }

TEST(CliRun, WritesSummaryAndTrajectoryAndRepeatsWithTheSameSeed) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_run_" + std::to_string(getpid()));
  const std::string world = MRSIM_SOURCE_DIR "/worlds/rendezvous.world";
  ASSERT_EQ(Mrsim("run " + world + " --physics kinematic --seed 3 --out " + (dir / "a").string()), 0);
  ASSERT_EQ(Mrsim("run " + world + " --physics kinematic --seed 3 --out " + (dir / "b").string()), 0);
  nlohmann::json a = ReadJson(dir / "a" / "summary.json"), b = ReadJson(dir / "b" / "summary.json");
  ASSERT_EQ(a["robots"].size(), 3u);
  for (const auto& r : a["robots"]) {
    for (const char* key : {"name", "arrival_time_s", "t_err_planned_s", "t_err_executed_s", "heading_err_planned_deg",
                            "heading_err_executed_deg", "min_clearance_m", "min_robot_distance_m", "collisions",
                            "path_length_m", "plan_time_ms"})
      EXPECT_TRUE(r.contains(key)) << key;
    EXPECT_GT(r["path_length_m"].get<double>(), 0.1);
  }
  EXPECT_EQ(a["physics"], "kinematic");
  EXPECT_EQ(a["seed"], 3);
  // Same seed, same summary (apart from wall-clock measurements).
  for (auto* j : {&a, &b}) {
    j->erase("wall_time_s");
    j->erase("real_time_factor");
    for (auto& r : (*j)["robots"]) r.erase("plan_time_ms");
  }
  EXPECT_EQ(a, b);
  std::ifstream csv(dir / "a" / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,robot,x,y,theta,v,w,x_d,y_d,theta_d");
  fs::remove_all(dir);
}

TEST(CliRun, BadArgumentsExitTwo) {
  EXPECT_EQ(Mrsim("run"), 2);
  EXPECT_EQ(Mrsim("run /nonexistent.world"), 2);
  EXPECT_EQ(Mrsim("run " MRSIM_SOURCE_DIR "/worlds/rendezvous.world --physics ode"), 2);
  // urban_mesh's target moves: not run by `mrsim run` yet, a clear exit 2.
  EXPECT_EQ(Mrsim("run " MRSIM_SOURCE_DIR "/worlds/urban_mesh.world --physics kinematic --out /tmp/mrsim_bad_run"), 2);
}

}  // namespace
}  // namespace mrsim::experiments
