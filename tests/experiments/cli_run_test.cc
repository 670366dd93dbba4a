#include "experiments/cli.h"

#include "sim/assets.h"
#include "sim/geometry.h"
#include "sim/world_file.h"
#include "tests/experiments/cli_runner.h"

#include "cli_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <vector>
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

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string v;
  while (std::getline(ss, v, ',')) out.push_back(v);
  return out;
}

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
  EXPECT_EQ(a["success"], true);  // exit 0: every robot arrived without a collision
  for (const auto& r : a["robots"]) EXPECT_TRUE(r["failure"].is_null()) << r["failure"];
  EXPECT_EQ(a["refine_pairs"], true);
  ASSERT_EQ(Mrsim("run " + world + " --physics kinematic --seed 3 --no-refine-pairs --out " + (dir / "c").string()), 0);
  EXPECT_EQ(ReadJson(dir / "c" / "summary.json")["refine_pairs"], false);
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

// The demo's claims (docs/rendezvous.md, make demo): in Bullet, seed 1, every robot
// arrives collision-free with |t_err| <= 0.1 s and heading error <= 3 deg
// (with the pair refinement; without it ugv2 is 0.33 s late on this seed);
// the closest approach recomputed from trajectory.csv agrees with the
// summary and never brings two 7 cm bodies into contact.
TEST(CliRun, DemoRendezvousInBulletMeetsTheArrivalTolerances) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_run_bullet_" + std::to_string(getpid()));
  ASSERT_EQ(Mrsim("run " MRSIM_SOURCE_DIR "/worlds/rendezvous.world --seed 1 --out " + dir.string()), 0);
  const nlohmann::json s = ReadJson(dir / "summary.json");
  EXPECT_EQ(s["physics"], "bullet");
  EXPECT_EQ(s["refine_pairs"], true);
  EXPECT_EQ(s["planning_order_searched"], true);  // 3 robots: every order tried
  ASSERT_EQ(s["robots"].size(), 3u);
  double min_distance_summary = INFINITY;
  for (const auto& r : s["robots"]) {
    ASSERT_FALSE(r["arrival_time_s"].is_null()) << r["name"];
    EXPECT_EQ(r["collisions"], 0) << r["name"];
    EXPECT_LE(std::abs(r["t_err_executed_s"].get<double>()), 0.1) << r["name"];
    EXPECT_LE(r["heading_err_executed_deg"].get<double>(), 3.0) << r["name"];
    min_distance_summary = std::min(min_distance_summary, r["min_robot_distance_m"].get<double>());
  }
  // Closest approach from the trajectory rows (t, robot, x, y, ...).
  std::ifstream csv(dir / "trajectory.csv");
  std::string line;
  std::getline(csv, line);
  std::map<std::string, std::vector<std::pair<double, double>>> at_time;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    std::string t, name, x, y;
    std::getline(ss, t, ',');
    std::getline(ss, name, ',');
    std::getline(ss, x, ',');
    std::getline(ss, y, ',');
    at_time[t].emplace_back(std::stod(x), std::stod(y));
  }
  double min_distance_csv = INFINITY;
  for (const auto& [t, pts] : at_time) {
    ASSERT_EQ(pts.size(), 3u) << t;
    for (size_t i = 0; i < 3; ++i)
      for (size_t j = i + 1; j < 3; ++j)
        min_distance_csv = std::min(min_distance_csv, std::hypot(pts[i].first - pts[j].first, pts[i].second - pts[j].second));
  }
  EXPECT_GT(min_distance_csv, 0.07);  // e-puck diameter
  EXPECT_NEAR(min_distance_csv, min_distance_summary, 0.01);  // the summary also sees physics steps between rows
  fs::remove_all(dir);
}

// Five robots: more than the planning-order search covers (4), so the team
// plans in name order, and the run says so on stderr and in summary.json.
TEST(CliRun, FiveRobotsArePlannedInNameOrderAndTheRunSaysSo) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_run_five_" + std::to_string(getpid()));
  const fs::path err = dir.string() + ".err";
  const std::string cmd = std::string(MRSIM_BINARY_DIR) + "/mrsim run " MRSIM_SOURCE_DIR
                          "/tests/testdata/rendezvous_five.world --physics kinematic --out " + dir.string() +
                          " > /dev/null 2> " + err.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::stringstream note;
  note << std::ifstream(err).rdbuf();
  EXPECT_NE(note.str().find("5 robots: the planning-order search covers teams of up to 4 robots"), std::string::npos)
      << note.str();
  const nlohmann::json s = ReadJson(dir / "summary.json");
  EXPECT_EQ(s["planning_order_searched"], false);
  EXPECT_EQ(s["planning_order"], nlohmann::json({"ugv1", "ugv2", "ugv3", "ugv4", "ugv5"}));
  ASSERT_EQ(s["robots"].size(), 5u);
  fs::remove_all(dir);
  fs::remove(err);
}

