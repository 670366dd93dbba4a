// The integrated engagement mission (thesis Sect. 5.1, 5.5; docs/engagement.md):
// the attack rules checked on the events against an exact line-of-sight test
// written here (segment against boxes, cylinders and mesh triangles), the
// option rules on the team's state, each behaviour on a small Bullet world,
// determinism, the generator, and `mrsim run` / `exp engagement-baselines`.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "experiments/engagement_mission.h"
#include "sim/episode.h"
#include "sim/model.h"
#include "sim/world_file.h"
#include "sim/world_generator.h"
#include "sim/world_validate.h"
#include "tests/experiments/cli_runner.h"

namespace mrsim::experiments {
namespace {

namespace fs = std::filesystem;
using planners::team::Option;
using test::Mrsim;

const std::string kWorld = std::string(MRSIM_SOURCE_DIR) + "/worlds/engagement.world";

// --- An exact line-of-sight test independent of the FCL one -------------

// Does segment a-b (3D) touch the box of full size `size` centred in its frame?
bool SegmentHitsBox(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& half) {
  double t0 = 0, t1 = 1;  // slab clipping (Liang-Barsky)
  const Eigen::Vector3d d = b - a;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (a[k] < -half[k] || a[k] > half[k]) return false;
      continue;
    }
    double u = (-half[k] - a[k]) / d[k], v = (half[k] - a[k]) / d[k];
    if (u > v) std::swap(u, v);
    t0 = std::max(t0, u);
    t1 = std::min(t1, v);
    if (t0 > t1) return false;
  }
  return true;
}

// Segment against a z-axis cylinder of radius r and length len centred at the origin.
bool SegmentHitsCylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, double len) {
  // Clip to the height slab, then the least distance of the clipped part to the axis.
  double t0 = 0, t1 = 1;
  const Eigen::Vector3d d = b - a;
  if (std::abs(d.z()) < 1e-15) {
    if (std::abs(a.z()) > len / 2) return false;
  } else {
    double u = (-len / 2 - a.z()) / d.z(), v = (len / 2 - a.z()) / d.z();
    if (u > v) std::swap(u, v);
    t0 = std::max(t0, u);
    t1 = std::min(t1, v);
    if (t0 > t1) return false;
  }
  const Eigen::Vector2d p = a.head<2>() + t0 * d.head<2>(), q = a.head<2>() + t1 * d.head<2>();
  const Eigen::Vector2d e = q - p;
  const double s = e.squaredNorm() > 0 ? std::clamp(-p.dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p + s * e).norm() <= r;
}

// Moller-Trumbore: does segment a-b cross triangle (v0, v1, v2)?
bool SegmentHitsTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& v0,
                         const Eigen::Vector3d& v1, const Eigen::Vector3d& v2) {
  const Eigen::Vector3d d = b - a, e1 = v1 - v0, e2 = v2 - v0;
  const Eigen::Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-18) return false;
  const Eigen::Vector3d s = a - v0;
  const double u = s.dot(p) / det;
  if (u < 0 || u > 1) return false;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0 || u + v > 1) return false;
  const double t = e2.dot(q) / det;
  return t >= 0 && t <= 1;
}

bool ExactLineOfSight(const sim::Model& model, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const auto& obstacles = model.def().obstacles;
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const sim::ObstacleDef& o = obstacles[i];
    const Eigen::Isometry3d X_SW = o.X_WS.inverse();
    const Eigen::Vector3d la = X_SW * a, lb = X_SW * b;
    bool hit = false;
    switch (o.shape) {
      case sim::ShapeKind::kBox: hit = SegmentHitsBox(la, lb, o.box_size_m / 2); break;
      case sim::ShapeKind::kCylinder: hit = SegmentHitsCylinder(la, lb, o.radius_m, o.length_m); break;
      case sim::ShapeKind::kSphere: {
        const Eigen::Vector3d e = lb - la;
        const double s = std::clamp(-la.dot(e) / e.squaredNorm(), 0.0, 1.0);
        hit = (la + s * e).norm() <= o.radius_m;
        break;
      }
      case sim::ShapeKind::kMesh: {
        const sim::TriangleMesh* m = model.obstacle_mesh(static_cast<int>(i));
        for (const auto& t : m->triangles)
          if (SegmentHitsTriangle(la, lb, m->vertices[t[0]], m->vertices[t[1]], m->vertices[t[2]])) {
            hit = true;
            break;
          }
        break;
      }
    }
    if (hit) return false;
  }
  return true;
}

