// Joint planning of a conflicting pair after Dec-VMCPSO (planners/vmc.h
// HeadingReferencePoint's arrival-speed ratio, planners/vmcpso.h
// PlanVmcpsoPair, planners/dec_vmcpso.h RefineConflictingPairs).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "planners/dec_vmcpso.h"
#include "planners/team/rendezvous.h"
#include "tests/planners/closest_approach.h"

namespace mrsim::planners {
namespace {

using test_util::ClosestApproach;
using test_util::SmallSwarm;

constexpr double kPi = std::numbers::pi;
constexpr double kSeparation = 0.085;

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

TEST(HeadingReferencePoint, ArrivalSpeedRatioMakesTheScaledArrivalVelocityReachable) {
  const Eigen::Vector2d s(0.3, -0.9), goal(-0.85, 0.9);
  const Eigen::Vector2d dir = (goal - s).normalized();
  for (double gamma : {kPi, 0.75 * kPi, 0.5 * kPi}) {
    const Eigen::Vector2d u(std::cos(gamma), std::sin(gamma));
    EXPECT_EQ(HeadingReferencePoint(s, goal, gamma, 1.0), HeadingReferencePoint(s, goal, gamma));
    for (double k : {0.8, 0.9, 1.0, 1.1}) {
      const Eigen::Vector2d xr = HeadingReferencePoint(s, goal, gamma, k, 0.1);
      if (xr == DefaultReferencePoint(s, goal)) continue;
      // At the goal x_a' = lambda'(N) (goal - x_r) + x_p' (4.19); it equals
      // k |x_p'| u for some lambda'(N) iff goal - x_r is parallel to k u - dir.
      EXPECT_NEAR(Cross((goal - xr).normalized(), (k * u - dir).normalized()), 0.0, 1e-9) << gamma << " " << k;
      // And x_r lies on the prey line's perpendicular bisector.
      EXPECT_NEAR((xr - 0.5 * (s + goal)).dot(dir), 0.0, 1e-9);
    }
  }
  // No point that far from the prey line: the default.
  EXPECT_EQ(HeadingReferencePoint(s, goal, kPi, 0.9, 1e6), DefaultReferencePoint(s, goal));
}

// Two robots on an X: straight lines from (-0.8, -+h) to (0.8, +-h) that
// cross at the origin at the same time when both move uniformly.
std::vector<VmcpsoProblem> Crossing(double h, double t_d, double C0) {
  std::vector<VmcpsoProblem> team;
  for (double s : {1.0, -1.0}) {
    VmcpsoProblem p;
    p.start = {-0.8, -s * h};
    p.goal = {0.8, s * h};
    p.cost.v_max_mps = 0.13;
    p.cost.arrival_time_s = t_d;
    p.cost.arrival_heading_rad = std::atan2(2 * s * h, 1.6);
    p.cost.weights.C0 = C0;
    p.cost.weights.risk_model = CostWeights::RiskModel::kSeparation;
    p.cost.weights.separation_m = kSeparation;
    team.push_back(p);
  }
  return team;
}

TEST(PlanVmcpsoPair, WithoutTheRiskTermItIsNoWorseThanItsWarmStarts) {
  VmcpsoOptions o = SmallSwarm(12, 60, 60);
  const Lgl lgl = MakeLgl(o.nodes);
  const auto team = Crossing(0.3, 15.0, 0.0);
  Rng r0(11), r1(12), r2(13);
  const PlanResult a = PlanVmcpso(team[0], o, lgl, r0), b = PlanVmcpso(team[1], o, lgl, r1);
  const PairPlanResult j = PlanVmcpsoPair(team[0], team[1], {{a.decision, b.decision}}, o, lgl, r2);
  // With C0 = 0 the joint cost is J_a + J_b, and the swarm keeps its best.
  EXPECT_LE(j.cost, a.cost + b.cost + 1e-9);
  EXPECT_NEAR(j.cost, j.a.cost + j.b.cost, 1e-12);
  EXPECT_EQ(j.b.terms.risk, 0.0);
}

TEST(PlanVmcpsoPair, TheJointRiskKeepsThePairApart) {
  VmcpsoOptions o = SmallSwarm(12, 100, 100);
  o.restarts = 2;
  const Lgl lgl = MakeLgl(o.nodes);
  Rng rng(5);
  const auto free_team = Crossing(0.3, 15.0, 0.0);
  const PairPlanResult plain = PlanVmcpsoPair(free_team[0], free_team[1], {}, o, lgl, rng);
  const auto team = Crossing(0.3, 15.0, 100.0);
  const PairPlanResult joint = PlanVmcpsoPair(team[0], team[1], {}, o, lgl, rng);
  // Without the term the two straight lines meet; with it (1/d - 1/0.085
  // costs 7 per sample at 8 cm, against 1 per second of lateness) the pair
  // stays more than an e-puck diameter apart.
  EXPECT_LT(ClosestApproach(plain.a, plain.b), 0.03);
  EXPECT_GT(ClosestApproach(joint.a, joint.b), 0.07);
  EXPECT_GT(joint.b.terms.risk, -1.0);
}

TEST(RefineConflictingPairs, Explore) {
  VmcpsoOptions o = SmallSwarm(16, 100, 120);
  o.restarts = 2;
  for (double h : {0.1, 0.3}) {
    for (double slack : {1.05, 1.1, 1.2}) {
      const double t_d = slack * std::hypot(1.6, 2 * h) / 0.13;
      const auto team = Crossing(h, t_d, 100.0);
      const auto seq = PlanDecVmcpso(team, o, 5);
      const auto ref = RefineConflictingPairs(team, seq, o, 5);
      std::printf("h %.2f slack %.2f seq t_err %.3f %.3f d %.3f J %.3f | ref %.3f %.3f d %.3f J %.3f\n", h, slack,
                  *seq[0].t_err_s, *seq[1].t_err_s, ClosestApproach(seq[0], seq[1]), seq[0].cost + seq[1].cost,
                  *ref[0].t_err_s, *ref[1].t_err_s, ClosestApproach(ref[0], ref[1]), ref[0].cost + ref[1].cost);
    }
  }
}

}  // namespace
}  // namespace mrsim::planners
