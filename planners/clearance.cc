#include "planners/clearance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "planners/error.h"

namespace mrsim::planners {

void SafeRadiusObstacles::Add(const Eigen::Vector2d& c, double radius_m) {
  if (!c.allFinite()) throw PlannerError("obstacle centre must be finite");
  if (!(radius_m > 0.0) || !std::isfinite(radius_m)) {
    throw PlannerError("obstacle safe radius must be a positive finite number, got " + std::to_string(radius_m));
  }
  cx_.push_back(c.x());
  cy_.push_back(c.y());
  r_.push_back(radius_m);
  r2_.push_back(radius_m * radius_m);
  inv_r_.push_back(1.0 / radius_m);
  RebuildGrid();
}

void SafeRadiusObstacles::RebuildGrid() {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0, rmin = x0;
  for (size_t i = 0; i < cx_.size(); ++i) {
    x0 = std::min(x0, cx_[i] - r_[i]);
    y0 = std::min(y0, cy_[i] - r_[i]);
    x1 = std::max(x1, cx_[i] + r_[i]);
    y1 = std::max(y1, cy_[i] + r_[i]);
    rmin = std::min(rmin, r_[i]);
  }
  // Cells a quarter of the smallest radius, at most 512 per side.
  gh_ = std::max({0.25 * rmin, (x1 - x0) / 512.0, (y1 - y0) / 512.0});
  ginv_h_ = 1.0 / gh_;
  gx0_ = x0;
  gy0_ = y0;
  gnx_ = std::max(1, static_cast<int>(std::ceil((x1 - x0) * ginv_h_)));
  gny_ = std::max(1, static_cast<int>(std::ceil((y1 - y0) * ginv_h_)));
  std::vector<std::vector<int>> cells(static_cast<size_t>(gnx_) * gny_);
  for (size_t i = 0; i < cx_.size(); ++i) {
    const int i0 = std::clamp(static_cast<int>((cx_[i] - r_[i] - gx0_) * ginv_h_), 0, gnx_ - 1);
    const int i1 = std::clamp(static_cast<int>((cx_[i] + r_[i] - gx0_) * ginv_h_), 0, gnx_ - 1);
    const int j0 = std::clamp(static_cast<int>((cy_[i] - r_[i] - gy0_) * ginv_h_), 0, gny_ - 1);
    const int j1 = std::clamp(static_cast<int>((cy_[i] + r_[i] - gy0_) * ginv_h_), 0, gny_ - 1);
    for (int j = j0; j <= j1; ++j)
      for (int ii = i0; ii <= i1; ++ii) {
        // Only cells the safe circle reaches (closest point of the cell
        // within the radius, with a margin for rounding).
        const double ax = gx0_ + ii * gh_, ay = gy0_ + j * gh_;
        const double qx = std::clamp(cx_[i], ax, ax + gh_), qy = std::clamp(cy_[i], ay, ay + gh_);
        if (std::hypot(qx - cx_[i], qy - cy_[i]) > r_[i] * (1.0 + 1e-9) + 1e-12) continue;
        cells[static_cast<size_t>(j) * gnx_ + ii].push_back(static_cast<int>(i));
      }
  }
  cell_start_.assign(cells.size() + 1, 0);
  cell_items_.clear();
  for (size_t c = 0; c < cells.size(); ++c) {
    cell_items_.insert(cell_items_.end(), cells[c].begin(), cells[c].end());
    cell_start_[c + 1] = static_cast<int>(cell_items_.size());
  }
  cell_start_.push_back(cell_start_.back());  // the outside cell, empty
  cell_count_.resize(cell_start_.size() - 1);
  for (size_t c = 0; c + 1 < cell_start_.size(); ++c) cell_count_[c] = cell_start_[c + 1] - cell_start_[c];
}

void ClearanceField::InversePenaltyEach(const double* x, const double* y, int n, double* pen) const {
  for (int k = 0; k < n; ++k) pen[k] += InversePenalty(x + k, y + k, 1);
}

template <class Sink>
void SafeRadiusObstacles::ForEachTerm(const double* x, const double* y, int n, Sink sink) const {
  constexpr double kMinD2 = 1e-12;  // a point on a centre costs 1/1e-6
  if (cx_.empty()) return;
  // Per chunk of points: their cells and the cells' obstacle counts in a
  // loop that vectorises, the points whose cell lists an obstacle gathered
  // without a branch (most points are far from every obstacle), then those
  // points' terms in order, as one by one.
  constexpr int kChunk = 64;
  int cell[kChunk], count[kChunk], near[kChunk];
  const int outside = gnx_ * gny_;  // the empty cell past the grid
  const double nx = gnx_, ny = gny_;
  const int* cell_count = cell_count_.data();
  for (int k = 0; k < n; k += kChunk) {
    const int m = std::min(kChunk, n - k);
    for (int c = 0; c < m; ++c) {
      const double fx = (x[k + c] - gx0_) * ginv_h_, fy = (y[k + c] - gy0_) * ginv_h_;
      // Outside the grid no safe circle can hold the point (NaN fails too).
      const bool in = fx >= 0.0 && fy >= 0.0 && fx < nx && fy < ny;
      const int i = static_cast<int>(in ? fx : 0.0), j = static_cast<int>(in ? fy : 0.0);
      cell[c] = in ? j * gnx_ + i : outside;
      count[c] = cell_count[cell[c]];
    }
    int n_near = 0;
    for (int c = 0; c < m; ++c) {
      near[n_near] = c;
      n_near += count[c] != 0 ? 1 : 0;
    }
    for (int q = 0; q < n_near; ++q) {
      const int c = near[q], kk = k + c;
      for (int e = cell_start_[cell[c]]; e < cell_start_[cell[c] + 1]; ++e) {
        const int i = cell_items_[e];
        const double dx = x[kk] - cx_[i], dy = y[kk] - cy_[i];
        const double d2 = dx * dx + dy * dy;
        if (d2 < r2_[i]) sink(kk, 1.0 / std::sqrt(std::max(d2, kMinD2)) - inv_r_[i]);  // (4.28) C3 term
      }
    }
  }
}

double SafeRadiusObstacles::InversePenalty(const double* x, const double* y, int n) const {
  double pen = 0.0;
  ForEachTerm(x, y, n, [&](int, double term) { pen += term; });
  return pen;
}

void SafeRadiusObstacles::InversePenaltyEach(const double* x, const double* y, int n, double* pen) const {
  ForEachTerm(x, y, n, [&](int k, double term) { pen[k] += term; });
}

double SafeRadiusObstacles::Margin(double x, double y) const {
  double m = std::numeric_limits<double>::infinity();
  // sqrt of the squared distance rather than std::hypot: a vectorisable
  // loop, an order of magnitude faster (the ray chains call this for every
  // segment sample); the two differ in the last bit at most, for distances
  // far from under- or overflow.
  for (size_t i = 0; i < cx_.size(); ++i) {
    const double dx = x - cx_[i], dy = y - cy_[i];
    m = std::min(m, std::sqrt(dx * dx + dy * dy) - r_[i]);
  }
  return m;
}

MapLayout CoveringLayout(const Eigen::Vector2d& lo_m, const Eigen::Vector2d& hi_m, double cell_m) {
  if (!lo_m.allFinite() || !hi_m.allFinite() || !(cell_m > 0) || !std::isfinite(cell_m))
    throw PlannerError("grid layout: needs finite bounds and a cell size > 0");
  auto cells = [&](double extent) {
    const double n = std::ceil(extent / cell_m - 1e-9);
    if (n > 1e5) throw PlannerError("grid layout: more than 1e5 cells along an axis");
    return n < 1 ? 1 : static_cast<int>(n);
  };
  return {lo_m, cell_m, cells(hi_m.x() - lo_m.x()), cells(hi_m.y() - lo_m.y())};
}

MapLayout LayoutOf(const SdfGrid& grid) { return {grid.origin(), grid.cell(), grid.nx(), grid.ny()}; }

SdfGrid::SdfGrid(Eigen::Vector2d origin_m, double cell_m, int nx, int ny, std::vector<double> values,
                 double safe_distance_m)
    : origin_(origin_m), h_(cell_m), nx_(nx), ny_(ny), v_(std::move(values)), safe_(safe_distance_m) {
  if (!origin_.allFinite() || !(h_ > 0.0) || !std::isfinite(h_)) throw PlannerError("SdfGrid: origin and cell size must be finite, cell > 0");
  if (nx_ < 1 || ny_ < 1 || v_.size() != static_cast<size_t>(nx_) * ny_) {
    throw PlannerError("SdfGrid: expected nx*ny values");
  }
  if (!(safe_ > 0.0) || !std::isfinite(safe_)) throw PlannerError("SdfGrid: safe distance must be > 0");
  for (double d : v_)
    if (!std::isfinite(d)) throw PlannerError("SdfGrid: non-finite signed distance sample");
  floor_m_ = std::min(1e-3, 0.5 * safe_);
  MarkFarCells();
}

void SdfGrid::Locate(double x, double y, int* i0, int* j0, double* fx, double* fy) const {
  // Continuous cell coordinates of the sample grid (centres at integers).
  double gx = (x - origin_.x()) / h_ - 0.5;
  double gy = (y - origin_.y()) / h_ - 0.5;
  gx = std::clamp(gx, 0.0, static_cast<double>(nx_ - 1));
  gy = std::clamp(gy, 0.0, static_cast<double>(ny_ - 1));
  *i0 = std::min(static_cast<int>(gx), std::max(nx_ - 2, 0));
  *j0 = std::min(static_cast<int>(gy), std::max(ny_ - 2, 0));
  *fx = gx - *i0;
  *fy = gy - *j0;
}

double SdfGrid::Interpolate(int i0, int j0, double fx, double fy) const {
  const int i1 = std::min(i0 + 1, nx_ - 1), j1 = std::min(j0 + 1, ny_ - 1);
  return InterpolateAt(static_cast<size_t>(j0) * nx_ + i0, i1 - i0, static_cast<size_t>(j1 - j0) * nx_, fx, fy);
}

double SdfGrid::Distance(double x, double y) const {
  int i0, j0;
  double fx, fy;
  Locate(x, y, &i0, &j0, &fx, &fy);
  return Interpolate(i0, j0, fx, fy);
}

void SdfGrid::MarkFarCells() {
  // Cell (i0, j0) interpolates its four corners; when all of them are at
  // least the safe distance (with a margin far above rounding), so is every
  // interpolated value, and InversePenalty skips the interpolation.
  far_.assign(v_.size(), 0);
  const double m = safe_ * (1.0 + 1e-9);
  for (int j0 = 0; j0 < ny_; ++j0)
    for (int i0 = 0; i0 < nx_; ++i0) {
      const int i1 = std::min(i0 + 1, nx_ - 1), j1 = std::min(j0 + 1, ny_ - 1);
      const double lo = std::min(std::min(v_[static_cast<size_t>(j0) * nx_ + i0], v_[static_cast<size_t>(j0) * nx_ + i1]),
                                 std::min(v_[static_cast<size_t>(j1) * nx_ + i0], v_[static_cast<size_t>(j1) * nx_ + i1]));
      far_[static_cast<size_t>(j0) * nx_ + i0] = lo >= m;
    }
  // far_nb_: the cell and its eight neighbours are far. A cell index found
  // with a multiplication instead of Locate's division is off by at most one,
  // so a far_nb_ hit there proves the exact cell far without dividing.
  far_nb_.assign(v_.size(), 0);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      bool all = true;
      for (int b = std::max(0, j - 1); b <= std::min(ny_ - 1, j + 1) && all; ++b)
        for (int a = std::max(0, i - 1); a <= std::min(nx_ - 1, i + 1) && all; ++a)
          all = far_[static_cast<size_t>(b) * nx_ + a] != 0;
      far_nb_[static_cast<size_t>(j) * nx_ + i] = all;
    }
  inv_h_ = 1.0 / h_;
}

