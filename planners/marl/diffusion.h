#pragma once
/// @file
/// Cooperative GQ-learning by diffusion (thesis Sect. 5.3, (5.28)–(5.39),
/// Algorithms 10–11), adapt-then-combine: every agent i adapts with the
/// corrections of the agents l it listens to, weighted by c_{l,i}, each
/// computed with agent i's own varphi_i and chi_i and o'_l greedy under
/// varphi_i (5.38); then it combines the intermediate estimates,
/// varphi_i = sum_l a_{l,i} sigma_l and chi_i = sum_l a_{l,i} varsigma_l.
/// Decisions (self weights, destroyed robots): docs/learning.md.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "planners/marl/gq.h"

namespace mrsim::planners::marl {

/// The combination / adaptation matrix of (5.51) generalised: entry (l, i)
/// is the weight agent i gives agent l. A live agent i listens to itself and
/// to every live agent of its type, uniformly (column i sums to 1); a
/// destroyed agent (alive[i] false) listens to itself only and nobody
/// listens to it. For types (1, 1, 2, 2, 3, 3), all alive: the blocks
/// {1, 2}, {3, 4}, {5, 6} with 1/2 everywhere inside them.
/// `alive` empty means all alive.
Eigen::MatrixXd SameTypeWeights(const std::vector<int>& types, const std::vector<bool>& alive = {});

/// N agents, each a GqLearner with the same parameters, coupled by A and C.
class DiffusionGq {
 public:
  /// Starts with A = C = identity (independent learners).
  DiffusionGq(int agents, int basis_size, int options, const GqParams& params);

  /// Non-negative N x N matrices whose columns each sum to 1 (within 1e-12),
  /// else PlannerError. Identity matrices make the agents independent:
  /// bit for bit GqLearner::Update.
  void SetMatrices(const Eigen::MatrixXd& combination_a, const Eigen::MatrixXd& adaptation_c);
  const Eigen::MatrixXd& combination() const { return a_; }
  const Eigen::MatrixXd& adaptation() const { return c_; }

  int agents() const { return static_cast<int>(learners_.size()); }
  const GqLearner& agent(int i) const;
  GqLearner& agent(int i);

  /// One adapt-then-combine round with step index n >= 1. experiences[l]
  /// is agent l's transition, or nullopt when it has none this round (it
  /// contributes no correction; weights are not renormalised). An agent
  /// without any correction still combines (sigma_i = varphi_i). Terms
  /// with a zero weight are skipped.
  void Update(const std::vector<std::optional<Experience>>& experiences, long n);

 private:
  std::vector<GqLearner> learners_;
  Eigen::MatrixXd a_, c_;
};

}  // namespace mrsim::planners::marl
