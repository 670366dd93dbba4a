#pragma once
/// @file
/// Episodic parameter optimisation, EPO (docs/decisions.md, thesis (3.7)–(3.9),
/// Algorithm 4, Table 3.1): a particle is a scoring matrix M (9 entries,
/// row-major: m11 m12 m13 m21 ... m33); its value is the mean return
/// R̄ = (1/N_ep) Σ R^(n) over N_ep episodes (3.9), maximised by the shared PSO
/// (planners/pso.h) with pBest / gBest bookkeeping as in Algorithm 4.
///
/// The episode itself is a callback (EpisodeEvaluator); planners/ never sees
/// the simulator. Common random numbers: the evaluator is asked for episode
/// n = 0..N_ep-1 every time, and must give the same initial condition and
/// random stream for episode n whatever M, particle or iteration.
/// Episodes run on `jobs` threads; results are written into a table indexed
/// by (particle, episode) and summed in episode order, so R̄ does not depend
/// on the thread count. The whole optimiser state is an EpoState, a plain
/// value that a checkpoint can store and Epo can resume from bit for bit.

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "planners/pso.h"
#include "planners/rng.h"

namespace mrsim::planners {

/// The return R of episode `episode` under scoring matrix M (3.8), computed
/// on worker thread `worker` (0..jobs-1, for per-thread scratch). Called
/// concurrently from several threads; must be deterministic in (M, episode).
using EpisodeEvaluator = std::function<double(const Eigen::Matrix3d& M, int episode, int worker)>;

/// Table 3.1 defaults.
struct EpoOptions {
  int particles = 10;    ///< S
  int episodes = 100;    ///< N_ep
  int iterations = 50;   ///< iter_max
  double lower = 0.0;    ///< lb of every m_kl
  double upper = 10.0;   ///< ub of every m_kl
  double c1 = 2.05, c2 = 2.05;
  /// Initial velocities U[-f, f] (ub - lb) per entry (Algorithm 4 line 3:
  /// random position and velocity matrices).
  double initial_velocity_fraction = 0.1;
  int jobs = 1;  ///< worker threads for the episodes
};

/// Everything an EPO run has computed and needs to continue.
struct EpoState {
  PsoSwarm::State swarm;                 ///< positions, velocities, pBest (cost = -R̄), gBest
  std::array<std::uint64_t, 4> rng{};    ///< PSO random stream (Rng::state())
  int iteration = 0;                     ///< iterations done
  /// values[iter][s]: R̄_s of the position particle s held in iteration iter.
  std::vector<std::vector<double>> values;
  /// positions[iter][s]: that position (9 entries, row-major M).
  std::vector<std::vector<std::array<double, 9>>> positions;
  std::vector<double> gbest_value;       ///< best pBest value after each iteration
};

/// Row-major 9-vector <-> 3x3 matrix.
Eigen::Matrix3d MatrixFromParticle(const Eigen::VectorXd& x);
Eigen::VectorXd ParticleFromMatrix(const Eigen::Matrix3d& M);

/// Mean returns R̄ (3.9) of every column of X (9 x S) over episodes
/// 0..episodes-1, on `jobs` threads; independent of `jobs`. Rethrows the
/// first evaluator exception (in (particle, episode) order).
Eigen::VectorXd EvaluateParticles(const EpisodeEvaluator& evaluate, const Eigen::MatrixXd& X, int episodes, int jobs);

/// Per-episode returns R^(n) for a list of matrices: out[m][n]
/// (matrix m, episode first_episode + n), on `jobs` threads.
std::vector<std::vector<double>> EvaluateEpisodes(const EpisodeEvaluator& evaluate,
                                                  const std::vector<Eigen::Matrix3d>& matrices, int first_episode,
                                                  int episodes, int jobs);

/// Evaluates every (matrix, episode) pair of a batch: out[m][n] is the
/// return of matrix m on episode first_episode + n. The default runs
/// EvaluateEpisodes on the `jobs` threads; a caller may farm the pairs
/// elsewhere (other processes), as long as each value is the evaluator's.
using EpisodeBatchEvaluator = std::function<std::vector<std::vector<double>>(
    const std::vector<Eigen::Matrix3d>& matrices, int first_episode, int episodes)>;

/// EvaluateParticles with the episodes evaluated by `batch`.
Eigen::VectorXd EvaluateParticles(const EpisodeBatchEvaluator& batch, const Eigen::MatrixXd& X, int episodes);

/// Algorithm 4, one iteration at a time.
class Epo {
 public:
  /// A fresh run: particles at U[lb, ub]^9, velocities as in the options,
  /// from `seed`. Throws PlannerError on bad options.
  Epo(const EpoOptions& options, EpisodeEvaluator evaluate, std::uint64_t seed);
  /// Continues `state` (e.g. from a checkpoint) with the same options.
  Epo(const EpoOptions& options, EpisodeEvaluator evaluate, EpoState state);

  bool done() const { return state_.iteration >= options_.iterations; }
  /// Lines 5–22: evaluate every particle on the N_ep episodes, update pBest
  /// and gBest, move the swarm by (3.10). No-op when done().
  void Iterate();
  /// Runs the remaining iterations; `after_iteration` (may be empty) is
  /// called after each, e.g. to checkpoint.
  void Run(const std::function<void(const Epo&)>& after_iteration = {});
  /// Evaluates the particles' episodes with `batch` instead of the
  /// evaluator on the `jobs` threads (empty: back to those).
  void set_batch_evaluator(EpisodeBatchEvaluator batch) { batch_ = std::move(batch); }

  const EpoState& state() const { return state_; }
  /// gBest = M* (line 24) and its value.
  Eigen::Matrix3d best() const;
  double best_value() const;
  const EpoOptions& options() const { return options_; }

 private:
  void Check() const;
  EpoOptions options_;
  EpisodeEvaluator evaluate_;
  EpisodeBatchEvaluator batch_;
  EpoState state_;
};

}  // namespace mrsim::planners
