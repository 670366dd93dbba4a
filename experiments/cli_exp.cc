// `mrsim exp NAME ...`: the thesis experiments. A plain if-chain; each
// experiment lives in its own experiments/cli_exp_<name>.cc.
#include <iostream>

#include "experiments/cli.h"
#include "experiments/plan_problem.h"

namespace mrsim::experiments {

namespace {
const char* kExpUsage =
    "usage: mrsim exp NAME [ARGS...]\n"
    "  surveillance WORLD [--out DIR] [--video FILE.mp4] [--seed N] [--duration S] [--grid RxC]\n"
    "                     two UAVs patrol, cameras detect threats, the C2 builds the threat map\n"
    "  NAME --help        the experiment's own options\n";
}  // namespace

int RunExpCommand(const std::vector<std::string>& args) {
  if (args.empty()) {
    std::cerr << kExpUsage;
    return 2;
  }
  const std::string& name = args[0];
  const Args rest(args.begin() + 1, args.end());
  if (name == "--help" || name == "-h") {
    std::cout << kExpUsage;
    return 0;
  }
  if (name == "surveillance") return RunExpSurveillanceCommand(rest);
  throw InputError("unknown experiment \"" + name + "\"\n" + kExpUsage);
}

}  // namespace mrsim::experiments
