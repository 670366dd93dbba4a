#include "planners/epo.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "planners/error.h"
#include "planners/parallel.h"

namespace mrsim::planners {

Eigen::Matrix3d MatrixFromParticle(const Eigen::VectorXd& x) {
  if (x.size() != 9) throw PlannerError("EPO: a particle has 9 entries");
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = x(3 * r + c);
  return M;
}

Eigen::VectorXd ParticleFromMatrix(const Eigen::Matrix3d& M) {
  Eigen::VectorXd x(9);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) x(3 * r + c) = M(r, c);
  return x;
}


std::vector<std::vector<double>> EvaluateEpisodes(const EpisodeEvaluator& evaluate,
                                                  const std::vector<Eigen::Matrix3d>& matrices, int first_episode,
                                                  int episodes, int jobs) {
  if (episodes < 0 || first_episode < 0) throw PlannerError("EPO: episode counts must be >= 0");
  if (jobs < 1) throw PlannerError("EPO: jobs must be >= 1");
  const long nm = static_cast<long>(matrices.size());
  std::vector<std::vector<double>> out(matrices.size(), std::vector<double>(episodes, 0.0));
  ParallelFor(nm * episodes, jobs, [&](long t, int worker) {
    const long m = t / episodes, n = t % episodes;
    const double R = evaluate(matrices[m], first_episode + static_cast<int>(n), worker);
    if (!std::isfinite(R)) throw PlannerError("EPO: episode " + std::to_string(first_episode + n) + " returned a non-finite value");
    out[m][n] = R;
  });
  return out;
}

Eigen::VectorXd EvaluateParticles(const EpisodeEvaluator& evaluate, const Eigen::MatrixXd& X, int episodes, int jobs) {
  return EvaluateParticles(
      [&](const std::vector<Eigen::Matrix3d>& Ms, int first, int n) { return EvaluateEpisodes(evaluate, Ms, first, n, jobs); },
      X, episodes);
}

Eigen::VectorXd EvaluateParticles(const EpisodeBatchEvaluator& batch, const Eigen::MatrixXd& X, int episodes) {
  if (X.rows() != 9) throw PlannerError("EPO: particles have 9 entries");
  if (episodes < 1) throw PlannerError("EPO: episodes must be >= 1");
  std::vector<Eigen::Matrix3d> Ms;
  for (Eigen::Index s = 0; s < X.cols(); ++s) Ms.push_back(MatrixFromParticle(X.col(s)));
  const auto R = batch(Ms, 0, episodes);
  if (R.size() != Ms.size()) throw PlannerError("EPO: the batch evaluator returned the wrong number of matrices");
  Eigen::VectorXd mean(X.cols());
  for (Eigen::Index s = 0; s < X.cols(); ++s) {
    if (static_cast<int>(R[s].size()) != episodes) throw PlannerError("EPO: the batch evaluator returned the wrong number of episodes");
    double sum = 0.0;
    for (double r : R[s]) sum += r;  // episode order: independent of jobs
    mean(s) = sum / episodes;        // (3.9)
  }
  return mean;
}

void Epo::Check() const {
  const EpoOptions& o = options_;
  if (o.particles < 1) throw PlannerError("EPO: particles must be >= 1");
  if (o.episodes < 1) throw PlannerError("EPO: episodes must be >= 1");
  if (o.iterations < 1) throw PlannerError("EPO: iterations must be >= 1");
  if (o.jobs < 1) throw PlannerError("EPO: jobs must be >= 1");
  if (!std::isfinite(o.lower) || !std::isfinite(o.upper) || !(o.lower < o.upper))
    throw PlannerError("EPO: bounds must be finite with lower < upper");
  if (!(o.initial_velocity_fraction >= 0) || !std::isfinite(o.initial_velocity_fraction))
    throw PlannerError("EPO: initial_velocity_fraction must be finite and >= 0");
  if (!evaluate_) throw PlannerError("EPO: no episode evaluator");
}

