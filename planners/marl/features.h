#pragma once
/// @file
/// The learner's view of a robot (thesis Sect. 5.2.2 and 5.4.1): the scaled
/// 13-feature state vector of Table 5.1, the second-order polynomial state
/// basis (5.12) normalised by its sum (5.13), and the block one-hot
/// state-option vector (5.11). Decisions: docs/learning.md.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "planners/team/behaviours.h"

namespace mrsim::planners::marl {

/// Table 5.1's features, in the table's order.
inline constexpr int kFeatureCount = 13;
/// All monomials of total degree <= 2 in the 13 features: 1 + 13 + 91.
inline constexpr int kStateBasisSize = 1 + kFeatureCount + kFeatureCount * (kFeatureCount + 1) / 2;
/// The five behaviours of Sect. 5.1 (team::Option 1..5 = option index 0..4).
inline constexpr int kOptions = team::kOptionCount;
/// Length of phi(s, o) (5.11): one block of kStateBasisSize per option.
inline constexpr int kStateOptionSize = kStateBasisSize * kOptions;

/// Index of each feature in the state vector.
enum Feature : int {
  kW = 0,                      ///< Weapon cooldown W_i, {0, 1}.
  kElapsed = 1,                ///< Elapsed mission time / T_m.
  kA = 2,                      ///< Inside attack range A_i, {0, 1}.
  kFirstTargetType = 3,        ///< k_j1, {0, 1, 2, 3} (0: no task).
  kClosestThreatType = 4,      ///< k_j-, {0, 1, 2, 3} (0: no known live threat).
  kRobotType = 5,              ///< k_i, {1, 2, 3}.
  kGoalDistance = 6,           ///< D_g / arena diagonal.
  kFirstTargetDistance = 7,    ///< D_j1 / arena diagonal (no task: kNoObjectDistance).
  kClosestThreatDistance = 8,  ///< D_j- / arena diagonal (no threat: kNoObjectDistance).
  kFirstTargetAlive = 9,       ///< S_j1, {0, 1}.
  kAlive = 10,                 ///< S_i, {0, 1}.
  kV = 11,                     ///< Visibility of threats V_j, {0, 1}.
  kEnemiesInRange = 12,        ///< N_e, {0, 1, ..., N_t}.
};

/// Short name of feature j (0..12), e.g. "W", "T", "D_j1".
const char* FeatureName(int j);

/// The scaled distance that stands for "no such object" (no task, no known
/// live threat): one arena diagonal, farther than any object in the arena.
inline constexpr double kNoObjectDistance = 1.0;

/// How raw features are scaled.
struct FeatureScaling {
  double arena_diagonal_m = 1;  ///< Distances are divided by this (> 0).
  double mission_time_s = 1;    ///< T_m; the elapsed time is divided by this (> 0).
  /// The type features k_j1, k_j-, k_i are multiplied by this (> 0): 1 uses
  /// them as given (0..3), 1/3 puts them in [0, 1] like the other features
  /// (`mrsim exp marl --type-scale`, docs/learning.md).
  double type_scale = 1;
};

using StateVector = Eigen::Matrix<double, kFeatureCount, 1>;

/// The 13 features of f, scaled (docs/learning.md): flags as 0/1, types and
/// N_e as given, distances / arena diagonal, elapsed time / T_m; an infinite
/// D_j1 or D_j- becomes kNoObjectDistance. Throws PlannerError on a
/// non-positive scale or a negative or NaN raw value. All entries are >= 0.
StateVector ScaleFeatures(const team::RobotFeatures& f, const FeatureScaling& scaling);

/// One monomial of the state basis: s[a] * s[b], with -1 meaning "absent"
/// (constant term {-1, -1}, linear term {j, -1}, square {j, j}).
struct Monomial {
  int a = -1, b = -1;
  bool operator==(const Monomial&) const = default;
};

/// The basis definition as data (for writing learned weights out): the
/// constant, then s_0..s_12, then s_j * s_k for j <= k in row-major order
/// (s_0^2, s_0 s_1, ..., s_0 s_12, s_1^2, s_1 s_2, ..., s_12^2).
const std::vector<Monomial>& StateBasisMonomials();
/// "1", "W", "W*T", "W^2", ...
std::string MonomialName(const Monomial& m);

/// The unnormalised monomials (5.12) of a state vector of any length n
/// (1 + n + n(n+1)/2 entries, ordered as StateBasisMonomials()).
Eigen::VectorXd PolynomialBasis(const Eigen::VectorXd& s);
/// The normalised basis (5.13): PolynomialBasis(s) / its sum. The states are
/// non-negative, so the sum is >= 1 (the constant term) and the entries lie
/// in [0, 1] and sum to 1. Throws PlannerError on a negative entry of s.
Eigen::VectorXd StateBasis(const Eigen::VectorXd& s);

/// StateBasis(ScaleFeatures(f, scaling)): a robot's kStateBasisSize entries.
Eigen::VectorXd RobotStateBasis(const team::RobotFeatures& f, const FeatureScaling& scaling);

/// phi(s, o) of (5.11) for option index o (0-based) among `options`: zeros
/// except the block [o * n, (o + 1) * n) that holds the state basis x.
Eigen::VectorXd StateOptionVector(const Eigen::VectorXd& x, int o, int options);

/// Option index 0..4 of a behaviour, and back.
inline int OptionIndex(team::Option o) { return static_cast<int>(o) - 1; }
inline team::Option OptionOfIndex(int index) { return static_cast<team::Option>(index + 1); }

}  // namespace mrsim::planners::marl
