#pragma once
/// @file
/// The learned weights file of `mrsim exp marl` (docs/learning.md): per robot
/// its weight vector varphi_i (5.10) over phi(s, o) (5.11), with the feature
/// names, the basis monomials and the option names it was learned with, so
/// that `mrsim run --policy FILE.json` can check it is read the way it was
/// written.

#include <cstdint>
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

/// The type-feature scale the weights were learned with ("training" /
/// "type_scale" of `mrsim exp marl`; 1 when absent). Throws InputError
/// naming the file when it is not a number in (0, 1].
double MarlWeightsTypeScale(const std::string& path);

/// Whether a --policy value names a weights file (ends in ".json").
bool IsWeightsFile(const std::string& policy);

/// The training state of `mrsim exp marl` after some episodes
/// (checkpoint.json, docs/learning.md): enough to continue bit for bit.
/// Nothing random needs saving: every episode's draws come from streams
/// derived from the seed and the episode number, and epsilon_n, alpha_n,
/// beta_n are functions of n.
struct MarlCheckpoint {
  nlohmann::json settings;  ///< What the results depend on; a resumed run must match it.
  long episodes_done = 0;
  long smdp_steps = 0;  ///< SMDP steps learned from so far (weights.csv's step counter).
  double last_t_s = 0;  ///< Mission time of the last of them.
  struct Robot {
    std::string name;
    int type = 1;
    Eigen::VectorXd weights, corrector;  ///< varphi_i and chi_i, kStateOptionSize each.
  };
  std::vector<Robot> robots;
  std::vector<std::string> learning_rows;  ///< learning.csv's rows so far, without the header.
  std::uint64_t weights_csv_bytes = 0;     ///< Length of the weights.csv written so far.
};

/// The checkpoint document: "format": "mrsim-marl-checkpoint", "version": 1,
/// every double as a C99 hex float string (exact), and "checksum", an
/// FNV-1a hash of the rest, so that a damaged file is refused.
std::string MarlCheckpointText(const MarlCheckpoint& c);
/// Reads and checks a checkpoint (format, version, checksum, sizes, finite
/// numbers). Throws InputError naming the file and the field.
MarlCheckpoint ReadMarlCheckpoint(const std::string& path);
/// ReadMarlCheckpoint of the file's text (`path` names it in the errors).
MarlCheckpoint ParseMarlCheckpoint(const std::string& text, const std::string& path);

}  // namespace mrsim::experiments
