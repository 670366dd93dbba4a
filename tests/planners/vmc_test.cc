#include "planners/vmc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "planners/rng.h"

namespace mrsim::planners {
namespace {

constexpr double kPi = std::numbers::pi;

VmcGeometry Geometry(Eigen::Vector2d start, Eigen::Vector2d goal, Eigen::Vector2d ref, double t0 = 0) {
  VmcGeometry g;
  g.start = start;
  g.goal = goal;
  g.reference = ref;
  g.t0_s = t0;
  return g;
}

TEST(Vmc, LambdaOneReproducesThePreyLine) {
  const Lgl lgl = MakeLgl(12);
  const VmcGeometry g = Geometry({-0.8, -0.8}, {0.9, 0.9}, {10, -9.5}, 2.0);
  VmcPath p;
  EvaluateVmcPath(lgl, g, Eigen::VectorXd::Ones(13), 22.0, &p);
  const double L = std::hypot(1.7, 1.7);
  for (int k = 0; k <= 12; ++k) {
    const double h = (lgl.tau(k) + 1) / 2;
    EXPECT_NEAR(p.x(k), -0.8 + 1.7 * h, 1e-12);
    EXPECT_NEAR(p.y(k), -0.8 + 1.7 * h, 1e-12);
    EXPECT_NEAR(p.t(k), 2.0 + 20.0 * h, 1e-12);
    EXPECT_NEAR(p.v(k), L / 20.0, 1e-12);
    EXPECT_NEAR(p.w(k), 0.0, 1e-10);
    EXPECT_NEAR(p.theta(k), kPi / 4, 1e-12);
  }
}

// A circular arc: reference point at the circle's centre, prey on the
// tangent line x = R; lambda = R / |x_p| puts x_a on the circle. The angle is
// phi(t) = atan(y_p(t) / R), so v = R phi' and w = phi' (counter-clockwise).
TEST(Vmc, SpeedAndTurnRateOfAnAnalyticArc) {
  const int N = 30;
  const Lgl lgl = MakeLgl(N);
  const double R = 0.5, T = 10.0;
  const VmcGeometry g = Geometry({R, -0.4}, {R, 0.6}, {0, 0});
  Eigen::VectorXd lambda(N + 1);
  for (int k = 0; k <= N; ++k) {
    const double yp = -0.4 + (lgl.tau(k) + 1) / 2;
    lambda(k) = R / std::hypot(R, yp);
  }
  VmcPath p;
  EvaluateVmcPath(lgl, g, lambda, T, &p);
  for (int k = 0; k <= N; ++k) {
    const double yp = -0.4 + (lgl.tau(k) + 1) / 2, ypdot = 1.0 / T;
    const double phidot = (ypdot / R) / (1 + (yp / R) * (yp / R));
    EXPECT_NEAR(std::hypot(p.x(k), p.y(k)), R, 1e-12);
    EXPECT_NEAR(p.v(k), R * phidot, 1e-9) << k;
    EXPECT_NEAR(p.w(k), phidot, 1e-7) << k;
    EXPECT_NEAR(WrapAngle(p.theta(k) - (std::atan2(yp, R) + kPi / 2)), 0.0, 1e-9);
  }
}

// Finite differences of (4.16) evaluated directly agree with (4.19)–(4.20).
TEST(Vmc, DerivativesMatchFiniteDifferencesOfThePosition) {
  const int N = 8;
  const Lgl lgl = MakeLgl(N);
  const VmcGeometry g = Geometry({0, 0}, {2, 1}, {3, -4}, 1.0);
  const double tf = 15.0, T = tf - 1.0;
  // lambda(tau) = 1 + 0.05 (1 - tau^2) tau: a cubic, so D is exact.
  auto lam = [](double tau) { return 1 + 0.05 * (1 - tau * tau) * tau; };
  Eigen::VectorXd lambda(N + 1);
  for (int k = 0; k <= N; ++k) lambda(k) = lam(lgl.tau(k));
  VmcPath p;
  EvaluateVmcPath(lgl, g, lambda, tf, &p);
  auto pos = [&](double t) {
    const double tau = 2 * (t - 1.0) / T - 1, h = (t - 1.0) / T;
    const Eigen::Vector2d xp = g.start + h * (g.goal - g.start);
    return Eigen::Vector2d(g.reference + lam(tau) * (xp - g.reference));
  };
  const double dt = 1e-4;
  for (int k = 1; k < N; ++k) {
    const double t = p.t(k);
    const Eigen::Vector2d v = (pos(t + dt) - pos(t - dt)) / (2 * dt);
    const Eigen::Vector2d a = (pos(t + dt) - 2 * pos(t) + pos(t - dt)) / (dt * dt);
    EXPECT_NEAR(p.vx(k), v.x(), 1e-7);
    EXPECT_NEAR(p.vy(k), v.y(), 1e-7);
    EXPECT_NEAR(p.ax(k), a.x(), 1e-5);
    EXPECT_NEAR(p.ay(k), a.y(), 1e-5);
    EXPECT_NEAR(p.w(k), (v.x() * a.y() - v.y() * a.x()) / v.squaredNorm(), 1e-4);
  }
}

// Each cost term on a hand-computed case: N = 2 (nodes at x = 0, 0.5, 1),
// lambda = 1 from (0,0) to (1,0) in 10 s: v = 0.1 m/s, w = 0, heading 0.
struct HandCase : ::testing::Test {
  Lgl lgl = MakeLgl(2);
  VmcGeometry g = Geometry({0, 0}, {1, 0}, {0.5, -5});
  VmcPath p;
  SafeRadiusObstacles obs;
  CostSpec spec;
  void SetUp() override {
    EvaluateVmcPath(lgl, g, Eigen::VectorXd::Ones(3), 10.0, &p);
    obs.Add({0.5, 0.05}, 0.1);  // node (0.5, 0) is 0.05 m from its centre
    spec.v_max_mps = 0.05;
    spec.w_max_radps = 1.0;
  }
};

TEST_F(HandCase, MinimumTimeTerms) {
  spec.obstacles = &obs;
  const CostTerms c = EvaluateCost(p, spec);
  EXPECT_NEAR(c.time, 10.0, 1e-12);                         // (tf - t0)
  EXPECT_NEAR(c.speed, 100.0 * 3 * (0.1 - 0.05) / 0.01, 1e-9);  // C1 sum excess / 1 cm
  EXPECT_NEAR(c.turn, 0.0, 1e-12);
  EXPECT_NEAR(c.obstacle, 100.0 * (1 / 0.05 - 1 / 0.1), 1e-9);  // C3 (1/d - 1/R)
  EXPECT_EQ(c.angle, 0.0);
  EXPECT_EQ(c.risk, 0.0);
  EXPECT_NEAR(c.total(), 10 + 1500 + 1000, 1e-9);
  const Violations v = CheckConstraints(p, spec);
  EXPECT_EQ(v.violating_nodes, 3);
  EXPECT_NEAR(v.max_speed_excess_mps, 0.05, 1e-12);
  EXPECT_NEAR(v.min_margin_m, 0.05 - 0.1, 1e-12);
}

TEST_F(HandCase, TerminalTimeAndAngleTerms) {
  spec.v_max_mps = 1.0;
  spec.arrival_time_s = 12.0;
  spec.arrival_heading_rad = kPi / 2;
  const CostTerms c = EvaluateCost(p, spec);
  EXPECT_NEAR(c.time, 1.0 * 2.0, 1e-12);  // I_T |t_d - t_est(N)|
  // Chords from nodes k = 0, 1 to the goal point east: |gamma_err| = pi/2 each.
  EXPECT_NEAR(c.angle, 10.0 * 2 * kPi / 2, 1e-9);
  EXPECT_NEAR(TerminalAngleError(p, kPi / 2, 5), kPi, 1e-12);
  EXPECT_NEAR(TerminalAngleError(p, -3 * kPi / 4, 5), 2 * 3 * kPi / 4, 1e-12);
  EXPECT_TRUE(CheckConstraints(p, spec).feasible());
}

TEST_F(HandCase, CollisionRiskTerm) {
  spec.v_max_mps = 1.0;
  TeammatePath mate;
  mate.t = Eigen::Vector2d(0.0, 5.0);
  mate.x = Eigen::Vector2d(0.0, 0.5);
  mate.y = Eigen::Vector2d(0.0, 0.3);
  spec.teammates.push_back(mate);
  // Pairs (node k at (x_k, 0, t_k), mate node j): exp(-(d/0.01 + |dt|/1)).
  double expect = 0;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 2; ++j) {
      const double d = std::hypot(p.x(k) - mate.x(j), p.y(k) - mate.y(j));
      expect += std::exp(-(d / 0.01 + std::abs(p.t(k) - mate.t(j))));
    }
  EXPECT_NEAR(expect, 1.0, 1e-9);  // only the coincident pair counts
  EXPECT_NEAR(EvaluateCost(p, spec).risk, 100.0 * expect, 1e-9);
  EXPECT_NEAR(CollisionRisk(p, mate, 0.1, 2.0),
              std::exp(0.0) + std::exp(-(std::hypot(0.5, 0.3) / 0.1 + 5.0 / 2)) +
                  std::exp(-(0.5 / 0.1 + 5.0 / 2)) + std::exp(-(0.3 / 0.1 + 0.0)) +
                  std::exp(-(1.0 / 0.1 + 10.0 / 2)) + std::exp(-(std::hypot(0.5, 0.3) / 0.1 + 5.0 / 2)),
              1e-12);
}

// (4.15)-(4.20), (4.25)-(4.27) at a curved lambda, by hand. N = 2 (nodes
// tau = -1, 0, 1), lambda = (1, 1.2, 1), i.e. lambda(tau) = 1 + 0.2 (1 - tau^2):
// d lambda/d tau = -0.4 tau = (0.4, 0, -0.4), d2 lambda/d tau2 = -0.4.
// Prey (0, 0) -> (1, 0) in t_f - t0 = 10 s (x_p' = (0.1, 0)), x_r = (0.5, -1),
// d tau/dt = 0.2: lambda' = (0.08, 0, -0.08) /s, lambda'' = -0.016 /s^2.
// x_p - x_r = (-0.5, 1), (0, 1), (0.5, 1) at the nodes, so
//   x_a   = x_r + lambda (x_p - x_r)                = (0, 0), (0.5, 0.2), (1, 0)
//   x_a'  = lambda' (x_p - x_r) + lambda x_p'       = (0.06, 0.08), (0.12, 0), (0.06, -0.08)
//   x_a'' = lambda'' (x_p - x_r) + 2 lambda' x_p'   = (0.024, -0.016), (0, -0.016), (-0.024, -0.016)
//   v = 0.1, 0.12, 0.1;  w = (x' y'' - y' x'') / v^2 = -0.288, -0.00192/0.0144, -0.288.
struct CurvedCase : ::testing::Test {
  Lgl lgl = MakeLgl(2);
  VmcGeometry g = Geometry({0, 0}, {1, 0}, {0.5, -1});
  VmcPath p;
  void SetUp() override { EvaluateVmcPath(lgl, g, Eigen::Vector3d(1, 1.2, 1), 10.0, &p); }
};

TEST_F(CurvedCase, NodeQuantitiesOfEqs416To427) {
  const double x[] = {0, 0.5, 1}, y[] = {0, 0.2, 0}, vx[] = {0.06, 0.12, 0.06}, vy[] = {0.08, 0, -0.08};
  const double ax[] = {0.024, 0, -0.024}, ay[] = {-0.016, -0.016, -0.016}, v[] = {0.1, 0.12, 0.1};
  const double w[] = {-0.288, -0.00192 / 0.0144, -0.288}, t[] = {0, 5, 10};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(p.t(k), t[k], 1e-12) << k;
    EXPECT_NEAR(p.x(k), x[k], 1e-12) << k;
    EXPECT_NEAR(p.y(k), y[k], 1e-12) << k;
    EXPECT_NEAR(p.vx(k), vx[k], 1e-12) << k;
    EXPECT_NEAR(p.vy(k), vy[k], 1e-12) << k;
    EXPECT_NEAR(p.ax(k), ax[k], 1e-12) << k;
    EXPECT_NEAR(p.ay(k), ay[k], 1e-12) << k;
    EXPECT_NEAR(p.v(k), v[k], 1e-12) << k;
    EXPECT_NEAR(p.w(k), w[k], 1e-10) << k;
  }
  EXPECT_NEAR(p.theta(0), std::atan2(0.08, 0.06), 1e-12);
  EXPECT_NEAR(p.theta(2), -std::atan2(0.08, 0.06), 1e-12);
}