TEST(ExactLineOfSight, AgreesWithHandComputedCases) {
  // A unit box at the origin and a cylinder of radius 0.2 at (2, 0), both 1 m tall.
  sim::WorldDef def;
  def.arena_min_m = {-3, -3};
  def.arena_max_m = {3, 3};
  sim::ObstacleDef box;
  box.X_WS.translation() = Eigen::Vector3d(0, 0, 0.5);
  box.box_size_m = Eigen::Vector3d(1, 1, 1);
  sim::ObstacleDef cyl;
  cyl.shape = sim::ShapeKind::kCylinder;
  cyl.radius_m = 0.2;
  cyl.length_m = 1;
  cyl.X_WS.translation() = Eigen::Vector3d(2, 0, 0.5);
  def.obstacles = {box, cyl};
  const auto model = sim::Model::Compile(def);
  EXPECT_FALSE(ExactLineOfSight(*model, {-1, 0, 0.1}, {1, 0, 0.1}));      // through the box
  EXPECT_TRUE(ExactLineOfSight(*model, {-1, 0.6, 0.1}, {1, 0.6, 0.1}));   // beside it
  EXPECT_TRUE(ExactLineOfSight(*model, {-1, 0, 1.2}, {1, 0, 1.2}));       // over it
  EXPECT_FALSE(ExactLineOfSight(*model, {2, -1, 0.1}, {2, 1, 0.1}));      // through the cylinder
  EXPECT_TRUE(ExactLineOfSight(*model, {2.25, -1, 0.1}, {2.25, 1, 0.1}));  // 5 cm past its radius
  EXPECT_FALSE(ExactLineOfSight(*model, {2.15, -1, 0.1}, {2.15, 1, 0.1}));
}

// --- One episode with the team's state recorded --------------------------

// Each robot's option and fire target (true threat index) as set by the
// last Act, and every attack checked against them when it shows up.
struct RuleChecker final : public sim::EpisodeObserver {
  explicit RuleChecker(const EngagementEpisode& e) : ep(e) {}
  void Observe(const sim::World& world, const sim::EpisodeFrame& f) override {
    option.clear();
    target.clear();
    const auto& known = world.c2()->known_threats();
    for (size_t k = 0; k < known.size(); ++k)
      if (known[k].truth >= 0 && !known_at.count(known[k].truth)) known_at[known[k].truth] = known[k].first_seen_s;
    for (int i = 0; i < world.ugv_count(); ++i) {
      option.push_back(ep.team().option(i));
      const auto& path = ep.team().cbba_path(i);
      for (int id : path) {
        ++assigned;
        if (id < 0 || id >= static_cast<int>(known.size())) ++assigned_unknown;
      }
      target.push_back(!path.empty() && option[i] == Option::kEngagement ? known[path.front()].truth : -1);
    }
    // The attacks of the period just ended, under the state its Act set.
    for (; seen < world.events().size(); ++seen) {
      const sim::EngagementEvent& e = world.events()[seen];
      if (e.attacker_side != sim::Side::kRobot) continue;
      ++robot_attacks;
      ASSERT_FALSE(option.empty());
      const int i = e.attacker;
      if (option[i] != Option::kEngagement) ++fired_outside_engagement;
      if (target[i] != e.target) ++fired_off_target;
      if (known_at.count(e.target) == 0 || known_at[e.target] > e.t_s) ++fired_at_unknown;
    }
    (void)f;
  }
  const EngagementEpisode& ep;
  size_t seen = 0;
  std::vector<Option> option;
  std::vector<int> target;
  std::map<int, double> known_at;
  int robot_attacks = 0, fired_outside_engagement = 0, fired_off_target = 0, fired_at_unknown = 0;
  long assigned = 0, assigned_unknown = 0;
};

