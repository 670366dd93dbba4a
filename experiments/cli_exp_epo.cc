// `mrsim exp epo`: EPO of the CBBA scoring matrix on the Sect. 3.3 scenario
// (Algorithm 4), with checkpoints, held-out evaluation, Fig. 3.2 / 3.3.
#include <unistd.h>

#include <chrono>
#include <functional>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/episode_farm.h"
#include "experiments/run_support.h"
#include "experiments/json_input.h"
#include "planners/epo.h"
#include "render/image.h"
#include "render/renderer.h"
#include "sim/epo_scenario.h"
#include "sim/model.h"
#include "sim/parse.h"

namespace mrsim::experiments {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const char* kEpoUsage =
    "usage: mrsim exp epo --out DIR [--particles 10] [--episodes 100] [--iterations 50]\n"
    "                     [--jobs N] [--seed S] [--heldout 1000] [--resume] [--no-images] [--mpi]\n"
    "  Optimises the CBBA scoring matrix M with EPO (thesis Algorithm 4, Table 3.1) on\n"
    "  the Sect. 3.3 battlefield and evaluates M*, M = ones (distance only) and random M\n"
    "  on held-out episodes. Writes DIR/results.json, DIR/survivability.csv,\n"
    "  DIR/heldout.csv, DIR/epo_survivability.png (needs python3-matplotlib),\n"
    "  DIR/allocation_mstar.png and DIR/allocation_distance.png (Fig. 3.3), and\n"
    "  DIR/checkpoint.json after every iteration (docs/epo.md).\n"
    "  --out DIR        output folder (required)\n"
    "  --particles P    swarm size (default 10)\n"
    "  --episodes E     training episodes per particle evaluation (default 100)\n"
    "  --iterations I   PSO iterations (default 50)\n"
    "  --heldout H      held-out episodes of the comparison, at least 2 (default 1000)\n"
    "  --seed S         random seed (default 1)\n"
    "  --jobs N         worker threads (default: all cores); results do not depend on it\n"
    "  --resume         continue from DIR/checkpoint.json (or start afresh without one)\n"
    "  --no-images      skip the two allocation PNGs (the plot of the data is still drawn)\n"
    "  --mpi            under mpirun: the episodes are dealt to the ranks (--jobs threads each);\n"
    "                   rank 0 writes the outputs; results do not depend on the rank count\n"
    "                   (docs/mpi.md)\n";

// Training episodes, held-out episodes and the random matrices of the held-out
// comparison come from disjoint streams of the seed.
constexpr std::uint64_t kTrainStream = 0, kHeldOutStream = 1, kRandomMStream = 2;

const Eigen::Matrix3d kThesisMStar = (Eigen::Matrix3d() << 3.48517, 0, 0, 0.464493, 4.23875, 0, 3.15284, 4.93702,
                                      9.29547)
                                         .finished();

int ParseCount(const std::string& flag, const std::string& v, int lo, int hi) {
  const auto n = sim::ParseInteger(v);
  if (!n || *n < lo || *n > hi)
    throw InputError(flag + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got \"" + v + "\"");
  return static_cast<int>(*n);
}

json MatrixJson(const Eigen::Matrix3d& M) {
  json j = json::array();
  for (int r = 0; r < 3; ++r) j.push_back({M(r, 0), M(r, 1), M(r, 2)});
  return j;
}

json ScenarioJson(const sim::EpoScenarioParams& p) {
  json starts = json::array();
  for (const auto& s : p.robot_starts_m) starts.push_back({s.x(), s.y()});
  json ranges_u = json::array(), ranges_t = json::array(), cool_u = json::array(), cool_t = json::array();
  for (int k = 0; k < 3; ++k) {
    ranges_u.push_back(p.engagement.ugv_types[k].attack_range_m);
    ranges_t.push_back(p.engagement.threat_types[k].attack_range_m);
    cool_u.push_back(p.engagement.ugv_types[k].cooldown_s);
    cool_t.push_back(p.engagement.threat_types[k].cooldown_s);
  }
  json ugv_kill = json::array(), threat_kill = json::array();
  for (int a = 0; a < 3; ++a) {
    ugv_kill.push_back({p.engagement.ugv_kill[a][0], p.engagement.ugv_kill[a][1], p.engagement.ugv_kill[a][2]});
    threat_kill.push_back({p.engagement.threat_kill[a][0], p.engagement.threat_kill[a][1], p.engagement.threat_kill[a][2]});
  }
  return {{"arena_m", {p.arena_min_m.x(), p.arena_min_m.y(), p.arena_max_m.x(), p.arena_max_m.y()}},
          {"robot_types", p.robot_types},
          {"robot_starts_m", starts},
          {"goal_m", {p.goal_m.x(), p.goal_m.y()}},
          {"threat_count", p.threat_count},
          {"start_clearance_m", p.start_clearance_m},
          {"robot_speed_mps", p.robot_speed_mps},
          {"dt_s", p.dt_s},
          {"mission_time_s", p.mission_time_s},
          {"standoff_fraction", p.standoff_fraction},
          {"max_tasks", p.max_tasks},
          {"robots_engage_only_target", p.robots_engage_only_target},
          {"idle_to_goal", p.idle_to_goal},
          {"ugv_attack_range_m", ranges_u},
          {"threat_attack_range_m", ranges_t},
          {"ugv_cooldown_s", cool_u},
          {"threat_cooldown_s", cool_t},
          {"ugv_kill", ugv_kill},
          {"threat_kill", threat_kill}};
}

// ---- checkpoint -----------------------------------------------------------

json MatrixXdJson(const Eigen::MatrixXd& A) {
  json j = json::array();
  for (Eigen::Index c = 0; c < A.cols(); ++c) {
    json col = json::array();
    for (Eigen::Index r = 0; r < A.rows(); ++r) col.push_back(A(r, c));
    j.push_back(col);
  }
  return j;
}

Eigen::MatrixXd MatrixXdOf(const json& j, Eigen::Index rows) {
  Eigen::MatrixXd A(rows, static_cast<Eigen::Index>(j.size()));
  for (size_t c = 0; c < j.size(); ++c) {
    if (static_cast<Eigen::Index>(j[c].size()) != rows) throw std::runtime_error("bad matrix column");
    for (Eigen::Index r = 0; r < rows; ++r) A(r, static_cast<Eigen::Index>(c)) = j[c][r].get<double>();
  }
  return A;
}

json RunKey(const planners::EpoOptions& o, std::uint64_t seed, int heldout) {
  return {{"particles", o.particles}, {"episodes", o.episodes}, {"iterations", o.iterations},
          {"seed", seed},             {"heldout", heldout}};
}

json CheckpointJson(const planners::EpoState& st, const json& key) {
  json pc = json::array();
  for (Eigen::Index s = 0; s < st.swarm.pbest_cost.size(); ++s) {
    const double c = st.swarm.pbest_cost(s);
    pc.push_back(std::isfinite(c) ? json(c) : json(nullptr));
  }
  json positions = json::array();
  for (const auto& it : st.positions) {
    json row = json::array();
    for (const auto& p : it) row.push_back(p);
    positions.push_back(row);
  }
  return {{"format", "mrsim-epo-checkpoint-1"},
          {"run", key},
          {"iteration", st.iteration},
          {"swarm",
           {{"X", MatrixXdJson(st.swarm.X)},
            {"V", MatrixXdJson(st.swarm.V)},
            {"pbest", MatrixXdJson(st.swarm.pbest)},
            {"pbest_cost", pc},
            {"gbest", st.swarm.gbest},
            {"iteration", st.swarm.iteration}}},
          {"rng", {st.rng[0], st.rng[1], st.rng[2], st.rng[3]}},
          {"values", st.values},
          {"positions", positions},
          {"gbest_value", st.gbest_value}};
}

planners::EpoState StateOf(const json& j) {
  planners::EpoState st;
  const json& sw = j.at("swarm");
  st.swarm.X = MatrixXdOf(sw.at("X"), 9);
  st.swarm.V = MatrixXdOf(sw.at("V"), 9);
  st.swarm.pbest = MatrixXdOf(sw.at("pbest"), 9);
  const json& pc = sw.at("pbest_cost");
  st.swarm.pbest_cost.resize(static_cast<Eigen::Index>(pc.size()));
  for (size_t s = 0; s < pc.size(); ++s)
    st.swarm.pbest_cost(static_cast<Eigen::Index>(s)) =
        pc[s].is_null() ? std::numeric_limits<double>::infinity() : pc[s].get<double>();
  st.swarm.gbest = sw.at("gbest").get<Eigen::Index>();
  st.swarm.iteration = sw.at("iteration").get<int>();
  for (int i = 0; i < 4; ++i) st.rng[i] = j.at("rng").at(i).get<std::uint64_t>();
  st.iteration = j.at("iteration").get<int>();
  st.values = j.at("values").get<std::vector<std::vector<double>>>();
  for (const auto& row : j.at("positions")) st.positions.push_back(row.get<std::vector<std::array<double, 9>>>());
  st.gbest_value = j.at("gbest_value").get<std::vector<double>>();
  return st;
}

// ---- held-out statistics ----------------------------------------------------

json Summary(const std::vector<double>& r) {
  const double n = static_cast<double>(r.size());
  double sum = 0;
  for (double x : r) sum += x;
  const double mean = sum / n;
  double ss = 0;
  for (double x : r) ss += (x - mean) * (x - mean);
  const double sd = r.size() > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  const double half = 1.959963984540054 * sd / std::sqrt(n);  // normal approximation
  return {{"mean", mean}, {"std", sd}, {"ci95", {mean - half, mean + half}}, {"episodes", r.size()}};
}

// ---- Fig. 3.3 ---------------------------------------------------------------

std::string TypeLabel(char side, int type) {
  std::string s(2, side);
  s[1] = static_cast<char>('0' + type);
  return s;
}

void RenderAllocation(const sim::EpoScenarioParams& p, const sim::EpoInitialCondition& ic, const Eigen::Matrix3d& M,
                      const sim::Engagement& engagement, const std::string& title, const fs::path& out,
                      render::Renderer& renderer) {
  const int nu = static_cast<int>(p.robot_types.size());
  // The team's first auction: every robot at its start, every threat alive.
  const sim::World world(sim::Model::Compile(sim::EpoWorldDef(p, ic)), sim::EpoWorldOptions(p), 0);
  const auto paths = planners::team::EpoTeam(sim::EpoTeamOptionsFor(p, M, engagement)).Assign(world.Observe());
  render::SceneState scene;
  for (int i = 0; i < nu; ++i) {
    const render::Rgba col = render::RobotTypeColor(p.robot_types[i]);
    render::Polyline line;
    line.points_m.push_back(Eigen::Vector3d(p.robot_starts_m[i].x(), p.robot_starts_m[i].y(), 1));
    for (int j : paths[i]) line.points_m.push_back(Eigen::Vector3d(ic.threat_positions_m[j].x(), ic.threat_positions_m[j].y(), 1));
    line.color = col;
    line.width_px = 3;
    if (line.points_m.size() > 1) scene.polylines.push_back(line);
    render::Marker m;
    m.p_m = line.points_m.front();
    m.color = col;
    m.shape = render::MarkerShape::kDisc;
    m.size_px = 16;
    m.label = TypeLabel('U', p.robot_types[i]);
    scene.markers.push_back(m);
  }
  for (size_t j = 0; j < ic.threat_types.size(); ++j) {
    render::Marker m;
    m.p_m = Eigen::Vector3d(ic.threat_positions_m[j].x(), ic.threat_positions_m[j].y(), 1);
    m.color = render::RobotTypeColor(ic.threat_types[j]);
    m.shape = render::MarkerShape::kTriangle;
    m.size_px = 14;
    m.label = TypeLabel('T', ic.threat_types[j]);
    scene.markers.push_back(m);
  }
  // The title and the legend in the side panel, beside the arena.
  for (size_t at = 0, next; at < title.size(); at = next + 1) {  // one status line per "\n"-separated part
    next = std::min(title.find('\n', at), title.size());
    scene.hud.status.push_back({title.substr(at, next - at), render::Rgba{0, 0, 0, 0}});
  }
  for (int t = 1; t <= 3; ++t) {
    const render::Rgba c = render::RobotTypeColor(t);
    scene.hud.legend.push_back({"robot of type " + std::to_string(t) + " (U" + std::to_string(t) + ")", c,
                                render::LegendSymbol::kMarker, render::MarkerShape::kDisc, true});
    scene.hud.legend.push_back({"threat of type " + std::to_string(t) + " (T" + std::to_string(t) + ")", c,
                                render::LegendSymbol::kMarker, render::MarkerShape::kTriangle, true});
  }
  scene.hud.legend.push_back({"robot's CBBA path", render::Rgba{0.3f, 0.3f, 0.3f, 1}, render::LegendSymbol::kLine,
                              render::MarkerShape::kDisc, true});
  constexpr int kW = 1280, kH = 800;
  float panel = -1;
  const render::Camera camera = renderer.TopView(kW, kH, &panel);
  scene.hud.panel_left_px = panel;
  render::WritePng(renderer.Render(camera, scene, kW, kH), out.string());
}

}  // namespace

