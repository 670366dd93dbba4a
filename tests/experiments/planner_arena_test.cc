#include "experiments/planner_arena.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "tests/experiments/cli_runner.h"
#include "experiments/planner_support.h"
#include "experiments/run_support.h"

namespace mrsim::experiments {
namespace {

namespace fs = std::filesystem;
using test::Mrsim;

// A plug-in that returns a fixed polyline from the start to the goal through
// `via` (10 s per leg), or NaN in its middle sample.
class ViaPlanner final : public planners::TrajectoryPlanner {
 public:
  ViaPlanner(Eigen::Vector2d via, bool nan) : via_(via), nan_(nan) {}
  planners::TrajectoryPlan Plan(const planners::TrajectoryRequest& r) override {
    const double mid_x = nan_ ? std::numeric_limits<double>::quiet_NaN() : via_.x();
    return {true, "", planners::TimedPath({{0, r.start.x, r.start.y, 0, 0.1, 0},
                                           {10, mid_x, via_.y(), 0, 0.1, 0},
                                           {20, r.goal.x(), r.goal.y(), 0, 0, 0}})};
  }

 private:
  Eigen::Vector2d via_;
  bool nan_;
};

TEST(GenerateArenaProblem, IsReproducibleAndPutsStartAndGoalInTheOpenAtLeastOneMetreApart) {
  const ArenaProblem a = GenerateArenaProblem(3, 2, ModelsDir());
  const ArenaProblem b = GenerateArenaProblem(3, 2, ModelsDir());
  EXPECT_EQ(a.start.x, b.start.x);
  EXPECT_EQ(a.goal.y(), b.goal.y());
  EXPECT_EQ(a.planner_seed, b.planner_seed);
  EXPECT_NE(GenerateArenaProblem(3, 3, ModelsDir()).start.x, a.start.x);
  EXPECT_GE((a.goal - Eigen::Vector2d(a.start.x, a.start.y)).norm(), 1.0);
  const planners::SdfGrid& sdf = a.model->planner_sdf();
  // Free: more than the safe distance from every building surface.
  EXPECT_GT(sdf.Distance(a.start.x, a.start.y), sdf.safe_distance());
  EXPECT_GT(sdf.Distance(a.goal.x(), a.goal.y()), sdf.safe_distance());
  const double L = (a.goal - Eigen::Vector2d(a.start.x, a.start.y)).norm();
  EXPECT_GE(a.arrival_time_s, 1.5 * L / 0.13 - 1e-9);
  EXPECT_LE(a.arrival_time_s, 2.2 * L / 0.13 + 1e-9);
  // The e-puck stands at the start pose.
  EXPECT_DOUBLE_EQ(a.model->ugvs()[0].def.pose.xyz_m.x(), a.start.x);
}

TEST(RunArenaProblem, APathThroughABuildingOrWithNaNIsAReportedFailure) {
  const ArenaProblem p = GenerateArenaProblem(3, 1, ModelsDir());
  // The centre of the first building.
  const Eigen::Vector2d building = p.model->def().obstacles.at(0).X_WS.translation().head<2>();
  ViaPlanner through(building, false), nan(building, true);
  const ArenaResult a = RunArenaProblem(p, through, sim::PhysicsBackend::kKinematic);
  EXPECT_FALSE(a.plan_ok);
  EXPECT_FALSE(a.success());
  EXPECT_NE(a.failure.find("invalid path: the path passes through an obstacle"), std::string::npos) << a.failure;
  const ArenaResult b = RunArenaProblem(p, nan, sim::PhysicsBackend::kKinematic);
  EXPECT_NE(b.failure.find("sample 1 has a non-finite value"), std::string::npos) << b.failure;
}

TEST(RunArenaProblem, VmcpsoPlansAreDrivenToTheGoal) {
  const ArenaProblem p = GenerateArenaProblem(3, 1, ModelsDir());
  std::unique_ptr<planners::TrajectoryPlanner> vmcpso = DefaultPlannerRegistry().Make("vmcpso");
  const ArenaResult r = RunArenaProblem(p, *vmcpso, sim::PhysicsBackend::kKinematic);
  ASSERT_TRUE(r.plan_ok) << r.failure;
  EXPECT_TRUE(r.executed_arrival);
  EXPECT_GT(r.planned_length_m, 1.0);  // start and goal are >= 1 m apart
}

TEST(CliPlannerArena, WritesOneRowPerPlannerAndProblemAndRejectsUnknownPlanners) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_arena_" + std::to_string(getpid()));
  const test::CliRun ok = Mrsim("exp planner-arena --out " + dir.string() +
                                " --worlds 1 --seeds 2 --first-world 5 --planners straight-line,ompl-bitstar "
                                "--physics kinematic --no-plots");
  ASSERT_EQ(ok.code, 0) << ok.err;
  const auto rows = test::ReadCsv(dir / "results.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].at("planner"), "straight-line");
  EXPECT_EQ(rows[1].at("planner"), "ompl-bitstar");
  EXPECT_EQ(rows[0].at("t_d_s"), rows[1].at("t_d_s"));  // the same problem for both
  EXPECT_TRUE(fs::exists(dir / "medians.md"));
  const test::CliRun bad = Mrsim("exp planner-arena --out " + dir.string() + " --planners vmcpso,rrt");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--planners: unknown planner \"rrt\"; registered planners: ompl-bitstar, ompl-rrtstar, "
                         "straight-line, vmcpso"),
            std::string::npos)
      << bad.err;
}

