#include "experiments/planner_reliability.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "planners/grid_path.h"
#include "tests/experiments/cli_runner.h"

namespace mrsim::experiments {
namespace {

namespace fs = std::filesystem;
using test::Mrsim;

Eigen::Vector2d Point(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>()}; }

TEST(GenerateReliabilityProblem, IsReproducibleAndEveryProblemHasTheGeneratorsProperties) {
  EXPECT_EQ(GenerateReliabilityProblem(5, 3).json, GenerateReliabilityProblem(5, 3).json);
  EXPECT_NE(GenerateReliabilityProblem(5, 3).json, GenerateReliabilityProblem(5, 4).json);
  EXPECT_NE(GenerateReliabilityProblem(5, 3).json, GenerateReliabilityProblem(6, 3).json);
  for (int k = 0; k < 25; ++k) {
    const ReliabilityProblem p = GenerateReliabilityProblem(123, k);
    const nlohmann::json& j = p.json;
    // A valid `mrsim plan` problem (the parser checks start and goal clear).
    const PlanProblem pp = ParsePlanProblem(j.dump(), "generated");
    const double side = p.arena_side_m;
    EXPECT_GE(side, 1.5);
    EXPECT_LE(side, 3.0);
    const Eigen::Vector2d s = Point(j["start"]), g = Point(j["goal"]);
    EXPECT_GE((g - s).norm(), 0.5 * side);
    for (const Eigen::Vector2d& q : {s, g}) {
      EXPECT_LE(q.cwiseAbs().maxCoeff(), 0.5 * side - 0.1 + 1e-12);
      EXPECT_GE(pp.obstacles->Margin(q.x(), q.y()), 0.05);
    }
    const int n = static_cast<int>(j["obstacles"].size());
    EXPECT_GE(n, static_cast<int>(std::floor(2.5 * side * side)));
    EXPECT_LE(n, static_cast<int>(std::ceil(4.5 * side * side)));
    for (const auto& o : j["obstacles"]) {
      EXPECT_GE(o["radius"].get<double>(), 0.10);
      EXPECT_LE(o["radius"].get<double>(), 0.20);
    }
    // t_d: 1.2 to 2 times the shortest path at v_max; the path exists and is
    // at least the straight line.
    const double v = j["v_max"].get<double>();
    EXPECT_DOUBLE_EQ(v, 0.13);
    EXPECT_GE(p.shortest_path_m, (g - s).norm());
    const double ratio = j["arrival_time_s"].get<double>() * v / p.shortest_path_m;
    EXPECT_GE(ratio, 1.2 - 1e-12);
    EXPECT_LE(ratio, 2.0 + 1e-12);
    // The 16-connected length is a few per cent above the string-pulled path
    // on the same grid (2.7 % per move, plus the ends' offsets from their
    // cells' centres), and never below it.
    const Eigen::Vector2d lo = Eigen::Vector2d::Constant(-0.5 * side - 0.5), hi = -lo;
    const planners::GridPath pulled = planners::GridShortestPath(*pp.obstacles, s, g, lo, hi, 0.01, 0.0, true);
    ASSERT_TRUE(pulled.found()) << k;
    EXPECT_LE(pulled.length_m, p.shortest_path_m + 1e-12) << k;
    EXPECT_GT(pulled.length_m * 1.05, p.shortest_path_m) << k;
    // gamma_d within 90 deg of the bearing, the last 15 cm of approach clear.
    const double bearing = std::atan2(g.y() - s.y(), g.x() - s.x());
    const double gd = j["arrival_heading_deg"].get<double>() * std::numbers::pi / 180;
    EXPECT_LE(std::abs(std::remainder(gd - bearing, 2 * std::numbers::pi)), std::numbers::pi / 2 + 1e-12);
    for (int i = 0; i <= 15; ++i) {
      const Eigen::Vector2d q = g - 0.01 * i * Eigen::Vector2d(std::cos(gd), std::sin(gd));
      EXPECT_GE(pp.obstacles->Margin(q.x(), q.y()), 0.02 - 1e-12);
    }
  }
}

TEST(SummariseReliability, CountsEachPlannersRunsAgainstTheBestCostOfTheirProblem) {
  // Problem 0: best J 1.0 (planner 1); problem 1: best 0.5 (planner 0).
  std::vector<ReliabilityRun> runs = {
      {0, 0, 1, 1.005, 0.01, true, 10, 100}, {0, 0, 2, 1.2, 0.2, false, 30, 100},
      {0, 1, 1, 1.0, 0.0, true, 20, 200},    {0, 1, 2, 1.011, -0.04, true, 40, 200},
      {1, 0, 1, 0.5, 0.06, true, 20, 100},   {1, 0, 2, 0.5049, 0.0, true, 50, 100},
      {1, 1, 1, 0.6, 0.0, false, 10, 200},   {1, 1, 2, 0.505, -0.051, true, 60, 200},
  };
  std::vector<double> ref;
  const auto s = SummariseReliability(runs, {"a", "b"}, 2, 0.01, 0.05, 0.1, &ref);
  ASSERT_EQ(ref.size(), 2u);
  EXPECT_EQ(ref[0], 1.0);
  EXPECT_EQ(ref[1], 0.5);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].runs, 4);
  EXPECT_DOUBLE_EQ(s[0].within_cost, 3.0 / 4);  // 1.005, 0.5, 0.5049 (< 0.505)
  EXPECT_DOUBLE_EQ(s[0].within_cost_abs, 3.0 / 4);  // 1.2 > 1.01 + 0.1
  EXPECT_DOUBLE_EQ(s[1].within_cost_abs, 4.0 / 4);  // 1.011 <= 1.11, 0.6 <= 0.605
  EXPECT_DOUBLE_EQ(s[0].within_time, 2.0 / 4);  // 0.01, 0.0
  EXPECT_DOUBLE_EQ(s[0].feasible, 3.0 / 4);
  EXPECT_DOUBLE_EQ(s[0].median_plan_ms, 25.0);
  EXPECT_DOUBLE_EQ(s[0].worst_cost_ratio, 1.2);
  EXPECT_DOUBLE_EQ(s[1].within_cost, 2.0 / 4);  // 1.0, 0.505 (= 1.01 x 0.5)
  EXPECT_DOUBLE_EQ(s[1].within_time, 3.0 / 4);
  EXPECT_DOUBLE_EQ(s[1].median_evaluations, 200.0);
  EXPECT_DOUBLE_EQ(s[1].median_cost_ratio, (1.011 + 1.01) / 2);
}

