#pragma once
// Test helper: closest approach over time between two planned paths.
#include <algorithm>
#include <cmath>

#include "planners/tracking.h"

namespace mrsim::planners::test_util {

/// Minimum centre distance of two plans' continuous references, sampled at
/// `samples` + 1 equal times from 0 to the later final time.
inline double ClosestApproach(const PlanResult& a, const PlanResult& b, int samples = 4000) {
  const PathReference ra(a.info), rb(b.info);
  const double t1 = std::max(a.info.tf_s, b.info.tf_s);
  double best = INFINITY;
  for (int i = 0; i <= samples; ++i) {
    const double t = t1 * i / samples;
    const DesiredState p = ra.At(t), q = rb.At(t);
    best = std::min(best, std::hypot(p.x - q.x, p.y - q.y));
  }
  return best;
}

/// Table 4.1 options with a smaller swarm for fast tests.
inline VmcpsoOptions SmallSwarm(int nodes, int particles, int iterations) {
  VmcpsoOptions o;
  o.nodes = nodes;
  o.particles = particles;
  o.iterations = iterations;
  return o;
}

}  // namespace mrsim::planners::test_util
