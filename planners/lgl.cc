#include "planners/lgl.h"

#include <cmath>
#include <numbers>
#include <string>

#include "planners/error.h"

namespace mrsim::planners {

void LegendreP(int n, double x, double* p, double* dp) {
  double p0 = 1.0, p1 = x;
  if (n == 0) {
    *p = 1.0;
    *dp = 0.0;
    return;
  }
  for (int k = 2; k <= n; ++k) {
    const double pk = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
    p0 = p1;
    p1 = pk;
  }
  *p = p1;
  // P'_n(x) = n (x P_n - P_{n-1}) / (x^2 - 1); at x = ±1, P'_n = (±1)^(n+1) n(n+1)/2.
  if (std::abs(std::abs(x) - 1.0) < 1e-15) {
    *dp = (x > 0 ? 1.0 : (n % 2 ? 1.0 : -1.0)) * n * (n + 1) / 2.0;
  } else {
    *dp = n * (x * p1 - p0) / (x * x - 1.0);
  }
}

Lgl MakeLgl(int N) {
  if (N < 2) throw PlannerError("LGL order N must be >= 2, got " + std::to_string(N));
  Lgl r;
  r.N = N;
  r.tau.resize(N + 1);
  r.weights.resize(N + 1);
  r.tau(0) = -1.0;
  r.tau(N) = 1.0;
  // Interior nodes are the zeros of P'_N. Newton on q(x) = P'_N(x) using the
  // Legendre ODE: (1-x^2) P''_N = 2x P'_N - N(N+1) P_N. Chebyshev–Gauss–
  // Lobatto points are the starting guesses.
  for (int k = 1; k < N; ++k) {
    double x = -std::cos(std::numbers::pi * k / N);
    for (int it = 0; it < 100; ++it) {
      double p, dp;
      LegendreP(N, x, &p, &dp);
      const double ddp = (2.0 * x * dp - N * (N + 1.0) * p) / (1.0 - x * x);
      const double dx = dp / ddp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    r.tau(k) = x;
  }
  Eigen::VectorXd pn(N + 1);
  for (int k = 0; k <= N; ++k) {
    double p, dp;
    LegendreP(N, r.tau(k), &p, &dp);
    pn(k) = p;
    r.weights(k) = 2.0 / (N * (N + 1.0) * p * p);
  }
  r.D.setZero(N + 1, N + 1);
  for (int k = 0; k <= N; ++k) {
    for (int j = 0; j <= N; ++j) {
      if (k != j) r.D(k, j) = pn(k) / (pn(j) * (r.tau(k) - r.tau(j)));
    }
  }
  r.D(0, 0) = -N * (N + 1.0) / 4.0;
  r.D(N, N) = N * (N + 1.0) / 4.0;
  r.D2 = r.D * r.D;
  return r;
}

Eigen::VectorXd BarycentricWeights(const Lgl& lgl) {
  Eigen::VectorXd b(lgl.N + 1);
  for (int j = 0; j <= lgl.N; ++j) {
    double p = 1.0;
    for (int k = 0; k <= lgl.N; ++k)
      if (k != j) p *= lgl.tau(j) - lgl.tau(k);
    b(j) = 1.0 / p;
  }
  return b;
}

Eigen::MatrixXd InterpolationMatrix(const Lgl& lgl, const Eigen::VectorXd& tau_out) {
  const Eigen::VectorXd bary = BarycentricWeights(lgl);
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(tau_out.size(), lgl.N + 1);
  for (Eigen::Index m = 0; m < tau_out.size(); ++m) {
    double den = 0.0;
    int exact = -1;
    for (int j = 0; j <= lgl.N; ++j) {
      const double diff = tau_out(m) - lgl.tau(j);
      if (diff == 0.0) exact = j;
      else den += bary(j) / diff;
    }
    if (exact >= 0) {
      E(m, exact) = 1.0;
      continue;
    }
    for (int j = 0; j <= lgl.N; ++j) E(m, j) = bary(j) / (tau_out(m) - lgl.tau(j)) / den;
  }
  return E;
}

}  // namespace mrsim::planners
