// `mrsim exp marl`: distributed MARL in the SMDP framework (thesis Sect.
// 5.3–5.5, Algorithm 11) on generated engagement scenarios: the robots learn
// their option values by cooperative GQ (diffusion over same-type robots,
// (5.51)) from the rewards (5.40)–(5.44), and the learned greedy policy
// (5.52) is compared with the hand-written ones on held-out scenarios
// (docs/learning.md, "`mrsim exp marl`").
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/engagement_mission.h"
#include "experiments/episode_farm.h"
#include "experiments/json_input.h"
#include "experiments/marl_weights.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "planners/marl/learned_policy.h"
#include "planners/marl/team_learner.h"

namespace mrsim::experiments {
namespace {

using nlohmann::json;
namespace marl = planners::marl;

const char* kUsage =
    "usage: mrsim exp marl --out DIR [--episodes N] [--heldout M] [--physics kinematic|bullet]\n"
    "                      [--jobs N] [--seed S] [--mission-time T] [--batch B]\n"
    "                      [--checkpoint-every K] [--weights-every E] [--resume] [--type-scale X]\n"
    "                      [--reward thesis|outcome] [--mpi]\n"
    "Learns the behaviour coordination of thesis Sect. 5.5 (Algorithm 11: cooperative GQ by\n"
    "diffusion over same-type robots) on N generated engagement scenarios (default 5000; episode n\n"
    "is `mrsim world generate --mission engagement --seed S+n-1`), then runs the learned greedy\n"
    "policy, rule, fixed:1 .. fixed:5 and random on M held-out scenarios (default 50; seeds\n"
    "S+1000000+m). Writes DIR/weights.json (for `mrsim run --policy`), learning.csv (one row per\n"
    "episode), weights.csv (phi_6..phi_10 of every robot every E-th SMDP step, default E = 10),\n"
    "heldout.json and heldout.md, options_heldout0.csv (each robot's option per SMDP step on\n"
    "held-out scenario 0 under the learned policy), checkpoint.json, and the plots\n"
    "fig5_1_learning.png, fig5_2_weights.png, fig5_10_options.png.\n"
    "--seed S: first scenario seed and the seed of every random stream (default 1).\n"
    "--physics: kinematic (default) or bullet.\n"
    "--mission-time: overrides the scenarios' T_m [s] (default: the scenarios' own, 60 s).\n"
    "--batch B: episodes run in batches of B, in parallel, each from the weights of the batch\n"
    "start; their updates are then applied in episode order. B = 1 (default) is strictly\n"
    "sequential. Results depend on B, never on --jobs (threads for the batches and the held-out\n"
    "runs; with more threads than B, one prepares the next batch's scenarios meanwhile).\n"
    "--checkpoint-every K: DIR/checkpoint.json after every K episodes (default 25) and at the end\n"
    "of training. --resume: continue from it (same settings, --episodes at least the episodes\n"
    "done; --heldout, --jobs, --checkpoint-every may differ); the outputs are the same as those of\n"
    "an uninterrupted run.\n"
    "--type-scale X: multiply the type features k_j1, k_j-, k_i by X in (0, 1] (default 1: as given,\n"
    "0..3; 0.333333: in [0, 1] like the others); recorded in weights.json and used by `mrsim run`.\n"
    "--reward: thesis (default: (5.40)-(5.44)) or outcome (10 N_u/N_t per threat the robot destroys,\n"
    "-10 when it is destroyed: the team's return ranks policies as survival + destruction does).\n"
    "--jobs N: default the cores. More in docs/learning.md.\n"
    "--mpi: under mpirun, the episodes of each training batch and the held-out runs are dealt to the\n"
    "ranks (--jobs threads each); rank 0 writes the outputs and the checkpoint; the results do not\n"
    "depend on the rank count (docs/mpi.md).\n";

constexpr std::uint64_t kHeldoutOffset = 1000000;
constexpr std::uint64_t kExploreStream = 4000;
/// weights.csv: phi_6 .. phi_10 of thesis Fig. 5.2 (1-based), entries 5..9 (docs/learning.md).
constexpr int kFirstPlottedWeight = 5, kPlottedWeights = 5;

struct Options {
  std::string out;
  int episodes = 5000;
  int heldout = 50;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::uint64_t seed = 1;
  sim::PhysicsBackend physics = sim::PhysicsBackend::kKinematic;
  std::optional<double> mission_time_s;
  int batch = 1;
  int checkpoint_every = 25;
  int weights_every = 10;
  bool resume = false, mpi = false;
  double type_scale = 1.0;
  marl::RewardKind reward = marl::RewardKind::kThesis;
};

Options ParseArgs(const Args& args) {
  Options o;
  ArgCursor cur(args, kUsage);
  while (cur.Next()) {
    const std::string& a = cur.arg();
    if (a == "--out") {
      o.out = cur.Value();
    } else if (a == "--episodes") {
      o.episodes = cur.PositiveInt();
    } else if (a == "--heldout") {
      o.heldout = cur.PositiveInt();
    } else if (a == "--type-scale") {
      o.type_scale = cur.PositiveNumber(1.0);
    } else if (a == "--reward") {
      try {
        o.reward = marl::ParseRewardKind(cur.Value());
      } catch (const planners::PlannerError& e) {
        throw InputError(std::string("--") + e.what());
      }
    } else if (a == "--jobs") {
      o.jobs = cur.PositiveInt();
    } else if (a == "--seed") {
      o.seed = ParseSeed("--seed", cur.Value());
    } else if (a == "--physics") {
      o.physics = ParsePhysicsFlag("--physics", cur.Value());
    } else if (a == "--mission-time") {
      o.mission_time_s = cur.PositiveNumber(1e5);
    } else if (a == "--batch") {
      o.batch = cur.PositiveInt();
    } else if (a == "--checkpoint-every") {
      o.checkpoint_every = cur.PositiveInt();
    } else if (a == "--weights-every") {
      o.weights_every = cur.PositiveInt();
    } else if (a == "--resume") {
      o.resume = true;
    } else if (a == "--mpi") {
      o.mpi = true;
    } else {
      throw InputError("exp marl: unknown argument " + a + "\n" + kUsage);
    }
  }
  if (o.out.empty()) throw InputError(std::string("exp marl needs --out DIR\n") + kUsage);
  if (o.heldout > 100000) throw InputError("--heldout: at most 100000");
  if (o.batch > 1000) throw InputError("--batch: at most 1000");
  return o;
}

json Stats(const std::vector<double>& x) {
  const MeanCi s = MeanWithCi95(x);
  return {{"mean", s.mean}, {"sd", s.sd}, {"ci95", {s.lo, s.hi}}};
}

struct Outcome {
  double survival = 0, destruction = 0;
  double mean_return = 0;  ///< The robots' mean sum of the learner's rewards over the episode.
  std::array<double, planners::team::kOptionCount> option_seconds{};  ///< Summed over the robots.
};

/// What the training results depend on: a resumed run must be given the same.
json TrainingSettings(const Options& o, const marl::GqParams& gq, const marl::Exploration& explore) {
  json s = {{"seed", o.seed},
          {"physics", o.physics == sim::PhysicsBackend::kBullet ? "bullet" : "kinematic"},
          {"mission_time_s", o.mission_time_s ? json(*o.mission_time_s) : json(nullptr)},
          {"batch", o.batch},
          {"weights_every", o.weights_every},
          {"method", marl::MethodName(gq.method)},
          {"gamma", gq.gamma},
          {"alpha0", gq.alpha0},
          {"kappa", gq.kappa},
          {"eta", gq.eta},
          {"epsilon0", explore.epsilon0},
          {"epsilon_decay", explore.decay},
          {"epsilon_min", explore.epsilon_min},
          {"cooperation", "diffusion over same-type robots (5.51)"}};
  // Only when set, so that runs and checkpoints from before the option read the same.
  if (o.type_scale != 1.0) s["type_scale"] = o.type_scale;
  if (o.reward != marl::RewardKind::kThesis) s["reward"] = marl::RewardKindName(o.reward);
  return s;
}

// Measures the return a policy earns under the learner's reward (5.40)–
// (5.44): each robot's rewards summed from its first option on (as
// TeamLearner counts them), whatever the policy.
class ReturnMeter final : public planners::team::BehaviourPolicy {
 public:
  ReturnMeter(planners::team::BehaviourPolicy* inner, int robots, marl::FeatureScaling scaling, marl::RewardSpec reward)
      : inner_(inner), scaling_(scaling), reward_(reward), started_(robots, false), return_(robots, 0.0) {}
  planners::team::Option Choose(int robot, const planners::team::RobotFeatures& f) override {
    started_.at(robot) = true;
    return inner_->Choose(robot, f);
  }
  void Step(int robot, const planners::team::RobotFeatures& f, const planners::team::SmdpStep& s) override {
    if (started_.at(robot)) return_[robot] += marl::StepReward(f, s, scaling_, reward_);
    inner_->Step(robot, f, s);
  }
  void EndStep(double t_s) override { inner_->EndStep(t_s); }
  std::string name() const override { return inner_->name(); }
  double MeanReturn() const {
    double sum = 0;
    for (double r : return_) sum += r;
    return return_.empty() ? 0.0 : sum / static_cast<double>(return_.size());
  }

