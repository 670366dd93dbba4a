#pragma once
/// @file
/// Bounded particle swarm optimisation with Clerc's constriction factor
/// (SPEC §2.2, thesis (3.10)–(3.11), (4.23); pBest/gBest bookkeeping of
/// Algorithms 4–5). One PSO serves VMCPSO and EPO.

#include <Eigen/Dense>
#include <functional>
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