TEST_F(CurvedCase, MinimumTimeCostTerms) {
  // (4.28) with v_max = 0.11, w_max = 0.2, an obstacle of safe radius 0.1 at
  // (0.5, 0.25) (node 1 is 0.05 from it): time 10; C1 (0.12 - 0.11) / 1 cm =
  // 100; C2 (2 x 0.088) = 17.6; C3 (1/0.05 - 1/0.1) = 1000.
  SafeRadiusObstacles obs;
  obs.Add({0.5, 0.25}, 0.1);
  CostSpec spec;
  spec.v_max_mps = 0.11;
  spec.w_max_radps = 0.2;
  spec.obstacles = &obs;
  const CostTerms c = EvaluateCost(p, spec);
  EXPECT_NEAR(c.time, 10.0, 1e-12);
  EXPECT_NEAR(c.speed, 100.0, 1e-9);
  EXPECT_NEAR(c.turn, 17.6, 1e-9);
  EXPECT_NEAR(c.obstacle, 1000.0, 1e-9);
  EXPECT_NEAR(c.total(), 1127.6, 1e-8);
  const Violations viol = CheckConstraints(p, spec);
  EXPECT_EQ(viol.violating_nodes, 3);  // node 1 too fast and too close, nodes 0, 2 turn too fast
  EXPECT_NEAR(viol.max_speed_excess_mps, 0.01, 1e-12);
  EXPECT_NEAR(viol.max_turn_excess_radps, 0.088, 1e-10);
  EXPECT_NEAR(viol.min_margin_m, -0.05, 1e-12);
}

