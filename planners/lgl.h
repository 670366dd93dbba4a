#pragma once
/// @file
/// Legendre–Gauss–Lobatto nodes, quadrature weights and differentiation matrix
/// (docs/decisions.md, thesis (4.12)–(4.15)).

#include <Eigen/Dense>

namespace mrsim::planners {

/// N+1 LGL nodes on [-1, 1] (ascending), their weights and the first-order
/// differentiation matrix D, so that (D f)_k ≈ f'(tau_k) exactly for
/// polynomials of degree ≤ N.
struct Lgl {
  int N = 0;                ///< polynomial order; there are N+1 nodes
  Eigen::VectorXd tau;      ///< nodes, ascending, tau_0 = -1, tau_N = 1
  Eigen::VectorXd weights;  ///< omega_k = 2 / (N (N+1) P_N(tau_k)^2)
  Eigen::MatrixXd D;        ///< (N+1) x (N+1) differentiation matrix
  Eigen::MatrixXd D2;       ///< D * D, the second-derivative matrix
};

/// Builds the LGL rule of order N. Throws mrsim::planners::PlannerError if
/// N < 2.
Lgl MakeLgl(int N);

/// Barycentric weights 1 / prod_{k != j} (tau_j - tau_k) of the nodes.
Eigen::VectorXd BarycentricWeights(const Lgl& lgl);

/// Lagrange interpolation matrix from the LGL nodes to the points tau_out:
/// (E f)(m) = the degree-N interpolant of the node values f at tau_out(m)
/// (barycentric form), so polynomials of degree <= N are reproduced exactly.
Eigen::MatrixXd InterpolationMatrix(const Lgl& lgl, const Eigen::VectorXd& tau_out);

/// Legendre polynomial P_n(x) and its derivative, by the three-term recurrence.
void LegendreP(int n, double x, double* p, double* dp);

}  // namespace mrsim::planners
