#include "experiments/cbba_instance.h"

#include <set>

#include "experiments/json_input.h"

namespace mrsim::experiments {
namespace {

using nlohmann::json;
constexpr CbbaLimits kLimits;

int TypeOf(const Reader& rd, const json& j, const std::string& field) {
  const int t = rd.Integer(j, field, 1);
  if (t > 3) rd.Fail(field, "expected a type 1, 2 or 3");
  return t;
}

}  // namespace

CbbaInstance ParseCbbaInstance(const std::string& text, const std::string& source) {
  const json j = ParseJsonText(text, source);
  Reader rd(source);
  if (!j.is_object()) rd.Fail("(top level)", "expected a JSON object");
  rd.OnlyKeys(j, {"max_tasks", "scoring_matrix", "agents", "tasks", "network", "message_loss", "seed", "comment"}, "");
  CbbaInstance in;
  in.settings.max_tasks = rd.Integer(rd.Required(j, "max_tasks"), "max_tasks", 1, kLimits.max_bundle);
  const json& m = rd.Required(j, "scoring_matrix");
  if (!m.is_array() || m.size() != 3) rd.Fail("scoring_matrix", "expected 3 rows of 3 numbers");
  for (int r = 0; r < 3; ++r) {
    if (!m[r].is_array() || m[r].size() != 3) rd.Fail("scoring_matrix[" + std::to_string(r) + "]", "expected 3 numbers");
    for (int c = 0; c < 3; ++c) {
      const std::string f = "scoring_matrix[" + std::to_string(r) + "][" + std::to_string(c) + "]";
      in.settings.scoring(r, c) = rd.NumberIn(m[r][c], f, 0, 1e9);
    }
  }
  std::set<long long> agent_ids, task_ids;
  for (const char* key : {"agents", "tasks"}) {
    const json& list = rd.Required(j, key);
    if (!list.is_array()) rd.Fail(key, "expected an array of {id, type, position}");
    const bool agents = std::string(key) == "agents";
    const size_t max = static_cast<size_t>(agents ? kLimits.max_agents : kLimits.max_tasks);
    if (list.size() > max)
      rd.Fail(key, "more than " + std::to_string(max) + " " + key + " (" + std::to_string(list.size()) + ")");
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string f = std::string(key) + "[" + std::to_string(i) + "]";
      if (!list[i].is_object()) rd.Fail(f, "expected {id, type, position}");
      rd.OnlyKeys(list[i], {"id", "type", "position"}, f + ".");
      const int id = rd.Integer(rd.Required(list[i], "id"), f + ".id", 0);
      const int type = TypeOf(rd, rd.Required(list[i], "type"), f + ".type");
      const Eigen::Vector2d pos = rd.Point(rd.Required(list[i], "position"), f + ".position");
      auto& ids = std::string(key) == "agents" ? agent_ids : task_ids;
      if (!ids.insert(id).second) rd.Fail(f + ".id", "duplicate id " + std::to_string(id));
      if (std::string(key) == "agents") in.agents.push_back({id, type, pos});
      else in.tasks.push_back({id, type, pos});
    }
  }
  if (static_cast<long long>(in.agents.size()) * static_cast<long long>(in.tasks.size()) > kLimits.max_agent_tasks)
    rd.Fail("tasks", "agents x tasks = " + std::to_string(in.agents.size() * in.tasks.size()) + " exceeds the limit " +
                         std::to_string(kLimits.max_agent_tasks));
  if (j.contains("seed")) in.seed = static_cast<std::uint64_t>(rd.Integer(j["seed"], "seed", 0));
  const int n = static_cast<int>(in.agents.size());
  if (j.contains("network")) {
    const json& net = j["network"];
    if (net.is_string() && net.get<std::string>() == "full") {
      in.network = planners::CbbaNetwork::Full(n);
    } else if (net.is_object() && net.contains("range_m")) {
      rd.OnlyKeys(net, {"range_m"}, "network.");
      in.network = planners::CbbaNetwork::Range(in.agents, rd.Positive(net["range_m"], "network.range_m"));
    } else if (net.is_object() && net.contains("adjacency")) {
      rd.OnlyKeys(net, {"adjacency"}, "network.");
      const json& a = net["adjacency"];
      if (!a.is_array() || static_cast<int>(a.size()) != n) rd.Fail("network.adjacency", "expected one row per agent");
      std::vector<std::vector<bool>> adj(n, std::vector<bool>(n));
      for (int r = 0; r < n; ++r) {
        if (!a[r].is_array() || static_cast<int>(a[r].size()) != n) {
          rd.Fail("network.adjacency[" + std::to_string(r) + "]", "expected " + std::to_string(n) + " entries of 0 or 1");
        }
        for (int c = 0; c < n; ++c) {
          const json& v = a[r][c];
          if (!(v.is_number_integer() && (v.get<int>() == 0 || v.get<int>() == 1)) && !v.is_boolean()) {
            rd.Fail("network.adjacency[" + std::to_string(r) + "][" + std::to_string(c) + "]", "expected 0 or 1");
          }
          adj[r][c] = v.is_boolean() ? v.get<bool>() : v.get<int>() == 1;
        }
      }
      try {
        in.network = planners::CbbaNetwork::Adjacency(adj);
      } catch (const std::exception& e) {
        rd.Fail("network.adjacency", e.what());
      }
    } else {
      rd.Fail("network", "expected \"full\", {\"range_m\": r} or {\"adjacency\": [[0, 1, ...], ...]}");
    }
  } else {
    in.network = planners::CbbaNetwork::Full(n);
  }
  if (j.contains("message_loss")) {
    in.network->message_loss = rd.Number(j["message_loss"], "message_loss");
    if (in.network->message_loss < 0 || in.network->message_loss >= 1) rd.Fail("message_loss", "expected a number in [0, 1)");
  }
  // Last, so that every field is checked first: an auction needs a bidder.
  if (in.agents.empty()) rd.Fail("agents", "expected at least one agent");
  return in;
}


nlohmann::json SolveCbbaInstance(const CbbaInstance& in) {
  planners::Rng rng(in.seed);
  const planners::CbbaResult r = planners::RunCbba(in.agents, in.tasks, in.settings, *in.network, rng);
  auto ids = [&](const std::vector<int>& idx) {
    nlohmann::json a = nlohmann::json::array();
    for (int j : idx) a.push_back(in.tasks[j].id);
    return a;
  };
  nlohmann::json out;
  out["agents"] = nlohmann::json::array();
  for (size_t i = 0; i < in.agents.size(); ++i) {
    out["agents"].push_back(
        {{"id", in.agents[i].id}, {"bundle", ids(r.bundles[i])}, {"path", ids(r.paths[i])}, {"score", r.scores[i]}});
  }
  out["winners"] = nlohmann::json::array();
  for (int w : r.winners) out["winners"].push_back(w < 0 ? nlohmann::json(nullptr) : nlohmann::json(in.agents[w].id));
  out["winning_bids"] = r.winning_bids;
  out["rounds"] = r.rounds;
  out["messages_sent"] = r.messages_sent;
  out["converged"] = r.converged;
  out["agreed"] = r.agreed;
  out["total_score"] = r.total_score;
  return out;
}

}  // namespace mrsim::experiments
