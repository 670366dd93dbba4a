#include "planners/threat_map.h"

#include <algorithm>
#include <cmath>

#include "planners/error.h"

namespace mrsim::planners {

ThreatMap::ThreatMap(const Eigen::Vector2d& min_m, const Eigen::Vector2d& max_m, int rows, int cols,
                     const ThreatMapOptions& options)
    : min_(min_m), max_(max_m), opt_(options) {
  if (!(std::isfinite(opt_.prior_level) && opt_.prior_level > 0 && opt_.prior_level <= 1))
    throw PlannerError("threat map: prior_level must be in (0, 1]");
  if (!min_.allFinite() || !max_.allFinite() || !(max_.array() > min_.array()).all())
    throw PlannerError("threat map: bounds must be finite with max > min");
  if (rows < 1 || cols < 1 || rows > 100000 || cols > 100000)
    throw PlannerError("threat map: rows and cols must be in [1, 100000]");
  cell_ = Eigen::Vector2d((max_.x() - min_.x()) / cols, (max_.y() - min_.y()) / rows);
  xc_ = min_.x() + (Eigen::ArrayXd::LinSpaced(cols, 0, cols - 1) + 0.5) * cell_.x();
  yc_ = min_.y() + (Eigen::ArrayXd::LinSpaced(rows, 0, rows - 1) + 0.5) * cell_.y();
  p_.resize(rows, cols);
  if (!opt_.literal) level_.resize(rows, cols);
  Reset();
}

void ThreatMap::Reset() {
  p_.setConstant(1.0 / static_cast<double>(p_.size()));  // Step 1: uniform
  if (!opt_.literal) level_.setConstant(opt_.prior_level);
  updates_ = 0;
}

Eigen::Vector2d ThreatMap::CellCenter(int row, int col) const { return Eigen::Vector2d(xc_[col], yc_[row]); }

Eigen::Vector2i ThreatMap::CellOf(const Eigen::Vector2d& p_m) const {
  const int c = static_cast<int>(std::floor((p_m.x() - min_.x()) / cell_.x()));
  const int r = static_cast<int>(std::floor((p_m.y() - min_.y()) / cell_.y()));
  return Eigen::Vector2i(std::clamp(r, 0, rows() - 1), std::clamp(c, 0, cols() - 1));
}

void ThreatMap::Update(const CellMask& observed, std::span<const ThreatEstimate> detected) {
  if (observed.rows() != p_.rows() || observed.cols() != p_.cols())
    throw PlannerError("threat map: observed mask has the wrong size");
  for (const auto& t : detected)
    if (!t.p_m.allFinite() || !(std::isfinite(t.sigma_m) && t.sigma_m > 0))
      throw PlannerError("threat map: detected threats need finite positions and sigma > 0");
  // (2.10): observed cells take the sum of the detected threats' Gaussians.
  Eigen::ArrayXXd& v = opt_.literal ? p_ : level_;
  for (int c = 0; c < cols(); ++c)
    for (int r = 0; r < rows(); ++r) {
      if (!observed(r, c)) continue;
      double sum = 0;
      for (const auto& t : detected) {
        const double dx = xc_[c] - t.p_m.x(), dy = yc_[r] - t.p_m.y();
        sum += std::exp(-(dx * dx + dy * dy) / (2.0 * t.sigma_m * t.sigma_m));
      }
      v(r, c) = sum;
    }
  // (2.11): normalise over the whole grid.
  const double total = v.sum();
  if (total > 0 && std::isfinite(total)) {
    p_ = v / total;
  } else {
    p_.setConstant(1.0 / static_cast<double>(p_.size()));
  }
  ++updates_;
}

}  // namespace mrsim::planners