template <class Sink>
void SdfGrid::ForEachTerm(const double* x, const double* y, int n, Sink sink) const {
  const double ir = 1.0 / safe_, f = floor_m_;
  const int imax = std::max(nx_ - 2, 0), jmax = std::max(ny_ - 2, 0);
  // The exact term of point k (0 when it is at least the safe distance away).
  auto add = [&](int k) {
    int i0, j0;
    double fx, fy;
    Locate(x[k], y[k], &i0, &j0, &fx, &fy);
    if (far_[static_cast<size_t>(j0) * nx_ + i0]) return;  // d >= safe for sure
    const double d = Interpolate(i0, j0, fx, fy);
    if (d >= safe_) return;
    sink(k, d > f ? 1.0 / d - ir : 1.0 / f - ir + (f - d) / (f * f));
  };
  if (v_.size() >= (static_cast<size_t>(1) << 31)) {  // cell indices beyond int: one by one
    for (int k = 0; k < n; ++k) {
      const double ax = std::clamp((x[k] - origin_.x()) * inv_h_ - 0.5, 0.0, static_cast<double>(nx_ - 1));
      const double ay = std::clamp((y[k] - origin_.y()) * inv_h_ - 0.5, 0.0, static_cast<double>(ny_ - 1));
      if (!far_nb_[static_cast<size_t>(std::min(static_cast<int>(ay), jmax)) * nx_ + std::min(static_cast<int>(ax), imax)])
        add(k);
    }
    return;
  }
  // Per chunk of points: their far_nb_ cells in a loop that vectorises (most
  // points are far from every obstacle), the near ones listed without a
  // branch, then the near points' terms in order, as one by one.
  constexpr int kChunk = 64;
  int cell[kChunk], near[kChunk];
  const double lx = static_cast<double>(nx_ - 1), ly = static_cast<double>(ny_ - 1);
  const double ox = origin_.x(), oy = origin_.y();
  for (int k = 0; k < n; k += kChunk) {
    const int m = std::min(kChunk, n - k);
    for (int c = 0; c < m; ++c) {
      const double ax = std::clamp((x[k + c] - ox) * inv_h_ - 0.5, 0.0, lx);
      const double ay = std::clamp((y[k + c] - oy) * inv_h_ - 0.5, 0.0, ly);
      cell[c] = std::min(static_cast<int>(ay), jmax) * nx_ + std::min(static_cast<int>(ax), imax);
    }
    int count = 0;
    for (int c = 0; c < m; ++c) {
      near[count] = k + c;
      count += far_nb_[static_cast<size_t>(cell[c])] ? 0 : 1;
    }
    // The near points' Locate and Interpolate in loops over the points, the
    // same arithmetic as add(); then their terms in order.
    double fxs[kChunk], fys[kChunk], d[kChunk];
    int base[kChunk], di[kChunk], dj[kChunk];
    for (int c = 0; c < count; ++c) {
      double gx = (x[near[c]] - ox) / h_ - 0.5, gy = (y[near[c]] - oy) / h_ - 0.5;
      gx = std::clamp(gx, 0.0, lx);
      gy = std::clamp(gy, 0.0, ly);
      const int i0 = std::min(static_cast<int>(gx), imax), j0 = std::min(static_cast<int>(gy), jmax);
      fxs[c] = gx - i0;
      fys[c] = gy - j0;
      base[c] = j0 * nx_ + i0;
      di[c] = std::min(i0 + 1, nx_ - 1) - i0;
      dj[c] = (std::min(j0 + 1, ny_ - 1) - j0) * nx_;
    }
    for (int c = 0; c < count; ++c) d[c] = InterpolateAt(base[c], di[c], dj[c], fxs[c], fys[c]);
    for (int c = 0; c < count; ++c) {
      if (far_[static_cast<size_t>(base[c])] || d[c] >= safe_) continue;
      sink(near[c], d[c] > f ? 1.0 / d[c] - ir : 1.0 / f - ir + (f - d[c]) / (f * f));
    }
  }
}

double SdfGrid::InversePenalty(const double* x, const double* y, int n) const {
  double pen = 0.0;
  ForEachTerm(x, y, n, [&](int, double term) { pen += term; });
  return pen;
}

void SdfGrid::InversePenaltyEach(const double* x, const double* y, int n, double* pen) const {
  ForEachTerm(x, y, n, [&](int k, double term) { pen[k] += term; });
}

}  // namespace mrsim::planners