TEST(ReliabilityPlanner, PresetsSetTheOptimiserOptions) {
  planners::VmcpsoOptions o;
  o.particles = kPlanDefaults.particles;
  o.polish_iterations = 30;
  o.path_guess = true;
  ReliabilityPlanner{"thesis"}.Apply(&o);
  EXPECT_EQ(o.particles, 200);
  EXPECT_EQ(o.polish_iterations, 0);
  EXPECT_FALSE(o.path_guess);
  EXPECT_EQ(o.restarts, 1);
  ReliabilityPlanner{"swarm:50:70:3:12:1"}.Apply(&o);
  EXPECT_EQ(o.particles, 50);
  EXPECT_EQ(o.iterations, 70);
  EXPECT_EQ(o.restarts, 3);
  EXPECT_EQ(o.polish_iterations, 12);
  EXPECT_TRUE(o.path_guess);
  for (const char* bad : {"swarm:50:70:3:12", "swarm:0:70:3:12:1", "swarm:50:70:3:12:2", "swarm:a:1:1:1:1", "rrt",
                          "exact:0:4", "exact:8", "exact:8:4:1", "exact:8:101", "exact:-1:4"})
    EXPECT_FALSE(ReliabilityPlanner::Known(bad)) << bad;
}

// "previous" is mrsim plan's defaults without exact terminal conditions;
// "exact:A:F" sets the pinned attempts and the full search's swarms.
TEST(ReliabilityPlanner, PreviousAndExactPresets) {
  planners::VmcpsoOptions o;
  o.exact_terminal = true;
  o.stop_cost = 1e-9;
  ReliabilityPlanner{"previous"}.Apply(&o);
  EXPECT_FALSE(o.exact_terminal);
  EXPECT_LT(o.stop_cost, 0);
  ASSERT_TRUE(ReliabilityPlanner::Known("exact:3:5"));
  ReliabilityPlanner{"exact:3:5"}.Apply(&o);
  EXPECT_EQ(o.pinned_attempts, 3);
  EXPECT_EQ(o.fallback_restarts, 5);
  ASSERT_TRUE(ReliabilityPlanner::Known("local:0"));
  ReliabilityPlanner{"local:0"}.Apply(&o);
  EXPECT_EQ(o.local_iterations, 0);
  ReliabilityPlanner{"local:120"}.Apply(&o);
  EXPECT_EQ(o.local_iterations, 120);
  for (const char* bad : {"local:", "local:-1", "local:x", "local:1:2", "local:200000"})
    EXPECT_FALSE(ReliabilityPlanner::Known(bad)) << bad;
  planners::VmcpsoOptions t;
  t.exact_terminal = true;
  ReliabilityPlanner{"thesis"}.Apply(&t);
  EXPECT_FALSE(t.exact_terminal);
}

TEST(CliExpPlannerReliability, WritesTheProblemsRunsAndSummaryAndRefusesBadArguments) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("reliability_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const test::CliRun ok =
      Mrsim("exp planner-reliability --out " + dir.string() + " --problems 2 --seeds 2 --problem-seed 9 --jobs 2");
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("| thesis | 4 |"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("| default | 4 |"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("| previous | 4 |"), std::string::npos) << ok.out;
  EXPECT_TRUE(fs::exists(dir / "problems" / "p000.json"));
  EXPECT_TRUE(fs::exists(dir / "problems" / "p001.json"));
  EXPECT_EQ(test::ReadCsv(dir / "runs.csv").size(), 12u);
  nlohmann::json s;
  std::ifstream(dir / "summary.json") >> s;
  EXPECT_EQ(s["planners"]["default"]["runs"], 4);
  EXPECT_EQ(s["reference_cost"].size(), 2u);
  // A problem file the experiment wrote plans with `mrsim plan` to the cost of its run.
  const test::CliRun plan = Mrsim("plan " + (dir / "problems" / "p001.json").string() + " --seed 2");
  ASSERT_EQ(plan.code, 0) << plan.err;
  const nlohmann::json pr = nlohmann::json::parse(plan.out);
  bool matched = false;
  for (const auto& row : test::ReadCsv(dir / "runs.csv"))
    if (row.at("problem") == "1" && row.at("planner") == "default" && row.at("seed") == "2")
      matched = std::abs(std::stod(row.at("cost")) - pr["cost"].get<double>()) <= 1e-8 * (1 + pr["cost"].get<double>());
  EXPECT_TRUE(matched);

  EXPECT_EQ(Mrsim("exp planner-reliability --out " + dir.string() + " --planners thesis,rrt").code, 2);
  EXPECT_EQ(Mrsim("exp planner-reliability --problems 2").code, 2);
  EXPECT_EQ(Mrsim("exp planner-reliability --out " + (dir / "runs.csv").string()).code, 2);
  EXPECT_EQ(Mrsim("exp planner-reliability --out " + dir.string() + " --seeds 0").code, 2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mrsim::experiments
