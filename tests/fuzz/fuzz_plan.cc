// Fuzz target: the `mrsim plan` problem reader, then a small VMCPSO run on
// what it accepts (nodes, particles and iterations capped so that one input
// stays fast). Bad input must end in InputError or PlannerError.
#include <algorithm>
#include <cstdint>
#include <string>

#include "experiments/plan_problem.h"
#include "planners/error.h"
#include "planners/rng.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    mrsim::experiments::PlanProblem pp = mrsim::experiments::ParsePlanProblem(text, "fuzz.json");
    pp.options.nodes = std::min(pp.options.nodes, 8);
    pp.options.particles = std::min(pp.options.particles, 4);
    pp.options.iterations = std::min(pp.options.iterations, 3);
    pp.options.restarts = std::min(pp.options.restarts, 2);
    pp.options.polish_iterations = std::min(pp.options.polish_iterations, 2);
    pp.options.harmonics = std::min(pp.options.harmonics, 4);
    mrsim::planners::Rng rng(1);
    const auto r = mrsim::planners::PlanVmcpso(pp.problem, pp.options, rng);
    (void)mrsim::experiments::SegmentMargin(r.path, *pp.obstacles);
  } catch (const mrsim::experiments::InputError&) {
  } catch (const mrsim::planners::PlannerError&) {
  }
  return 0;
}