TEST_F(CurvedCase, TerminalStartHeadingAndRiskTerms) {
  // (4.31) with t_d = 12 and gamma_d = 0: I_T |12 - 10| = 2; chords to the goal
  // (1, 0) from node 0 (heading 0) and node 1 (atan2(-0.2, 0.5)): I_A 0.3805;
  // start heading 0 against atan2(0.08, 0.06): I_S 0.9273.
  // (4.29)-(4.30): a teammate standing at node 1's point at t = 0, 5, 10 s:
  // node 1 pairs exp(-(0 + 5)), exp(0), exp(-5); node 0 and 2 pairs are
  // 0.54 m away (exponent > 50, cut): C0 (1 + 2 e^-5).
  CostSpec spec;
  spec.v_max_mps = 1;
  spec.w_max_radps = 1;
  spec.arrival_time_s = 12.0;
  spec.arrival_heading_rad = 0.0;
  spec.start_heading_rad = 0.0;
  TeammatePath mate;
  mate.t = Eigen::Vector3d(0, 5, 10);
  mate.x = Eigen::Vector3d(0.5, 0.5, 0.5);
  mate.y = Eigen::Vector3d(0.2, 0.2, 0.2);
  spec.teammates.push_back(mate);
  const CostTerms c = EvaluateCost(p, spec);
  EXPECT_NEAR(c.time, 2.0, 1e-12);
  spec.arrival_time_s = 7.5;  // early or late alike: |t_err|
  EXPECT_NEAR(EvaluateCost(p, spec).time, 2.5, 1e-12);
  spec.arrival_time_s = 12.0;
  EXPECT_NEAR(c.angle, 10.0 * std::atan2(0.2, 0.5), 1e-11);
  EXPECT_NEAR(c.start_heading, 10.0 * std::atan2(0.08, 0.06), 1e-11);
  EXPECT_NEAR(c.risk, 100.0 * (1 + 2 * std::exp(-5.0)), 1e-9);
  EXPECT_EQ(c.penalty(), 0.0);
  // Only the chords of the last n nodes before N count (k = N - n .. N - 1).
  EXPECT_NEAR(TerminalAngleError(p, kPi / 2, 1), kPi / 2 + std::atan2(0.2, 0.5), 1e-12);
  EXPECT_NEAR(TerminalAngleError(p, kPi / 2, 2), kPi / 2 + (kPi / 2 + std::atan2(0.2, 0.5)), 1e-12);
  spec.arrival_heading_rad = kPi / 2;
  spec.weights.angle_nodes = 1;
  EXPECT_NEAR(EvaluateCost(p, spec).angle, 10.0 * (kPi / 2 + std::atan2(0.2, 0.5)), 1e-11);
}

