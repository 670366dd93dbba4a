#include "experiments/cli.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/experiments/cli_runner.h"

#include <filesystem>
#include <fstream>
#include <string>

namespace mrsim::experiments {
namespace {

using test::CliRun;
using test::Mrsim;
using test::WriteTemp;

TEST(CliPlan, PrintsAResultAndRepeatsWithTheSameSeed) {
  const std::string problem = MRSIM_SOURCE_DIR "/experiments/problems/urban13_rendezvous.json";
  const CliRun a = Mrsim("plan " + problem + " --seed 4");
  ASSERT_EQ(a.code, 0) << a.err;
  const auto j = nlohmann::json::parse(a.out);
  ASSERT_EQ(j["nodes"].size(), 25u);
  for (const char* key : {"t", "x", "y", "theta_deg", "v", "w_deg"}) EXPECT_TRUE(j["nodes"][0].contains(key)) << key;
  EXPECT_NEAR(j["nodes"][0]["x"].get<double>(), -0.8, 1e-12);
  EXPECT_TRUE(j["feasible"].get<bool>());
  EXPECT_LT(std::abs(j["t_err_s"].get<double>()), 0.05);
  // (4.31) puts the chords of the last nodes on gamma_d (asserted below);
  // the interpolant's tangent at the goal follows from them, within a few
  // degrees (0-5.6 deg over seeds 1-16), as the vmcpso-table tests' bound.
  EXPECT_LT(j["heading_err_deg"].get<double>(), 10.0);
  // Exact terminal conditions (mrsim plan's default): a swarm stops once J
  // is at the level of rounding, which here comes before the 150 iterations.
  EXPECT_LT(j["cost"].get<double>(), 1e-9);
  EXPECT_LT(j["iterations"].get<int>(), 150);
  EXPECT_GE(j["iterations"].get<int>(), 1);
  EXPECT_LT(std::abs(j["t_err_s"].get<double>()), 1e-9);
  EXPECT_LT(j["gamma_err_sum_deg"].get<double>(), 1e-6);
  EXPECT_TRUE(j["plan_time_ms"].is_number());  // wall time: present, never asserted on
  const CliRun b = Mrsim("plan " + problem + " --seed 4");
  auto jb = nlohmann::json::parse(b.out);
  auto ja = j;
  ja.erase("plan_time_ms");
  jb.erase("plan_time_ms");
  EXPECT_EQ(ja, jb);
}

// --jobs runs the problem's restarts on threads; the printed plan is the
// same as on one thread.
TEST(CliPlan, JobsRunTheRestartsInParallelWithTheSameResult) {
  std::ifstream in(MRSIM_SOURCE_DIR "/experiments/problems/urban13_rendezvous.json");
  nlohmann::json problem = nlohmann::json::parse(in);
  problem["restarts"] = 3;
  problem["particles"] = 40;
  problem["iterations"] = 60;
  problem["polish_iterations"] = 0;  // so that the evaluations are the swarms' alone
  problem["exact_terminal"] = false;  // every swarm runs all its iterations
  const std::string file = WriteTemp("restarts_problem.json", problem.dump());
  const CliRun one = Mrsim("plan " + file + " --seed 2 --jobs 1");
  const CliRun three = Mrsim("plan " + file + " --seed 2 --jobs 3");
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(three.code, 0) << three.err;
  auto a = nlohmann::json::parse(one.out), b = nlohmann::json::parse(three.out);
  EXPECT_EQ(a["evaluations"].get<long>(), 3L * 40 * 60);
  a.erase("plan_time_ms");
  b.erase("plan_time_ms");
  EXPECT_EQ(a, b);
  for (const char* bad : {"--jobs 0", "--jobs 257", "--jobs x", "--jobs"}) {
    const CliRun r = Mrsim("plan " + file + " " + bad);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_NE(r.err.find("--jobs"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << bad;
  }
}

TEST(CliPlan, BadInputExitsTwoNamingTheField) {
  const std::string bad = WriteTemp("bad_problem.json", R"({"start": [0, 0], "goal": [1, 0], "v_max": 0.1})");
  const CliRun r = Mrsim("plan " + bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("w_max_deg"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad_problem.json"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(Mrsim("plan /nonexistent.json").code, 2);
  EXPECT_EQ(Mrsim("plan").code, 2);
  EXPECT_EQ(Mrsim("plan x.json --seed -3").code, 2);
  EXPECT_EQ(Mrsim("frobnicate").code, 2);
  EXPECT_EQ(Mrsim("--help").code, 0);
}

TEST(CliWorld, GenerateCreatesTheOutputFolderLikeEveryOut) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("generate_" + std::to_string(getpid())) / "new" / "folder";
  std::filesystem::remove_all(dir.parent_path().parent_path());
  const std::string world = (dir / "town.world").string();
  const CliRun r = Mrsim("world generate --seed 7 --size 2x2 --buildings 8 -o " + world);
  ASSERT_EQ(r.code, 0) << r.err;
  const CliRun check = Mrsim("world check " + world);
  EXPECT_EQ(check.code, 0) << check.err;
  const CliRun info = Mrsim("world info " + world);
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["obstacles"].get<int>(), 8);
  std::filesystem::remove_all(dir.parent_path().parent_path());
}

TEST(CliWorld, EverySubcommandHasItsOwnHelp) {
  for (const std::string sub : {"check", "info", "generate", "render"}) {
    const CliRun r = Mrsim("world " + sub + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_EQ(r.out.rfind("usage: mrsim world " + sub, 0), 0u) << r.out;
  }
  EXPECT_NE(Mrsim("world generate --help").out.find("(default 0)"), std::string::npos);  // --mesh-fraction
}

}  // namespace
}  // namespace mrsim::experiments
