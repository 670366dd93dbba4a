// `mrsim exp NAME ...`: the thesis experiments (README). One subcommand per
// file (cli_exp_<name>.cc); this file only dispatches.
#include <iostream>

#include "experiments/cli.h"
#include "experiments/plan_problem.h"

namespace mrsim::experiments {

namespace {

const char* kExpUsage =
    "usage: mrsim exp NAME [ARGS...]   (mrsim exp NAME --help for one experiment)\n"
    "  visibility WORLD --out DIR [--cell M] [--threats FILE]\n"
    "                 visibility maps per threat and common (Fig. 2.7), agreement with FCL\n"
    "  epo --out DIR [--particles 10] [--episodes 100] [--iterations 50] [--jobs N] [--seed S] [--resume]\n"
    "                 episodic parameter optimisation of the CBBA scoring matrix (Sect. 3.3)\n"
    "  surveillance WORLD [--out DIR] [--video FILE.mp4] [--seed N] [--duration S] [--grid RxC]\n"
    "                 two UAVs patrol, cameras detect threats, the C2 builds the threat map\n"
    "                 (--view, --size, --fps, --speed, --hold: docs/video.md)\n"
    "  vmcpso-table --out DIR [--seeds K] [--physics bullet|kinematic]\n"
    "                 Table 4.2's nine (t_d, gamma_d) cases on urban13, planned and executed\n"
    "  moving-target --out DIR [--world FILE] [--video FILE] [--seed N] [--physics bullet|kinematic]\n"
    "                 Sect. 4.3.2: GPP/LPP rendezvous with a moving target (video options as surveillance)\n"
    "  engagement-baselines --out DIR [--scenarios 200] [--jobs N] [--physics kinematic|bullet]\n"
    "                 rule, fixed and random behaviour policies on generated engagement scenarios\n"
    "  marl --out DIR [--episodes 5000] [--heldout 50] [--jobs N] [--physics kinematic|bullet]\n"
    "                 learns the behaviour coordination (Algorithm 11), compares it on held-out scenarios\n"
    "  planner-arena --out DIR [--worlds 20] [--seeds 5] [--planners a,b,...] [--physics bullet|kinematic]\n"
    "                 every registered planner on generated problems, planned and executed (docs/planners.md)\n";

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
  throw InputError("exp: unknown experiment \"" + name + "\"\n" + kExpUsage);
}

}  // namespace mrsim::experiments
