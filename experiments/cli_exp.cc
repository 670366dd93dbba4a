// `mrsim exp SUBCOMMAND ...`: the thesis's experiments as repeatable runs.
// A plain if-chain: each experiment adds one line here and one declaration
// in cli.h.
#include <iostream>

#include "experiments/cli.h"
#include "experiments/plan_problem.h"

namespace mrsim::experiments {

namespace {
const char* kExpUsage =
    "usage: mrsim exp EXPERIMENT [ARGS...]\n"
    "  vmcpso-table --out DIR [--seeds K] [--physics bullet|kinematic]\n"
    "                      Table 4.2's nine (t_d, gamma_d) cases on urban13, planned and executed\n"
    "  moving-target --out DIR [--world FILE] [--video FILE] [--seed N] [--physics bullet|kinematic]\n"
    "                      Sect. 4.3.2: GPP/LPP rendezvous with a moving target\n"
    "EXPERIMENT --help for its options.\n";
}  // namespace

int RunExpCommand(const Args& args) {
  if (args.empty()) throw InputError(std::string("missing EXPERIMENT\n") + kExpUsage);
  const std::string& sub = args[0];
  const Args rest(args.begin() + 1, args.end());
  if (sub == "--help" || sub == "-h") {
    std::cout << kExpUsage;
    return 0;
  }
  if (sub == "vmcpso-table") return RunExpVmcpsoTable(rest);
  if (sub == "moving-target") return RunExpMovingTarget(rest);
  throw InputError("unknown experiment \"" + sub + "\"\n" + kExpUsage);
}

}  // namespace mrsim::experiments
