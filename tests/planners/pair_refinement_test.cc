// Joint refinement of a conflicting pair after Dec-VMCPSO (planners/vmcpso.h
// PlanVmcpsoPair, planners/dec_vmcpso.h RefineConflictingPairs).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "planners/dec_vmcpso.h"
#include "tests/planners/closest_approach.h"

namespace mrsim::planners {
namespace {

using test_util::ClosestApproach;
using test_util::SmallSwarm;

constexpr double kSeparation = 0.085;

// Two robots on a shallow X: straight lines from (-0.8, -+h) to (0.8, +-h)
// that cross at the origin at the same time when both move uniformly.
std::vector<VmcpsoProblem> ShallowCrossing(double h, double t_d) {
  std::vector<VmcpsoProblem> team;
  for (double s : {1.0, -1.0}) {
    VmcpsoProblem p;
    p.start = {-0.8, -s * h};
    p.goal = {0.8, s * h};
    p.cost.v_max_mps = 0.13;
    p.cost.arrival_time_s = t_d;
    p.cost.weights.C0 = 100.0;
    p.cost.weights.risk_model = CostWeights::RiskModel::kSeparation;
    p.cost.weights.separation_m = kSeparation;
    team.push_back(p);
  }
  return team;
}

TEST(PairRefinement, Explore) {
  VmcpsoOptions o = SmallSwarm(16, 100, 120);
  o.restarts = 2;
  for (double h : {0.05, 0.1, 0.2}) {
    for (double slack : {1.05, 1.1, 1.2}) {
      const double L = std::hypot(1.6, 2 * h);
      const double t_d = slack * L / 0.13;
      auto team = ShallowCrossing(h, t_d);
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