 private:
  planners::team::BehaviourPolicy* inner_;
  marl::FeatureScaling scaling_;
  marl::RewardSpec reward_;
  std::vector<bool> started_;
  std::vector<double> return_;
};

/// Records the option every robot runs at every SMDP step (thesis Fig.
/// 5.10) around another policy: one row per EndStep, 0 for a destroyed robot.
class OptionTrace final : public planners::team::BehaviourPolicy {
 public:
  OptionTrace(planners::team::BehaviourPolicy* inner, int robots) : inner_(inner), option_(robots, 0), dead_(robots) {}
  planners::team::Option Choose(int robot, const planners::team::RobotFeatures& f) override {
    const planners::team::Option o = inner_->Choose(robot, f);
    option_.at(robot) = static_cast<int>(o);
    return o;
  }
  void Step(int robot, const planners::team::RobotFeatures& f, const planners::team::SmdpStep& s) override {
    if (s.destroyed) dead_.at(robot) = true;
    inner_->Step(robot, f, s);
  }
  void EndStep(double t_s) override {
    inner_->EndStep(t_s);
    char b[48];
    std::snprintf(b, sizeof b, "%d,%.3f", steps_++, t_s);
    csv_ << b;
    for (size_t i = 0; i < option_.size(); ++i) csv_ << ',' << (dead_[i] ? 0 : option_[i]);
    csv_ << '\n';
  }
  std::string name() const override { return inner_->name(); }
  std::string Csv() const {
    std::string head = "step,t_s";
    for (size_t i = 0; i < option_.size(); ++i) head += ",robot" + std::to_string(i + 1);
    return head + "\n" + csv_.str();
  }

