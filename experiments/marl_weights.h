#pragma once
/// @file
/// The learned weights file of `mrsim exp marl` (docs/learning.md): per robot
/// its weight vector varphi_i (5.10) over phi(s, o) (5.11), with the feature
/// names, the basis monomials and the option names it was learned with, so
/// that `mrsim run --policy FILE.json` can check it is read the way it was
/// written.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace mrsim::experiments {

struct MarlRobotWeights {
  std::string name;
  int type = 1;
  Eigen::VectorXd weights;  ///< planners::marl::kStateOptionSize entries.
};

/// The weights document: "format": "mrsim-marl-weights", "version": 1,
/// "features", "basis", "options", "robots": [{name, type, weights}], and
/// `extra` merged in (training settings).
nlohmann::json MarlWeightsJson(const std::vector<MarlRobotWeights>& robots, const nlohmann::json& extra);

/// Reads and checks a weights file: JSON, the format and version, the same
/// features, basis and options as this build, at least one robot, each with
/// kStateOptionSize finite weights. Throws InputError naming the file.
std::vector<MarlRobotWeights> ReadMarlWeights(const std::string& path);

/// Whether a --policy value names a weights file (ends in ".json").
bool IsWeightsFile(const std::string& policy);

}  // namespace mrsim::experiments
