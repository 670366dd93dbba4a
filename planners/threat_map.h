#pragma once
/// @file
/// The grid threat map of the C2 vehicle (thesis Sect. 2.3, (2.10)–(2.11)):
/// N_ROW x N_COL cells over the battlefield, uniform at start; at each update
/// every observed cell x_c takes
///
///   p(x_c) = sum_{detected j} exp(-((x_c - x_j)^2 + (y_c - y_j)^2) / (2 sigma_j^2))   (2.10)
///
/// (unobserved cells keep their value), then the whole grid is normalised to
/// sum 1 (2.11).
///
/// Decision (the thesis leaves it open; docs/decisions.md): by default (2.10) is applied to an
/// unnormalised threat level l(x_c) in [0, 1] — uniform prior_level at start,
/// observed cells take the Gaussian sum, unobserved cells keep their level —
/// and (2.11) gives p = l / sum l. Applied literally to the normalised p
/// (ThreatMapOptions::literal = true), the raw Gaussian sums (order 1 per
/// cell) meet unobserved values of order 1 / N_cells, and every update
/// divides the unobserved cells by about the Gaussian mass in view (~10-30
/// for one threat in a 40 x 40 map): the map forgets everything outside the
/// current footprints within a few seconds.
///
/// Decisions (docs/decisions.md): "detected j" is the list of threats known so far
/// (position estimate and sigma_j), so that an observed cell next to a known
/// threat outside the current view keeps that threat's tail. If the update
/// leaves every cell at 0 (the whole grid observed, nothing detected) the map
/// returns to uniform: there is nothing to prefer. Row r covers
/// y in [min.y + r dy, min.y + (r+1) dy), column c covers x likewise.

#include <Eigen/Core>
#include <span>

namespace mrsim::planners {

/// A threat as the map sees it: estimated position [m] and sigma_j [m].
struct ThreatEstimate {
  Eigen::Vector2d p_m = Eigen::Vector2d::Zero();
  double sigma_m = 0.1;
};

/// Observed-cell mask: rows x cols, true = observed in this update.
using CellMask = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>;

struct ThreatMapOptions {
  bool literal = false;      ///< (2.10) on the normalised p itself (see above).
  double prior_level = 0.1;  ///< Level of a never-observed cell, in (0, 1] (a threat's peak is 1).
};

class ThreatMap {
 public:
  /// Throws PlannerError on non-finite or empty bounds, rows, cols < 1 or a
  /// prior level outside (0, 1].
  ThreatMap(const Eigen::Vector2d& min_m, const Eigen::Vector2d& max_m, int rows, int cols,
            const ThreatMapOptions& options = {});

  /// One step of (2.10)–(2.11). `observed` must be rows() x cols(); every
  /// sigma_m > 0 and finite. Throws PlannerError otherwise. Allocates nothing.
  void Update(const CellMask& observed, std::span<const ThreatEstimate> detected);
  /// Back to the uniform map.
  void Reset();

  int rows() const { return static_cast<int>(p_.rows()); }
  int cols() const { return static_cast<int>(p_.cols()); }
  /// Cell probabilities p(row, col); sums to 1.
  const Eigen::ArrayXXd& p() const { return p_; }
  Eigen::Vector2d CellCenter(int row, int col) const;
  /// (row, col) of the cell containing p, clamped to the grid.
  Eigen::Vector2i CellOf(const Eigen::Vector2d& p_m) const;
  const Eigen::Vector2d& min_m() const { return min_; }
  const Eigen::Vector2d& max_m() const { return max_; }
  Eigen::Vector2d cell_size_m() const { return cell_; }
  int update_count() const { return updates_; }

 private:
  Eigen::Vector2d min_, max_, cell_;
  ThreatMapOptions opt_;
  Eigen::ArrayXXd p_;
  Eigen::ArrayXXd level_;  // unnormalised threat level (not literal)
  Eigen::ArrayXd xc_, yc_;  // cell-centre coordinates of columns / rows
  int updates_ = 0;
};

}  // namespace mrsim::planners