 private:
  planners::team::BehaviourPolicy* inner_;
  std::vector<int> option_;
  std::vector<bool> dead_;
  int steps_ = 0;
  std::ostringstream csv_;
};

/// One training episode on a copy of the learner at the batch start.
struct TrainingEpisode {
  std::unique_ptr<marl::TeamLearner> learner;
  EngagementResult result;
  marl::LearningStats stats;
  double compile_s = 0, setup_s = 0;  ///< Wall time of the scenario compile and of the episode's construction.
};

/// Training episode n's scenario, compiled, with its planner obstacle field
/// sampled (the costly part of a new scenario).
std::shared_ptr<const sim::Model> TrainingScenario(const Options& o, long n) {
  const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(n - 1);
  std::shared_ptr<const sim::Model> model = CompileEngagementScenario(seed, "training episode " + std::to_string(n));
  model->planner_sdf();
  return model;
}

/// The learner's reward on a scenario (its team sizes).
marl::RewardSpec RewardOf(const Options& o, const sim::Model& model) {
  return {o.reward, static_cast<int>(model.ugvs().size()), std::max(1, static_cast<int>(model.def().threats.size()))};
}

/// `model`: episode n's scenario if already prepared, else null.
TrainingEpisode RunTrainingEpisode(const Options& o, int n, const marl::TeamLearner& start,
                                   std::shared_ptr<const sim::Model> model) {
  const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(n - 1);
  const auto t0 = std::chrono::steady_clock::now();
  if (!model) model = TrainingScenario(o, n);
  const auto t1 = std::chrono::steady_clock::now();
  std::vector<int> t;
  for (const sim::UgvModel& u : model->ugvs()) t.push_back(u.def.type);
  if (t != start.types())
    throw sim::SimError("training scenario (seed " + std::to_string(seed) + "): robot types differ from episode 1's");
  TrainingEpisode x;
  x.learner = std::make_unique<marl::TeamLearner>(start);
  EngagementSettings es;
  es.seed = seed;
  es.physics = o.physics;
  es.behaviour = x.learner.get();
  es.mission_time_s = o.mission_time_s;
  EngagementEpisode ep(model, es);
  x.compile_s = std::chrono::duration<double>(t1 - t0).count();
  x.setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  x.learner->BeginEpisode(n, {ep.arena_diagonal_m(), ep.mission_time_s(), o.type_scale},
                          planners::Rng::Derive(o.seed, {kExploreStream, static_cast<std::uint64_t>(n)}).NextU64(),
                          RewardOf(o, *model));
  x.result = ep.Run();
  x.stats = x.learner->EndEpisode();
  return x;
}

/// What the batch loop needs of a training episode, as the farm's bytes:
/// the learning rounds (replayed on the learner in episode order), the
/// outcome and the timings of the progress line.
std::string TrainingEpisodeBytes(const TrainingEpisode& x) {
  FarmWriter w;
  const auto& rounds = x.learner->rounds();
  w.Int(static_cast<std::int64_t>(rounds.size()));
  for (const marl::LearningRound& r : rounds) {
    w.Double(r.t_s);
    w.Int(static_cast<std::int64_t>(r.experiences.size()));
    for (const std::optional<marl::Experience>& e : r.experiences) {
      w.Int(e ? 1 : 0);
      if (!e) continue;
      w.Doubles(e->state.data(), static_cast<std::size_t>(e->state.size()));
      w.Int(e->option);
      w.Double(e->mean_reward);
      w.Int(e->steps);
      w.Doubles(e->next_state.data(), static_cast<std::size_t>(e->next_state.size()));
      w.Int(e->terminal ? 1 : 0);
    }
    w.Int(static_cast<std::int64_t>(r.alive.size()));
    for (bool a : r.alive) w.Int(a ? 1 : 0);
  }
  for (double v : {x.learner->epsilon(), x.result.survival_rate, x.result.destruction_rate, x.result.wall_time_s,
                   x.result.planning_wall_s, x.stats.sum_abs_delta, x.stats.reward_sum, x.compile_s, x.setup_s})
    w.Double(v);
  w.Int(x.stats.transitions);
  return w.bytes();
}

struct FarmedEpisode {
  std::vector<marl::LearningRound> rounds;
  double epsilon = 0, survival = 0, destruction = 0, wall_s = 0, planning_wall_s = 0, compile_s = 0, setup_s = 0;
  marl::LearningStats stats;
};

Eigen::VectorXd VectorOf(const std::vector<double>& v) { return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())); }

