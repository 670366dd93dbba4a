// mrsim command-line interface: exit 0 success, 1 runtime failure, 2 bad input or usage.
#include <iostream>
#include <string>
#include <vector>

#include "experiments/cli.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "planners/error.h"
#include "sim/error.h"
#include "sim/mesh.h"

namespace {

const char* kHelp =
    "mrsim — physics-based 3-D testbed for heterogeneous multi-robot systems\n"
    "\n"
    "usage: mrsim COMMAND [ARGS...]     (mrsim COMMAND --help: the command's options and defaults)\n"
    "  run WORLD [OPTIONS]              the world's mission (rendezvous, moving target or\n"
    "                                   engagement), measured and optionally filmed (video options\n"
    "                                   --view, --size, --fps, --speed, --hold: docs/video.md)\n"
    "  plan PROBLEM.json [--seed N]     plan one trajectory (VMCPSO), JSON on stdout\n"
    "  cbba INSTANCE.json               one CBBA task-assignment auction, JSON on stdout\n"
    "  world check FILE...              validate world / URDF files (docs/worlds.md)\n"
    "  world info FILE                  JSON summary of a world: bounds, counts\n"
    "  world generate [OPTIONS] -o FILE generate an urban world or an engagement scenario\n"
    "  world render FILE -o IMAGE.png   draw a world offscreen\n"
    "  exp NAME [OPTIONS]               the thesis's experiments (mrsim exp --help):\n"
    "      visibility                   visibility maps (Fig. 2.7) and agreement with FCL\n"
    "      epo                          EPO of the CBBA scoring matrix (Sect. 3.3, Fig. 3.2)\n"
    "      surveillance                 UAV patrols, camera detections, the C2 threat map\n"
    "      vmcpso-table                 Table 4.2 planned and executed (Sect. 4.3.1)\n"
    "      moving-target                GPP/LPP rendezvous with a moving target (Sect. 4.3.2)\n"
    "      engagement-baselines         rule, fixed and random behaviour policies (Ch. 5)\n"
    "      marl                         learned behaviour coordination (Algorithm 11)\n"
    "      planner-arena                every registered planner on generated problems\n"
    "      planner-reliability          VMCPSO settings over many seeds on held-out problems\n"
    "  --help                           this text\n"
    "  --version                        version\n"
    "  --paths                          the models and plot-script folders mrsim reads\n"
    "Exit status: 0 success, 1 runtime failure or a failed mission, 2 bad input or usage.\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace mrsim::experiments;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::cerr << kHelp;
    return 2;
  }
  const std::string cmd = args[0];
  const Args rest(args.begin() + 1, args.end());
  // The loaders confine robot models and meshes to the world's tree and the
  // models folder: the one this mrsim uses (an installed one's own).
  mrsim::sim::SetModelsDir(ModelsDir());
  try {
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      std::cout << kHelp;
      return 0;
    }
    if (cmd == "--version") {
      std::cout << "mrsim " MRSIM_VERSION "\n";
      return 0;
    }
    if (cmd == "--paths") {
      std::cout << "models: " << ModelsDir() << "\nplots: " << PlotsDir() << "\n";
      return 0;
    }
    if (cmd == "plan") return RunPlanCommand(rest);
    if (cmd == "cbba") return RunCbbaCommand(rest);
    if (cmd == "run") return RunRunCommand(rest);
    if (cmd == "world") return RunWorldCommand(rest);
    if (cmd == "exp") return RunExpCommand(rest);
    std::cerr << "mrsim: unknown command \"" << cmd << "\"\n" << kHelp;
    return 2;
  } catch (const mrsim::Error& e) {
    std::cerr << e.Message(cmd) << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "mrsim " << cmd << ": error: " << e.what() << "\n";
    return 1;
  }
}