// A world whose target moves runs the GPP/LPP loop (Sect. 4.3.2).
TEST(CliRun, MovingTargetWorldRunsTheGlobalLocalPlanner) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_run_moving_" + std::to_string(getpid()));
  ASSERT_EQ(Mrsim("run " MRSIM_SOURCE_DIR "/worlds/rendezvous_moving.world --physics kinematic --seed 1 --out " +
                  dir.string()),
            0);
  const nlohmann::json s = ReadJson(dir / "summary.json");
  ASSERT_EQ(s["robots"].size(), 3u);
  EXPECT_GT(s["planning_steps"].get<int>(), 10);
  for (const auto& r : s["robots"]) EXPECT_EQ(r["collisions"], 0) << r["name"];
  fs::remove_all(dir);
}

// A mission that fails still writes its outputs, says why per robot, and exits 1.
TEST(CliRun, AMissionCutShortExitsOneWithTheReasons) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_run_short_" + std::to_string(getpid()));
  ASSERT_EQ(Mrsim("run " MRSIM_SOURCE_DIR "/worlds/rendezvous.world --physics kinematic --seed 1 --duration 5 --out " +
                  dir.string()),
            1);
  const nlohmann::json s = ReadJson(dir / "summary.json");
  EXPECT_EQ(s["success"], false);
  EXPECT_DOUBLE_EQ(s["duration_s"].get<double>(), 5.0);
  EXPECT_LE(s["sim_time_s"].get<double>(), 5.0 + 1e-9);
  ASSERT_EQ(s["robots"].size(), 3u);
  for (const auto& r : s["robots"]) {
    EXPECT_TRUE(r["arrival_time_s"].is_null());
    EXPECT_EQ(r["success"], false);
    EXPECT_NE(r["failure"].get<std::string>().find("did not arrive within the mission's 5.0 s"), std::string::npos)
        << r["failure"];
  }
  EXPECT_TRUE(fs::exists(dir / "trajectory.csv"));
  fs::remove_all(dir);
}

// A snapshot after the mission's end could never be taken: exit 2 before
// anything is planned or written, naming the time and the end, on each kind
// of mission (stationary and moving-target rendezvous, engagement).
TEST(CliRun, SnapshotsAfterTheEndAreRefused) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_run_snap_" + std::to_string(getpid()));
  fs::remove_all(dir);
  struct Case {
    std::string world, end;
  };
  for (const Case& c : {Case{"rendezvous.world", "34.5"}, Case{"rendezvous_moving.world", ""},
                        Case{"engagement.world", ""}}) {
    const test::CliRun r = test::Mrsim("run " MRSIM_SOURCE_DIR "/worlds/" + c.world +
                                       " --physics kinematic --snapshots 0,5000 --out " + dir.string());
    EXPECT_EQ(r.code, 2) << c.world << "\n" << r.err;
    EXPECT_NE(r.err.find("--snapshots: 5000 s is after the end of the mission at " + c.end), std::string::npos)
        << c.world << "\n" << r.err;
    EXPECT_TRUE(!fs::exists(dir) || fs::is_empty(dir)) << c.world << ": something was written";
    fs::remove_all(dir);
  }
  // Within the mission they are taken: --duration moves the end.
  const test::CliRun ok = test::Mrsim("run " MRSIM_SOURCE_DIR "/worlds/rendezvous.world --physics kinematic --duration 2 "
                                      "--snapshots 0,2 --out " + dir.string());
  EXPECT_EQ(ok.code, 1) << ok.err;  // cut short: nobody arrives in 2 s
  EXPECT_TRUE(fs::exists(dir / "snapshot_t000.0.png"));
  EXPECT_TRUE(fs::exists(dir / "snapshot_t002.0.png"));
  fs::remove_all(dir);
}

// Every shipped world that `mrsim run` runs keeps each robot's body (the
// e-puck's 35 mm radius, sim::RobotShape) inside the arena at every row of
// trajectory.csv (kinematic physics, seed 1).
TEST(CliRun, EveryRobotOfEveryShippedWorldStaysInsideItsArena) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_run_arena_" + std::to_string(getpid()));
  const double body = sim::RobotShape{}.radius_m;
  int ran = 0;
  for (const auto& e : fs::directory_iterator(MRSIM_SOURCE_DIR "/worlds")) {
    if (e.path().extension() != ".world") continue;
    const sim::WorldDef def = sim::LoadWorldFile(e.path().string());
    if (def.ugvs.empty()) continue;  // nothing drives (`mrsim run` refuses it)
    const fs::path out = dir / e.path().stem();
    const int rc = Mrsim("run " + e.path().string() + " --physics kinematic --seed 1 --out " + out.string());
    ASSERT_TRUE(rc == 0 || rc == 1) << e.path() << " exit " << rc;
    ++ran;
    std::ifstream csv(out / "trajectory.csv");
    std::string line;
    std::getline(csv, line);
    const std::vector<std::string> header = SplitCsv(line);
    const auto col = [&](const std::string& name) {
      for (size_t k = 0; k < header.size(); ++k)
        if (header[k] == name) return static_cast<int>(k);
      ADD_FAILURE() << e.path() << ": no column " << name;
      return 0;
    };
    const int cx = col("x"), cy = col("y");
    int rows = 0;
    double worst = 1e9;
    while (std::getline(csv, line)) {
      const std::vector<std::string> f = SplitCsv(line);
      const double x = std::stod(f.at(cx)), y = std::stod(f.at(cy));
      worst = std::min({worst, x - def.arena_min_m.x(), def.arena_max_m.x() - x, y - def.arena_min_m.y(),
                        def.arena_max_m.y() - y});
      ++rows;
    }
    EXPECT_GT(rows, 10) << e.path();
    EXPECT_GE(worst, body) << e.path() << ": a robot's body leaves the arena (centre " << worst << " m from an edge)";
  }
  EXPECT_GE(ran, 4);
  fs::remove_all(dir);
}

