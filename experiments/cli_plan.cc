#include <stdexcept>
#include <charconv>
#include <iostream>

#include "experiments/cli.h"
#include "experiments/plan_problem.h"
#include "planners/error.h"

namespace mrsim::experiments {

unsigned long long ParseSeed(const std::string& flag, const std::string& value) {
  unsigned long long v = 0;
  const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
  if (ec != std::errc() || ptr != value.data() + value.size()) {
    throw InputError(flag + ": expected a non-negative integer, got \"" + value + "\"");
  }
  return v;
}

int RunPlanCommand(const Args& args) {
  static const char* kUsage =
      "usage: mrsim plan PROBLEM.json [--seed N] [--jobs N]\n"
      "Plans one trajectory with VMCPSO and prints the result as JSON on stdout.\n"
      "  --seed N   random seed of the swarm (default 1)\n"
      "  --jobs N   threads for the problem's independent swarms (\"restarts\"), 1..256 (default 1;\n"
      "             the result does not depend on it)\n"
      "The problem and result formats: docs/plan.md (examples: experiments/problems/).\n";
  std::string file;
  unsigned long long seed = 1;
  int jobs = 1;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--help" || args[i] == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (args[i] == "--seed") {
      if (i + 1 >= args.size()) throw InputError("--seed: missing value");
      seed = ParseSeed("--seed", args[++i]);
    } else if (args[i] == "--jobs") {
      if (i + 1 >= args.size()) throw InputError("--jobs: missing value");
      const unsigned long long n = ParseSeed("--jobs", args[++i]);
      if (n < 1 || n > 256) throw InputError("--jobs: expected an integer in 1..256, got " + args[i]);
      jobs = static_cast<int>(n);
    } else if (!args[i].empty() && args[i][0] == '-') {
      throw InputError("unknown option " + args[i] + "\n" + kUsage);
    } else if (file.empty()) {
      file = args[i];
    } else {
      throw InputError("plan takes one problem file\n" + std::string(kUsage));
    }
  }
  if (file.empty()) throw InputError(std::string("missing PROBLEM.json\n") + kUsage);
  PlanProblem pp = LoadPlanProblem(file);
  pp.options.jobs = jobs;
  const nlohmann::json j = SolvePlanProblem(pp, seed, file);
  std::cout << j.dump(2) << "\n";
  return 0;
}

}  // namespace mrsim::experiments