TEST(EngagementMission, RobotsFireOnlyInEngagementAtTheirCbbaTargetAndOnlyAtKnownThreats) {
  const auto model = sim::Model::Load(kWorld);
  for (const char* policy : {"rule", "random"}) {
    EngagementSettings s;
    s.physics = sim::PhysicsBackend::kKinematic;
    s.policy = policy;
    s.seed = 3;
    EngagementEpisode ep(model, s);
    RuleChecker check(ep);
    sim::EpisodeObserver* obs[] = {&check};
    const EngagementResult r = ep.Run(obs);
    EXPECT_GT(check.robot_attacks, 0) << policy << ": the check needs attacks to look at";
    EXPECT_GT(check.assigned, 0) << policy;
    EXPECT_EQ(check.fired_outside_engagement, 0) << policy;
    EXPECT_EQ(check.fired_off_target, 0) << policy;
    EXPECT_EQ(check.fired_at_unknown, 0) << policy;
    EXPECT_EQ(check.assigned_unknown, 0) << policy;
    EXPECT_GE(r.survival_rate, 0.0);
    EXPECT_LE(r.survival_rate, 1.0);
  }
}

TEST(EngagementMission, WithoutUavsNothingIsKnownSoNothingIsAssignedOrAttackedByRobots) {
  sim::WorldDef def = sim::LoadWorldFile(kWorld);
  def.uavs.clear();
  const auto model = sim::Model::Compile(def);
  EngagementSettings s;
  s.physics = sim::PhysicsBackend::kKinematic;
  EngagementEpisode ep(model, s);
  const EngagementResult r = ep.Run();
  for (const sim::EngagementEvent& e : r.events) EXPECT_EQ(e.attacker_side, sim::Side::kThreat);
  for (const auto& d : r.decisions) EXPECT_EQ(d.option, Option::kMoveToGoal) << "no task: the rule sends robots to the goal";
  for (int i = 0; i < ep.world().ugv_count(); ++i) EXPECT_TRUE(ep.team().cbba_path(i).empty());
}

// --- events.csv of `mrsim run` --------------------------------------------