TEST_F(CurvedCase, RepairStretchesTimeByTheWorstRateRatio) {
  // v_max = 0.1, w_max = 0.2: ratios 0.12 / 0.1 = 1.2 and 0.288 / 0.2 = 1.44;
  // the path is the same curve with t_f - t0 = 14.4 s (here from t0 = 2 s).
  g.t0_s = 2.0;
  EvaluateVmcPath(lgl, g, Eigen::Vector3d(1, 1.2, 1), 12.0, &p);
  const double r = RepairFinalTime(&p, 2.0, 0.1, 0.2);
  EXPECT_NEAR(r, 1.44, 1e-9);
  VmcPath slow;
  EvaluateVmcPath(lgl, g, Eigen::Vector3d(1, 1.2, 1), 16.4, &slow);
  EXPECT_NEAR(p.t(0), 2.0, 1e-12);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(p.t(k), slow.t(k), 1e-9) << k;
    EXPECT_NEAR(p.x(k), slow.x(k), 1e-15) << k;
    EXPECT_NEAR(p.vx(k), slow.vx(k), 1e-12) << k;
    EXPECT_NEAR(p.vy(k), slow.vy(k), 1e-12) << k;
    EXPECT_NEAR(p.v(k), slow.v(k), 1e-12) << k;
    EXPECT_NEAR(p.ax(k), slow.ax(k), 1e-12) << k;
    EXPECT_NEAR(p.ay(k), slow.ay(k), 1e-12) << k;
    EXPECT_NEAR(p.w(k), slow.w(k), 1e-10) << k;
    EXPECT_LE(std::abs(p.w(k)), 0.2) << k;
  }
  EXPECT_NEAR(p.w(0), -0.2, 1e-10);
  // Only v_max binding (w_max = 1): the speed ratio 1.2 decides.
  EvaluateVmcPath(lgl, g, Eigen::Vector3d(1, 1.2, 1), 12.0, &p);
  EXPECT_NEAR(RepairFinalTime(&p, 2.0, 0.1, 1.0), 1.2, 1e-9);
  EXPECT_NEAR(p.v(1), 0.1, 1e-9);
}