// A world with a warning (a t_d with little margin) runs, and `mrsim run`
// prints the warning as `world check` does.
TEST(CliRun, PrintsTheWorldsWarnings) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_run_warn_" + std::to_string(getpid()));
  const std::string world = MRSIM_SOURCE_DIR "/tests/testdata/rendezvous_tight_td.world";
  const test::CliRun r = test::Mrsim("run " + world + " --physics kinematic --duration 1 --out " + dir.string());
  EXPECT_EQ(r.code, 1);  // nobody arrives within 1 s
  const std::string& text = r.err;
  EXPECT_NE(text.find("rendezvous_tight_td.world:107: <mrsim:arrival>: warning: UGV \"ugv2\" to target \"target\": "
                      "t_d = 18.6 s leaves little margin"),
            std::string::npos)
      << text;
  fs::remove_all(dir);
}

TEST(CliRun, BadArgumentsExitTwo) {
  EXPECT_EQ(Mrsim("run " MRSIM_SOURCE_DIR "/worlds/rendezvous.world --duration 0"), 2);
  EXPECT_EQ(Mrsim("run " MRSIM_SOURCE_DIR "/worlds/rendezvous.world --duration nan"), 2);
  EXPECT_EQ(Mrsim("run " MRSIM_SOURCE_DIR "/worlds/engagement.world --duration 10"), 2);
  EXPECT_EQ(Mrsim("run"), 2);
  EXPECT_EQ(Mrsim("run /nonexistent.world"), 2);
  EXPECT_EQ(Mrsim("run " MRSIM_SOURCE_DIR "/worlds/rendezvous.world --physics ode"), 2);
}

}  // namespace
}  // namespace mrsim::experiments

namespace mrsim::experiments {
namespace {

// One e-puck, one mesh building and a target 0.35 m ahead: `mrsim run` with
// a video and snapshots, in this process, so that the reads can be counted.
std::string TinyWorld() {
  return test::TinyRendezvousWorld(std::string(R"(    <model name="block">
      <static>true</static>
      <pose>-0.35 0.35 0 0 0 0</pose>
      <link name="link">
        <collision name="c"><geometry><mesh><uri>)") + MRSIM_SOURCE_DIR + R"(/models/meshes/building_block.obj</uri><scale>0.1 0.1 0.1</scale></mesh></geometry></collision>
        <visual name="v"><geometry><mesh><uri>)" + MRSIM_SOURCE_DIR + R"(/models/meshes/building_block.obj</uri><scale>0.1 0.1 0.1</scale></mesh></geometry></visual>
      </link>
    </model>
)");
}

TEST(CliRun, ReadsEachModelFileOnceWithVideoAndSnapshots) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_reads_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string world = (dir / "tiny.world").string();
  std::ofstream(world) << TinyWorld();
  sim::ResetModelFileReads();
  ASSERT_EQ(RunRunCommand({world, "--physics", "kinematic", "--out", (dir / "out").string(), "--video",
                           (dir / "out" / "run.mp4").string(), "--snapshots", "0,1"}),
            0);
  const std::map<std::string, int> reads = sim::ModelFileReads();
  EXPECT_EQ(reads.count(MRSIM_SOURCE_DIR "/models/epuck.urdf"), 1u);
  EXPECT_EQ(reads.count(MRSIM_SOURCE_DIR "/models/meshes/building_block.obj"), 1u);
  for (const auto& [path, n] : reads) EXPECT_EQ(n, 1) << path;
  EXPECT_TRUE(fs::exists(dir / "out" / "run.mp4"));
  EXPECT_TRUE(fs::exists(dir / "out" / "snapshot_t001.0.png"));
  const nlohmann::json s = ReadJson(dir / "out" / "summary.json");
  EXPECT_FALSE(s["robots"][0]["arrival_time_s"].is_null());
  fs::remove_all(dir);
}

TEST(CliRun, SurveillanceWithVideoReadsEachModelFileOnce) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_reads_s_" + std::to_string(getpid()));
  sim::ResetModelFileReads();
  ASSERT_EQ(RunExpSurveillanceCommand({MRSIM_SOURCE_DIR "/worlds/surveillance.world", "--out", dir.string(), "--video",
                                       (dir / "s.mp4").string(), "--duration", "2"}),
            0);
  const std::map<std::string, int> reads = sim::ModelFileReads();
  EXPECT_EQ(reads.count(MRSIM_SOURCE_DIR "/models/quadrotor.urdf"), 1u);
  for (const auto& [path, n] : reads) EXPECT_EQ(n, 1) << path;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mrsim::experiments
