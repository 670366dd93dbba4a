// mrsim command-line interface: exit 0 success, 1 runtime failure, 2 bad input or usage.
#include <iostream>
#include <string>
#include <vector>

#include "experiments/cli.h"
#include "experiments/plan_problem.h"
#include "planners/error.h"
#include "sim/error.h"

namespace {

const char* kHelp =
    "mrsim — physics-based 3-D testbed for heterogeneous multi-robot systems\n"
    "\n"
    "usage: mrsim COMMAND [ARGS...]\n"
    "  run WORLD [--seed N] [--out DIR] [--video FILE.mp4] [--physics bullet|kinematic]\n"
    "                                  the world's rendezvous mission, measured (and filmed)\n"
    "      [--view V] [--size WxH] [--fps F] [--speed S] [--hold S]\n"
    "                                  video and snapshot options (run, exp surveillance,\n"
    "                                  exp moving-target, world render; docs/video.md)\n"
    "  exp NAME [ARGS...]              thesis experiments (mrsim exp --help):\n"
    "      visibility WORLD --out DIR [--cell M] [--threats FILE]\n"
    "                                  visibility maps (Fig. 2.7) and agreement with FCL\n"
    "      epo --out DIR [--particles P] [--episodes E] [--iterations I] [--jobs N] [--resume]\n"
    "                                  EPO of the CBBA scoring matrix (Sect. 3.3, Fig. 3.2)\n"
    "      surveillance WORLD [--out DIR] [--video FILE.mp4] [--seed N] [--duration S]\n"
    "                                  UAV patrols, camera detections, the C2 threat map\n"
    "      vmcpso-table --out DIR [--seeds K]   Table 4.2 planned and executed (Sect. 4.3.1)\n"
    "      moving-target --out DIR [--video FILE]\n"
    "                                  GPP/LPP rendezvous with a moving target (Sect. 4.3.2)\n"
    "  plan PROBLEM.json [--seed N]   plan one trajectory (VMCPSO), JSON on stdout\n"
    "  cbba INSTANCE.json              one CBBA task-assignment auction, JSON on stdout\n"
    "  world check FILE...             validate world / URDF files (worlds/README.md)\n"
    "  world info FILE                 JSON summary of a world: bounds, counts\n"
    "  world generate --seed N --size WxH --buildings K [--mesh-fraction F] -o FILE\n"
    "                                  generate an urban world\n"
    "  --help                          this text; COMMAND --help for a command's\n"
    "  --version                       version\n";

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
  try {
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      std::cout << kHelp;
      return 0;
    }
    if (cmd == "--version") {
      std::cout << "mrsim " MRSIM_VERSION "\n";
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
