#include "sim/world_validate.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "planners/rng.h"
#include "sim/world_file.h"
#include "sim/world_generator.h"

namespace mrsim::sim {
namespace {

namespace fs = std::filesystem;
const std::string kSrc = MRSIM_SOURCE_DIR;
// Inline worlds parse as if they were in worlds/, so ../models resolves.
const std::string kFile = kSrc + "/worlds/inline_test.world";

std::string World(const std::string& body) {
  return R"(<?xml version="1.0"?>
<sdf version="1.9" xmlns:mrsim="https://mrsim.dev/sdf/1">
  <world name="w">
    <mrsim:arena><mrsim:min>-1.2 -1.2</mrsim:min><mrsim:max>1.2 1.2</mrsim:max></mrsim:arena>
)" + body + "  </world>\n</sdf>\n";
}
std::string Box(const std::string& name, double x, double y, double sx, double sy) {
  return "<model name=\"" + name + "\"><static>true</static><pose>" + std::to_string(x) + " " + std::to_string(y) +
         " 0.1 0 0 0</pose><link name=\"l\"><collision name=\"c\"><geometry><box><size>" + std::to_string(sx) + " " +
         std::to_string(sy) + " 0.2</size></box></geometry></collision></link></model>\n";
}
std::string Ugv(const std::string& name, double x, double y) {
  return "<include><uri>../models/epuck.urdf</uri><name>" + name + "</name><pose>" + std::to_string(x) + " " +
         std::to_string(y) + " 0 0 0 0</pose><mrsim:ugv/></include>\n";
}
std::string Mission(double tx, double ty, double td, const std::string& robot = "u1", const std::string& vel = "") {
  return "<mrsim:mission><mrsim:rendezvous name=\"t\"><mrsim:position>" + std::to_string(tx) + " " + std::to_string(ty) +
         "</mrsim:position>" + (vel.empty() ? "" : "<mrsim:velocity>" + vel + "</mrsim:velocity>") +
         "</mrsim:rendezvous><mrsim:arrival robot=\"" + robot + "\" target=\"t\"><mrsim:time>" + std::to_string(td) +
         "</mrsim:time></mrsim:arrival></mrsim:mission>\n";
}

std::string Errors(const std::string& xml) {
  try {
    ParseWorld(xml, kFile);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

// Every shipped world loads without an error or a warning, and every robot,
// UAV waypoint and threat of it lies in its arena (a UGV's whole footprint).
TEST(WorldValidate, ShippedWorldsPassAndEveryRobotStartsInsideItsArena) {
  int worlds = 0;
  for (const auto& e : fs::directory_iterator(kSrc + "/worlds")) {
    if (e.path().extension() != ".world") continue;
    ++worlds;
    SCOPED_TRACE(e.path().string());
    WorldDef def;
    ASSERT_NO_THROW(def = LoadWorldFile(e.path().string()));
    EXPECT_TRUE(def.warnings.empty()) << def.warnings.front().ToString();
    auto inside = [&](const Eigen::Vector2d& p, double r) {
      return (p.array() - r >= def.arena_min_m.array()).all() && (p.array() + r <= def.arena_max_m.array()).all();
    };
    for (const auto& u : def.ugvs) EXPECT_TRUE(inside(u.pose.xyz_m.head<2>(), 0.035)) << u.name;
    for (const auto& u : def.uavs) {
      EXPECT_TRUE(inside(u.pose.xyz_m.head<2>(), 0)) << u.name;
      for (const auto& w : u.waypoints_m) EXPECT_TRUE(inside(w, 0)) << u.name;
    }
    for (const auto& t : def.threats) EXPECT_TRUE(inside(t.position_m.head<2>(), 0)) << t.name;
    for (const auto& r : def.mission.rendezvous) EXPECT_TRUE(inside(r.position_m, 0)) << r.name;
  }
  EXPECT_GE(worlds, 5);
}

TEST(WorldValidate, RobotInsideABuildingNamesRobotBuildingAndLine) {
  const std::string e = Errors(World(Box("house", 0, 0, 0.3, 0.3) + Ugv("u1", 0.05, 0)));
  EXPECT_NE(e.find("inline_test.world:6: <include>: UGV \"u1\" starts inside obstacle \"house\""), std::string::npos) << e;
}

TEST(WorldValidate, OverlappingStartsAreRefusedSeparateOnesAreNot) {
  EXPECT_NE(Errors(World(Ugv("u1", 0, 0) + Ugv("u2", 0.069, 0))).find("their bodies overlap"), std::string::npos);
  EXPECT_EQ(Errors(World(Ugv("u1", 0, 0) + Ugv("u2", 0.071, 0))), "");
}

TEST(WorldValidate, ArrivalTimeImpossibleTightOrComfortable) {
  // 2 m straight: 15.4 s at 0.13 m/s.
  const std::string robots = Ugv("u1", -1, 0);
  EXPECT_NE(Errors(World(robots + Mission(1, 0, 14))).find("t_d = 14 s is impossible"), std::string::npos);
  const WorldDef tight = ParseWorld(World(robots + Mission(1, 0, 15.8)), kFile);
  ASSERT_EQ(tight.warnings.size(), 1u);
  EXPECT_NE(tight.warnings[0].ToString().find("warning: UGV \"u1\" to target \"t\": t_d = 15.8 s leaves little margin"),
            std::string::npos)
      << tight.warnings[0].ToString();
  EXPECT_TRUE(ParseWorld(World(robots + Mission(1, 0, 20)), kFile).warnings.empty());
}

TEST(WorldValidate, DetourAroundAWallCountsNotTheStraightLine) {
  // A wall from y = -1.2 to 0.8 between robot and target: the path goes
  // round its end, about 2 x 1.1 m instead of 0.6 m.
  const std::string w = Box("wall", 0, -0.2, 0.1, 2.0) + Ugv("u1", -0.3, -0.6);
  EXPECT_NE(Errors(World(w + Mission(0.3, -0.6, 10))).find("shortest collision-free path is at least"), std::string::npos);
  EXPECT_EQ(Errors(World(w + Mission(0.3, -0.6, 25))), "");
}

TEST(WorldValidate, NarrowButPassableGapIsNotRefused) {
  // Two walls leave a 0.09 m gap: an e-puck (0.07 m) passes. The relaxed
  // grid must not call this mission impossible.
  const std::string w = Box("w1", 0, 0.5, 0.1, 1.31) + Box("w2", 0, -0.7, 0.1, 0.91) + Ugv("u1", -0.5, -0.2);
  EXPECT_EQ(Errors(World(w + Mission(0.5, -0.2, 12))), "");
}

TEST(WorldValidate, EnclosedTargetHasNoPath) {
  const std::string ring = Box("n", 0.6, 0.82, 0.6, 0.1) + Box("s", 0.6, 0.38, 0.6, 0.1) + Box("e", 0.85, 0.6, 0.1, 0.5) +
                           Box("w", 0.35, 0.6, 0.1, 0.5);
  EXPECT_NE(Errors(World(ring + Ugv("u1", -0.8, -0.8) + Mission(0.6, 0.6, 100))).find("no collision-free path"),
            std::string::npos);
}

TEST(WorldValidate, MovingTargetsMustBeSlowerAndStayInTheArena) {
  const std::string r = Ugv("u1", 0, 0);
  EXPECT_NE(Errors(World(r + Mission(1, 1, 20, "u1", "-9999 0"))).find("not slower than UGV \"u1\""), std::string::npos);
  EXPECT_NE(Errors(World(r + Mission(1, 1, 60, "u1", "-0.05 0"))).find("leaves the arena at t = 44 s"), std::string::npos);
  EXPECT_EQ(Errors(World(r + Mission(1, 1, 20, "u1", "-0.043 0"))), "");
}

TEST(WorldValidate, GeneratedWorldsPass) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    UrbanWorldOptions o;
    o.buildings = 12;
    o.ugv_urdf_path = kSrc + "/models/epuck.urdf";
    planners::Rng rng(seed);
    const WorldDef def = GenerateUrbanWorld(o, rng);
    std::vector<Diagnostic> errors;
    ValidateWorld(def, &errors, nullptr);
    EXPECT_TRUE(errors.empty()) << seed << ": " << errors.front().ToString();
  }
}

}  // namespace
}  // namespace mrsim::sim