TEST(Vmc, RepairSlowsThePathToTheLimits) {
  const Lgl lgl = MakeLgl(6);
  const VmcGeometry g = Geometry({0, 0}, {1, 0}, {0.5, -5});
  VmcPath p;
  EvaluateVmcPath(lgl, g, Eigen::VectorXd::Ones(7), 5.0, &p);  // 0.2 m/s
  const double r = RepairFinalTime(&p, 0.0, 0.1, 1.0);
  EXPECT_NEAR(r, 2.0, 1e-9);
  EXPECT_NEAR(p.t(6), 10.0, 1e-9);
  for (int k = 0; k <= 6; ++k) EXPECT_LE(p.v(k), 0.1);
  EXPECT_NEAR(p.v(3), 0.1, 1e-9);
  EXPECT_EQ(RepairFinalTime(&p, 0.0, 0.1, 1.0), 1.0);  // already within limits
}

TEST(Vmc, FastAtan2MatchesLibm) {
  Rng rng(9);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double y = rng.Uniform(-10, 10) * std::pow(10.0, rng.Uniform(-6, 6));
    const double x = rng.Uniform(-10, 10) * std::pow(10.0, rng.Uniform(-6, 6));
    worst = std::max(worst, std::abs(FastAtan2(y, x) - std::atan2(y, x)));
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR(FastAtan2(0, -1), kPi, 1e-15);
  EXPECT_NEAR(FastAtan2(1, 0), kPi / 2, 1e-15);
  EXPECT_NEAR(FastAtan2(-1, 0), -kPi / 2, 1e-15);
}

TEST(Vmc, WrapAngleRange) {
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(0.5), 0.5, 0);
  EXPECT_NEAR(WrapAngle(-kPi), kPi, 1e-12);
}

TEST(Vmc, HeadingReferencePointMakesTheArrivalDirectionReachable) {
  const Eigen::Vector2d s(-0.8, -0.8), goal(0.9, 0.9);
  for (double gamma : {0.0, kPi / 2, 3 * kPi / 4 - 0.3}) {
    const Eigen::Vector2d xr = HeadingReferencePoint(s, goal, gamma);
    ASSERT_NE(xr, DefaultReferencePoint(s, goal)) << gamma;
    const Eigen::Vector2d dir = (goal - s).normalized(), u(std::cos(gamma), std::sin(gamma));
    const Eigen::Vector2d e = goal - xr, a = u - dir;
    EXPECT_NEAR(e.x() * a.y() - e.y() * a.x(), 0.0, 1e-9 * e.norm());  // goal - x_r parallel to u - dir
    const Eigen::Vector2d mid = 0.5 * (s + goal);
    EXPECT_NEAR((xr - mid).dot(dir), 0.0, 1e-9);  // on the perpendicular bisector
  }
  // Along the prey line the default is kept.
  EXPECT_EQ(HeadingReferencePoint(s, goal, kPi / 4), DefaultReferencePoint(s, goal));
}

}  // namespace
}  // namespace mrsim::planners