struct RunOut {
  fs::path dir;
  test::CliRun cli;
};
RunOut RunCli(const std::string& name, const std::string& extra) {
  RunOut o;
  o.dir = fs::path(::testing::TempDir()) / ("engagement_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(o.dir);
  o.cli = Mrsim("run " + kWorld + " --out " + o.dir.string() + " " + extra);
  return o;
}
std::string Slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(EngagementRun, EveryAttackInEventsCsvWasInRangeAfterItsCooldownAndInExactLineOfSight) {
  const RunOut run = RunCli("events", "--seed 1 --physics bullet");
  ASSERT_EQ(run.cli.code, 0) << run.cli.err;
  const auto model = sim::Model::Load(kWorld);
  const sim::WorldDef& def = model->def();
  std::map<std::string, int> ugv_type, threat_type;
  for (const auto& u : def.ugvs) ugv_type[u.name] = u.type;
  for (const auto& t : def.threats) threat_type[t.name] = t.type;
  const auto rows = test::ReadCsv(run.dir / "events.csv");
  ASSERT_GT(rows.size(), 3u);
  std::map<std::string, double> last_attack;
  int robot_rows = 0, threat_rows = 0;
  for (const auto& r : rows) {
    const bool robot = r.at("attacker_side") == "robot";
    (robot ? robot_rows : threat_rows)++;
    const std::string& a = r.at("attacker");
    const int type = robot ? ugv_type.at(a) : threat_type.at(a);
    const double range = (robot ? def.mission.engagement.ugv_types : def.mission.engagement.threat_types)[type - 1].attack_range_m;
    const double cooldown = (robot ? def.mission.engagement.ugv_types : def.mission.engagement.threat_types)[type - 1].cooldown_s;
    const Eigen::Vector3d pa(std::stod(r.at("attacker_x")), std::stod(r.at("attacker_y")), 0.05);
    const Eigen::Vector3d pt(std::stod(r.at("target_x")), std::stod(r.at("target_y")), 0.05);
    const double t = std::stod(r.at("t_s"));
    EXPECT_LE((pa - pt).norm(), range + 1e-5) << "attack by " << a << " at " << t;
    EXPECT_NEAR((pa - pt).norm(), std::stod(r.at("distance_m")), 1e-5);
    if (last_attack.count(a)) {
      EXPECT_GT(t - last_attack[a], cooldown - 1e-9) << a << " fired during its cooldown (2.9)";
    }
    last_attack[a] = t;
    // Positions are printed to 1e-6 m: a sight line grazing a corner could
    // flip within that, so the exact test is asked of the endpoints as printed.
    EXPECT_TRUE(ExactLineOfSight(*model, pa, pt)) << a << " -> " << r.at("target") << " at " << t;
    const double p = std::stod(r.at("p_kill"));
    EXPECT_GT(p, 0.0) << "nobody fires a weapon that cannot hurt";
  }
  EXPECT_GT(robot_rows, 0);
  EXPECT_GT(threat_rows, 0);
  // The summary's fields.
  const nlohmann::json s = nlohmann::json::parse(Slurp(run.dir / "summary.json"));
  for (const char* k : {"survival_rate", "destruction_rate", "robots", "threats", "seed", "physics", "policy", "wall_time_s"})
    EXPECT_TRUE(s.contains(k)) << k;
  ASSERT_EQ(s["robots"].size(), def.ugvs.size());
  int alive = 0;
  for (const auto& r : s["robots"]) {
    alive += r["alive"].get<bool>();
    double secs = 0;
    for (const auto& [k, v] : r["option_seconds"].items()) secs += v.get<double>();
    if (r["alive"].get<bool>()) {
      EXPECT_NEAR(secs, s["end_time_s"].get<double>(), 0.051) << r["name"];
    }
  }
  EXPECT_DOUBLE_EQ(s["survival_rate"].get<double>(), alive / static_cast<double>(def.ugvs.size()));
  const auto options = test::ReadCsv(run.dir / "options.csv");
  EXPECT_GE(options.size(), def.ugvs.size());
  EXPECT_TRUE(fs::exists(run.dir / "trajectory.csv"));
}

TEST(EngagementRun, SameSeedSameOutputsInBothPhysicsAndWhateverTheJobs) {
  for (const char* physics : {"kinematic", "bullet"}) {
    const RunOut a = RunCli(std::string("det_a_") + physics, std::string("--seed 2 --jobs 1 --physics ") + physics);
    const RunOut b = RunCli(std::string("det_b_") + physics, std::string("--seed 2 --jobs 2 --physics ") + physics);
    ASSERT_EQ(a.cli.code, 0) << a.cli.err;
    ASSERT_EQ(b.cli.code, 0) << b.cli.err;
    EXPECT_EQ(Slurp(a.dir / "events.csv"), Slurp(b.dir / "events.csv")) << physics;
    EXPECT_EQ(Slurp(a.dir / "options.csv"), Slurp(b.dir / "options.csv")) << physics;
    EXPECT_EQ(Slurp(a.dir / "trajectory.csv"), Slurp(b.dir / "trajectory.csv")) << physics;
    auto strip = [](nlohmann::json j) {
      j.erase("wall_time_s");
      j.erase("timing");
      return j.dump();
    };
    EXPECT_EQ(strip(nlohmann::json::parse(Slurp(a.dir / "summary.json"))),
              strip(nlohmann::json::parse(Slurp(b.dir / "summary.json"))));
  }
  const RunOut c = RunCli("det_c", "--seed 3 --physics kinematic");
  ASSERT_EQ(c.cli.code, 0);
  const RunOut a = RunCli("det_a_kinematic2", "--seed 2 --physics kinematic");
  EXPECT_NE(Slurp(a.dir / "events.csv"), Slurp(c.dir / "events.csv")) << "another seed, other kills";
}

TEST(EngagementRun, BadPolicyAndScoringFilesAreInputErrors) {
  const RunOut a = RunCli("bad_policy", "--policy fixed:9");
  EXPECT_EQ(a.cli.code, 2);
  EXPECT_NE(a.cli.err.find("--policy"), std::string::npos) << a.cli.err;
  const std::string bad = test::WriteTemp("scoring_bad.json", R"({"scoring_matrix": [[1, 2], [3, 4]]})");
  const RunOut b = RunCli("bad_scoring", "--scoring-matrix " + bad);
  EXPECT_EQ(b.cli.code, 2);
  EXPECT_NE(b.cli.err.find("scoring_bad.json"), std::string::npos) << b.cli.err;
  const std::string good = test::WriteTemp("scoring_ok.json", R"({"M_star": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]})");
  const RunOut c = RunCli("good_scoring", "--scoring-matrix " + good + " --physics kinematic --seed 1");
  ASSERT_EQ(c.cli.code, 0) << c.cli.err;
  const nlohmann::json s = nlohmann::json::parse(Slurp(c.dir / "summary.json"));
  EXPECT_EQ(s["scoring_matrix"][0][0].get<double>(), 1.0);
  EXPECT_EQ(s["scoring_matrix"][0][1].get<double>(), 0.0);
}

// --- The generator ------------------------------------------------------------

TEST(EngagementGenerator, SameSeedSameBytesAndFiftyScenariosPassCheckAndRun) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("engagement_gen_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const auto a = Mrsim("world generate --mission engagement --seed 7 -o " + (dir / "a.world").string());
  const auto b = Mrsim("world generate --mission engagement --seed 7 -o " + (dir / "b.world").string());
  const auto c = Mrsim("world generate --mission engagement --seed 8 -o " + (dir / "c.world").string());
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0);
  ASSERT_EQ(c.code, 0);
  EXPECT_EQ(Slurp(dir / "a.world"), Slurp(dir / "b.world"));
  EXPECT_NE(Slurp(dir / "a.world"), Slurp(dir / "c.world"));
  const auto chk = Mrsim("world check " + (dir / "a.world").string());
  EXPECT_EQ(chk.code, 0) << chk.err;
  // Seeds 100-149, and seed 80, whose crowded first obstacle layout once
  // failed the generator (it now starts the layout again).
  std::vector<int> seeds{80};
  for (int seed = 100; seed < 150; ++seed) seeds.push_back(seed);
  for (int seed : seeds) {
    sim::EngagementWorldOptions o;
    o.mission_time_s = 4.0;  // a short run each: the scenario must run, not finish
    sim::WorldDef def = GenerateEngagementScenario(static_cast<std::uint64_t>(seed), o);
    std::vector<sim::Diagnostic> errors;
    sim::ValidateWorld(def, &errors, nullptr);
    EXPECT_TRUE(errors.empty()) << "seed " << seed << ": " << (errors.empty() ? "" : errors[0].message);
    ASSERT_EQ(def.ugvs.size(), 6u);
    ASSERT_EQ(def.threats.size(), 20u);
    ASSERT_EQ(def.obstacles.size(), 20u);
    int meshes = 0;
    for (const auto& ob : def.obstacles) meshes += ob.shape == sim::ShapeKind::kMesh;
    EXPECT_GE(meshes, 2);
    // No threat has a robot in its attack range at t = 0.
    for (const auto& t : def.threats)
      for (const auto& u : def.ugvs)
        EXPECT_GT((t.position_m.head<2>() - u.pose.xyz_m.head<2>()).norm(),
                  def.mission.engagement.threat_types[t.type - 1].attack_range_m);
    EngagementSettings s;
    s.physics = sim::PhysicsBackend::kKinematic;
    s.seed = static_cast<std::uint64_t>(seed);
    EngagementEpisode ep(sim::Model::Compile(def), s);
    const EngagementResult r = ep.Run();
    EXPECT_NEAR(r.end_time_s, 4.0, 1e-6) << "seed " << seed;
  }
}

TEST(EngagementBaselines, WritesOneRowPerScenarioAndPolicyAndATable) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("engagement_base_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const auto r = Mrsim("exp engagement-baselines --out " + dir.string() + " --scenarios 2 --policies rule,fixed:5 --jobs 2");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = test::ReadCsv(dir / "results.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& row : rows) {
    const double s = std::stod(row.at("survival_rate")), d = std::stod(row.at("destruction_rate"));
    EXPECT_NEAR(std::stod(row.at("sum")), s + d, 1e-6);
    if (row.at("policy") == "fixed:5") {
      EXPECT_EQ(d, 0.0) << "robots in Standby never fire";
    }
  }
  const std::string table = Slurp(dir / "table.md");
  EXPECT_NE(table.find("| rule |"), std::string::npos);
  EXPECT_NE(table.find("| fixed:5 |"), std::string::npos);
}

}  // namespace
}  // namespace mrsim::experiments
