#include "planners/lgl.h"

#include <gtest/gtest.h>

#include <cmath>

#include "planners/error.h"

namespace mrsim::planners {
namespace {

// Closed-form LGL rules (docs/decisions.md and Canuto et al., Spectral Methods).
TEST(Lgl, OrderTwoMatchesClosedForm) {
  const Lgl r = MakeLgl(2);
  const double nodes[] = {-1, 0, 1}, weights[] = {1.0 / 3, 4.0 / 3, 1.0 / 3};
  const double D[3][3] = {{-1.5, 2, -0.5}, {-0.5, 0, 0.5}, {0.5, -2, 1.5}};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(r.tau(k), nodes[k], 1e-15);
    EXPECT_NEAR(r.weights(k), weights[k], 1e-15);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(r.D(k, j), D[k][j], 1e-14) << k << "," << j;
  }
}

TEST(Lgl, OrderThreeMatchesClosedForm) {
  const Lgl r = MakeLgl(3);
  const double s = 1.0 / std::sqrt(5.0);
  const double nodes[] = {-1, -s, s, 1}, weights[] = {1.0 / 6, 5.0 / 6, 5.0 / 6, 1.0 / 6};
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(r.tau(k), nodes[k], 1e-15);
    EXPECT_NEAR(r.weights(k), weights[k], 1e-15);
  }
}

TEST(Lgl, OrderFourMatchesClosedForm) {
  const Lgl r = MakeLgl(4);
  const double s = std::sqrt(3.0 / 7.0);
  const double nodes[] = {-1, -s, 0, s, 1};
  const double weights[] = {1.0 / 10, 49.0 / 90, 32.0 / 45, 49.0 / 90, 1.0 / 10};
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(r.tau(k), nodes[k], 1e-15);
    EXPECT_NEAR(r.weights(k), weights[k], 1e-15);
  }
}

TEST(Lgl, OrderFiveMatchesClosedForm) {
  const Lgl r = MakeLgl(5);
  const double a = std::sqrt(1.0 / 3 - 2 * std::sqrt(7.0) / 21), b = std::sqrt(1.0 / 3 + 2 * std::sqrt(7.0) / 21);
  const double nodes[] = {-1, -b, -a, a, b, 1};
  const double wb = (14 - std::sqrt(7.0)) / 30, wa = (14 + std::sqrt(7.0)) / 30;
  const double weights[] = {1.0 / 15, wb, wa, wa, wb, 1.0 / 15};
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(r.tau(k), nodes[k], 1e-15);
    EXPECT_NEAR(r.weights(k), weights[k], 1e-14);
  }
}

TEST(Lgl, DifferentiationExactOnPolynomialsUpToOrderN) {
  for (int N = 2; N <= 30; ++N) {
    const Lgl r = MakeLgl(N);
    for (int p = 0; p <= N; ++p) {
      Eigen::VectorXd f(N + 1), df(N + 1);
      for (int k = 0; k <= N; ++k) {
        f(k) = std::pow(r.tau(k), p);
        df(k) = p == 0 ? 0.0 : p * std::pow(r.tau(k), p - 1);
      }
      const Eigen::VectorXd d = r.D * f;
      EXPECT_LT((d - df).cwiseAbs().maxCoeff(), 1e-9 * (1 + p * p)) << "N=" << N << " p=" << p;
      const Eigen::VectorXd d2 = r.D2 * f;
      for (int k = 0; k <= N; ++k) {
        const double exact = p < 2 ? 0.0 : p * (p - 1) * std::pow(r.tau(k), p - 2);
        EXPECT_NEAR(d2(k), exact, 1e-7 * (1 + p * p * p * p)) << "N=" << N << " p=" << p;
      }
    }
  }
}

TEST(Lgl, QuadratureExactUpToDegreeTwoNMinusOne) {
  for (int N = 2; N <= 40; ++N) {
    const Lgl r = MakeLgl(N);
    EXPECT_NEAR(r.weights.sum(), 2.0, 1e-13);
    for (int p = 0; p <= 2 * N - 1; ++p) {
      double q = 0;
      for (int k = 0; k <= N; ++k) q += r.weights(k) * std::pow(r.tau(k), p);
      const double exact = p % 2 ? 0.0 : 2.0 / (p + 1);
      EXPECT_NEAR(q, exact, 1e-12) << "N=" << N << " p=" << p;
    }
    for (int k = 1; k <= N; ++k) EXPECT_GT(r.tau(k), r.tau(k - 1));
  }
}

TEST(Lgl, RejectsOrderBelowTwo) {
  EXPECT_THROW(MakeLgl(1), PlannerError);
  EXPECT_THROW(MakeLgl(-3), PlannerError);
}

}  // namespace
}  // namespace mrsim::planners
