// `mrsim cbba INSTANCE.json`: one decentralised CBBA auction, JSON on stdout.
#include <iostream>

#include "experiments/cli.h"
#include "experiments/cbba_instance.h"
#include "experiments/json_input.h"

namespace mrsim::experiments {

using nlohmann::json;

int RunCbbaCommand(const Args& args) {
  static const char* kUsage =
      "usage: mrsim cbba INSTANCE.json\n"
      "Runs one decentralised CBBA auction and prints the assignment as JSON.\n"
      "No options; the seed (of the message losses) is the instance's \"seed\".\n"
      "The instance and output formats: docs/cbba.md (example: experiments/problems/cbba_example.json).\n";
  if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kUsage;
    return 0;
  }
  if (args.size() != 1 || (!args[0].empty() && args[0][0] == '-')) throw InputError(std::string("expected one INSTANCE.json\n") + kUsage);
  const CbbaInstance in = ParseCbbaInstance(ReadTextFile(args[0]), args[0]);
  const json out = SolveCbbaInstance(in);
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace mrsim::experiments
