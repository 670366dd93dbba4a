#include "sim/world_file.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include <nlohmann/json.hpp>

#include "sim/geometry.h"

namespace mrsim::sim {
namespace {

namespace fs = std::filesystem;

const std::string kSrc = MRSIM_SOURCE_DIR;

std::string Wrap(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<sdf version=\"1.9\" xmlns:mrsim=\"https://mrsim.dev/sdf/1\">\n<world name=\"w\">\n" +
         body + "</world>\n</sdf>\n";
}

TEST(WorldFile, LoadsUrban13WithTheThesisArena) {
  const WorldDef def = LoadWorldFile(kSrc + "/worlds/urban13.world");
  ASSERT_EQ(def.obstacles.size(), 13u);
  EXPECT_EQ(def.arena_min_m, Eigen::Vector2d(-1, -1));
  EXPECT_EQ(def.arena_max_m, Eigen::Vector2d(1, 1));
  // The buildings stand where the planner's problem file has its obstacles.
  std::ifstream in(kSrc + "/experiments/problems/urban13_min_time.json");
  const nlohmann::json problem = nlohmann::json::parse(in);
  ASSERT_EQ(problem["obstacles"].size(), def.obstacles.size());
  for (size_t i = 0; i < def.obstacles.size(); ++i) {
    EXPECT_EQ(def.obstacles[i].box_size_m, Eigen::Vector3d(0.14, 0.14, 0.15));
    EXPECT_NEAR(def.obstacles[i].X_WS.translation().x(), problem["obstacles"][i]["center"][0].get<double>(), 1e-12);
    EXPECT_NEAR(def.obstacles[i].X_WS.translation().y(), problem["obstacles"][i]["center"][1].get<double>(), 1e-12);
  }
  ASSERT_EQ(def.ugvs.size(), 1u);
  EXPECT_NEAR(def.ugvs[0].pose.rpy_rad.z(), M_PI / 4, 1e-12);
  ASSERT_TRUE(def.mission.goal_m.has_value());
  EXPECT_EQ(*def.mission.goal_m, Eigen::Vector2d(0.9, 0.9));
  ASSERT_EQ(def.mission.arrivals.size(), 1u);
  EXPECT_NEAR(*def.mission.arrivals[0].heading_rad, M_PI / 4, 1e-12);  // degrees="true"
  EXPECT_DOUBLE_EQ(*def.mission.arrivals[0].time_s, 25.0);
}

TEST(WorldFile, Urban13BlocksTheStraightLineForTheEpuck) {
  const WorldDef def = LoadWorldFile(kSrc + "/worlds/urban13.world");
  const Geometry g(def);
  // An e-puck driving the straight line start -> goal hits a building.
  bool hit = false;
  for (int i = 0; i <= 1000 && !hit; ++i) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(-0.8 + 1.7 * i / 1000.0, -0.8 + 1.7 * i / 1000.0, 0);
    hit = g.RobotCollides(X, RobotShape{});
  }
  EXPECT_TRUE(hit);
  // Every building centre keeps the 0.16 m safe radius free of the others' footprints.
  for (const auto& o : def.obstacles) {
    const Eigen::Vector3d c = o.X_WS.translation();
    for (const auto& p : def.obstacles)
      if (&p != &o) {
        EXPECT_GT((p.X_WS.translation() - c).head<2>().norm(), 0.16 + 0.099);
      }
  }
}

TEST(WorldFile, LoadsUrbanMeshWithEveryElementKind) {
  const WorldDef def = LoadWorldFile(kSrc + "/worlds/urban_mesh.world");
  EXPECT_EQ(def.obstacles.size(), 12u);
  for (const auto& o : def.obstacles) EXPECT_EQ(o.shape, ShapeKind::kMesh);
  EXPECT_EQ(def.ugvs.size(), 3u);
  ASSERT_EQ(def.uavs.size(), 1u);
  EXPECT_EQ(def.uavs[0].waypoints_m.size(), 4u);
  EXPECT_EQ(def.threats.size(), 3u);
  ASSERT_EQ(def.mission.rendezvous.size(), 1u);
  EXPECT_EQ(def.mission.rendezvous[0].velocity_mps, Eigen::Vector2d(-0.043, 0));
  EXPECT_DOUBLE_EQ(def.mission.engagement.threat_kill[2][1], 0.5);
  EXPECT_DOUBLE_EQ(def.mission.engagement.ugv_types[2].attack_range_m, 0.4);
}

TEST(WorldFile, ComposesModelLinkAndCollisionPoses) {
  const WorldDef def = ParseWorld(Wrap(R"(
  <model name="m"><static>true</static><pose>1 0 0 0 0 1.5707963267948966</pose>
    <link name="l"><pose>1 0 0 0 0 0</pose>
      <collision name="c"><pose>0 0 0.5 0 0 0</pose><geometry><sphere><radius>0.1</radius></sphere></geometry></collision>
    </link>
  </model>)"), "/tmp/x.world");
  ASSERT_EQ(def.obstacles.size(), 1u);
  // Link offset (1, 0) rotated by 90 deg: (0, 1), plus the model's (1, 0).
  EXPECT_TRUE(def.obstacles[0].X_WS.translation().isApprox(Eigen::Vector3d(1, 1, 0.5), 1e-12));
}

TEST(WorldFile, ReportsEveryProblemWithFileAndLine) {
  try {
    ParseWorld(Wrap("<model name=\"a\"><static>true</static><link name=\"l\">\n"
                    "<collision name=\"c\"><geometry><box><size>1 nan 1</size></box></geometry></collision>\n"
                    "<collision name=\"d\"><geometry><sphere><radius>-1</radius></sphere></geometry></collision>\n"
                    "</link></model>\n"),
               "t.world");
    FAIL() << "no error";
  } catch (const FileError& e) {
    ASSERT_EQ(e.diagnostics().size(), 2u);
    EXPECT_EQ(e.diagnostics()[0].ToString(), "t.world:5: <box><size>: expected 3 positive numbers, got \"1 nan 1\"");
    EXPECT_EQ(e.diagnostics()[1].line, 6);
  }
}

TEST(WorldFile, RoundTripsThroughWorldToSdf) {
  const WorldDef a = LoadWorldFile(kSrc + "/worlds/urban_mesh.world");
  const std::string dir = (fs::temp_directory_path() / "mrsim_roundtrip").string();
  fs::create_directories(dir);
  const std::string path = dir + "/w.world";
  WriteFileAtomic(path, WorldToSdf(a, dir));
  const WorldDef b = LoadWorldFile(path);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (size_t i = 0; i < a.obstacles.size(); ++i) {
    EXPECT_TRUE(a.obstacles[i].X_WS.isApprox(b.obstacles[i].X_WS, 1e-12));
    EXPECT_EQ(fs::weakly_canonical(a.obstacles[i].mesh_path), fs::weakly_canonical(b.obstacles[i].mesh_path));
  }
  EXPECT_EQ(a.ugvs.size(), b.ugvs.size());
  EXPECT_EQ(a.mission.arrivals.size(), b.mission.arrivals.size());
  EXPECT_EQ(*a.mission.arrivals[1].heading_rad, *b.mission.arrivals[1].heading_rad);
  EXPECT_EQ(a.mission.engagement.ugv_kill, b.mission.engagement.ugv_kill);
}

struct CliRun {
  int code;
  std::string out, err;
};

CliRun Cli(const std::string& args) {
  // One file per process: ctest runs tests in parallel.
  const std::string err_file = (fs::temp_directory_path() / ("mrsim_world_cli_err_" + std::to_string(getpid()) + ".txt")).string();
  const std::string cmd = "timeout 30 " MRSIM_BINARY_DIR "/mrsim " + args + " 2>" + err_file;
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  std::ifstream e(err_file);
  std::string err((std::istreambuf_iterator<char>(e)), std::istreambuf_iterator<char>());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out, err};
}

// tests/testdata/malformed/expected.txt: "CASE | FILE:LINE | FRAGMENT" per case.
struct ExpectedDiagnostic {
  std::string where;     // FILE:LINE, FILE relative to the corpus folder
  std::string fragment;  // a piece of the message
};

std::map<std::string, ExpectedDiagnostic> LoadExpectedDiagnostics(const fs::path& file) {
  std::map<std::string, ExpectedDiagnostic> out;
  std::ifstream in(file);
  std::string line;
  auto trim = [](std::string v) {
    v.erase(0, v.find_first_not_of(' '));
    v.erase(v.find_last_not_of(' ') + 1);
    return v;
  };
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t a = line.find(" | "), b = line.find(" | ", a + 3);
    if (a == std::string::npos || b == std::string::npos) {
      ADD_FAILURE() << file << ": bad line " << line;
      continue;
    }
    out[trim(line.substr(0, a))] = {trim(line.substr(a + 3, b - a - 3)), trim(line.substr(b + 3))};
  }
  return out;
}

