#include "experiments/plan_problem.h"

#include <gtest/gtest.h>

#include <numbers>

namespace mrsim::experiments {
namespace {

const char* kMinimal = R"({
  "start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90
})";

std::string ErrorOf(const std::string& text) {
  try {
    ParsePlanProblem(text, "p.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PlanProblem, ParsesTheExampleFile) {
  const PlanProblem p = LoadPlanProblem(MRSIM_SOURCE_DIR "/experiments/problems/urban13_rendezvous.json");
  EXPECT_EQ(p.obstacles->size(), 13);
  EXPECT_EQ(p.problem.cost.obstacles, p.obstacles.get());
  EXPECT_DOUBLE_EQ(p.problem.start.x(), -0.8);
  EXPECT_DOUBLE_EQ(p.problem.goal.y(), 0.9);
  EXPECT_DOUBLE_EQ(*p.problem.cost.arrival_time_s, 25.0);
  EXPECT_NEAR(*p.problem.cost.arrival_heading_rad, std::numbers::pi / 4, 1e-15);
  EXPECT_NEAR(p.problem.cost.w_max_radps, 135 * std::numbers::pi / 180, 1e-15);
  EXPECT_EQ(p.options.nodes, 24);
  // The file's own S (Table 4.1); mrsim plan's other defaults (docs/planner_reliability.md):
  // 30 polish steps, the guess, one swarm.
  EXPECT_EQ(p.options.particles, 200);
  EXPECT_EQ(p.options.polish_iterations, 30);
  EXPECT_TRUE(p.options.path_guess);
  EXPECT_EQ(p.options.restarts, 1);
  EXPECT_FALSE(p.problem.cost.weights.dense_obstacles);  // (4.28) at the nodes, as printed
  EXPECT_EQ(p.options.iterations, 150);
  EXPECT_EQ(p.options.particles, 200);
  EXPECT_EQ(p.options.iterations, 150);
  EXPECT_EQ(p.options.harmonics, 4);
}

TEST(PlanProblem, DefaultsAndOptionalFields) {
  const PlanProblem p = ParsePlanProblem(kMinimal, "p.json");
  EXPECT_FALSE(p.problem.cost.arrival_time_s.has_value());
  EXPECT_FALSE(p.problem.reference_point.has_value());
  EXPECT_EQ(p.options.nodes, 24);
  EXPECT_EQ(p.options.particles, 160);  // mrsim plan's default S (Table 4.1: 200)
  const PlanProblem q = ParsePlanProblem(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90,
      "teammates": [[{"t": 0, "x": 0, "y": 1}, {"t": 5, "x": 1, "y": 1}]], "weights": {"C0": 5, "risk_length_m": 0.05}})",
                                         "q.json");
  ASSERT_EQ(q.problem.cost.teammates.size(), 1u);
  EXPECT_EQ(q.problem.cost.teammates[0].t.size(), 2);
  EXPECT_DOUBLE_EQ(q.problem.cost.weights.C0, 5);
  EXPECT_DOUBLE_EQ(q.problem.cost.weights.risk_length_m, 0.05);
}

TEST(PlanProblem, ErrorsNameTheField) {
  EXPECT_NE(ErrorOf(R"({"goal": [1, 0], "v_max": 0.1, "w_max_deg": 90})").find("start: missing"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": "nan", "w_max_deg": 90})").find("v_max"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": -1, "w_max_deg": 90})").find("v_max"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90, "nodes": 1})").find("nodes"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90, "nodes": 2.5})").find("nodes"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90,
                       "obstacles": [{"center": [0.05, 0], "radius": 0.1}]})")
                .find("start: lies inside the safe radius of obstacles[0]"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90, "speed": 3})").find("speed: unknown field"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90})").find("start"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [0, 0], "v_max": 0.1, "w_max_deg": 90})").find("goal"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": 1e999, "w_max_deg": 90})").find("1e999"),
            std::string::npos);
  // 100 x (160 x 150 + 13 x 10000 x 84) x 25 = 2.736e10 evaluations' work (the polish and, by
  // default, the 12 polishes of the slide along the safe radii): refused; without the slide
  // 100 x (160 x 150 + 10000 x 84) x 25 = 2.16e9, refused too; without the polish
  // 100 x 24000 x 25 = 6e7 passes.
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90, "restarts": 100,
                       "polish_iterations": 10000})")
                .find("= 2.736e+10 exceeds the limit 5e+08"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90, "restarts": 100,
                       "polish_iterations": 10000, "slide_polish": false})")
                .find("= 2.16e+09 exceeds the limit 5e+08"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90, "slide_polish": 1})")
                .find("slide_polish"),
            std::string::npos);
  EXPECT_NO_THROW(ParsePlanProblem(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90,
                                       "restarts": 100, "polish_iterations": 0})", "p.json"));
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90, "restarts": 101})")
                .find("restarts"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90, "path_guess": 1})")
                .find("path_guess: expected true or false"),
            std::string::npos);
  EXPECT_TRUE(ParsePlanProblem(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90,
                                   "dense_obstacles": true})", "p.json")
                  .problem.cost.weights.dense_obstacles);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90, "dense_obstacles": "yes"})")
                .find("dense_obstacles: expected true or false"),
            std::string::npos);
  EXPECT_NE(ErrorOf("{\n  \"start\": [0, 0],\n  oops\n}").find("p.json:3: invalid JSON"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90, "arrival_time_s": -1})")
                .find("arrival_time_s"),
            std::string::npos);
}

