#include "experiments/marl_weights.h"

#include <cmath>

#include "experiments/json_input.h"
#include "experiments/plan_problem.h"
#include "planners/marl/features.h"
#include "planners/team/behaviours.h"

namespace mrsim::experiments {

using nlohmann::json;
namespace marl = planners::marl;

namespace {

json FeatureNames() {
  json f = json::array();
  for (int j = 0; j < marl::kFeatureCount; ++j) f.push_back(marl::FeatureName(j));
  return f;
}
json BasisNames() {
  json b = json::array();
  for (const marl::Monomial& m : marl::StateBasisMonomials()) b.push_back(marl::MonomialName(m));
  return b;
}
json OptionNames() {
  json o = json::array();
  for (int k = 1; k <= planners::team::kOptionCount; ++k)
    o.push_back(planners::team::OptionName(static_cast<planners::team::Option>(k)));
  return o;
}

}  // namespace

bool IsWeightsFile(const std::string& policy) {
  return policy.size() > 5 && policy.compare(policy.size() - 5, 5, ".json") == 0;
}

json MarlWeightsJson(const std::vector<MarlRobotWeights>& robots, const json& extra) {
  json j;
  j["format"] = "mrsim-marl-weights";
  j["version"] = 1;
  j["features"] = FeatureNames();
  j["basis"] = BasisNames();
  j["options"] = OptionNames();
  j["layout"] = "weights[o * basis_size + b]: option o (0-based, as options), basis entry b";
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  j["robots"] = json::array();
  for (const MarlRobotWeights& r : robots) {
    json w = json::array();
    for (Eigen::Index k = 0; k < r.weights.size(); ++k) w.push_back(r.weights[k]);
    j["robots"].push_back({{"name", r.name}, {"type", r.type}, {"weights", w}});
  }
  return j;
}

std::vector<MarlRobotWeights> ReadMarlWeights(const std::string& path) {
  const json j = ParseJsonText(ReadTextFile(path), path);
  if (!j.is_object() || j.value("format", json()) != "mrsim-marl-weights")
    throw InputError(path + ": not a weights file of `mrsim exp marl` (\"format\": \"mrsim-marl-weights\" expected)");
  if (j.value("version", json()) != 1) throw InputError(path + ": unsupported weights file version (1 expected)");
  if (j.value("features", json()) != FeatureNames())
    throw InputError(path + ": \"features\" differ from this build's 13 features (Table 5.1)");
  if (j.value("basis", json()) != BasisNames())
    throw InputError(path + ": \"basis\" differs from this build's " + std::to_string(marl::kStateBasisSize) +
                     "-term polynomial basis");
  if (j.value("options", json()) != OptionNames()) throw InputError(path + ": \"options\" differ from this build's five options");
  const json& robots = j.value("robots", json());
  if (!robots.is_array() || robots.empty()) throw InputError(path + ": \"robots\" must be a non-empty array");
  std::vector<MarlRobotWeights> out;
  for (size_t i = 0; i < robots.size(); ++i) {
    const json& r = robots[i];
    const std::string where = path + ": robots[" + std::to_string(i) + "]";
    if (!r.is_object() || !r.contains("weights") || !r["weights"].is_array())
      throw InputError(where + " needs a \"weights\" array");
    const json& w = r["weights"];
    if (static_cast<int>(w.size()) != marl::kStateOptionSize)
      throw InputError(where + ": " + std::to_string(w.size()) + " weights, expected " +
                       std::to_string(marl::kStateOptionSize));
    MarlRobotWeights m;
    m.name = r.value("name", std::string());
    m.type = r.value("type", 1);
    m.weights.resize(marl::kStateOptionSize);
    for (int k = 0; k < marl::kStateOptionSize; ++k) {
      if (!w[k].is_number() || !std::isfinite(w[k].get<double>()))
        throw InputError(where + ": weight " + std::to_string(k) + " is not a finite number");
      m.weights[k] = w[k].get<double>();
    }
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace mrsim::experiments
