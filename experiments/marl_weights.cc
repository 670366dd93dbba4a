#include "experiments/marl_weights.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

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

double MarlWeightsTypeScale(const std::string& path) {
  const json j = ParseJsonText(ReadTextFile(path), path);
  const json training = j.is_object() ? j.value("training", json::object()) : json::object();
  if (!training.is_object() || !training.contains("type_scale")) return 1.0;
  const json& v = training["type_scale"];
  if (!v.is_number() || !(v.get<double>() > 0) || v.get<double>() > 1)
    throw InputError(path + ": training.type_scale: expected a number in (0, 1]");
  return v.get<double>();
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

namespace {

json HexVector(const Eigen::VectorXd& v) {
  json a = json::array();
  char b[40];
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    std::snprintf(b, sizeof b, "%a", v[k]);
    a.push_back(b);
  }
  return a;
}

// An exact double from a hex float string (any strtod form), finite.
double ParseExact(const json& x, const std::string& where) {
  if (!x.is_string()) throw InputError(where + ": a number as a hex float string expected");
  const std::string& s = x.get_ref<const std::string&>();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    throw InputError(where + ": \"" + s + "\" is not a finite number");
  return v;
}

Eigen::VectorXd ParseHexVector(const json& a, const std::string& where) {
  if (!a.is_array() || static_cast<int>(a.size()) != marl::kStateOptionSize)
    throw InputError(where + ": an array of " + std::to_string(marl::kStateOptionSize) + " numbers expected");
  Eigen::VectorXd v(marl::kStateOptionSize);
  for (int k = 0; k < marl::kStateOptionSize; ++k) v[k] = ParseExact(a[k], where + "[" + std::to_string(k) + "]");
  return v;
}

std::string Fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

const json& Field(const json& j, const char* key, const std::string& path) {
  if (!j.contains(key)) throw InputError(path + ": the checkpoint has no \"" + key + "\"");
  return j[key];
}

long NonNegativeInt(const json& j, const char* key, const std::string& path) {
  const json& v = Field(j, key, path);
  if (!v.is_number_integer() || v.get<long long>() < 0)
    throw InputError(path + ": \"" + key + "\" must be a non-negative integer");
  return static_cast<long>(v.get<long long>());
}

}  // namespace

std::string MarlCheckpointText(const MarlCheckpoint& c) {
  json j;
  j["format"] = "mrsim-marl-checkpoint";
  j["version"] = 1;
  j["settings"] = c.settings;
  j["episodes_done"] = c.episodes_done;
  j["smdp_steps"] = c.smdp_steps;
  j["last_t_s"] = HexVector(Eigen::VectorXd::Constant(1, c.last_t_s))[0];
  j["robots"] = json::array();
  for (const MarlCheckpoint::Robot& r : c.robots)
    j["robots"].push_back(
        {{"name", r.name}, {"type", r.type}, {"weights", HexVector(r.weights)}, {"corrector", HexVector(r.corrector)}});
  j["learning_rows"] = c.learning_rows;
  j["weights_csv_bytes"] = c.weights_csv_bytes;
  j["checksum"] = Fnv1a(j.dump());
  return j.dump(1) + "\n";
}

MarlCheckpoint ReadMarlCheckpoint(const std::string& path) { return ParseMarlCheckpoint(ReadTextFile(path), path); }

MarlCheckpoint ParseMarlCheckpoint(const std::string& text, const std::string& path) {
  json j = ParseJsonText(text, path);
  if (!j.is_object() || j.value("format", json()) != "mrsim-marl-checkpoint")
    throw InputError(path + ": not a checkpoint of `mrsim exp marl` (\"format\": \"mrsim-marl-checkpoint\" expected)");
  if (j.value("version", json()) != 1) throw InputError(path + ": unsupported checkpoint version (1 expected)");
  const json sum = Field(j, "checksum", path);
  j.erase("checksum");
  if (!sum.is_string() || sum.get<std::string>() != Fnv1a(j.dump()))
    throw InputError(path + ": \"checksum\" does not match the contents (the file is damaged)");
  MarlCheckpoint c;
  c.settings = Field(j, "settings", path);
  if (!c.settings.is_object()) throw InputError(path + ": \"settings\" must be an object");
  c.episodes_done = NonNegativeInt(j, "episodes_done", path);
  c.smdp_steps = NonNegativeInt(j, "smdp_steps", path);
  c.last_t_s = ParseExact(Field(j, "last_t_s", path), path + ": last_t_s");
  c.weights_csv_bytes = static_cast<std::uint64_t>(NonNegativeInt(j, "weights_csv_bytes", path));
  const json& robots = Field(j, "robots", path);
  if (!robots.is_array() || robots.empty()) throw InputError(path + ": \"robots\" must be a non-empty array");
  for (size_t i = 0; i < robots.size(); ++i) {
    const std::string where = path + ": robots[" + std::to_string(i) + "]";
    const json& r = robots[i];
    if (!r.is_object() || !r.contains("name") || !r["name"].is_string() || !r.contains("type") ||
        !r["type"].is_number_integer())
      throw InputError(where + " needs a \"name\" and an integer \"type\"");
    c.robots.push_back({r["name"].get<std::string>(), r["type"].get<int>(),
                        ParseHexVector(r.value("weights", json()), where + ".weights"),
                        ParseHexVector(r.value("corrector", json()), where + ".corrector")});
  }
  const json& rows = Field(j, "learning_rows", path);
  if (!rows.is_array() || static_cast<long>(rows.size()) != c.episodes_done)
    throw InputError(path + ": \"learning_rows\" must hold one row per episode done (" +
                     std::to_string(c.episodes_done) + ")");
  for (const json& r : rows) {
    if (!r.is_string()) throw InputError(path + ": \"learning_rows\" must be strings");
    c.learning_rows.push_back(r.get<std::string>());
  }
  return c;
}

}  // namespace mrsim::experiments