TEST(WorldFileCli, RejectsEveryMalformedCaseAtItsLineWithItsMessage) {
  const fs::path dir = kSrc + "/tests/testdata/malformed";
  const auto expected = LoadExpectedDiagnostics(dir / "expected.txt");
  std::vector<fs::path> cases;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".world") cases.push_back(e.path());
  std::sort(cases.begin(), cases.end());
  ASSERT_GE(cases.size(), 25u);
  EXPECT_EQ(expected.size(), cases.size()) << "expected.txt and the corpus differ";
  const std::regex line_re(R"(^(\S+):(\d+): .+$)");
  for (const auto& c : cases) {
    const auto want = expected.find(c.filename().string());
    ASSERT_NE(want, expected.end()) << c << " has no line in expected.txt";
    const CliRun r = Cli("world check " + c.string());
    EXPECT_EQ(r.code, 2) << c << "\n" << r.err;  // not 0, not a crash (>= 128), not a timeout (124)
    EXPECT_TRUE(r.out.empty()) << c;
    ASSERT_FALSE(r.err.empty()) << c;
    std::istringstream lines(r.err);
    std::string line;
    std::getline(lines, line);
    // The first diagnostic names the defect: its file and line, then what is wrong.
    const std::string prefix = (dir / want->second.where).string() + ": ";
    EXPECT_EQ(line.compare(0, prefix.size(), prefix), 0) << c << ": " << line << "\nwanted " << prefix;
    EXPECT_NE(line.find(want->second.fragment), std::string::npos) << c << ": " << line;
    do {
      std::smatch m;
      ASSERT_TRUE(std::regex_match(line, m, line_re)) << c << ": " << line;
    } while (std::getline(lines, line));
    // No partial state: `world info` prints nothing on stdout either.
    const CliRun info = Cli("world info " + c.string());
    EXPECT_EQ(info.code, 2) << c;
    EXPECT_TRUE(info.out.empty()) << c;
  }
}

TEST(WorldFileCli, AcceptsTheShippedWorldsAndModels) {
  const CliRun r = Cli("world check " + kSrc + "/worlds/urban13.world " + kSrc + "/worlds/urban_mesh.world " + kSrc +
                    "/models/epuck.urdf " + kSrc + "/models/quadrotor.urdf");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(WorldFileCli, InfoReportsBoundsAndCounts) {
  const CliRun r = Cli("world info " + kSrc + "/worlds/urban_mesh.world");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"threats\": 3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"robots\": 4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"obstacles\": 12"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace mrsim::sim
