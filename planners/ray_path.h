#pragma once
/// @file
/// The best path on VMC's rays by dynamic programming: a deterministic
/// initial guess for VMCPSO that respects the timing (4.16) imposes.
///
/// In virtual motion camouflage the robot is at x_r + lambda_k (x_p(t_k) -
/// x_r) at node time t_k (thesis (4.16)): node k lies on the ray from the
/// reference point through the prey's position at t_k, and only lambda_k is
/// free. With the final time fixed, the whole path is one choice of lambda
/// per ray, and a chain over the rays: node k's cost depends on node k - 1
/// only through the segment between them. RayPathLambdas discretises every
/// free ray and finds the cheapest chain exactly (Viterbi over the rays).
/// A segment costs its time-weighted speed ratio to the fourth power, which
/// favours even speeds below v_max; segments faster than v_max, and nodes or
/// segment samples inside a safe radius, cost a large penalty per metre of
/// excess, so that the chain avoids them wherever it can but a chain always
/// exists. The segments are checked along their length, not only at the
/// nodes as (4.28) does.

#include <Eigen/Dense>
#include <optional>
#include <utility>
#include <vector>

#include "planners/clearance.h"
#include "planners/lgl.h"
#include "planners/vmc.h"

namespace mrsim::planners {

struct RayPathOptions {
  int samples = 96;                  ///< lambda values per free ray, uniform in [lambda_lo, lambda_hi]
  double lambda_lo = 0.0;            ///< the free rays' range
  double lambda_hi = 2.0;
  double node_margin_m = 0.01;       ///< a node keeps this beyond every safe radius
  double segment_step_m = 0.02;      ///< segment samples at most this far apart
  /// Extra keep-out discs (centre, radius) besides the obstacles: a disc on
  /// an earlier chain makes the next one take another way round.
  std::vector<std::pair<Eigen::Vector2d, double>> keep_out;
};

/// Ray k's direction u_k = x_p(t_k) - x_r of (4.16), row k for k = 0..N:
/// node k is at x_r + lambda_k u_k, with the prey at its uniform-speed
/// position at the LGL node time.
Eigen::Matrix<double, Eigen::Dynamic, 2> RayDirections(const Lgl& lgl, const VmcGeometry& g);

/// The chain lambda_0..lambda_N (lambda_0 = lambda_N = 1) of least cost for
/// a path from g.start at g.t0_s to g.goal at g.t0_s + duration_s, with the
/// given (node index, lambda) pairs held fixed. obstacles may be null.
/// Throws PlannerError on a non-finite or non-positive input.
Eigen::VectorXd RayPathLambdas(const Lgl& lgl, const VmcGeometry& g, double duration_s, double v_max_mps,
                               double w_max_radps, const ClearanceField* obstacles, const std::vector<std::pair<int, double>>& pinned,
                               const RayPathOptions& options = {});

/// lambda minimising sum_k |u_k|^2 (lambda_k - lambda_hat_k)^2 + alpha
/// sum_k omega_k |x_a''(tau_k)|^2 over the nodes not in `fixed` (u_k =
/// x_p(t_k) - x_r; x_a'' from the LGL second-derivative matrix, omega the LGL
/// weights): the chain smoothed towards the least squared acceleration of the
/// path's interpolant, which the turn-rate limit sees. Fixed nodes (the ends
/// and the pinned ones) keep lambda_hat's value. One linear solve.
Eigen::VectorXd SmoothRayLambdas(const Lgl& lgl, const VmcGeometry& g, const Eigen::VectorXd& lambda_hat,
                                 const std::vector<bool>& fixed, double alpha);
}  // namespace mrsim::planners