namespace {

struct EpoRun {
  planners::EpoOptions opt;  // Table 3.1
  std::uint64_t seed = 1;
  int heldout = 1000;
  bool resume = false, images = true, mpi = false;
  std::string out;
};

EpoRun ParseEpoArgs(const Args& args) {
  EpoRun r;
  r.opt.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  ArgCursor cur(args, kEpoUsage);
  while (cur.Next()) {
    const std::string a = cur.arg();
    if (a == "--out") r.out = cur.Value();
    else if (a == "--particles") r.opt.particles = ParseCount(a, cur.Value(), 1, 10000);
    else if (a == "--episodes") r.opt.episodes = ParseCount(a, cur.Value(), 1, 1000000);
    else if (a == "--iterations") r.opt.iterations = ParseCount(a, cur.Value(), 1, 100000);
    else if (a == "--jobs") r.opt.jobs = ParseCount(a, cur.Value(), 1, 1024);
    else if (a == "--heldout") r.heldout = ParseCount(a, cur.Value(), 2, 1000000);
    else if (a == "--seed") r.seed = ParseSeed(a, cur.Value());
    else if (a == "--resume") r.resume = true;
    else if (a == "--no-images") r.images = false;
    else if (a == "--mpi") r.mpi = true;
    else cur.Unknown();
  }
  if (r.out.empty()) throw InputError(std::string("exp epo needs --out DIR\n") + kEpoUsage);
  return r;
}

// Episodes first..first+episodes-1 of every matrix on the farm: out[m][n];
// item t is the pair (t / episodes, t % episodes).
std::vector<std::vector<double>> FarmEpisodes(EpisodeFarm& farm, const planners::EpisodeEvaluator& evaluate,
                                              const std::vector<Eigen::Matrix3d>& Ms, int first, int episodes) {
  const std::vector<double> flat =
      farm.MapDoubles(static_cast<long>(Ms.size()) * episodes, [&](long t, int worker) {
        const planners::EpisodeEvaluator on_worker = [&](const Eigen::Matrix3d& M, int n, int) {
          return evaluate(M, n, worker);
        };
        return planners::EvaluateEpisodes(on_worker, {Ms[t / episodes]}, first + static_cast<int>(t % episodes), 1, 1)[0][0];
      });
  std::vector<std::vector<double>> out(Ms.size());
  for (size_t m = 0; m < Ms.size(); ++m)
    out[m].assign(flat.begin() + static_cast<long>(m) * episodes, flat.begin() + static_cast<long>(m + 1) * episodes);
  return out;
}

// Algorithm 4 from scratch or from the checkpoint, writing the checkpoint
// after every iteration (rank 0; the others get its checkpoint text).
std::unique_ptr<planners::Epo> Optimise(const EpoRun& run, EpisodeFarm& farm, const planners::EpisodeEvaluator& train,
                                        const fs::path& checkpoint, const std::function<double()>& elapsed) {
  const bool tty = farm.root() && isatty(STDERR_FILENO);
  const json key = RunKey(run.opt, run.seed, run.heldout);
  std::unique_ptr<planners::Epo> epo;
  // "1" + the checkpoint's text, or "0" when there is none to resume from.
  const std::string saved = farm.Broadcast(
      farm.root() && run.resume && fs::exists(checkpoint) ? "1" + ReadTextFile(checkpoint.string()) : "0");
  if (saved[0] == '1') {
    const json cj = ParseJsonText(saved.substr(1), checkpoint.string());
    if (!cj.is_object() || !cj.contains("format") || cj["format"] != "mrsim-epo-checkpoint-1")
      throw InputError(checkpoint.string() + ": not an mrsim EPO checkpoint (delete it or drop --resume)");
    if (!cj.contains("run") || cj["run"] != key)
      throw InputError(checkpoint.string() + ": written by a run with other options (" + Describe(cj.value("run", json())) +
                       ", expected " + sim::Excerpt(key.dump(), 300) + "): delete it or drop --resume");
    try {  // A damaged checkpoint: name the file, never echo its values.
      epo = std::make_unique<planners::Epo>(run.opt, train, StateOf(cj));
    } catch (const std::exception& e) {
      throw InputError(checkpoint.string() + ": damaged EPO checkpoint: " + sim::Excerpt(e.what(), 200));
    }
    if (tty) std::cerr << "exp epo: resuming after iteration " << epo->state().iteration << "\n";
  } else {
    epo = std::make_unique<planners::Epo>(run.opt, train, run.seed);
  }
  epo->set_batch_evaluator([&](const std::vector<Eigen::Matrix3d>& Ms, int first, int episodes) {
    return FarmEpisodes(farm, train, Ms, first, episodes);
  });
  epo->Run([&](const planners::Epo& e) {
    if (farm.root()) WriteFileAtomic(checkpoint.string(), CheckpointJson(e.state(), key).dump());
    if (tty) {
      const auto& v = e.state().values.back();
      double mean = 0;
      for (double x : v) mean += x;
      mean /= static_cast<double>(v.size());
      std::fprintf(stderr, "\rexp epo: iteration %d/%d  mean %.3f  best %.3f  [%.1f s]   ", e.state().iteration,
                   run.opt.iterations, mean, e.state().gbest_value.back(), elapsed());
    }
  });
  if (tty) std::cerr << "\n";
  return epo;
}

// Held-out survivability per episode: M*, M = ones (distance only), the
// thesis's M*, and a uniform random M per episode.
struct HeldOut {
  std::vector<std::vector<double>> R;  // M*, ones, thesis M*
  std::vector<double> random, diff;    // random M; M* - ones
};

HeldOut EvaluateHeldOut(const EpoRun& run, EpisodeFarm& farm, const Eigen::Matrix3d& Mstar,
                        const std::vector<std::unique_ptr<sim::EpoEpisodeRunner>>& runners) {
  const planners::EpisodeEvaluator test = [&](const Eigen::Matrix3d& M, int n, int w) {
    return runners[w]->Run(M, kHeldOutStream, n).survivability;
  };
  auto random_matrix = [&](int n) {  // one uniform M in [lb, ub]^9 per episode
    planners::Rng r = planners::Rng::Derive(run.seed, {kRandomMStream, static_cast<std::uint64_t>(n)});
    Eigen::Matrix3d M;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) M(a, b) = r.Uniform(run.opt.lower, run.opt.upper);
    return M;
  };
  const planners::EpisodeEvaluator test_random = [&](const Eigen::Matrix3d&, int n, int w) {
    return runners[w]->Run(random_matrix(n), kHeldOutStream, n).survivability;
  };
  HeldOut h;
  h.R = FarmEpisodes(farm, test, {Mstar, Eigen::Matrix3d::Ones(), kThesisMStar}, 0, run.heldout);
  h.random = FarmEpisodes(farm, test_random, {Eigen::Matrix3d::Zero()}, 0, run.heldout)[0];
  h.diff.resize(run.heldout);
  for (int n = 0; n < run.heldout; ++n) h.diff[n] = h.R[0][n] - h.R[1][n];
  return h;
}

