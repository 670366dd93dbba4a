#pragma once
/// @file
/// The `mrsim cbba` instance format (JSON, documented in docs/cbba.md): agents,
/// tasks, the scoring matrix and the network of one CBBA auction (Sect. 3.1).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "planners/cbba.h"

namespace mrsim::experiments {

/// Documented maxima of a CBBA instance (docs/cbba.md, "Limits"): larger
/// instances are refused as bad input so that no file runs unbounded.
struct CbbaLimits {
  int max_agents = 200;
  int max_tasks = 2000;
  int max_bundle = 50;            ///< max_tasks (L_t) of one agent.
  long long max_agent_tasks = 100000;  ///< agents x tasks.
};

/// A parsed CBBA instance.
struct CbbaInstance {
  std::vector<planners::CbbaAgentSpec> agents;
  std::vector<planners::CbbaTaskSpec> tasks;
  planners::CbbaSettings settings;
  std::optional<planners::CbbaNetwork> network;
  std::uint64_t seed = 1;
};

/// Parses an instance from JSON text; `source` names it in messages. Checks
/// every field (type, finite, range, CbbaLimits); at least one agent.
/// Throws InputError.
CbbaInstance ParseCbbaInstance(const std::string& text, const std::string& source);

/// Runs the auction of `in` (Rng(in.seed)) and returns what `mrsim cbba`
/// prints: agents with bundle, path (task ids) and score, winners,
/// winning_bids, rounds, messages_sent, converged, agreed, total_score.
nlohmann::json SolveCbbaInstance(const CbbaInstance& in);

}  // namespace mrsim::experiments
