#include "experiments/cli.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

namespace mrsim::experiments {
namespace {

struct CliRun {
  int code;
  std::string out, err;
};

// Runs build/mrsim with arguments, capturing stdout and stderr.
CliRun Mrsim(const std::string& args) {
  // One file per process: ctest runs tests in parallel.
  const std::string err_file = ::testing::TempDir() + "/mrsim_cli_err_" + std::to_string(getpid()) + ".txt";
  const std::string cmd = std::string(MRSIM_BINARY_DIR) + "/mrsim " + args + " 2>" + err_file;
  CliRun r{};
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_file);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + std::to_string(getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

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
  EXPECT_LT(j["heading_err_deg"].get<double>(), 5.0);
  EXPECT_EQ(j["iterations"].get<int>(), 150);
  EXPECT_GT(j["plan_time_ms"].get<double>(), 0.0);
  const CliRun b = Mrsim("plan " + problem + " --seed 4");
  auto jb = nlohmann::json::parse(b.out);
  auto ja = j;
  ja.erase("plan_time_ms");
  jb.erase("plan_time_ms");
  EXPECT_EQ(ja, jb);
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

}  // namespace
}  // namespace mrsim::experiments
