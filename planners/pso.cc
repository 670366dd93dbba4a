#include "planners/pso.h"

#include <cmath>
#include <limits>
#include <string>

#include "planners/error.h"

namespace mrsim::planners {

namespace {

// (3.10) for one particle with absorbing walls (position clamped to the
// bounds, that velocity component zeroed). Raw arrays so it vectorises.
void MoveParticle(int dim, double K, double c1, double c2, const double* __restrict r1, const double* __restrict r2,
                  const double* __restrict pb, const double* __restrict gb, const double* __restrict lb,
                  const double* __restrict ub, double* __restrict x, double* __restrict v) {
  for (int d = 0; d < dim; ++d) {
    const double vn = K * (v[d] + c1 * r1[d] * (pb[d] - x[d]) + c2 * r2[d] * (gb[d] - x[d]));
    const double xn = x[d] + vn;
    const bool out = xn < lb[d] || xn > ub[d];
    x[d] = xn < lb[d] ? lb[d] : (xn > ub[d] ? ub[d] : xn);
    v[d] = out ? 0.0 : vn;
  }
}

}  // namespace

double ConstrictionFactor(double phi) {
  if (!(phi > 4.0)) throw PlannerError("PSO: phi = c1 + c2 must exceed 4, got " + std::to_string(phi));
  return 2.0 / std::abs(2.0 - phi - std::sqrt(phi * phi - 4.0 * phi));
}

PsoResult MinimizePso(const BatchCost& cost, const Eigen::MatrixXd& X0, const Eigen::VectorXd& lb,
                      const Eigen::VectorXd& ub, const PsoOptions& options, Rng& rng) {
  const Eigen::Index dim = X0.rows();
  const Eigen::Index S = X0.cols();
  if (dim < 1 || S < 1) throw PlannerError("PSO: the initial swarm must have at least one particle and one dimension");
  if (lb.size() != dim || ub.size() != dim) throw PlannerError("PSO: bounds must have one entry per dimension");
  if (options.iterations < 1) throw PlannerError("PSO: iterations must be >= 1");
  for (Eigen::Index d = 0; d < dim; ++d) {
    if (!std::isfinite(lb(d)) || !std::isfinite(ub(d)) || lb(d) > ub(d)) {
      throw PlannerError("PSO: bound " + std::to_string(d) + " is not a finite interval");
    }
  }
  const double K = ConstrictionFactor(options.c1 + options.c2);
  constexpr double kInf = std::numeric_limits<double>::infinity();

  Eigen::MatrixXd X = X0.cwiseMax(lb.replicate(1, S)).cwiseMin(ub.replicate(1, S));
  Eigen::MatrixXd R1(dim, S), R2(dim, S);
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(dim, S);
  Eigen::MatrixXd pbest = X;
  Eigen::VectorXd pbest_cost = Eigen::VectorXd::Constant(S, kInf);  // J_s^(0) = inf
  Eigen::VectorXd J(S);
  Eigen::Index g = 0;

  PsoResult r;
  r.best_cost_history.reserve(options.iterations);
  if (options.record_particle_history) r.particle_history.resize(options.iterations, S);

  for (int iter = 0; iter < options.iterations; ++iter) {
    cost(X, J);
    r.evaluations += S;
    for (Eigen::Index s = 0; s < S; ++s) {
      const double js = std::isnan(J(s)) ? kInf : J(s);
      if (js < pbest_cost(s)) {  // Algorithm 5 lines 9–13
        pbest_cost(s) = js;
        pbest.col(s) = X.col(s);
      }
    }
    pbest_cost.minCoeff(&g);  // line 17: gBest = argmin over pBest (first on ties)
    r.best_cost_history.push_back(pbest_cost(g));
    if (options.record_particle_history) r.particle_history.row(iter) = pbest_cost.transpose();

    // (3.10) / (4.23): velocity with constriction, then position, clamped.
    // Draws first (particle-major; r1 and r2 of one dimension from one 64-bit
    // draw), then the update as array expressions that vectorise.
    double* r1 = R1.data();
    double* r2 = R2.data();
    for (Eigen::Index i = 0; i < dim * S; ++i) rng.UniformPair(r1 + i, r2 + i);
    const double* gb = pbest.col(g).data();
    for (Eigen::Index sidx = 0; sidx < S; ++sidx) {
      MoveParticle(static_cast<int>(dim), K, options.c1, options.c2, R1.col(sidx).data(), R2.col(sidx).data(),
                   pbest.col(sidx).data(), gb, lb.data(), ub.data(), X.col(sidx).data(), V.col(sidx).data());
    }
  }
  r.iterations = options.iterations;
  r.best = pbest.col(g);
  r.best_cost = pbest_cost(g);
  return r;
}

}  // namespace mrsim::planners
