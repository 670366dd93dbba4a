// The learner on the engagement mission (thesis Sect. 5.4–5.5,
// docs/learning.md): the team's SMDP step reports, `mrsim exp marl` and
// `mrsim run --policy weights.json`.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "experiments/plan_problem.h"
#include "experiments/engagement_mission.h"
#include "experiments/marl_weights.h"
#include "planners/marl/features.h"
#include "sim/model.h"
#include "tests/experiments/cli_runner.h"

namespace mrsim::experiments {
namespace {

namespace fs = std::filesystem;
using test::Mrsim;

const std::string kWorld = std::string(MRSIM_SOURCE_DIR) + "/worlds/engagement.world";

std::string Slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Every file `exp marl` writes.
const char* const kOutputs[] = {"weights.json", "learning.csv", "weights.csv", "heldout.json", "heldout.md",
                                "options_heldout0.csv", "checkpoint.json", "fig5_1_learning.png",
                                "fig5_2_weights.png", "fig5_10_options.png"};
// The files that must not depend on --jobs or on an interruption.
const char* const kResults[] = {"weights.json", "learning.csv", "weights.csv", "heldout.json", "options_heldout0.csv"};

// Wraps the rule policy and counts what the team reports.
class Recorder final : public planners::team::BehaviourPolicy {
 public:
  planners::team::Option Choose(int robot, const planners::team::RobotFeatures& f) override {
    ++chosen;
    EXPECT_EQ(robot, last_step_robot) << "Choose follows the robot's Step";
    EXPECT_TRUE(last_decision);
    EXPECT_FALSE(saw_final) << "no Choose after the final report";
    return rule.Choose(robot, f);
  }
  void Step(int robot, const planners::team::RobotFeatures& f, const planners::team::SmdpStep& s) override {
    ++steps;
    EXPECT_TRUE(s.final || !saw_final) << "the final reports come last";
    saw_final = saw_final || s.final;
    finals += s.final;
    last_step_robot = robot;
    last_decision = s.decision;
    EXPECT_EQ(f.alive, !s.destroyed);
    if (s.destroyed) ++destroyed;
    EXPECT_GE(s.kills, 0);
    kills.resize(std::max(kills.size(), static_cast<size_t>(robot) + 1), 0);
    kills[robot] += s.kills;
  }
  void EndStep(double) override { ++rounds; }
  std::string name() const override { return "recorder"; }
  planners::team::RulePolicy rule;
  int chosen = 0, steps = 0, rounds = 0, destroyed = 0, finals = 0, last_step_robot = -1;
  std::vector<int> kills;  // SmdpStep::kills summed per robot
  bool last_decision = false, saw_final = false;
};

// worlds/engagement.world, kinematic, under `rec` for `mission_time_s`.
EngagementSettings RecordedSettings(Recorder* rec, double mission_time_s) {
  EngagementSettings es;
  es.physics = sim::PhysicsBackend::kKinematic;
  es.behaviour = rec;
  es.mission_time_s = mission_time_s;
  return es;
}

TEST(MarlExp, TeamReportsEveryLiveRobotEverySmdpStep) {
  const auto model = sim::Model::Load(kWorld);
  // The first seed whose 8-s episode destroys a robot, so that the reports
  // of a robot that died are checked too.
  Recorder rec;
  EngagementSettings es;
  EngagementResult r;
  bool died = false;
  for (std::uint64_t seed = 1; seed <= 10 && !died; ++seed) {
    rec = Recorder();
    es = RecordedSettings(&rec, 8);
    es.seed = seed;
    EngagementEpisode ep(model, es);
    r = ep.Run();
    for (const EngagementRobotResult& robot : r.robots) died = died || !robot.alive;
  }
  ASSERT_TRUE(died) << "no robot destroyed in 8 s on seeds 1-10";
  EXPECT_EQ(rec.rounds, r.planning_steps + 1);  // and the final report
  EXPECT_EQ(rec.chosen, static_cast<int>(r.decisions.size()));
  // Rule decisions are the same as with --policy rule.
  EngagementSettings rs = es;
  rs.behaviour = nullptr;
  EngagementEpisode rule(model, rs);
  const EngagementResult rr = rule.Run();
  ASSERT_EQ(rr.decisions.size(), r.decisions.size());
  for (size_t k = 0; k < r.decisions.size(); ++k) EXPECT_EQ(rr.decisions[k].option, r.decisions[k].option);
  // Every robot every planning step until (and including the step after) it
  // died, and once more at the end if it was alive at the last one.
  const double last_plan_t = 0.5 * (r.planning_steps - 1);
  int expected = 0, finals = 0, dead = 0;
  for (const EngagementRobotResult& robot : r.robots) {
    dead += !robot.alive;
    const bool at_last = robot.alive || robot.destroyed_at_s > last_plan_t;
    const int until = at_last ? r.planning_steps - 1 : static_cast<int>(std::ceil(robot.destroyed_at_s / 0.5 - 1e-9));
    expected += until + 1 + (at_last ? 1 : 0);
    finals += at_last;
  }
  EXPECT_EQ(rec.steps, expected);
  EXPECT_EQ(rec.finals, finals);
  EXPECT_GT(dead, 0);
  EXPECT_EQ(rec.destroyed, dead);
}

TEST(MarlExp, StepKillsAddUpToEachRobotsKillsInTheEvents) {
  // The outcome reward's input: the threats a robot destroyed in each SMDP
  // step, summed over the episode, must be its kills counted from events.csv's
  // rows (attacker side robot, killed).
  Recorder rec;
  EngagementEpisode ep(sim::Model::Load(kWorld), RecordedSettings(&rec, 40));
  const EngagementResult r = ep.Run();
  std::vector<int> from_events(r.robots.size(), 0);
  for (const sim::EngagementEvent& e : r.events)
    if (e.killed && e.attacker_side == sim::Side::kRobot) ++from_events.at(e.attacker);
  rec.kills.resize(r.robots.size(), 0);
  int total = 0;
  for (size_t i = 0; i < r.robots.size(); ++i) {
    EXPECT_EQ(rec.kills[i], from_events[i]) << "robot " << i;
    total += from_events[i];
  }
  EXPECT_GT(total, 0) << "the run must contain kills for the check to mean anything";
}

TEST(MarlExp, SmallRunWritesItsFilesIndependentOfJobsAndItsWeightsRun) {
  const fs::path base = fs::path(::testing::TempDir()) / ("marl_exp_" + std::to_string(getpid()));
  fs::remove_all(base);
  // Batches of 2 episodes: run in parallel with --jobs 2, one after the other with --jobs 1.
  const std::string common =
      " --episodes 3 --heldout 1 --mission-time 4 --physics kinematic --seed 5 --batch 2 --weights-every 1";
  const test::CliRun a = Mrsim("exp marl --out " + (base / "j1").string() + common + " --jobs 1");
  ASSERT_EQ(a.code, 0) << a.err;
  const test::CliRun b = Mrsim("exp marl --out " + (base / "j2").string() + common + " --jobs 2");
  ASSERT_EQ(b.code, 0) << b.err;
  for (const char* f : kOutputs) EXPECT_TRUE(fs::exists(base / "j1" / f)) << f;
  for (const char* f : kResults) EXPECT_EQ(Slurp(base / "j1" / f), Slurp(base / "j2" / f)) << f;
  EXPECT_FALSE(fs::exists(base / "j1" / "weights.csv.part"));
  // learning.csv: one row per episode; heldout.json: every policy and the paired difference.
  const auto rows = test::ReadCsv(base / "j1" / "learning.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[2].at("episode"), "3");
  EXPECT_EQ(rows[2].at("batch"), "2");
  EXPECT_GT(std::stol(rows[0].at("transitions")), 0);
  const nlohmann::json h = nlohmann::json::parse(Slurp(base / "j1" / "heldout.json"));
  for (const char* p : {"learned", "rule", "fixed:1", "fixed:5", "random"}) {
    ASSERT_TRUE(h["policies"].contains(p)) << p;
    EXPECT_EQ(h["policies"][p]["sum"]["ci95"].size(), 2u);
  }
  EXPECT_TRUE(h["learned_minus_rule"].contains("sum"));
  EXPECT_TRUE(h["learned_minus_rule"].contains("return"));
  for (const char* p : {"rule", "fixed:1", "fixed:2", "fixed:3", "fixed:4", "fixed:5", "random"}) {
    EXPECT_TRUE(h["learned_minus"][p].contains("sum")) << p;
    EXPECT_TRUE(h["learned_minus"][p].contains("return")) << p;
    // Every policy pays at least the r5 term of (5.44) while t < T_m: its return is finite and nonzero.
    const double ret = h["policies"][p]["return"]["mean"].get<double>();
    EXPECT_TRUE(std::isfinite(ret) && ret != 0.0) << p;
  }
  EXPECT_EQ(h["policies"]["fixed:2"]["option_share"]["concealment"].get<double>(), 1.0);
  double share = 0;
  for (const auto& [option, x] : h["policies"]["learned"]["option_share"].items()) share += x.get<double>();
  EXPECT_NEAR(share, 1.0, 1e-12);
  // The weights read back: six robots, learned (not all zero).
  const std::vector<MarlRobotWeights> w = ReadMarlWeights((base / "j1" / "weights.json").string());
  ASSERT_EQ(w.size(), 6u);
  EXPECT_EQ(MarlWeightsTypeScale((base / "j1" / "weights.json").string()), 1.0);  // not given
  EXPECT_GT(w[0].weights.lpNorm<Eigen::Infinity>(), 0);
  EXPECT_EQ(w[0].weights, w[1].weights);  // same type, (5.51)
  ASSERT_EQ(h["same_type_relative_distance"].size(), 3u);
  EXPECT_EQ(h["same_type_relative_distance"][0]["robots"], nlohmann::json({1, 2}));
  EXPECT_EQ(h["same_type_relative_distance"][0]["value"].get<double>(), 0.0);
  // weights.csv: one row per SMDP step (--weights-every 1), the last one
  // with weights 6..10 (1-based) of every robot's final weights.
  const auto steps = test::ReadCsv(base / "j1" / "weights.csv");
  ASSERT_GT(steps.size(), 3u);
  for (size_t k = 0; k < steps.size(); ++k) ASSERT_EQ(steps[k].at("step"), std::to_string(k + 1));
  for (int i = 0; i < 6; ++i)
    for (int j = 6; j <= 10; ++j) {
      const double x = w[i].weights[j - 1];
      EXPECT_NEAR(std::stod(steps.back().at("r" + std::to_string(i + 1) + "_phi" + std::to_string(j))), x,
                  1e-5 * std::abs(x) + 1e-300)
          << i << " " << j;
    }
  // options_heldout0.csv: six robots, options 0 (destroyed) .. 5.
  const auto options = test::ReadCsv(base / "j1" / "options_heldout0.csv");
  ASSERT_GT(options.size(), 5u);
  for (const auto& row : options)
    for (int i = 1; i <= 6; ++i) {
      const int o = std::stoi(row.at("robot" + std::to_string(i)));
      EXPECT_TRUE(o >= 0 && o <= 5) << o;
    }

  const test::CliRun run = Mrsim("run " + kWorld + " --physics kinematic --policy " + (base / "j1" / "weights.json").string() +
                                 " --out " + (base / "run").string());
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_TRUE(fs::exists(base / "run" / "options.csv"));
  const nlohmann::json summary = nlohmann::json::parse(Slurp(base / "run" / "summary.json"));
  EXPECT_GT(summary["decisions"].get<int>(), 0);

  // Bad weights files: exit 2, naming the file.
  nlohmann::json good = nlohmann::json::parse(Slurp(base / "j1" / "weights.json"));
  std::vector<std::pair<std::string, std::string>> bad;
  bad.push_back({"not_json.json", "{ nope"});
  nlohmann::json j = good;
  j["format"] = "other";
  bad.push_back({"format.json", j.dump()});
  j = good;
  j["robots"][2]["weights"].erase(0);
  bad.push_back({"short.json", j.dump()});
  j = good;
  j["robots"][1]["weights"][7] = "x";
  bad.push_back({"nan.json", j.dump()});
  j = good;
  j["basis"][3] = "W^3";
  bad.push_back({"basis.json", j.dump()});
  j = good;
  j["robots"].erase(5);
  bad.push_back({"five_robots.json", j.dump()});
  for (const auto& [name, text] : bad) {
    const std::string path = test::WriteTemp(name, text);
    const test::CliRun r = Mrsim("run " + kWorld + " --physics kinematic --policy " + path + " --out " + (base / "bad").string());
    EXPECT_EQ(r.code, 2) << name;
    EXPECT_NE(r.err.find(path), std::string::npos) << name << ": " << r.err;
  }
  const test::CliRun missing = Mrsim("run " + kWorld + " --policy " + (base / "missing.json").string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("missing.json"), std::string::npos);
  fs::remove_all(base);
}

// A run killed with SIGKILL during training and resumed from its checkpoint
// writes the same files as an uninterrupted run; a resume with other
// settings, a damaged or a missing checkpoint is refused (exit 2, naming it).
TEST(MarlWeights, TypeScaleIsReadFromTheTrainingSettings) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("marl_type_scale_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  EXPECT_DOUBLE_EQ(MarlWeightsTypeScale(write("a.json", R"({"training": {"type_scale": 0.5}})")), 0.5);
  EXPECT_DOUBLE_EQ(MarlWeightsTypeScale(write("b.json", R"({"training": {"seed": 1}})")), 1.0);
  EXPECT_THROW(MarlWeightsTypeScale(write("c.json", R"({"training": {"type_scale": 2}})")), InputError);
  EXPECT_THROW(MarlWeightsTypeScale(write("d.json", R"({"training": {"type_scale": "x"}})")), InputError);
  fs::remove_all(dir);
}

TEST(MarlExp, KilledRunResumesToTheSameFiles) {
  const fs::path base = fs::path(::testing::TempDir()) / ("marl_resume_" + std::to_string(getpid()));
  fs::remove_all(base);
  const std::string common =
      " --episodes 8 --heldout 1 --mission-time 4 --physics kinematic --seed 3 --weights-every 1 --checkpoint-every 2";
  const test::CliRun whole = Mrsim("exp marl --out " + (base / "whole").string() + common + " --jobs 1");
  ASSERT_EQ(whole.code, 0) << whole.err;

  const fs::path cut = base / "cut";
  const std::string bin = std::string(MRSIM_BINARY_DIR) + "/mrsim";
  const std::string args = "exp marl --out " + cut.string() + common + " --jobs 1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) _exit(127);
    execl("/bin/sh", "sh", "-c", ("exec " + bin + " " + args).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it as soon as its first checkpoint (episode 2 of 8) is there.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(cut / "checkpoint.json") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(pid, SIGKILL);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the run ended before it was killed";
  EXPECT_FALSE(fs::exists(cut / "weights.json"));
  const nlohmann::json ck = nlohmann::json::parse(Slurp(cut / "checkpoint.json"));
  EXPECT_GE(ck["episodes_done"].get<int>(), 2);
  EXPECT_LT(ck["episodes_done"].get<int>(), 8);

  // Refusals first (they leave the checkpoint alone).
  const std::string ck_path = (cut / "checkpoint.json").string();
  const test::CliRun other = Mrsim("exp marl --out " + cut.string() + common + " --batch 2 --resume");
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find(ck_path), std::string::npos) << other.err;
  EXPECT_NE(other.err.find("batch"), std::string::npos) << other.err;
  const test::CliRun none = Mrsim("exp marl --out " + (base / "empty").string() + common + " --resume");
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find((base / "empty" / "checkpoint.json").string()), std::string::npos) << none.err;
  const std::string good = Slurp(cut / "checkpoint.json");
  std::string flipped = good;
  const size_t at = flipped.find("0x1.");
  ASSERT_NE(at, std::string::npos);
  flipped[at + 4] = flipped[at + 4] == '8' ? '9' : '8';  // one weight changed
  for (const std::string& damaged : {flipped, good.substr(0, good.size() / 2)}) {
    fs::create_directories(base / "damaged");
    std::ofstream(base / "damaged" / "checkpoint.json") << damaged;
    const test::CliRun r = Mrsim("exp marl --out " + (base / "damaged").string() + common + " --resume");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find((base / "damaged" / "checkpoint.json").string()), std::string::npos) << r.err;
  }

  const test::CliRun resumed = Mrsim(args + " --jobs 2 --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  for (const char* f : kOutputs) EXPECT_TRUE(fs::exists(cut / f)) << f;
  for (const char* f : kResults) EXPECT_EQ(Slurp(base / "whole" / f), Slurp(cut / f)) << f;
  EXPECT_EQ(test::ReadCsv(cut / "learning.csv").size(), 8u);
  fs::remove_all(base);
}

// Bullet physics: a one-episode run completes and writes every file.
TEST(MarlExp, BulletSmokeRun) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("marl_bullet_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const test::CliRun r =
      Mrsim("exp marl --out " + dir.string() + " --episodes 1 --heldout 1 --mission-time 3 --physics bullet --jobs 2");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : kOutputs) EXPECT_TRUE(fs::exists(dir / f)) << f;
  const nlohmann::json w = nlohmann::json::parse(Slurp(dir / "weights.json"));
  EXPECT_EQ(w["training"]["physics"], "bullet");
  EXPECT_EQ(test::ReadCsv(dir / "learning.csv").size(), 1u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mrsim::experiments
