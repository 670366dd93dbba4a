// `mrsim exp epo`: thread-count independence and SIGKILL + --resume.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tests/experiments/cli_runner.h"

namespace mrsim::experiments::test {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream f(p);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("epo_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

const std::string kSmall = " --particles 3 --episodes 8 --iterations 3 --heldout 20 --seed 5 --no-images";

TEST(CliExpEpo, ResultsDoNotDependOnJobs) {
  const fs::path a = FreshDir("j1"), b = FreshDir("j2");
  const CliRun r1 = Mrsim("exp epo --out " + a.string() + kSmall + " --jobs 1");
  ASSERT_EQ(r1.code, 0) << r1.err;
  const CliRun r2 = Mrsim("exp epo --out " + b.string() + kSmall + " --jobs 2");
  ASSERT_EQ(r2.code, 0) << r2.err;
  const std::string ra = Slurp(a / "results.json"), rb = Slurp(b / "results.json");
  ASSERT_FALSE(ra.empty());
  EXPECT_EQ(ra, rb);
  EXPECT_EQ(Slurp(a / "survivability.csv"), Slurp(b / "survivability.csv"));
  const auto j = nlohmann::json::parse(ra);
  EXPECT_EQ(j["per_iteration"].size(), 3u);
  EXPECT_EQ(j["per_iteration"][0]["survivability"].size(), 3u);
  // The held-out statistics recomputed from heldout.csv: every episode's
  // survivability is N_s / N_u with N_u = 5 robots (Sect. 3.3), the mean and
  // sample deviation over the 20 episodes, ci95 = mean -+ 1.96 sd / sqrt(20).
  const auto rows = test::ReadCsv(a / "heldout.csv");
  ASSERT_EQ(rows.size(), 20u);
  for (const char* k : {"M_star", "distance_only", "random_M"}) {
    double sum = 0, ss = 0;
    for (const auto& row : rows) {
      const double v = std::stod(row.at(k));
      EXPECT_NEAR(v * 5, std::round(v * 5), 1e-9) << k << " " << v;
      sum += v;
    }
    const double mean = sum / 20;
    for (const auto& row : rows) ss += (std::stod(row.at(k)) - mean) * (std::stod(row.at(k)) - mean);
    const double half = 1.959963984540054 * std::sqrt(ss / 19) / std::sqrt(20.0);
    EXPECT_NEAR(j["heldout"][k]["mean"].get<double>(), mean, 1e-9) << k;
    EXPECT_NEAR(j["heldout"][k]["ci95"][0].get<double>(), mean - half, 1e-6) << k;
    EXPECT_NEAR(j["heldout"][k]["ci95"][1].get<double>(), mean + half, 1e-6) << k;
  }
}

TEST(CliExpEpo, BadArgumentsExitTwo) {
  EXPECT_EQ(Mrsim("exp epo --particles 3").code, 2);  // no --out
  EXPECT_EQ(Mrsim("exp epo --out /tmp/x --episodes 0").code, 2);
  EXPECT_EQ(Mrsim("exp nosuch").code, 2);
  EXPECT_EQ(Mrsim("exp epo --help").code, 0);
}

int CheckpointIteration(const fs::path& f) {
  std::ifstream in(f);
  if (!in) return 0;
  try {
    return nlohmann::json::parse(in).at("iteration").get<int>();
  } catch (...) {
    return -1;  // a torn file would be a bug: writes are atomic
  }
}

TEST(CliExpEpo, KilledRunResumesToTheSameResult) {
  const std::string sizes = " --particles 4 --episodes 40 --iterations 12 --heldout 20 --seed 9 --jobs 1 --no-images";
  const fs::path whole = FreshDir("whole"), killed = FreshDir("killed");
  const CliRun ref = Mrsim("exp epo --out " + whole.string() + sizes);
  ASSERT_EQ(ref.code, 0) << ref.err;

  fs::create_directories(killed);
  const std::string bin = std::string(MRSIM_BINARY_DIR) + "/mrsim";
  std::vector<std::string> argv_s{bin, "exp", "epo", "--out", killed.string()};
  std::istringstream words(sizes);
  for (std::string w; words >> w;) argv_s.push_back(w);
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    dup2(devnull, 2);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  const fs::path cp = killed / "checkpoint.json";
  int at = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while ((at = CheckpointIteration(cp)) < 3 && std::chrono::steady_clock::now() < deadline) {
    ASSERT_GE(at, 0) << "torn checkpoint";
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  at = CheckpointIteration(cp);
  ASSERT_GE(at, 3);
  ASSERT_LT(at, 12);
  EXPECT_FALSE(fs::exists(killed / "results.json"));

  const CliRun res = Mrsim("exp epo --out " + killed.string() + sizes + " --resume");
  ASSERT_EQ(res.code, 0) << res.err;
  EXPECT_EQ(Slurp(killed / "results.json"), Slurp(whole / "results.json"));
  EXPECT_EQ(Slurp(killed / "checkpoint.json"), Slurp(whole / "checkpoint.json"));
  // --resume of a different run is refused.
  EXPECT_EQ(Mrsim("exp epo --out " + killed.string() + " --particles 5 --episodes 40 --iterations 12 --heldout 20 "
                  "--seed 9 --no-images --resume")
                .code,
            2);
}

}  // namespace
}  // namespace mrsim::experiments::test