FarmedEpisode ParseTrainingEpisode(const std::string& bytes) {
  FarmReader in(bytes);
  FarmedEpisode x;
  x.rounds.resize(static_cast<size_t>(in.Int()));
  for (marl::LearningRound& r : x.rounds) {
    r.t_s = in.Double();
    r.experiences.resize(static_cast<size_t>(in.Int()));
    for (std::optional<marl::Experience>& e : r.experiences) {
      if (in.Int() == 0) continue;
      e.emplace();
      e->state = VectorOf(in.Doubles());
      e->option = static_cast<int>(in.Int());
      e->mean_reward = in.Double();
      e->steps = static_cast<int>(in.Int());
      e->next_state = VectorOf(in.Doubles());
      e->terminal = in.Int() != 0;
    }
    r.alive.resize(static_cast<size_t>(in.Int()));
    for (size_t i = 0; i < r.alive.size(); ++i) r.alive[i] = in.Int() != 0;
  }
  for (double* v : {&x.epsilon, &x.survival, &x.destruction, &x.wall_s, &x.planning_wall_s, &x.stats.sum_abs_delta,
                    &x.stats.reward_sum, &x.compile_s, &x.setup_s})
    *v = in.Double();
  x.stats.transitions = in.Int();
  return x;
}

std::string WeightsCsvHeader(int robots) {
  std::string h = "step,episode,t_s";
  for (int i = 1; i <= robots; ++i)
    for (int k = kFirstPlottedWeight + 1; k <= kFirstPlottedWeight + kPlottedWeights; ++k)
      h += ",r" + std::to_string(i) + "_phi" + std::to_string(k);
  return h + "\n";
}

/// The settings that differ, "key: checkpoint X, this command Y; ...".
std::string SettingsDiff(const json& checkpoint, const json& command) {
  std::string d;
  json keys = json::object();
  for (const auto& [k, v] : checkpoint.items()) keys[k] = true;
  for (const auto& [k, v] : command.items()) keys[k] = true;
  for (const auto& [k, v] : keys.items()) {
    const json a = checkpoint.value(k, json("(none)")), b = command.value(k, json("(none)"));
    if (a != b) d += (d.empty() ? "" : "; ") + k + ": checkpoint " + a.dump() + ", this command " + b.dump();
  }
  return d;
}

// The learner and its record so far: from scratch or from the checkpoint.
struct Training {
  std::unique_ptr<marl::TeamLearner> learner;
  std::vector<std::string> names;  ///< robot names, in the learner's order
  std::vector<std::string> rows;   ///< learning.csv rows
  long done = 0, smdp_steps = 0;
  double last_t_s = 0;
  int robots() const { return static_cast<int>(names.size()); }
};

// Files of the training: DIR/checkpoint.json, and weights.csv written as
// weights.csv.part until training ends.
struct TrainingFiles {
  explicit TrainingFiles(const std::string& out)
      : checkpoint(out + "/checkpoint.json"), weights_part(out + "/weights.csv.part"), weights_csv(out + "/weights.csv") {}
  std::string checkpoint, weights_part, weights_csv;
};

