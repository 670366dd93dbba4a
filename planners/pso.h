#pragma once
/// @file
/// Bounded particle swarm optimisation with Clerc's constriction factor
/// (docs/decisions.md, thesis (3.10)–(3.11), (4.23); pBest/gBest bookkeeping of
/// Algorithms 4–5). One PSO serves VMCPSO and EPO.

#include <Eigen/Dense>
#include <functional>
#include <limits>
#include <vector>

#include "planners/rng.h"

namespace mrsim::planners {

/// Swarm settings. Defaults are the thesis's (phi = c1 + c2 = 4.1).
struct PsoOptions {
  int iterations = 150;  ///< iter_max
  double c1 = 2.05;      ///< cognitive coefficient
  double c2 = 2.05;      ///< social coefficient
  /// Keep the per-iteration pBest cost of every particle (Fig. 4.4 c);
  /// iterations x S doubles.
  bool record_particle_history = false;
  /// Stop after the iteration whose gBest cost is at most this (a known
  /// lower bound of the cost reached); -infinity: run all iterations.
  double stop_cost = -std::numeric_limits<double>::infinity();
};

/// Constriction factor K = 2 / |2 - phi - sqrt(phi^2 - 4 phi)| (3.11); phi > 4.
double ConstrictionFactor(double phi);

/// Cost of a whole swarm in one call: column s of X (dim x S) is particle s;
/// write its cost into J(s). Lower is better; NaN counts as +infinity.
using BatchCost = std::function<void(const Eigen::MatrixXd& X, Eigen::VectorXd& J)>;

/// Outcome of one PSO run.
struct PsoResult {
  Eigen::VectorXd best;               ///< gBest after the last iteration
  double best_cost = 0;               ///< its cost
  std::vector<double> best_cost_history;  ///< gBest cost after each iteration
  Eigen::MatrixXd particle_history;   ///< iterations x S pBest costs (optional)
  int iterations = 0;                 ///< iterations run
  long evaluations = 0;               ///< particle cost evaluations
};

/// A swarm advanced one iteration at a time, with its whole state readable
/// and restorable (checkpoints: EPO). MinimizePso is a loop over it.
class PsoSwarm {
 public:
  /// Everything that determines the swarm's future given the same costs
  /// and random draws: positions X, velocities V (dim x S), pBest positions
  /// and costs, the gBest column, and the number of Tell() calls so far.
  struct State {
    Eigen::MatrixXd X, V, pbest;
    Eigen::VectorXd pbest_cost;  ///< +infinity before the first Tell()
    Eigen::Index gbest = 0;
    int iteration = 0;
  };

  /// A swarm at X0 (dim x S; clamped to [lb, ub]) with velocity V0 (zero if
  /// empty). Throws PlannerError on inconsistent sizes, bounds or c1 + c2 <= 4.
  PsoSwarm(const Eigen::MatrixXd& X0, const Eigen::VectorXd& lb, const Eigen::VectorXd& ub, double c1 = 2.05,
           double c2 = 2.05, const Eigen::MatrixXd& V0 = Eigen::MatrixXd());
  /// A swarm continuing from `state` (same checks).
  PsoSwarm(State state, const Eigen::VectorXd& lb, const Eigen::VectorXd& ub, double c1 = 2.05, double c2 = 2.05);

  /// The positions to evaluate next (column s = particle s).
  const Eigen::MatrixXd& positions() const { return st_.X; }
  /// Records the costs J of positions() (lower is better, NaN = +infinity):
  /// pBest where a cost improved, then gBest = the best pBest (first on
  /// ties) — Algorithm 4 lines 13–21, Algorithm 5 lines 9–17.
  void Tell(const Eigen::VectorXd& J);
  /// Moves every particle by (3.10) with r1, r2 ~ U[0,1] per dimension from
  /// `rng` (particle-major; one 64-bit draw gives r1 and r2), clamped.
  void Move(Rng& rng);

  const State& state() const { return st_; }
  Eigen::VectorXd best() const { return st_.pbest.col(st_.gbest); }
  double best_cost() const { return st_.pbest_cost(st_.gbest); }

 private:
  void Check(const Eigen::VectorXd& lb, const Eigen::VectorXd& ub);
  State st_;
  Eigen::VectorXd lb_, ub_;
  double c1_, c2_, K_;
  Eigen::MatrixXd R1_, R2_;
};

/// Minimises `cost` from the initial swarm X0 (dim x S, zero initial
/// velocity) inside the box [lb, ub] (positions clamped, the clamped velocity
/// component set to zero). Per iteration (Algorithm 5 lines 6–18): evaluate
/// all particles, update pBest where the cost improved, take gBest as the best
/// pBest, then move every particle by (3.10) with r1, r2 ~ U[0,1] drawn per
/// dimension from `rng` (particle-major; one 64-bit draw gives r1 and r2).
/// Throws PlannerError on inconsistent sizes or bounds.
PsoResult MinimizePso(const BatchCost& cost, const Eigen::MatrixXd& X0,
                      const Eigen::VectorXd& lb, const Eigen::VectorXd& ub,
                      const PsoOptions& options, Rng& rng);

}  // namespace mrsim::planners