Epo::Epo(const EpoOptions& options, EpisodeEvaluator evaluate, std::uint64_t seed)
    : options_(options), evaluate_(std::move(evaluate)) {
  Check();
  Rng rng(seed);
  const int S = options_.particles;
  const double lb = options_.lower, ub = options_.upper;
  Eigen::MatrixXd X0(9, S), V0(9, S);
  const double vmax = options_.initial_velocity_fraction * (ub - lb);
  for (int s = 0; s < S; ++s) {  // line 3: random position and velocity matrices
    for (int d = 0; d < 9; ++d) X0(d, s) = rng.Uniform(lb, ub);
    for (int d = 0; d < 9; ++d) V0(d, s) = rng.Uniform(-vmax, vmax);
  }
  const PsoSwarm swarm(X0, Eigen::VectorXd::Constant(9, lb), Eigen::VectorXd::Constant(9, ub), options_.c1,
                       options_.c2, V0);
  state_.swarm = swarm.state();  // line 4: pBest = M, value -inf (cost +inf)
  state_.rng = rng.state();
}

Epo::Epo(const EpoOptions& options, EpisodeEvaluator evaluate, EpoState state)
    : options_(options), evaluate_(std::move(evaluate)), state_(std::move(state)) {
  Check();
  const auto& sw = state_.swarm;
  if (sw.X.rows() != 9 || sw.X.cols() != options_.particles)
    throw PlannerError("EPO: the saved swarm does not have " + std::to_string(options_.particles) + " particles");
  if (state_.iteration < 0 || state_.iteration > options_.iterations || sw.iteration != state_.iteration ||
      static_cast<int>(state_.values.size()) != state_.iteration ||
      static_cast<int>(state_.positions.size()) != state_.iteration ||
      static_cast<int>(state_.gbest_value.size()) != state_.iteration)
    throw PlannerError("EPO: inconsistent saved state (iteration counts differ)");
  // Validates the swarm's sizes and bounds.
  const PsoSwarm check(sw, Eigen::VectorXd::Constant(9, options_.lower), Eigen::VectorXd::Constant(9, options_.upper),
                       options_.c1, options_.c2);
  (void)check;
}

void Epo::Iterate() {
  if (done()) return;
  PsoSwarm swarm(state_.swarm, Eigen::VectorXd::Constant(9, options_.lower),
                 Eigen::VectorXd::Constant(9, options_.upper), options_.c1, options_.c2);
  Rng rng = Rng::FromState(state_.rng);
  const Eigen::MatrixXd X = swarm.positions();
  // Lines 6–12: every particle on the same N_ep episodes (common random numbers).
  const Eigen::VectorXd R = batch_ ? EvaluateParticles(batch_, X, options_.episodes)
                                   : EvaluateParticles(evaluate_, X, options_.episodes, options_.jobs);
  // Lines 13–21 on the PSO's minimisation: cost = -R̄; pBest keeps the best
  // value seen (line 16), gBest = argmax over pBest values.
  swarm.Tell(-R);
  std::vector<double> values(R.data(), R.data() + R.size());
  std::vector<std::array<double, 9>> pos(X.cols());
  for (Eigen::Index s = 0; s < X.cols(); ++s)
    for (int d = 0; d < 9; ++d) pos[s][d] = X(d, s);
  state_.values.push_back(std::move(values));
  state_.positions.push_back(std::move(pos));
  state_.gbest_value.push_back(-swarm.best_cost());
  swarm.Move(rng);  // line 22: (3.10)
  state_.swarm = swarm.state();
  state_.rng = rng.state();
  state_.iteration = swarm.state().iteration;
}

void Epo::Run(const std::function<void(const Epo&)>& after_iteration) {
  while (!done()) {
    Iterate();
    if (after_iteration) after_iteration(*this);
  }
}

Eigen::Matrix3d Epo::best() const { return MatrixFromParticle(state_.swarm.pbest.col(state_.swarm.gbest)); }

double Epo::best_value() const {
  const double c = state_.swarm.pbest_cost(state_.swarm.gbest);
  return std::isinf(c) ? -std::numeric_limits<double>::infinity() : -c;
}

}  // namespace mrsim::planners
