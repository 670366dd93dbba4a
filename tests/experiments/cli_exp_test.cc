// CLI tests of `mrsim exp`: they run the built binary.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "tests/experiments/cli_runner.h"

namespace mrsim::experiments::test {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

double Wrap(double a) { return std::remainder(a, 2 * kPi); }

fs::path TempDir(const std::string& name) {
  return fs::path(::testing::TempDir()) / ("mrsim_exp_" + name + "_" + std::to_string(getpid()));
}

TEST(ExpVmcpsoTable, NineCasesWhosePlannedErrorsFollowFromThePlans) {
  const fs::path dir = TempDir("table");
  const CliRun r = Mrsim("exp vmcpso-table --out " + dir.string() +
                         " --seeds 1 --physics kinematic --iterations 20 --timing-repeats 1 --no-plots");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = ReadCsv(dir / "results.csv");
  ASSERT_EQ(rows.size(), 9u);
  std::set<std::pair<double, double>> cases;
  for (const auto& row : rows) {
    const double td = std::stod(row.at("t_d_s")), g = std::stod(row.at("gamma_d_deg")) * kPi / 180;
    cases.insert({td, std::stod(row.at("gamma_d_deg"))});
    // Independent recomputation from the plan's nodes: t_err = t_d - t_est(N),
    // (4.31)'s sum over k = N-5..N-1 of |wrap(gamma_d - atan2(y(N)-y(k), x(N)-x(k)))|.
    const nlohmann::json plan =
        nlohmann::json::parse(std::ifstream(dir / "plans" / ("case" + row.at("case") + "_seed1.json")));
    const auto& nodes = plan["nodes"];
    const auto& last = nodes.back();
    EXPECT_NEAR(std::stod(row.at("planned_t_err_abs_s")), std::abs(td - last["t"].get<double>()),
                1e-5 * std::max(1.0, std::abs(td - last["t"].get<double>())));
    double sum = 0;
    const size_t N = nodes.size() - 1;
    for (size_t k = N - 5; k < N; ++k) {
      const double a = std::atan2(last["y"].get<double>() - nodes[k]["y"].get<double>(),
                                  last["x"].get<double>() - nodes[k]["x"].get<double>());
      sum += std::abs(Wrap(g - a));
    }
    EXPECT_NEAR(std::stod(row.at("planned_gamma_err_sum_deg")), sum * 180 / kPi, 1e-3 + 1e-5 * sum * 180 / kPi);
    // Executed arrival recomputed from the logged path: first sample within
    // 1 cm of the goal (0.9, 0.9), crossing interpolated from the previous one.
    double prev_t = 0, prev_d = 0, arrival = -1;
    for (const auto& s : ReadCsv(dir / "paths.csv")) {
      if (s.at("case") != row.at("case")) continue;
      const double t = std::stod(s.at("t"));
      const double d = std::hypot(std::stod(s.at("x")) - 0.9, std::stod(s.at("y")) - 0.9);
      if (d <= 0.01) {
        arrival = prev_t + (t - prev_t) * (prev_d - 0.01) / (prev_d - d);
        break;
      }
      prev_t = t;
      prev_d = d;
    }
    ASSERT_FALSE(row.at("arrival_time_s").empty()) << "case " << row.at("case") << " never arrived";
    EXPECT_NEAR(std::stod(row.at("arrival_time_s")), arrival, 2e-3);
    EXPECT_NEAR(std::stod(row.at("executed_t_err_abs_s")), std::abs(td - arrival), 2e-3);
  }
  EXPECT_EQ(cases.size(), 9u);
  const auto times = ReadCsv(dir / "planning_times.csv");
  ASSERT_EQ(times.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(std::stoi(times[i].at("particles")), 100 * (i + 1));
    EXPECT_EQ(std::stoi(times[i].at("plans")), 9);
  }
  // Fig. 4.4 (c) data: 200 particles per iteration of one case, for at most
  // the 20 iterations (a swarm stops once J is at the level of rounding).
  const auto particles = ReadCsv(dir / "particles.csv");
  EXPECT_GT(particles.size(), 0u);
  EXPECT_LE(particles.size(), 20u * 200u);
  EXPECT_EQ(particles.size() % 200u, 0u);
  fs::remove_all(dir);
}

nlohmann::json RunMoving(const fs::path& dir, int seed, const std::string& physics = "kinematic",
                         const std::string& extra = "") {
  const CliRun r = Mrsim("exp moving-target --physics " + physics + " --no-plots --seed " + std::to_string(seed) +
                         " --out " + dir.string() + extra);
  EXPECT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  for (const char* k : {"wall_time_s", "real_time_factor", "plan_time_per_step_ms"}) j.erase(k);
  for (auto& r : j["robots"]) r.erase("plan_time_ms");  // wall time
  return j;
}

TEST(ExpMovingTarget, SameSeedSameSummaryAndTheRendezvousHolds) {
  const fs::path dir = TempDir("moving");
  const nlohmann::json a = RunMoving(dir / "a", 1), b = RunMoving(dir / "b", 1);
  EXPECT_EQ(a, b);
  ASSERT_EQ(a["robots"].size(), 3u);
  std::vector<double> arrivals;
  for (const auto& r : a["robots"]) {
    ASSERT_FALSE(r["arrival_time_s"].is_null()) << r["name"];
    arrivals.push_back(r["arrival_time_s"].get<double>());
    EXPECT_EQ(r["collisions"], 0) << r["name"];
    EXPECT_LE(r["heading_err_deg"].get<double>(), 10.0) << r["name"];
    EXPECT_GT(r["min_robot_distance_m"].get<double>(), 0.07) << r["name"];  // two e-puck radii
    // The run-summary fields `mrsim run` writes for every world.
    for (const char* k : {"t_err_planned_s", "t_err_executed_s", "heading_err_planned_deg", "heading_err_executed_deg",
                          "min_clearance_m", "path_length_m"})
      EXPECT_TRUE(r.contains(k) && r[k].is_number()) << r["name"] << " " << k;
    EXPECT_NEAR(r["t_err_executed_s"].get<double>(), r["t_d_s"].get<double>() - arrivals.back(), 1e-9);
  }
  EXPECT_LE(*std::max_element(arrivals.begin(), arrivals.end()) - *std::min_element(arrivals.begin(), arrivals.end()),
            1.0);
  // Velocities log: the header and one row per robot and control step.
  const auto vel = ReadCsv(dir / "a" / "velocities.csv");
  ASSERT_FALSE(vel.empty());
  EXPECT_EQ(vel.size() % 3, 0u);
  for (const char* k : {"t", "robot", "v", "w"}) EXPECT_TRUE(vel[0].count(k)) << k;
  EXPECT_TRUE(fs::exists(dir / "a" / "snapshot_t00.0.png"));
  fs::remove_all(dir);
}

// docs/moving_target.md's claims in Bullet, on three seeds: all arrive, within 1 s of
// each other, within 10 deg of gamma_d, without a collision.
TEST(ExpMovingTarget, BulletRendezvousHoldsOnEverySeed) {
  const fs::path dir = TempDir("moving_bullet");
  for (int seed = 1; seed <= 3; ++seed) {
    const nlohmann::json s = RunMoving(dir / std::to_string(seed), seed, "bullet");
    EXPECT_EQ(s["thesis_loop"], false);
    ASSERT_TRUE(s["all_arrived"].get<bool>()) << seed;
    EXPECT_LE(s["arrival_spread_s"].get<double>(), 1.0) << seed;
    EXPECT_LE(s["max_heading_err_deg"].get<double>(), 10.0) << seed;
    EXPECT_EQ(s["collisions"], 0) << seed;
    // One agreed arrival time, no earlier than t_d.
    for (const auto& r : s["robots"]) {
      EXPECT_EQ(r["agreed_arrival_time_s"], s["robots"][0]["agreed_arrival_time_s"]);
      EXPECT_GE(r["agreed_arrival_time_s"].get<double>(), r["t_d_s"].get<double>());
    }
  }
  // The loop as printed runs too and says so.
  const nlohmann::json t = RunMoving(dir / "thesis", 1, "kinematic", " --thesis-loop");
  EXPECT_EQ(t["thesis_loop"], true);
  EXPECT_EQ(t["robots"].size(), 3u);
  fs::remove_all(dir);
}

TEST(ExpCli, BadArgumentsExitTwo) {
  EXPECT_EQ(Mrsim("exp").code, 2);
  EXPECT_EQ(Mrsim("exp no-such-experiment").code, 2);
  EXPECT_EQ(Mrsim("exp vmcpso-table").code, 2);  // --out is required
  EXPECT_EQ(Mrsim("exp vmcpso-table --out /tmp/x --seeds 0").code, 2);
  EXPECT_EQ(Mrsim("exp moving-target --out /tmp/x --physics ode").code, 2);
  EXPECT_EQ(Mrsim("exp moving-target --out /tmp/x --world /nonexistent.world").code, 2);
  EXPECT_EQ(Mrsim("exp --help").code, 0);
}

}  // namespace
}  // namespace mrsim::experiments::test
