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

PsoSwarm::PsoSwarm(const Eigen::MatrixXd& X0, const Eigen::VectorXd& lb, const Eigen::VectorXd& ub, double c1,
                   double c2, const Eigen::MatrixXd& V0)
    : c1_(c1), c2_(c2) {
  const Eigen::Index dim = X0.rows(), S = X0.cols();
  if (dim < 1 || S < 1) throw PlannerError("PSO: the initial swarm must have at least one particle and one dimension");
  if (lb.size() != dim || ub.size() != dim) throw PlannerError("PSO: bounds must have one entry per dimension");
  lb_ = lb;
  ub_ = ub;
  Check(lb, ub);
  st_.X = X0.cwiseMax(lb.replicate(1, S)).cwiseMin(ub.replicate(1, S));
  if (V0.size() == 0) {
    st_.V = Eigen::MatrixXd::Zero(dim, S);
  } else {
    if (V0.rows() != dim || V0.cols() != S || !V0.allFinite())
      throw PlannerError("PSO: the initial velocity must be finite and the size of the swarm");
    st_.V = V0;
  }
  st_.pbest = st_.X;
  st_.pbest_cost = Eigen::VectorXd::Constant(S, std::numeric_limits<double>::infinity());  // J_s^(0) = inf
}

PsoSwarm::PsoSwarm(State state, const Eigen::VectorXd& lb, const Eigen::VectorXd& ub, double c1, double c2)
    : st_(std::move(state)), lb_(lb), ub_(ub), c1_(c1), c2_(c2) {
  const Eigen::Index dim = st_.X.rows(), S = st_.X.cols();
  if (dim < 1 || S < 1 || st_.V.rows() != dim || st_.V.cols() != S || st_.pbest.rows() != dim ||
      st_.pbest.cols() != S || st_.pbest_cost.size() != S || st_.gbest < 0 || st_.gbest >= S || st_.iteration < 0)
    throw PlannerError("PSO: inconsistent swarm state");
  if (lb.size() != dim || ub.size() != dim) throw PlannerError("PSO: bounds must have one entry per dimension");
  Check(lb, ub);
}

void PsoSwarm::Check(const Eigen::VectorXd& lb, const Eigen::VectorXd& ub) {
  for (Eigen::Index d = 0; d < lb.size(); ++d) {
    if (!std::isfinite(lb(d)) || !std::isfinite(ub(d)) || lb(d) > ub(d)) {
      throw PlannerError("PSO: bound " + std::to_string(d) + " is not a finite interval");
    }
  }
  K_ = ConstrictionFactor(c1_ + c2_);
  R1_.resize(lb.size(), 0);
}

void PsoSwarm::Tell(const Eigen::VectorXd& J) {
  const Eigen::Index S = st_.X.cols();
  if (J.size() != S) throw PlannerError("PSO: one cost per particle expected");
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (Eigen::Index s = 0; s < S; ++s) {
    const double js = std::isnan(J(s)) ? kInf : J(s);
    if (js < st_.pbest_cost(s)) {  // Algorithm 5 lines 9–13
      st_.pbest_cost(s) = js;
      st_.pbest.col(s) = st_.X.col(s);
    }
  }
  st_.pbest_cost.minCoeff(&st_.gbest);  // line 17: gBest = argmin over pBest (first on ties)
  ++st_.iteration;
}

void PsoSwarm::Move(Rng& rng) {
  const Eigen::Index dim = st_.X.rows(), S = st_.X.cols();
  R1_.resize(dim, S);
  R2_.resize(dim, S);
  // (3.10) / (4.23): velocity with constriction, then position, clamped.
  // Draws first (particle-major; r1 and r2 of one dimension from one 64-bit
  // draw of four streams side by side, Rng::UniformPairsX4), then the update
  // as array expressions that vectorise.
  double* r1 = R1_.data();
  double* r2 = R2_.data();
  rng.UniformPairsX4(r1, r2, static_cast<long>(dim * S));
  const double* gb = st_.pbest.col(st_.gbest).data();
  for (Eigen::Index sidx = 0; sidx < S; ++sidx) {
    MoveParticle(static_cast<int>(dim), K_, c1_, c2_, R1_.col(sidx).data(), R2_.col(sidx).data(),
                 st_.pbest.col(sidx).data(), gb, lb_.data(), ub_.data(), st_.X.col(sidx).data(),
                 st_.V.col(sidx).data());
  }
}

PsoResult MinimizePso(const BatchCost& cost, const Eigen::MatrixXd& X0, const Eigen::VectorXd& lb,
                      const Eigen::VectorXd& ub, const PsoOptions& options, Rng& rng) {
  if (options.iterations < 1) throw PlannerError("PSO: iterations must be >= 1");
  PsoSwarm swarm(X0, lb, ub, options.c1, options.c2);
  const Eigen::Index S = X0.cols();
  Eigen::VectorXd J(S);
  PsoResult r;
  r.best_cost_history.reserve(options.iterations);
  if (options.record_particle_history) r.particle_history.resize(options.iterations, S);
  for (int iter = 0; iter < options.iterations; ++iter) {
    cost(swarm.positions(), J);
    r.evaluations += S;
    swarm.Tell(J);
    r.best_cost_history.push_back(swarm.best_cost());
    if (options.record_particle_history) r.particle_history.row(iter) = swarm.state().pbest_cost.transpose();
    r.iterations = iter + 1;
    if (swarm.best_cost() <= options.stop_cost) break;
    swarm.Move(rng);
  }
  if (options.record_particle_history) r.particle_history.conservativeResize(r.iterations, S);
  r.best = swarm.best();
  r.best_cost = swarm.best_cost();
  return r;
}

}  // namespace mrsim::planners