// results.json (deterministic: no timings, the source of truth), survivability.csv, heldout.csv.
json WriteEpoResults(const EpoRun& run, const sim::EpoScenarioParams& params, const planners::Epo& epo,
                     const HeldOut& h, const fs::path& dir) {
  const auto& st = epo.state();
  const Eigen::Matrix3d Mstar = epo.best();
  json iterations = json::array();
  for (int it = 0; it < st.iteration; ++it) {
    const auto& v = st.values[it];
    double mean = 0;
    for (double x : v) mean += x;
    iterations.push_back({{"iteration", it + 1},
                          {"survivability", v},
                          {"mean", mean / static_cast<double>(v.size())},
                          {"gbest", st.gbest_value[it]}});
  }
  json results = {{"experiment", "epo"},
                  {"seed", run.seed},
                  {"particles", run.opt.particles},
                  {"episodes", run.opt.episodes},
                  {"iterations", run.opt.iterations},
                  {"bounds", {run.opt.lower, run.opt.upper}},
                  {"heldout_episodes", run.heldout},
                  {"scenario", ScenarioJson(params)},
                  {"M_star", MatrixJson(Mstar)},
                  {"M_star_training_survivability", epo.best_value()},
                  {"thesis_M_star", MatrixJson(kThesisMStar)},
                  {"per_iteration", iterations},
                  {"heldout",
                   {{"M_star", Summary(h.R[0])},
                    {"distance_only", Summary(h.R[1])},
                    {"random_M", Summary(h.random)},
                    {"thesis_M_star", Summary(h.R[2])},
                    {"M_star_minus_distance_only", Summary(h.diff)}}}};
  WriteFileAtomic((dir / "results.json").string(), results.dump(2) + "\n");
  std::ostringstream csv;
  csv.precision(17);
  csv << "iteration,particle,survivability,m11,m12,m13,m21,m22,m23,m31,m32,m33\n";
  for (int it = 0; it < st.iteration; ++it)
    for (int s = 0; s < run.opt.particles; ++s) {
      csv << it + 1 << "," << s << "," << st.values[it][s];
      for (double m : st.positions[it][s]) csv << "," << m;
      csv << "\n";
    }
  WriteFileAtomic((dir / "survivability.csv").string(), csv.str());
  std::ostringstream hc;
  hc << "episode,M_star,distance_only,random_M,thesis_M_star\n";
  for (int n = 0; n < run.heldout; ++n)
    hc << n << "," << h.R[0][n] << "," << h.R[1][n] << "," << h.random[n] << "," << h.R[2][n] << "\n";
  WriteFileAtomic((dir / "heldout.csv").string(), hc.str());
  return results;
}

