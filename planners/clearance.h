#pragma once
/// @file
/// How obstacles reach the trajectory planners: a small interface the planners
/// own (like OMPL's StateValidityChecker), with the thesis's model (obstacle
/// centres with a safe radius R_obs) and a sampled 2-D signed-distance grid.

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace mrsim::planners {

/// Obstacle field seen by VMC costs. Lengths in metres, world frame.
class ClearanceField {
 public:
  virtual ~ClearanceField() = default;

  /// The obstacle penalty of (4.28) summed over the n points (x[k], y[k]):
  /// sum_k sum_i max(0, 1/d_i(k) - 1/R_i) [1/m].
  virtual double InversePenalty(const double* x, const double* y, int n) const = 0;

  /// The same term point by point: adds point k's share of InversePenalty
  /// to pen[k], for k < n (the batched cost of a whole swarm: one call per
  /// node, the particles' points side by side). The default calls
  /// InversePenalty on each point.
  virtual void InversePenaltyEach(const double* x, const double* y, int n, double* pen) const;

  /// Safety margin min_i (d_i - R_i) [m] at (x, y); >= 0 means the point
  /// respects every obstacle's safe distance.
  virtual double Margin(double x, double y) const = 0;
};

/// The thesis's obstacle model: d_i is the distance from the point to the
/// centre of obstacle i and R_i its safe radius (Table 4.1: R_obs = 0.16 m).
/// A uniform grid over the circles' bounding boxes lists, per cell, the
/// obstacles whose safe circle touches it, so that a point far from every
/// obstacle costs one lookup.
class SafeRadiusObstacles final : public ClearanceField {
 public:
  SafeRadiusObstacles() = default;
  /// Throws PlannerError on a non-finite centre or a radius <= 0.
  void Add(const Eigen::Vector2d& center_m, double radius_m);
  int size() const { return static_cast<int>(cx_.size()); }
  Eigen::Vector2d center(int i) const { return {cx_[i], cy_[i]}; }
  double radius(int i) const { return r_[i]; }

  double InversePenalty(const double* x, const double* y, int n) const override;
  void InversePenaltyEach(const double* x, const double* y, int n, double* pen) const override;
  double Margin(double x, double y) const override;

 private:
  void RebuildGrid();
  // Calls sink(k, term) for every point k and obstacle whose safe circle holds it.
  template <class Sink>
  void ForEachTerm(const double* x, const double* y, int n, Sink sink) const;
  std::vector<double> cx_, cy_, r_, r2_, inv_r_;
  // Broadphase grid: cell (i, j) lists obstacles cell_items_[cell_start_[c] .. cell_start_[c+1]);
  // one more cell at the end, empty, stands for every point outside the grid.
  double gx0_ = 0, gy0_ = 0, gh_ = 1, ginv_h_ = 1;
  int gnx_ = 0, gny_ = 0;
  std::vector<int> cell_start_, cell_items_;
  std::vector<int> cell_count_;  ///< per cell (and the outside cell): obstacles listed
};

/// The cells of a grid map: cell (i, j) at index j * nx + i, centre
/// origin + ((i + 0.5) cell, (j + 0.5) cell).
struct MapLayout {
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();
  double cell_m = 1;
  int nx = 0, ny = 0;
};

/// The cells of size cell_m from lo that cover [lo, hi] (at least one per
/// axis), as SdfGrid::Sample lays them out. Throws PlannerError on
/// non-finite bounds, a cell size that is not > 0, or more than 1e5 cells
/// per axis.
MapLayout CoveringLayout(const Eigen::Vector2d& lo_m, const Eigen::Vector2d& hi_m, double cell_m);

/// Axis-aligned grid of signed distances to the obstacle surfaces (negative
/// inside), sampled at cell centres, read by bilinear interpolation. Points
/// outside the grid read the nearest border value. The penalty uses
/// d = sdf - 0 with safe distance `safe_distance_m`: max(0, 1/d - 1/R), and
/// continues linearly below `floor_m` so that deeper points cost more.
class SdfGrid final : public ClearanceField {
 public:
  /// nx x ny cells of size cell_m; cell (i, j) has its centre at
  /// origin + ((i + 0.5) cell, (j + 0.5) cell). values are row-major in j
  /// (values[j * nx + i]). Throws PlannerError on bad sizes or non-finite data.
  SdfGrid(Eigen::Vector2d origin_m, double cell_m, int nx, int ny, std::vector<double> values,
          double safe_distance_m);

  /// Samples `sdf(x, y)` at every cell centre covering [lo, hi].
  template <class F>
  static SdfGrid Sample(const F& sdf, Eigen::Vector2d lo, Eigen::Vector2d hi, double cell_m,
                        double safe_distance_m);

  /// Interpolated signed distance [m].
  double Distance(double x, double y) const;

  double InversePenalty(const double* x, const double* y, int n) const override;
  void InversePenaltyEach(const double* x, const double* y, int n, double* pen) const override;
  double Margin(double x, double y) const override { return Distance(x, y) - safe_; }

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double cell() const { return h_; }
  Eigen::Vector2d origin() const { return origin_; }
  const std::vector<double>& values() const { return v_; }
  double safe_distance() const { return safe_; }

 private:
  void Locate(double x, double y, int* i0, int* j0, double* fx, double* fy) const;
  double Interpolate(int i0, int j0, double fx, double fy) const;
  /// The bilinear value of the cell whose corner (i0, j0) is value `base`,
  /// (i1, j0) base + di, (i0, j1) base + dj: Interpolate's arithmetic.
  double InterpolateAt(size_t base, size_t di, size_t dj, double fx, double fy) const {
    const double* v = v_.data() + base;
    const double a = v[0], b = v[di], c = v[dj], d = v[dj + di];
    return (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
  }
  void MarkFarCells();
  // Calls sink(k, term) for every point k closer than the safe distance.
  template <class Sink>
  void ForEachTerm(const double* x, const double* y, int n, Sink sink) const;

  Eigen::Vector2d origin_;
  double h_;
  int nx_, ny_;
  std::vector<double> v_;
  double safe_;
  double floor_m_ = 1e-3;
  std::vector<std::uint8_t> far_;     ///< per cell (i0, j0): every interpolated value >= safe
  std::vector<std::uint8_t> far_nb_;  ///< far_ of the cell and of its eight neighbours
  double inv_h_ = 1.0;
};

/// The layout of `grid`.
MapLayout LayoutOf(const SdfGrid& grid);

template <class F>
SdfGrid SdfGrid::Sample(const F& sdf, Eigen::Vector2d lo, Eigen::Vector2d hi, double cell_m,
                        double safe_distance_m) {
  // The layout of CoveringLayout (tests/planners/clearance_test.cc checks
  // that they agree), written out: the sampling loop compiles to the same
  // code, so the sampled values stay the same to the last bit.
  const int nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_m - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_m - 1e-9)));
  std::vector<double> v(static_cast<size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      v[static_cast<size_t>(j) * nx + i] = sdf(lo.x() + (i + 0.5) * cell_m, lo.y() + (j + 0.5) * cell_m);
  return SdfGrid(lo, cell_m, nx, ny, std::move(v), safe_distance_m);
}

}  // namespace mrsim::planners
