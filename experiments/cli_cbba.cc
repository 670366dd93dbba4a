// `mrsim cbba INSTANCE.json`: one decentralised CBBA auction, JSON on stdout.
#include <iostream>

#include "experiments/cli.h"
#include "experiments/cbba_instance.h"
#include "experiments/json_input.h"
#include "planners/cbba.h"

namespace mrsim::experiments {

using nlohmann::json;

int RunCbbaCommand(const Args& args) {
  static const char* kUsage =
      "usage: mrsim cbba INSTANCE.json\n"
      "Runs one decentralised CBBA auction and prints the assignment as JSON.\n"
      "The instance format is documented in README.md (example: experiments/problems/cbba_example.json).\n";
  if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kUsage;
    return 0;
  }
  if (args.size() != 1 || (!args[0].empty() && args[0][0] == '-')) throw InputError(std::string("expected one INSTANCE.json\n") + kUsage);
  const CbbaInstance in = ParseCbbaInstance(ReadTextFile(args[0]), args[0]);
  planners::Rng rng(in.seed);
  const planners::CbbaResult r = planners::RunCbba(in.agents, in.tasks, in.settings, *in.network, rng);
  auto ids = [&](const std::vector<int>& idx) {
    json a = json::array();
    for (int j : idx) a.push_back(in.tasks[j].id);
    return a;
  };
  json out;
  out["agents"] = json::array();
  for (size_t i = 0; i < in.agents.size(); ++i) {
    out["agents"].push_back(
        {{"id", in.agents[i].id}, {"bundle", ids(r.bundles[i])}, {"path", ids(r.paths[i])}, {"score", r.scores[i]}});
  }
  out["winners"] = json::array();
  for (int w : r.winners) out["winners"].push_back(w < 0 ? json(nullptr) : json(in.agents[w].id));
  out["winning_bids"] = r.winning_bids;
  out["rounds"] = r.rounds;
  out["messages_sent"] = r.messages_sent;
  out["converged"] = r.converged;
  out["agreed"] = r.agreed;
  out["total_score"] = r.total_score;
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace mrsim::experiments