void WriteAllocationImages(const EpoRun& run, const sim::EpoScenarioParams& params, const Eigen::Matrix3d& Mstar,
                           const fs::path& dir) {
  try {
    sim::WorldDef world;  // an empty battlefield; everything is overlay
    world.name = "epo";
    world.arena_min_m = params.arena_min_m;
    world.arena_max_m = params.arena_max_m;
    render::RendererOptions ro;
    ro.msaa_samples = 4;
    render::Renderer renderer(world, ro);
    sim::EpoEpisodeRunner r0(params, run.seed);
    const sim::EpoInitialCondition ic = r0.InitialCondition(kHeldOutStream, 0);
    RenderAllocation(params, ic, Mstar, r0.engagement(), "CBBA with M*\n(held-out episode 0)",
                     dir / "allocation_mstar.png", renderer);
    RenderAllocation(params, ic, Eigen::Matrix3d::Ones(), r0.engagement(), "CBBA, distance only\n(M = ones)",
                     dir / "allocation_distance.png", renderer);
  } catch (const std::exception& e) {
    std::cerr << "mrsim exp epo: no allocation images: " << e.what() << "\n";
  }
}

}  // namespace

int RunExpEpoCommand(const Args& args) {
  const EpoRun run = ParseEpoArgs(args);
  EpisodeFarm farm(run.mpi, run.opt.jobs);
  const fs::path dir(run.out);
  if (farm.root()) fs::create_directories(dir);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  // One scenario runner (Geometry + Engagement) per worker thread.
  const sim::EpoScenarioParams params;
  std::vector<std::unique_ptr<sim::EpoEpisodeRunner>> runners;
  for (int w = 0; w < run.opt.jobs; ++w) runners.push_back(std::make_unique<sim::EpoEpisodeRunner>(params, run.seed));
  const planners::EpisodeEvaluator train = [&](const Eigen::Matrix3d& M, int n, int w) {
    return runners[w]->Run(M, kTrainStream, n).survivability;
  };
  const std::unique_ptr<planners::Epo> epo = Optimise(run, farm, train, dir / "checkpoint.json", elapsed);
  const Eigen::Matrix3d Mstar = epo->best();

  // Held-out evaluation on episodes never used in training (their own stream).
  if (farm.root() && isatty(STDERR_FILENO)) std::cerr << "exp epo: held-out evaluation on " << run.heldout << " episodes\n";
  const HeldOut held = EvaluateHeldOut(run, farm, Mstar, runners);
  if (!farm.root()) return 0;
  const json results = WriteEpoResults(run, params, *epo, held, dir);
  const double train_s = elapsed();
  RunPlotScript("epo.py", {dir.string()});
  if (run.images) WriteAllocationImages(run, params, Mstar, dir);
  WriteFileAtomic((dir / "timing.json").string(),
                  json({{"wall_time_s", elapsed()},
                        {"optimisation_and_heldout_s", train_s},
                        {"jobs", run.opt.jobs},
                        {"ranks", farm.ranks()},
                        {"farm", FarmStatsJson(farm.stats())}})
                          .dump(2) +
                      "\n");
  const json& h = results["heldout"];
  std::printf("M* = %s\nheld-out survivability (%d episodes): M* %.3f, distance only %.3f, random M %.3f, thesis M* %.3f\n"
              "wall time %.1f s (jobs %d, ranks %d); results in %s\n",
              MatrixJson(Mstar).dump().c_str(), run.heldout, h["M_star"]["mean"].get<double>(),
              h["distance_only"]["mean"].get<double>(), h["random_M"]["mean"].get<double>(),
              h["thesis_M_star"]["mean"].get<double>(), elapsed(), run.opt.jobs, farm.ranks(), (dir / "results.json").c_str());
  return 0;
}

}  // namespace mrsim::experiments
