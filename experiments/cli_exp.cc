// `mrsim exp NAME ...`: the thesis experiments, one subcommand each.
#include <iostream>

#include "experiments/cli.h"
#include "experiments/plan_problem.h"

namespace mrsim::experiments {

namespace {
const char* kExpUsage =
    "usage: mrsim exp NAME [OPTIONS]   (mrsim exp NAME --help for its options)\n"
    "  epo    episodic parameter optimisation of the CBBA scoring matrix (thesis Sect. 3.3)\n";
}  // namespace

int RunExpCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    (args.empty() ? std::cerr : std::cout) << kExpUsage;
    return args.empty() ? 2 : 0;
  }
  const std::string& name = args[0];
  const Args rest(args.begin() + 1, args.end());
  if (name == "epo") return RunExpEpoCommand(rest);
  throw InputError("exp: unknown experiment \"" + name + "\"\n" + kExpUsage);
}

}  // namespace mrsim::experiments
