// `mrsim exp NAME ...`: the thesis experiments (docs/). One subcommand per
// file (cli_exp_<name>.cc); this file only dispatches.
#include <iostream>

#include "experiments/cli.h"
#include "experiments/plan_problem.h"

namespace mrsim::experiments {

namespace {

const char* kExpUsage =
    "usage: mrsim exp NAME [OPTIONS]   (mrsim exp NAME --help: its options and their defaults)\n"
    "  visibility WORLD              visibility maps per threat and common (Fig. 2.7), agreement with\n"
    "                                FCL ray casting (docs/visibility.md)\n"
    "  epo --out DIR                 episodic parameter optimisation of the CBBA scoring matrix\n"
    "                                (Sect. 3.3; docs/epo.md)\n"
    "  surveillance WORLD            two UAVs patrol, cameras detect threats, the C2 builds the threat\n"
    "                                map (Sect. 2.2-2.3; docs/surveillance.md); video options\n"
    "                                --view, --size, --fps, --speed, --hold (docs/video.md)\n"
    "  vmcpso-table --out DIR        Table 4.2's nine (t_d, gamma_d) cases on urban13, planned and\n"
    "                                executed (docs/vmcpso_table.md)\n"
    "  moving-target --out DIR       Sect. 4.3.2: GPP/LPP rendezvous with a moving target\n"
    "                                (docs/moving_target.md); the same video options\n"
    "  engagement-baselines --out DIR\n"
    "                                rule, fixed and random behaviour policies on generated engagement\n"
    "                                scenarios (docs/engagement_baselines.md)\n"
    "  marl --out DIR                learns the behaviour coordination (Algorithm 11), compares it on\n"
    "                                held-out scenarios (docs/learning.md)\n"
    "  planner-arena --out DIR       every registered planner on generated problems, planned and\n"
    "                                executed (docs/planners.md)\n"
    "  planner-reliability --out DIR VMCPSO presets on generated problems over many seeds: share of runs\n"
    "                                within 1 % of the best cost (docs/planner_reliability.md)\n";

}  // namespace

int RunExpCommand(const Args& args) {
  if (args.empty()) throw InputError(std::string("exp needs an experiment NAME\n") + kExpUsage);
  const std::string& name = args[0];
  const Args rest(args.begin() + 1, args.end());
  if (name == "--help" || name == "-h") {
    std::cout << kExpUsage;
    return 0;
  }
  if (name == "visibility") return RunExpVisibilityCommand(rest);
  if (name == "epo") return RunExpEpoCommand(rest);
  if (name == "surveillance") return RunExpSurveillanceCommand(rest);
  if (name == "vmcpso-table") return RunExpVmcpsoTable(rest);
  if (name == "moving-target") return RunExpMovingTarget(rest);
  if (name == "engagement-baselines") return RunExpEngagementBaselines(rest);
  if (name == "marl") return RunExpMarl(rest);
  if (name == "planner-arena") return RunExpPlannerArena(rest);
  if (name == "planner-reliability") return RunExpPlannerReliability(rest);
  throw InputError("exp: unknown experiment \"" + name + "\"\n" + kExpUsage);
}

}  // namespace mrsim::experiments