TEST(CliRunPlanner, UnknownPlannersAndNonRendezvousWorldsExitTwo) {
  const test::CliRun bad = Mrsim("run " MRSIM_SOURCE_DIR "/worlds/rendezvous.world --planner rrt");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("mrsim run: --planner: unknown planner \"rrt\""), std::string::npos) << bad.err;
  const test::CliRun eng = Mrsim("run " MRSIM_SOURCE_DIR "/worlds/engagement.world --planner vmcpso");
  EXPECT_EQ(eng.code, 2);
  EXPECT_NE(eng.err.find("--planner is for stationary rendezvous worlds"), std::string::npos) << eng.err;
}

TEST(CliRunPlanner, OmplBitStarDrivesEveryRobotToTheRendezvousWithTheDefaultSummaryFields) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mrsim_run_planner_" + std::to_string(getpid()));
  const test::CliRun r =
      Mrsim("run " MRSIM_SOURCE_DIR "/worlds/rendezvous.world --planner ompl-bitstar --physics kinematic --out " +
            dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  EXPECT_EQ(s["planner"], "ompl-bitstar");
  for (const char* key : {"world", "seed", "physics", "arrival_radius_m", "standoff_m", "sim_time_s", "wall_time_s",
                          "real_time_factor", "replans", "refine_pairs", "planning_order"})
    EXPECT_TRUE(s.contains(key)) << key;
  ASSERT_EQ(s["robots"].size(), 3u);
  for (const auto& robot : s["robots"]) {
    for (const char* key : {"name", "arrival_time_s", "planned_arrival_time_s", "t_err_planned_s", "t_err_executed_s",
                            "t_err_plan_terminal_s", "heading_err_planned_deg", "heading_err_executed_deg",
                            "min_clearance_m", "min_robot_distance_m", "collisions", "path_length_m", "plan_time_ms",
                            "plan_feasible", "plan_attempts"})
      EXPECT_TRUE(robot.contains(key)) << key;
    EXPECT_FALSE(robot["arrival_time_s"].is_null()) << robot["name"];  // arrived
    // Prioritised planning keeps the robots apart on this world.
    EXPECT_EQ(robot["collisions"], 0) << robot["name"];
  }
  EXPECT_EQ(s["success"], true);
  // The first robot plans alone; each later one against the paths before it.
  EXPECT_FALSE(s["robots"][0].contains("plan_closest_earlier_robot_m"));
  EXPECT_TRUE(s["robots"][1].contains("plan_closest_earlier_robot_m"));
}

}  // namespace
}  // namespace mrsim::experiments
