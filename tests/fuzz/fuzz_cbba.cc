// Fuzz target: the `mrsim cbba` instance reader, then the auction on small
// accepted instances. Bad input must end in InputError or PlannerError.
#include <cstdint>
#include <string>

#include "experiments/cbba_instance.h"
#include "experiments/plan_problem.h"
#include "planners/error.h"
#include "planners/rng.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const mrsim::experiments::CbbaInstance in = mrsim::experiments::ParseCbbaInstance(text, "fuzz.json");
    if (in.agents.size() * (in.tasks.size() + 1) <= 400) {
      mrsim::planners::Rng rng(in.seed);
      mrsim::planners::RunCbba(in.agents, in.tasks, in.settings, *in.network, rng);
    }
  } catch (const mrsim::experiments::InputError&) {
  } catch (const mrsim::planners::PlannerError&) {
  }
  return 0;
}