Training StartTraining(const Options& o, EpisodeFarm& farm, const json& settings, const marl::GqParams& gq,
                       const marl::Exploration& explore, const TrainingFiles& f) {
  const bool root = farm.root();
  Training t;
  std::vector<int> types;
  if (!o.resume) {
    const std::shared_ptr<const sim::Model> first = CompileEngagementScenario(o.seed, "training episode 1");
    for (const sim::UgvModel& u : first->ugvs()) types.push_back(u.def.type), t.names.push_back(u.def.name);
    t.learner = std::make_unique<marl::TeamLearner>(types, gq, explore);
    if (root) WriteFileAtomic(f.weights_part, WeightsCsvHeader(static_cast<int>(types.size())));
    return t;
  }
  // Rank 0's checkpoint on every rank: "1" + its text, "0" when there is none.
  const std::string saved =
      farm.Broadcast(!root ? "" : std::filesystem::exists(f.checkpoint) ? "1" + ReadTextFile(f.checkpoint) : "0");
  if (saved[0] != '1') throw InputError(f.checkpoint + ": no checkpoint to resume from (run without --resume first)");
  const MarlCheckpoint c = ParseMarlCheckpoint(saved.substr(1), f.checkpoint);
  const std::string diff = SettingsDiff(c.settings, settings);
  if (!diff.empty()) throw InputError(f.checkpoint + ": written with other settings (" + diff + ")");
  if (c.episodes_done > o.episodes)
    throw InputError(f.checkpoint + ": " + std::to_string(c.episodes_done) + " episodes done, more than --episodes " +
                     std::to_string(o.episodes));
  for (const MarlCheckpoint::Robot& r : c.robots) types.push_back(r.type), t.names.push_back(r.name);
  t.learner = std::make_unique<marl::TeamLearner>(types, gq, explore);
  for (size_t i = 0; i < c.robots.size(); ++i) {
    t.learner->learners().agent(static_cast<int>(i)).set_weights(c.robots[i].weights);
    t.learner->learners().agent(static_cast<int>(i)).set_corrector(c.robots[i].corrector);
  }
  t.done = c.episodes_done;
  t.smdp_steps = c.smdp_steps;
  t.last_t_s = c.last_t_s;
  t.rows = c.learning_rows;
  // weights.csv so far (rank 0's): the partial file (or the finished one,
  // if training had ended), cut back to the checkpoint's length.
  if (!root) return t;
  if (!std::filesystem::exists(f.weights_part) && std::filesystem::exists(f.weights_csv))
    std::filesystem::rename(f.weights_csv, f.weights_part);
  if (!std::filesystem::exists(f.weights_part) || std::filesystem::file_size(f.weights_part) < c.weights_csv_bytes)
    throw InputError(f.checkpoint + ": " + f.weights_part + " is missing or shorter than the checkpoint's " +
                     std::to_string(c.weights_csv_bytes) + " bytes");
  std::filesystem::resize_file(f.weights_part, c.weights_csv_bytes);
  return t;
}

// Rank 0's weights.csv rows and checkpoints (other ranks write nothing).
class TrainingLog {
 public:
  TrainingLog(bool root, const TrainingFiles& f, const json& settings)
      : root_(root), f_(f), settings_(settings),
        csv_(root ? std::fopen(f.weights_part.c_str(), "ab") : nullptr, &std::fclose) {
    if (root_ && !csv_) throw sim::SimError(f.weights_part + ": cannot open for writing");
  }
  void WeightsRow(const Training& t, long episode) {
    if (!root_) return;
    std::fprintf(csv_.get(), "%ld,%ld,%.3f", t.smdp_steps, episode, t.last_t_s);
    for (int i = 0; i < t.robots(); ++i)
      for (int k = 0; k < kPlottedWeights; ++k)
        std::fprintf(csv_.get(), ",%.6g", t.learner->learners().agent(i).weights()[kFirstPlottedWeight + k]);
    std::fputc('\n', csv_.get());
  }
  void Checkpoint(const Training& t) {
    if (!root_) return;
    if (std::fflush(csv_.get()) != 0) throw sim::SimError(f_.weights_part + ": write failed");
    MarlCheckpoint c;
    c.settings = settings_;
    c.episodes_done = t.done;
    c.smdp_steps = t.smdp_steps;
    c.last_t_s = t.last_t_s;
    for (int i = 0; i < t.robots(); ++i)
      c.robots.push_back({t.names[i], t.learner->types()[i], t.learner->learners().agent(i).weights(),
                          t.learner->learners().agent(i).corrector()});
    c.learning_rows = t.rows;
    c.weights_csv_bytes = static_cast<std::uint64_t>(std::ftell(csv_.get()));
    WriteFileAtomic(f_.checkpoint, MarlCheckpointText(c));
  }
  // Closes weights.csv.part and gives it its final name.
  void Finish() {
    csv_.reset();
    if (root_) std::filesystem::rename(f_.weights_part, f_.weights_csv);
  }

 private:
  bool root_;
  const TrainingFiles& f_;
  const json& settings_;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> csv_;
};

