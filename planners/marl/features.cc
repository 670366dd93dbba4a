#include "planners/marl/features.h"

#include <cmath>

#include "planners/error.h"

namespace mrsim::planners::marl {
namespace {

const char* const kNames[kFeatureCount] = {"W", "T", "A", "k_j1", "k_j-", "k_i", "D_g",
                                           "D_j1", "D_j-", "S_j1", "S_i", "V", "N_e"};

double Checked(double v, const char* what) {
  if (std::isnan(v) || v < 0) throw PlannerError(std::string("marl features: ") + what + " must be >= 0");
  return v;
}

// A distance over the arena diagonal; no object (infinity) is kNoObjectDistance.
double ScaledDistance(double d_m, double diagonal_m, const char* what) {
  Checked(d_m, what);
  return std::isinf(d_m) ? kNoObjectDistance : d_m / diagonal_m;
}

}  // namespace

const char* FeatureName(int j) {
  if (j < 0 || j >= kFeatureCount) throw PlannerError("marl features: feature index out of range");
  return kNames[j];
}

StateVector ScaleFeatures(const team::RobotFeatures& f, const FeatureScaling& scaling) {
  if (!(scaling.arena_diagonal_m > 0) || !(scaling.mission_time_s > 0) || std::isinf(scaling.arena_diagonal_m) ||
      std::isinf(scaling.mission_time_s) || !(scaling.type_scale > 0) || std::isinf(scaling.type_scale))
    throw PlannerError("marl features: arena diagonal, mission time and type scale must be positive and finite");
  if (f.first_target_type < 0 || f.first_target_type > 3 || f.closest_threat_type < 0 || f.closest_threat_type > 3 ||
      f.robot_type < 1 || f.robot_type > 3 || f.enemies_in_range < 0)
    throw PlannerError("marl features: types must be 0..3 (robot 1..3) and N_e >= 0");
  StateVector s;
  s[kW] = f.W ? 1 : 0;
  s[kElapsed] = Checked(f.elapsed_s, "elapsed time") / scaling.mission_time_s;
  s[kA] = f.A ? 1 : 0;
  s[kFirstTargetType] = scaling.type_scale * f.first_target_type;
  s[kClosestThreatType] = scaling.type_scale * f.closest_threat_type;
  s[kRobotType] = scaling.type_scale * f.robot_type;
  s[kGoalDistance] = Checked(f.goal_distance_m, "goal distance") / scaling.arena_diagonal_m;
  s[kFirstTargetDistance] = ScaledDistance(f.first_target_distance_m, scaling.arena_diagonal_m, "D_j1");
  s[kClosestThreatDistance] = ScaledDistance(f.closest_threat_distance_m, scaling.arena_diagonal_m, "D_j-");
  s[kFirstTargetAlive] = f.first_target_alive ? 1 : 0;
  s[kAlive] = f.alive ? 1 : 0;
  s[kV] = f.V ? 1 : 0;
  s[kEnemiesInRange] = f.enemies_in_range;
  if (std::isinf(s[kElapsed]) || std::isinf(s[kGoalDistance]))
    throw PlannerError("marl features: elapsed time and goal distance must be finite");
  return s;
}

const std::vector<Monomial>& StateBasisMonomials() {
  static const std::vector<Monomial> monomials = [] {
    std::vector<Monomial> m;
    m.push_back({-1, -1});
    for (int j = 0; j < kFeatureCount; ++j) m.push_back({j, -1});
    for (int j = 0; j < kFeatureCount; ++j)
      for (int k = j; k < kFeatureCount; ++k) m.push_back({j, k});
    return m;
  }();
  return monomials;
}

std::string MonomialName(const Monomial& m) {
  if (m.a < 0) return "1";
  if (m.b < 0) return FeatureName(m.a);
  if (m.a == m.b) return std::string(FeatureName(m.a)) + "^2";
  return std::string(FeatureName(m.a)) + "*" + FeatureName(m.b);
}

Eigen::VectorXd PolynomialBasis(const Eigen::VectorXd& s) {
  const Eigen::Index n = s.size();
  Eigen::VectorXd x(1 + n + n * (n + 1) / 2);
  Eigen::Index r = 0;
  x[r++] = 1;
  for (Eigen::Index j = 0; j < n; ++j) x[r++] = s[j];
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index k = j; k < n; ++k) x[r++] = s[j] * s[k];
  return x;
}

Eigen::VectorXd StateBasis(const Eigen::VectorXd& s) {
  for (Eigen::Index j = 0; j < s.size(); ++j)
    if (!(s[j] >= 0) || std::isinf(s[j])) throw PlannerError("marl basis: state entries must be finite and >= 0");
  Eigen::VectorXd x = PolynomialBasis(s);
  return x / x.sum();  // sum >= 1: the constant term plus non-negative monomials
}

Eigen::VectorXd RobotStateBasis(const team::RobotFeatures& f, const FeatureScaling& scaling) {
  return StateBasis(ScaleFeatures(f, scaling));
}

Eigen::VectorXd StateOptionVector(const Eigen::VectorXd& x, int o, int options) {
  if (options < 1 || o < 0 || o >= options) throw PlannerError("marl basis: option index out of range");
  Eigen::VectorXd phi = Eigen::VectorXd::Zero(x.size() * options);
  phi.segment(o * x.size(), x.size()) = x;
  return phi;
}

}  // namespace mrsim::planners::marl