// Exact terminal conditions: defaults, fields, their errors, and the work
// limit counting every swarm they may run.
TEST(PlanProblem, ExactTerminalFields) {
  const std::string base = R"("start": [0, 0], "goal": [1, 0], "v_max": 0.1, "w_max_deg": 90)";
  const PlanProblem d = ParsePlanProblem("{" + base + "}", "p.json");
  EXPECT_EQ(d.options.exact_terminal, kPlanDefaults.exact_terminal);
  EXPECT_EQ(d.options.stop_cost, kPlanDefaults.stop_cost);
  EXPECT_EQ(d.options.pinned_attempts, kPlanDefaults.pinned_attempts);
  EXPECT_EQ(d.options.fallback_restarts, kPlanDefaults.fallback_restarts);
  EXPECT_EQ(d.options.local_iterations, kPlanDefaults.local_iterations);
  const PlanProblem p = ParsePlanProblem("{" + base +
                                             R"(, "exact_terminal": false, "stop_cost": 0.5, "pinned_attempts": 2, )"
                                             R"("fallback_restarts": 0, "local_iterations": 0})",
                                         "p.json");
  EXPECT_EQ(p.options.local_iterations, 0);
  EXPECT_FALSE(p.options.exact_terminal);
  EXPECT_EQ(p.options.stop_cost, 0.5);
  EXPECT_EQ(p.options.pinned_attempts, 2);
  EXPECT_EQ(p.options.fallback_restarts, 0);
  for (const char* bad : {R"("exact_terminal": 1)", R"("pinned_attempts": 0)", R"("pinned_attempts": 101)",
                          R"("fallback_restarts": -1)", R"("stop_cost": "x")", R"("stop_cost": -2)",
                          R"("local_iterations": -1)", R"("local_iterations": 0.5)"}) {
    const std::string field = std::string(bad).substr(1, std::string(bad).find('"', 1) - 1);
    EXPECT_NE(ErrorOf("{" + base + ", " + bad + "}").find(field), std::string::npos) << bad;
  }
  // 8 pinned searches + 4 full swarms of 160 x 150 + 30 x 84 evaluations and
  // the local swarm of 160 x 300 + 30 x 84, x 25: (12 x 26520 + 50520) x 25 =
  // 9.22e6 with a terminal time; 40 restarts make 40 x 8 + 4 = 324 swarms,
  // 2.16e8, and 100 make 804 swarms, 5.34e8, refused. Without a
  // terminal time or heading nothing is pinned and 100 restarts are 100 swarms.
  const std::string td = R"(, "arrival_time_s": 20)";
  EXPECT_NO_THROW(ParsePlanProblem("{" + base + td + R"(, "restarts": 40})", "p.json"));
  EXPECT_NE(ErrorOf("{" + base + td + R"(, "restarts": 100})").find("exceeds the limit"), std::string::npos);
  EXPECT_NO_THROW(ParsePlanProblem("{" + base + R"(, "restarts": 100})", "p.json"));
}

TEST(PlanProblem, MissingFileIsAnInputError) {
  EXPECT_THROW(LoadPlanProblem("/nonexistent/problem.json"), InputError);
}

}  // namespace
}  // namespace mrsim::experiments