// Training: batches of B episodes (B = 1: strictly sequential), each from
// the weights at the batch start; updates applied in episode order.
// With a thread to spare (--jobs above --batch), the next batch's
// scenarios are compiled while this batch runs; nothing else changes.
// Under MPI the episodes of a batch are dealt to the ranks as the farm
// deals items (episode first + b to rank b mod K), and each rank prepares
// only its own.
void Train(const Options& o, EpisodeFarm& farm, Training& t, TrainingLog& log) {
  const bool prefetch = o.jobs > o.batch;
  const int rank = farm.rank(), ranks = farm.ranks();
  auto batch_range = [&](long d) {
    return std::make_pair(d + 1, std::min<long>(o.episodes, (d / o.batch + 1) * o.batch));
  };
  auto prepare = [&](long d) {
    const auto [a, b] = batch_range(d);
    return std::async(std::launch::async, [&o, a, b, rank, ranks] {
      std::vector<std::shared_ptr<const sim::Model>> models;
      for (long n = a; n <= b; ++n) models.push_back((n - a) % ranks == rank ? TrainingScenario(o, n) : nullptr);
      return models;
    });
  };
  std::future<std::vector<std::shared_ptr<const sim::Model>>> next;
  if (prefetch && t.done < o.episodes) next = prepare(t.done);
  while (t.done < o.episodes) {
    const auto [first, last] = batch_range(t.done);
    const size_t size = static_cast<size_t>(last - first + 1);
    std::vector<std::shared_ptr<const sim::Model>> models(size);
    if (next.valid()) models = next.get();
    if (prefetch && last < o.episodes) next = prepare(last);
    const std::vector<std::string> farmed = farm.Map(static_cast<long>(size), [&](long b, int) {
      return TrainingEpisodeBytes(RunTrainingEpisode(o, static_cast<int>(first + b), *t.learner, models[b]));
    });
    for (size_t b = 0; b < size; ++b) {
      const int n = static_cast<int>(first + static_cast<long>(b));
      const FarmedEpisode x = ParseTrainingEpisode(farmed[b]);
      const marl::LearningStats& st = x.stats;
      t.learner->Replay(x.rounds, n, [&](const marl::LearningRound& round) {
        t.last_t_s = round.t_s;
        if (++t.smdp_steps % o.weights_every == 0) log.WeightsRow(t, n);
      });
      char line[320];
      std::snprintf(line, sizeof line, "%d,%llu,%.6f,%.6f,%.6f,%.6f,%ld,%.9g,%.9g,%d", n,
                    static_cast<unsigned long long>(o.seed + static_cast<std::uint64_t>(n - 1)), x.epsilon,
                    x.survival, x.destruction, x.survival + x.destruction, st.transitions, st.mean_abs_delta(),
                    st.reward_sum, o.batch);
      t.rows.push_back(line);
      if (farm.root())
        std::fprintf(stderr,
                     "exp marl: episode %d / %d (survival %.2f, destruction %.2f, mean |delta| %.3g; wall: %.2f s "
                     "compile, %.2f s setup, %.2f s run, of which %.2f s the team's planning)\n",
                     n, o.episodes, x.survival, x.destruction, st.mean_abs_delta(), x.compile_s, x.setup_s, x.wall_s,
                     x.planning_wall_s);
    }
    const long before = t.done;
    t.done = last;
    if (t.done / o.checkpoint_every > before / o.checkpoint_every || t.done == o.episodes) log.Checkpoint(t);
  }
  // weights.csv ends with the final weights (after the last checkpoint, so
  // that a resumed run writes this row again).
  if (t.smdp_steps % o.weights_every != 0) log.WeightsRow(t, t.done);
  log.Finish();
}

// learning.csv and weights.json (rank 0).
void WriteTrainingOutputs(const Options& o, const Training& t, const json& settings,
                          const std::vector<Eigen::VectorXd>& weights) {
  std::string csv =
      "episode,scenario_seed,epsilon,survival_rate,destruction_rate,sum,transitions,mean_abs_delta,reward_sum,batch\n";
  for (const std::string& r : t.rows) csv += r + "\n";
  WriteFileAtomic(o.out + "/learning.csv", csv);
  std::vector<MarlRobotWeights> robot_weights;
  for (int i = 0; i < t.robots(); ++i) robot_weights.push_back({t.names[i], t.learner->types()[i], weights[i]});
  json training = settings;
  training["episodes"] = o.episodes;
  json extra = {{"training", training},
                {"scaling", "distances / the arena diagonal, elapsed time / T_m of the world run"}};
  WriteFileAtomic(o.out + "/weights.json", MarlWeightsJson(robot_weights, extra).dump(1) + "\n");
}

const std::vector<std::string> kHeldoutPolicies{"learned", "rule",    "fixed:1", "fixed:2",
                                                "fixed:3", "fixed:4", "fixed:5", "random"};

