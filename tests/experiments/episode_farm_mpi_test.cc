// The episode farm under mpirun (registered only in builds with MPI): the
// farmed commands write the same bytes on 1, 2 and 3 ranks as `--jobs 2`
// without MPI, and a rank that dies ends the run with an error and a
// checkpoint that resumes to the same results. The reference of every
// comparison is the run without MPI, whose independence of --jobs the
// commands' own tests check.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/experiments/cli_runner.h"

namespace mrsim::experiments::test {
namespace {

namespace fs = std::filesystem;

std::string Contents(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

fs::path Fresh(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("farm_mpi_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

// `mpirun -n RANKS build/mrsim ARGS --mpi`, with `env` (VAR=value ...) in front.
CliRun MpiRun(int ranks, const std::string& args, const std::string& env = "") {
  return Shell(env + " " + MRSIM_MPIEXEC + " --oversubscribe -n " + std::to_string(ranks) + " " + MRSIM_BINARY_DIR +
               "/mrsim " + args + " --mpi");
}

// A CSV file without the columns named (timings), as text.
std::string CsvWithout(const fs::path& p, const std::vector<std::string>& drop) {
  std::ifstream f(p);
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(f, line)) {
    std::stringstream ls(line);
    std::string cell, row;
    for (size_t c = 0; std::getline(ls, cell, ','); ++c) {
      if (keep.size() <= c && out.empty()) keep.push_back(std::find(drop.begin(), drop.end(), cell) == drop.end());
      if (c < keep.size() && keep[c]) row += cell + ",";
    }
    out += row + "\n";
  }
  return out;
}

struct Config {
  std::string name;
  int ranks;  // 0: without MPI
  int jobs;
};
const Config kConfigs[] = {{"jobs2", 0, 2}, {"rank1", 1, 1}, {"ranks2", 2, 1}, {"ranks3", 3, 2}};

// Runs `args` in every configuration into Fresh(prefix + name).
std::vector<fs::path> RunEverywhere(const std::string& prefix, const std::string& args) {
  std::vector<fs::path> dirs;
  for (const Config& c : kConfigs) {
    const fs::path d = Fresh(prefix + c.name);
    const std::string a = args + " --out " + d.string() + " --jobs " + std::to_string(c.jobs);
    const CliRun r = c.ranks == 0 ? Mrsim(a) : MpiRun(c.ranks, a);
    EXPECT_EQ(r.code, 0) << c.name << ": " << r.err;
    dirs.push_back(d);
  }
  return dirs;
}

const std::string kEpo = "exp epo --particles 3 --episodes 7 --iterations 3 --heldout 11 --seed 5 --no-images";

TEST(EpisodeFarmMpi, EpoResultsAreTheSameBytesOnAnyRankCount) {
  const std::vector<fs::path> d = RunEverywhere("epo_", kEpo);
  const std::string ref = Contents(d[0] / "results.json");
  ASSERT_FALSE(ref.empty());
  ASSERT_EQ(nlohmann::json::parse(ref)["per_iteration"].size(), 3u);
  for (size_t i = 1; i < d.size(); ++i) {
    SCOPED_TRACE(kConfigs[i].name);
    EXPECT_EQ(Contents(d[i] / "results.json"), ref);
    EXPECT_EQ(Contents(d[i] / "survivability.csv"), Contents(d[0] / "survivability.csv"));
    EXPECT_EQ(Contents(d[i] / "heldout.csv"), Contents(d[0] / "heldout.csv"));
    EXPECT_TRUE(fs::exists(d[i] / "checkpoint.json"));
  }
  // Every rank ran its share: 3 particles x 7 episodes x 3 iterations plus
  // 4 x 11 held-out episodes, dealt round-robin.
  const nlohmann::json t = nlohmann::json::parse(Contents(d[3] / "timing.json"));
  EXPECT_EQ(t["ranks"], 3);
  EXPECT_EQ(t["farm"]["items"], 3 * 7 * 3 + 4 * 11);
  EXPECT_EQ(t["farm"]["calls"], 3 + 2);
  // Rank 0's items: ceil(21 / 3) = 7 per iteration, ceil(33 / 3) = 11 and ceil(11 / 3) = 4 held out.
  EXPECT_EQ(t["farm"]["local_items"], 7 * 3 + 11 + 4);
}

TEST(EpisodeFarmMpi, MarlWeightsAndHeldOutAreTheSameBytesOnAnyRankCount) {
  const std::vector<fs::path> d = RunEverywhere(
      "marl_", "exp marl --episodes 4 --batch 2 --heldout 2 --mission-time 4 --physics kinematic --seed 5 "
               "--weights-every 1");
  for (const char* f : {"weights.json", "heldout.json", "learning.csv", "weights.csv", "options_heldout0.csv"}) {
    const std::string ref = Contents(d[0] / f);
    ASSERT_FALSE(ref.empty()) << f;
    for (size_t i = 1; i < d.size(); ++i) EXPECT_EQ(Contents(d[i] / f), ref) << kConfigs[i].name << ": " << f;
  }
}

// `args` without MPI (with --jobs 2 if `jobs`) and on `ranks` ranks (--jobs
// 1): the same results.csv but for the `timing` column, with `rows` rows;
// returns the two folders.
std::pair<fs::path, fs::path> ThreadsAndRanks(const std::string& name, const std::string& args, bool jobs, int ranks,
                                              const std::string& timing, long rows) {
  const fs::path a = Fresh(name + "_threads"), b = Fresh(name + "_ranks");
  const CliRun r1 = Mrsim(args + (jobs ? " --jobs 2" : "") + " --out " + a.string());
  EXPECT_EQ(r1.code, 0) << r1.err;
  const CliRun r2 = MpiRun(ranks, args + (jobs ? " --jobs 1" : "") + " --out " + b.string());
  EXPECT_EQ(r2.code, 0) << r2.err;
  const std::string ref = CsvWithout(a / "results.csv", {timing});
  EXPECT_EQ(std::count(ref.begin(), ref.end(), '\n'), 1 + rows);
  EXPECT_EQ(CsvWithout(b / "results.csv", {timing}), ref);
  return {a, b};
}

TEST(EpisodeFarmMpi, BaselinesAndVmcpsoTableAreTheSameOnTwoAndThreeRanks) {
  const auto [a, b] = ThreadsAndRanks(
      "base", "exp engagement-baselines --scenarios 3 --policies rule,fixed:2 --seed 4", true, 2, "wall_time_s", 3 * 2);
  EXPECT_EQ(Contents(b / "table.md"), Contents(a / "table.md"));
  const auto [c, e] = ThreadsAndRanks(
      "table", "exp vmcpso-table --iterations 5 --physics kinematic --timing-repeats 1 --no-plots --seeds 2", false, 3,
      "plan_time_ms", 9 * 2);
  for (const char* f : {"paths.csv", "convergence.csv", "particles.csv"})
    EXPECT_EQ(Contents(e / f), Contents(c / f)) << f;
  EXPECT_TRUE(fs::exists(e / "plans" / "case8_seed2.json"));
}

TEST(EpisodeFarmMpi, ARankThatDiesEndsTheRunAndItsCheckpointResumes) {
  const fs::path ref = Fresh("die_ref"), cut = Fresh("die_cut");
  ASSERT_EQ(Mrsim(kEpo + " --jobs 1 --out " + ref.string()).code, 0);
  // Rank 1 is killed at the start of farm call 2: the third iteration's episodes.
  const CliRun dead = MpiRun(2, kEpo + " --jobs 1 --out " + cut.string(), "MRSIM_FARM_FAULT=1:2");
  EXPECT_NE(dead.code, 0);
  EXPECT_NE(dead.err.find("rank 1"), std::string::npos) << dead.err;
  EXPECT_FALSE(fs::exists(cut / "results.json"));
  const nlohmann::json cp = nlohmann::json::parse(Contents(cut / "checkpoint.json"));
  EXPECT_EQ(cp["iteration"], 2);
  const CliRun resumed = MpiRun(2, kEpo + " --jobs 1 --resume --out " + cut.string());
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(Contents(cut / "results.json"), Contents(ref / "results.json"));
  EXPECT_EQ(Contents(cut / "survivability.csv"), Contents(ref / "survivability.csv"));

  // The learner: rank 1 dies in the second training batch (episodes 3-4),
  // after the checkpoint of episode 2; resumed on 3 ranks, the same files.
  const std::string marl = "exp marl --episodes 4 --batch 2 --heldout 1 --mission-time 4 --physics kinematic "
                           "--seed 2 --weights-every 1 --checkpoint-every 2 --jobs 1";
  const fs::path mref = Fresh("die_marl_ref"), mcut = Fresh("die_marl_cut");
  ASSERT_EQ(Mrsim(marl + " --out " + mref.string()).code, 0);
  const CliRun mdead = MpiRun(2, marl + " --out " + mcut.string(), "MRSIM_FARM_FAULT=1:1");
  EXPECT_NE(mdead.code, 0);
  EXPECT_FALSE(fs::exists(mcut / "weights.json"));
  ASSERT_TRUE(fs::exists(mcut / "checkpoint.json"));
  const CliRun mres = MpiRun(3, marl + " --resume --out " + mcut.string());
  ASSERT_EQ(mres.code, 0) << mres.err;
  for (const char* f : {"weights.json", "heldout.json", "learning.csv", "weights.csv"})
    EXPECT_EQ(Contents(mcut / f), Contents(mref / f)) << f;
}

}  // namespace
}  // namespace mrsim::experiments::test
