#include "planners/ray_path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planners/clearance.h"
#include "planners/error.h"
#include "planners/lgl.h"
#include "planners/vmc.h"

namespace mrsim::planners {
namespace {

constexpr double kV = 0.13, kW = 2.356;  // e-puck limits (Table 4.1)

VmcGeometry Geometry() {
  VmcGeometry g;
  g.start = {0.0, 0.0};
  g.goal = {1.0, 0.0};
  g.reference = DefaultReferencePoint(g.start, g.goal);
  return g;
}

// Node k's position x_r + lambda_k (x_p(t_k) - x_r), from (4.16).
Eigen::Vector2d Position(const Lgl& lgl, const VmcGeometry& g, const Eigen::VectorXd& lambda, int k) {
  const double h = 0.5 * (lgl.tau(k) + 1.0);
  return g.reference + lambda(k) * (g.start + h * (g.goal - g.start) - g.reference);
}

TEST(RayPathLambdas, WithoutObstaclesTheChainIsThePreyLineDrivenEvenly) {
  // The straight line at constant speed (lambda = 1) is the least of the sum
  // of dt (speed / v_max)^4 over every path of the same duration (Jensen), and
  // it turns nowhere.
  const Lgl lgl = MakeLgl(24);
  const VmcGeometry g = Geometry();
  const double T = 2.0 / kV;
  const Eigen::VectorXd lambda = RayPathLambdas(lgl, g, T, kV, kW, nullptr, {});
  ASSERT_EQ(lambda.size(), 25);
  EXPECT_EQ(lambda(0), 1.0);
  EXPECT_EQ(lambda(24), 1.0);
  // The chain picks among samples of the part of each ray it can reach (up
  // to 1 m from the line here); consecutive rays' samples do not line up, so
  // it may drift by a few of them (about 1 cm apart mid-way), but no more.
  for (int k = 1; k < 24; ++k) {
    const Eigen::Vector2d p = Position(lgl, g, lambda, k);
    const double h = 0.5 * (lgl.tau(k) + 1.0);
    EXPECT_LE((p - Eigen::Vector2d(h, 0.0)).norm(), 0.02) << "node " << k;
  }
}

TEST(RayPathLambdas, GoesAroundADiscOnThePreyLineWithinTheSpeedLimit) {
  const Lgl lgl = MakeLgl(24);
  const VmcGeometry g = Geometry();
  SafeRadiusObstacles disc;
  disc.Add({0.5, 0.0}, 0.2);
  const double T = 2.0 / kV;
  RayPathOptions o;
  const Eigen::VectorXd lambda = RayPathLambdas(lgl, g, T, kV, kW, &disc, {}, o);
  for (int k = 1; k <= 24; ++k) {
    const Eigen::Vector2d a = Position(lgl, g, lambda, k - 1), b = Position(lgl, g, lambda, k);
    if (k < 24) {
      EXPECT_GE(disc.Margin(b.x(), b.y()), o.node_margin_m - 1e-12) << "node " << k;
    }
    // Every 5 mm of the segment clear (the chain checks every 2 cm; a chord of
    // 2 cm dips at most 0.25 mm into a circle of 0.2 m).
    const int n = static_cast<int>(std::ceil((b - a).norm() / 0.005));
    for (int s = 0; s <= n; ++s) {
      const Eigen::Vector2d p = a + (b - a) * (s / double(std::max(n, 1)));
      EXPECT_GE(disc.Margin(p.x(), p.y()), -3e-4) << "segment " << k;
    }
    const double dt = 0.5 * (lgl.tau(k) - lgl.tau(k - 1)) * T;
    EXPECT_LE((b - a).norm() / dt, kV * (1 + 1e-12)) << "segment " << k;
  }
  // It does leave the line: the disc covers the middle of it.
  EXPECT_GT(std::abs(Position(lgl, g, lambda, 12).y()), 0.2);
}

TEST(RayPathLambdas, AKeepOutDiscActsLikeAnObstacle) {
  const Lgl lgl = MakeLgl(24);
  const VmcGeometry g = Geometry();
  const double T = 2.0 / kV;
  RayPathOptions o;
  o.keep_out.emplace_back(Eigen::Vector2d(0.5, 0.0), 0.2);
  const Eigen::VectorXd lambda = RayPathLambdas(lgl, g, T, kV, kW, nullptr, {}, o);
  for (int k = 1; k < 24; ++k)
    EXPECT_GE((Position(lgl, g, lambda, k) - Eigen::Vector2d(0.5, 0.0)).norm(), 0.2 + o.node_margin_m - 1e-12)
        << "node " << k;
  o.keep_out.back().second = NAN;
  EXPECT_THROW(RayPathLambdas(lgl, g, T, kV, kW, nullptr, {}, o), PlannerError);
}

TEST(RayPathLambdas, PinnedNodesAndTheEndsKeepTheirValues) {
  const Lgl lgl = MakeLgl(12);
  const VmcGeometry g = Geometry();
  const std::vector<std::pair<int, double>> pinned{{9, 1.01}, {10, 1.003}};
  const Eigen::VectorXd lambda = RayPathLambdas(lgl, g, 20.0, kV, kW, nullptr, pinned);
  EXPECT_EQ(lambda(0), 1.0);
  EXPECT_EQ(lambda(12), 1.0);
  EXPECT_EQ(lambda(9), 1.01);
  EXPECT_EQ(lambda(10), 1.003);
}

TEST(RayPathLambdas, RejectsBadInput) {
  const Lgl lgl = MakeLgl(8);
  const VmcGeometry g = Geometry();
  EXPECT_THROW(RayPathLambdas(lgl, g, 0.0, kV, kW, nullptr, {}), PlannerError);
  EXPECT_THROW(RayPathLambdas(lgl, g, NAN, kV, kW, nullptr, {}), PlannerError);
  EXPECT_THROW(RayPathLambdas(lgl, g, 10.0, -1.0, kW, nullptr, {}), PlannerError);
  EXPECT_THROW(RayPathLambdas(lgl, g, 10.0, kV, 0.0, nullptr, {}), PlannerError);
  EXPECT_THROW(RayPathLambdas(lgl, g, 10.0, kV, kW, nullptr, {{3, INFINITY}}), PlannerError);
  RayPathOptions o;
  o.samples = 1;
  EXPECT_THROW(RayPathLambdas(lgl, g, 10.0, kV, kW, nullptr, {}, o), PlannerError);
  o = {};
  o.lambda_lo = 2.0;
  o.lambda_hi = 1.0;
  EXPECT_THROW(RayPathLambdas(lgl, g, 10.0, kV, kW, nullptr, {}, o), PlannerError);
}

// SmoothRayLambdas's objective, computed here from its definition.
double Objective(const Lgl& lgl, const VmcGeometry& g, const Eigen::VectorXd& hat, const Eigen::VectorXd& lambda,
                 double alpha, double* accel = nullptr) {
  const int N = lgl.N;
  Eigen::MatrixXd P(N + 1, 2);
  double fit = 0;
  for (int k = 0; k <= N; ++k) {
    P.row(k) = Position(lgl, g, lambda, k).transpose();
    const double h = 0.5 * (lgl.tau(k) + 1.0);
    fit += (g.start + h * (g.goal - g.start) - g.reference).squaredNorm() * std::pow(lambda(k) - hat(k), 2);
  }
  const Eigen::MatrixXd A = lgl.D2 * P;
  double acc = 0;
  for (int k = 0; k <= N; ++k) acc += lgl.weights(k) * A.row(k).squaredNorm();
  if (accel) *accel = acc;
  return fit + alpha * acc;
}

TEST(SmoothRayLambdas, MinimisesFitPlusAccelerationAndKeepsTheFixedNodes) {
  const Lgl lgl = MakeLgl(16);
  const VmcGeometry g = Geometry();
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  Eigen::VectorXd hat(17);
  for (int k = 0; k <= 16; ++k) hat(k) = 1.0 + (k == 0 || k == 16 ? 0.0 : u(gen));
  std::vector<bool> fixed(17, false);
  fixed[0] = fixed[16] = fixed[13] = true;
  EXPECT_TRUE(SmoothRayLambdas(lgl, g, hat, fixed, 0.0).isApprox(hat, 1e-12));
  double previous_accel = INFINITY;
  for (double alpha : {1e-5, 1e-3, 1e-1}) {
    const Eigen::VectorXd s = SmoothRayLambdas(lgl, g, hat, fixed, alpha);
    EXPECT_EQ(s(0), hat(0));
    EXPECT_EQ(s(13), hat(13));
    EXPECT_EQ(s(16), hat(16));
    double accel = 0;
    const double J = Objective(lgl, g, hat, s, alpha, &accel);
    // A minimum: no perturbation of a free node lowers the objective.
    for (int k = 1; k < 16; ++k) {
      if (fixed[static_cast<size_t>(k)]) continue;
      for (double e : {-1e-4, 1e-4}) {
        Eigen::VectorXd t = s;
        t(k) += e;
        EXPECT_GE(Objective(lgl, g, hat, t, alpha), J) << "alpha " << alpha << " node " << k;
      }
    }
    // A larger weight never leaves more acceleration.
    EXPECT_LE(accel, previous_accel * (1 + 1e-9));
    previous_accel = accel;
  }
  EXPECT_THROW(SmoothRayLambdas(lgl, g, hat, std::vector<bool>(5, false), 1.0), PlannerError);
  EXPECT_THROW(SmoothRayLambdas(lgl, g, hat, fixed, -1.0), PlannerError);
}

}  // namespace
}  // namespace mrsim::planners