// One held-out run, as the farm's bytes: held-out scenario m under policy p
// of kHeldoutPolicies (0: the learned greedy policy of `weights`, with the
// option trace on scenario 0).
std::string HeldoutRunBytes(const Options& o, int m, int p, const std::vector<Eigen::VectorXd>& weights) {
  const std::uint64_t seed = o.seed + kHeldoutOffset + static_cast<std::uint64_t>(m);
  const std::shared_ptr<const sim::Model> model = CompileEngagementScenario(seed, "held-out " + std::to_string(m));
  EngagementSettings es;
  es.seed = seed;
  es.physics = o.physics;
  es.mission_time_s = o.mission_time_s;
  es.policy = p == 0 ? "rule" : kHeldoutPolicies[p];
  std::unique_ptr<marl::LearnedPolicy> learned;
  std::unique_ptr<OptionTrace> trace;
  // The scaling of this scenario, as in training (EngagementEpisode's).
  const sim::WorldDef& def = model->def();
  const marl::FeatureScaling scaling{(def.arena_max_m - def.arena_min_m).norm(),
                                     o.mission_time_s.value_or(*def.mission.duration_s), o.type_scale};
  std::unique_ptr<ReturnMeter> meter;
  es.wrap_behaviour = [&](planners::team::BehaviourPolicy* inner) {
    meter = std::make_unique<ReturnMeter>(inner, static_cast<int>(model->ugvs().size()), scaling, RewardOf(o, *model));
    return meter.get();
  };
  if (p == 0) {
    if (model->ugvs().size() != weights.size())
      throw sim::SimError("held-out scenario (seed " + std::to_string(seed) + "): robot count differs from training");
    learned = std::make_unique<marl::LearnedPolicy>(weights, scaling);
    es.behaviour = learned.get();
    if (m == 0) es.behaviour = (trace = std::make_unique<OptionTrace>(learned.get(), static_cast<int>(weights.size()))).get();
  }
  EngagementEpisode ep(model, es);
  const EngagementResult r = ep.Run();
  Outcome x;
  x.survival = r.survival_rate;
  x.destruction = r.destruction_rate;
  x.mean_return = meter->MeanReturn();
  for (const EngagementRobotResult& robot : r.robots)
    for (int q = 0; q < planners::team::kOptionCount; ++q) x.option_seconds[q] += robot.option_seconds[q];
  FarmWriter w;
  for (double v : {x.survival, x.destruction, x.mean_return}) w.Double(v);
  w.Doubles(x.option_seconds.data(), x.option_seconds.size());
  w.Text(trace ? trace->Csv() : std::string());
  return w.bytes();
}

// Every (scenario, policy) pair of the held-out evaluation (independent:
// farmed). Returns out[policy][scenario]; *options_csv: the option trace.
std::vector<std::vector<Outcome>> RunHeldout(const Options& o, EpisodeFarm& farm,
                                             const std::vector<Eigen::VectorXd>& weights, std::string* options_csv) {
  const int np = static_cast<int>(kHeldoutPolicies.size());
  std::vector<std::vector<Outcome>> out(np, std::vector<Outcome>(o.heldout));
  const std::vector<std::string> farmed = farm.Map(static_cast<long>(o.heldout) * np, [&](long k, int) {
    return HeldoutRunBytes(o, static_cast<int>(k / np), static_cast<int>(k % np), weights);
  });
  for (long k = 0; k < static_cast<long>(farmed.size()); ++k) {
    FarmReader in(farmed[static_cast<size_t>(k)]);
    Outcome& x = out[k % np][k / np];
    x.survival = in.Double();
    x.destruction = in.Double();
    x.mean_return = in.Double();
    const std::vector<double> seconds = in.Doubles();
    std::copy(seconds.begin(), seconds.end(), x.option_seconds.begin());
    if (k == 0) *options_csv = in.Text();
  }
  return out;
}

