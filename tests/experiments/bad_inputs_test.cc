// The bad-input corpus (tests/testdata/bad/cases.tsv, written by
// make_cases.py): every hostile or broken input exits 2 with one short
// message that names the file, the line where there is one, and what is
// wrong; plus the checkpoint, plan and CBBA cases that need a set-up.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/cbba_instance.h"
#include "experiments/json_input.h"
#include "experiments/plan_problem.h"
#include "tests/experiments/cli_runner.h"

namespace mrsim::experiments {
namespace {

namespace fs = std::filesystem;
using test::Mrsim;

const std::string kBad = std::string(MRSIM_SOURCE_DIR) + "/tests/testdata/bad/";

struct Case {
  std::string args, file, line, fragment;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.args; }

std::vector<Case> LoadCases() {
  std::vector<Case> out;
  std::ifstream in(kBad + "cases.tsv");
  std::string l;
  while (std::getline(in, l)) {
    if (l.empty() || l[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(l);
    std::string x;
    while (std::getline(ss, x, '\t')) f.push_back(x);
    if (f.size() == 4) out.push_back({f[0], f[1], f[2], f[3]});
  }
  return out;
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  for (size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
  return s;
}

std::string TempDir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("mrsim_bad_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

class BadInput : public ::testing::TestWithParam<Case> {};

TEST_P(BadInput, ExitsTwoNamingFileLineAndProblem) {
  const Case& c = GetParam();
  const std::string tmp = TempDir("case");
  const std::string args = Replace(Replace(c.args, "@/", kBad), "%T/", tmp + "/");
  const auto r = Mrsim(args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.err.substr(0, 2000);
  EXPECT_TRUE(r.out.empty()) << args;
  EXPECT_NE(r.err.find(c.file), std::string::npos) << args << "\n" << r.err.substr(0, 2000);
  if (c.line != "-") {
    EXPECT_NE(r.err.find(c.file + ":" + c.line + ":"), std::string::npos) << r.err.substr(0, 2000);
  }
  EXPECT_NE(r.err.find(c.fragment), std::string::npos) << args << "\nwanted: " << c.fragment << "\n" << r.err.substr(0, 2000);
  // A sane length: no hostile value echoed whole.
  EXPECT_LT(r.err.size(), 4096u) << args;
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err.substr(0, 2000);
  // Nothing written by a refused command.
  EXPECT_TRUE(fs::is_empty(tmp)) << args;
  fs::remove_all(tmp);
}

std::string CaseName(const ::testing::TestParamInfo<Case>& info) {
  std::string n = std::to_string(info.index) + "_";
  const std::string& a = info.param.args;
  const size_t slash = a.find_last_of('/');
  for (char ch : a.substr(slash == std::string::npos ? 0 : slash + 1)) n += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(LoadCases()), CaseName);

TEST(BadInputCorpus, HoldsAtLeastSixtyCases) { EXPECT_GE(LoadCases().size(), 60u); }

// `exp epo --resume` on a damaged checkpoint names the checkpoint and never
// echoes it (a deep value, a wrong format, a wrong shape).
TEST(EpoCheckpoint, DamagedCheckpointsAreNamedAndRefused) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {std::string(5000, '[') + std::string(5000, ']'), "nested deeper than 32"},
      {"{\"format\": 7}", "not an mrsim EPO checkpoint"},
      {"[]", "not an mrsim EPO checkpoint"},
      {"{\"format\": \"mrsim-epo-checkpoint-1\", \"run\": " + std::string(20, '[') + std::string(20, ']') + "}",
       "written by a run with other options"},
  };
  for (const auto& [text, fragment] : cases) {
    const std::string dir = TempDir("epo");
    std::ofstream(dir + "/checkpoint.json") << text;
    const auto r = Mrsim("exp epo --out " + dir + " --resume --particles 2 --episodes 2 --iterations 1 --no-images");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(dir + "/checkpoint.json"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
    EXPECT_LT(r.err.size(), 2048u);
    fs::remove_all(dir);
  }
}

// A goal ringed by safe radii: whatever the nodes do, a segment or a node
// enters a radius, so the plan is never reported feasible.
TEST(PlanFeasibility, EnclosedGoalIsNeverFeasible) {
  std::string obstacles;
  for (int k = 0; k < 12; ++k) {
    const double a = 2 * 3.14159265358979 * k / 12;
    if (k) obstacles += ", ";
    obstacles += "{\"center\": [" + std::to_string(0.9 + 0.2 * std::cos(a)) + ", " + std::to_string(0.9 + 0.2 * std::sin(a)) +
                 "], \"radius\": 0.06}";
  }
  const std::string path = test::WriteTemp("enclosed.json",
                                           "{\"start\": [-0.8, -0.8], \"goal\": [0.9, 0.9], \"v_max\": 0.13, \"w_max_deg\": 135, "
                                           "\"nodes\": 12, \"particles\": 30, \"iterations\": 20, \"obstacles\": [" +
                                               obstacles + "]}");
  const auto r = Mrsim("plan " + path + " --seed 3");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["feasible"].get<bool>());
  EXPECT_TRUE(j["violations"].contains("min_segment_margin_m"));
}

TEST(PlanFeasibility, SegmentMarginSeesACutCorner) {
  planners::VmcPath p;
  p.Resize(2);
  p.x << 0, 1;
  p.y << 0, 0;
  planners::SafeRadiusObstacles obs;
  obs.Add({0.5, 0.05}, 0.1);  // Both nodes clear, the segment 5 cm inside.
  EXPECT_NEAR(SegmentMargin(p, obs), -0.05, 1e-12);
  planners::SafeRadiusObstacles none;
  EXPECT_TRUE(std::isinf(SegmentMargin(p, none)));
}

TEST(JsonInput, DescribeNeverDumpsContainers) {
  nlohmann::json deep = nlohmann::json::array();
  nlohmann::json* cur = &deep;
  for (int i = 0; i < 10000; ++i) {
    cur->push_back(nlohmann::json::array());
    cur = &(*cur)[0];
  }
  EXPECT_EQ(Describe(deep), "an array of 1 elements");
  EXPECT_EQ(Describe(nlohmann::json(std::string(1000, 'x'))).size(), 2u + 40u + std::string("... (1000 bytes)").size());
  EXPECT_EQ(Describe(nlohmann::json(2.5)), "2.5");
}

TEST(CbbaInstance, ZeroAgentsIsAnInputError) {
  EXPECT_THROW(ParseCbbaInstance(R"({"max_tasks": 1, "scoring_matrix": [[1,1,1],[1,1,1],[1,1,1]], "agents": [],
                                     "tasks": [{"id": 0, "type": 1, "position": [0, 0]}]})",
                                 "x.json"),
               InputError);
}

}  // namespace
}  // namespace mrsim::experiments
