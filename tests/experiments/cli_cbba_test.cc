#include "experiments/cli.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/experiments/cli_runner.h"

#include <fstream>
#include <set>
#include <string>

namespace mrsim::experiments {
namespace {

using test::CliRun;
using test::Mrsim;
using test::WriteTemp;

TEST(CliCbba, AssignsTheExampleInstanceByIds) {
  const CliRun r = Mrsim("cbba " MRSIM_SOURCE_DIR "/experiments/problems/cbba_example.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["agents"].size(), 5u);
  ASSERT_EQ(j["winners"].size(), 10u);
  EXPECT_TRUE(j["converged"].get<bool>());
  std::set<int> seen;
  double total = 0;
  for (const auto& a : j["agents"]) {
    EXPECT_LE(a["bundle"].size(), 3u);
    for (const auto& t : a["bundle"]) {
      EXPECT_TRUE(seen.insert(t.get<int>()).second) << "task in two bundles";
      EXPECT_GE(t.get<int>(), 101);
    }
    total += a["score"].get<double>();
  }
  EXPECT_EQ(seen.size(), 10u);  // 5 x 3 >= 10: complete
  EXPECT_NEAR(total, j["total_score"].get<double>(), 1e-9);
  // The type-3 robots (ids 4, 5) are the only ones scoring type-3 threats.
  const auto in = nlohmann::json::parse(std::ifstream(MRSIM_SOURCE_DIR "/experiments/problems/cbba_example.json"));
  for (size_t t = 0; t < 10; ++t) {
    if (in["tasks"][t]["type"].get<int>() == 3) {
      EXPECT_GE(j["winners"][t].get<int>(), 4) << t;
    }
  }
}

TEST(CliCbba, BadInstancesExitTwoNamingTheField) {
  auto run = [](const std::string& text) { return Mrsim("cbba " + WriteTemp("bad_cbba.json", text)); };
  const std::string ok_head = R"("max_tasks": 2, "scoring_matrix": [[1,0,0],[1,1,0],[1,1,1]])";
  CliRun r = run("{" + ok_head + R"(, "agents": [{"id": 1, "type": 4, "position": [0, 0]}], "tasks": []})");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("agents[0].type"), std::string::npos) << r.err;
  r = run("{" + ok_head + R"(, "agents": [{"id": 1, "type": 1, "position": [0, 0]}, {"id": 1, "type": 1, "position": [1, 0]}], "tasks": []})");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("duplicate id"), std::string::npos) << r.err;
  r = run(R"({"max_tasks": 2, "scoring_matrix": [[1,0],[1,1,0],[1,1,1]], "agents": [], "tasks": []})");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("scoring_matrix[0]"), std::string::npos) << r.err;
  r = run("{" + ok_head + R"(, "agents": [], "tasks": [], "network": "mesh"})");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("network"), std::string::npos) << r.err;
  r = run("{" + ok_head + R"(, "agents": [{"id": 1, "type": 1, "position": [0, 0]}], "tasks": [], "message_loss": 1.5})");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("message_loss"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mrsim::experiments
