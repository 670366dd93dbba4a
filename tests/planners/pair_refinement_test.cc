// Joint planning of a conflicting pair after Dec-VMCPSO (planners/vmc.h
// HeadingReferencePoint's arrival-speed ratio, planners/vmcpso.h
// PlanVmcpsoPair, planners/dec_vmcpso.h RefineConflictingPairs).
#include <gtest/gtest.h>

#include <cmath>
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
  // Without the term the two straight lines meet, and so do the plans of
  // some streams; with it (C0 (1/d - 1/0.085) costs 74 per sample at 8 cm,
  // against 1 per second of lateness) the pair stays more than an e-puck
  // diameter apart on every stream.
  double closest = 1.0;
  for (int i = 0; i < 6; ++i) {
    const PairPlanResult plain = PlanVmcpsoPair(free_team[0], free_team[1], {}, o, lgl, rng);
    closest = std::min(closest, ClosestApproach(plain.a, plain.b));
  }
  EXPECT_LT(closest, 0.03);
  const auto team = Crossing(0.3, 15.0, 100.0);
  for (int i = 0; i < 6; ++i) {
    const PairPlanResult joint = PlanVmcpsoPair(team[0], team[1], {}, o, lgl, rng);
    EXPECT_GT(ClosestApproach(joint.a, joint.b), 0.07) << "stream " << i;
  }
}

// Robot a crosses the arena on y = 0 from x = -0.8 to 0.8; robot b comes
// from below to arrive heading north at (gx, 0.6); both due at t_d.
std::vector<VmcpsoProblem> Merge(double bx, double gx, double t_d) {
  std::vector<VmcpsoProblem> team(2);
  team[0].start = {-0.8, 0.0};
  team[0].goal = {0.8, 0.0};
  team[0].cost.arrival_heading_rad = 0.0;
  team[1].start = {bx, -0.6};
  team[1].goal = {gx, 0.6};
  team[1].cost.arrival_heading_rad = 0.5 * kPi;
  for (VmcpsoProblem& p : team) {
    p.cost.arrival_time_s = t_d;
    p.cost.weights.C0 = 100.0;
    p.cost.weights.risk_model = CostWeights::RiskModel::kSeparation;
    p.cost.weights.separation_m = kSeparation;
  }
  return team;
}

TEST(RefineConflictingPairs, BringsATrailingRobotOnTimeWhenItHasTheSpeedForIt) {
  // b's prey line (1.34 m) at t_d = 15 s needs 0.089 m/s of its 0.13, a's
  // 1.6 m 0.107 m/s. Their paths meet near the middle of the arena at mid
  // time, where Dec-VMCPSO makes b trail a by about the separation: with
  // HeadingReferencePoint's x_r, passing there later means arriving later
  // ((4.16): the time a VMC path passes a point is fixed by x_r and t_f).
  // Passing that point as late and catching up the separation (8.5 cm plus a
  // few cm of detour) in the remaining ~7.5 s needs ~0.015 m/s more than b's
  // 0.089, well within v_max: so an on-time b that keeps clear of a exists,
  // and the refinement, which re-times b for just this, should find both
  // within 0.1 s wherever Dec-VMCPSO leaves b more than 0.3 s off. The
  // argument does not cover the start-direction term (keep_start_direction,
  // a tracking aid that trades against lateness), so it is off here; with it
  // on, the team is still never worse off.
  VmcpsoOptions o = SmallSwarm(16, 100, 120);
  o.restarts = 2;
  const auto team = Merge(-0.3, 0.3, 15.0);
  PairRefinementOptions free_start;
  free_start.keep_start_direction = false;
  int conflicts = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const auto seq = PlanDecVmcpso(team, o, seed);
    const auto kept = RefineConflictingPairs(team, seq, o, seed);
    EXPECT_LE(DecVmcpsoTotalCost(team, kept), DecVmcpsoTotalCost(team, seq) + 1e-9) << seed;
    const auto ref = RefineConflictingPairs(team, seq, o, seed, free_start);
    // Never worse for the team (scored as Dec-VMCPSO scores it), and every
    // plan returned carries that score.
    const double j_seq = DecVmcpsoTotalCost(team, seq), j_ref = DecVmcpsoTotalCost(team, ref);
    EXPECT_LE(j_ref, j_seq + 1e-9) << seed;
    EXPECT_NEAR(ref[0].cost + ref[1].cost, j_ref, 1e-9) << seed;
    EXPECT_GT(ClosestApproach(ref[0], ref[1]), 0.08) << seed;
    for (const PlanResult& p : ref) EXPECT_TRUE(p.feasible()) << seed;
    if (std::abs(*seq[1].t_err_s) <= 0.3) continue;
    ++conflicts;
    EXPECT_LE(std::abs(*ref[0].t_err_s), 0.1) << seed;
    EXPECT_LE(std::abs(*ref[1].t_err_s), 0.1) << seed;
  }
  // The case is one: on some seeds sequential planning leaves b off time.
  EXPECT_GE(conflicts, 1);
}

TEST(RefineConflictingPairs, OffByDefaultAndDeterministic) {
  EXPECT_FALSE(team::RendezvousOptions{}.refine_pairs);
  VmcpsoOptions o = SmallSwarm(12, 60, 60);
  const auto team = Merge(-0.3, 0.3, 14.0);
  const auto seq = PlanDecVmcpso(team, o, 4);
  PairRefinementOptions none;
  none.max_pairs = 0;
  const auto same = RefineConflictingPairs(team, seq, o, 4, none);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(same[i].decision, seq[i].decision);
  const auto r1 = RefineConflictingPairs(team, seq, o, 4), r2 = RefineConflictingPairs(team, seq, o, 4);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(r1[i].decision, r2[i].decision);
}

}  // namespace
}  // namespace mrsim::planners