// heldout.json, heldout.md (also printed): each policy's survival,
// destruction, their sum and the return, paired differences of the learned
// policy against the others, how far apart same-type robots' weights ended.
void WriteHeldoutReport(const Options& o, const Training& t, const std::vector<Eigen::VectorXd>& weights,
                        const std::vector<std::vector<Outcome>>& out) {
  const int np = static_cast<int>(kHeldoutPolicies.size());
  const std::vector<std::string>& policies = kHeldoutPolicies;
  const int robots = t.robots();
  const marl::TeamLearner& learner = *t.learner;
  json h;
  h["scenarios"] = o.heldout;
  h["scenario_seeds"] = {o.seed + kHeldoutOffset, o.seed + kHeldoutOffset + o.heldout - 1};
  h["training_episodes"] = o.episodes;
  h["training_batch"] = o.batch;
  // Diffusion (Fig. 5.2): how far apart same-type robots' weights ended.
  h["same_type_relative_distance"] = json::array();
  for (int a = 0; a < robots; ++a)
    for (int b = a + 1; b < robots; ++b) {
      if (learner.types()[a] != learner.types()[b]) continue;
      const double na = weights[a].norm(), d = (weights[a] - weights[b]).norm();
      h["same_type_relative_distance"].push_back(
          {{"robots", {a + 1, b + 1}}, {"type", learner.types()[a]}, {"value", na > 0 ? d / na : (d > 0 ? 1.0 : 0.0)}});
    }
  std::ostringstream table;
  const std::string return_head =
      o.reward == marl::RewardKind::kOutcome ? "return (outcome reward)" : "return (5.40)-(5.44)";
  h["return_reward"] = marl::RewardKindName(o.reward);
  table << "| policy | survival | destruction | sum | " << return_head << " |\n|---|---|---|---|---|\n";
  auto cell = [](const json& s) {
    char b[96];
    std::snprintf(b, sizeof b, "%.3f [%.3f, %.3f]", s["mean"].get<double>(), s["ci95"][0].get<double>(),
                  s["ci95"][1].get<double>());
    return std::string(b);
  };
  for (int p = 0; p < np; ++p) {
    std::vector<double> s, d, sum, ret;
    for (const Outcome& x : out[p]) {
      s.push_back(x.survival);
      d.push_back(x.destruction);
      sum.push_back(x.survival + x.destruction);
      ret.push_back(x.mean_return);
    }
    h["policies"][policies[p]] = {
        {"survival", Stats(s)}, {"destruction", Stats(d)}, {"sum", Stats(sum)}, {"return", Stats(ret)}};
    // The share of the live robots' time in each option (Fig. 5.10's question).
    std::array<double, planners::team::kOptionCount> t{};
    double total = 0;
    for (const Outcome& x : out[p])
      for (int q = 0; q < planners::team::kOptionCount; ++q) t[q] += x.option_seconds[q], total += x.option_seconds[q];
    for (int q = 0; q < planners::team::kOptionCount; ++q)
      h["policies"][policies[p]]["option_share"][planners::team::OptionName(static_cast<planners::team::Option>(q + 1))] =
          total > 0 ? t[q] / total : 0.0;
    table << "| " << policies[p] << " | " << cell(Stats(s)) << " | " << cell(Stats(d)) << " | " << cell(Stats(sum))
          << " | " << cell(Stats(ret)) << " |\n";
  }
  // Paired by scenario: learned - rule.
  std::vector<double> ds, dd, dsum;
  for (int m = 0; m < o.heldout; ++m) {
    ds.push_back(out[0][m].survival - out[1][m].survival);
    dd.push_back(out[0][m].destruction - out[1][m].destruction);
    dsum.push_back(ds.back() + dd.back());
  }
  h["learned_minus_rule"] = {{"survival", Stats(ds)}, {"destruction", Stats(dd)}, {"sum", Stats(dsum)}};
  std::vector<double> dret;
  for (int m = 0; m < o.heldout; ++m) dret.push_back(out[0][m].mean_return - out[1][m].mean_return);
  h["learned_minus_rule"]["return"] = Stats(dret);
  table << "| learned - rule (paired) | " << cell(Stats(ds)) << " | " << cell(Stats(dd)) << " | " << cell(Stats(dsum))
        << " | " << cell(Stats(dret)) << " |\n";
  // Paired by scenario against every other policy: survival + destruction and the return.
  std::ostringstream paired;
  paired << "\n| learned - policy (paired) | sum | " << return_head << " |\n|---|---|---|\n";
  for (int p = 1; p < np; ++p) {
    std::vector<double> dsp, drp;
    for (int m = 0; m < o.heldout; ++m) {
      dsp.push_back(out[0][m].survival + out[0][m].destruction - out[p][m].survival - out[p][m].destruction);
      drp.push_back(out[0][m].mean_return - out[p][m].mean_return);
    }
    h["learned_minus"][policies[p]] = {{"sum", Stats(dsp)}, {"return", Stats(drp)}};
    paired << "| learned - " << policies[p] << " | " << cell(Stats(dsp)) << " | " << cell(Stats(drp)) << " |\n";
  }
  table << paired.str();
  WriteFileAtomic(o.out + "/heldout.json", h.dump(2) + "\n");
  WriteFileAtomic(o.out + "/heldout.md", table.str());
  std::cout << table.str();
  for (const json& d : h["same_type_relative_distance"])
    std::printf("robots %d and %d (type %d): relative weight distance %.3g\n", d["robots"][0].get<int>(),
                d["robots"][1].get<int>(), d["type"].get<int>(), d["value"].get<double>());
}

}  // namespace

int RunExpMarl(const Args& args) {
  const Options o = ParseArgs(args);
  EpisodeFarm farm(o.mpi, o.jobs);
  const bool root = farm.root();  // writes the files; every rank learns the same weights
  if (root) std::filesystem::create_directories(o.out);
  const auto t0 = std::chrono::steady_clock::now();
  const marl::GqParams gq;
  const marl::Exploration explore;
  const json settings = TrainingSettings(o, gq, explore);
  const TrainingFiles files(o.out);
  Training t = StartTraining(o, farm, settings, gq, explore, files);
  TrainingLog log(root, files, settings);
  Train(o, farm, t, log);
  const std::vector<Eigen::VectorXd> weights = t.learner->Weights();
  if (root) WriteTrainingOutputs(o, t, settings, weights);
  const double train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::string options_csv;
  const std::vector<std::vector<Outcome>> out = RunHeldout(o, farm, weights, &options_csv);
  if (!root) return 0;
  WriteFileAtomic(o.out + "/options_heldout0.csv", options_csv);
  WriteHeldoutReport(o, t, weights, out);
  RunPlotScript("marl_figures.py", {o.out});
  std::printf("exp marl: %d training episodes in %.1f s, %d held-out scenarios x %zu policies in %.1f s total\n",
              o.episodes, train_s, o.heldout, kHeldoutPolicies.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace mrsim::experiments
