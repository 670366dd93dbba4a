#include "planners/visibility.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "planners/error.h"

namespace mrsim::planners {

bool VisibilityMap::VisibleAt(const Eigen::Vector2d& p_m) const {
  const int i = std::clamp(static_cast<int>(std::floor((p_m.x() - origin_m.x()) / cell_m)), 0, nx - 1);
  const int j = std::clamp(static_cast<int>(std::floor((p_m.y() - origin_m.y()) / cell_m)), 0, ny - 1);
  return Visible(i, j);
}

namespace {

// The sweep of Algorithm 1 in index coordinates: cell (i, j) sits at (i, j),
// the vantage point at (a, b). A cell's upwind point x'_v is where the ray
// from the cell towards the vantage point crosses the next grid line (a
// column when |dx| >= |dy|, a row otherwise); it lies between two cells one
// step closer to the vantage point, whose rho_h is interpolated linearly.
// Within one step of the vantage point the ray reaches x_o first and
// x'_v = x_o (Algorithm 1 line 2: rho(x_o) = varrho(x_o)).
class Sweep {
 public:
  Sweep(const double* phi, double* rho, int nx, int ny, double a, double b, double rho_o, double band)
      : phi_(phi), rho_(rho), nx_(nx), ny_(ny), a_(a), b_(b), rho_o_(std::clamp(rho_o, -band, band)), band_(band) {}

  // (2.14) at cell (i, j); its upwind neighbours must be done.
  void Update(int i, int j) const {
    const double dx = i - a_, dy = j - b_;
    const double adx = std::abs(dx), ady = std::abs(dy);
    double prev;
    if (adx >= ady) {
      if (adx < 1) {
        prev = rho_o_;
      } else {
        const int i1 = dx > 0 ? i - 1 : i + 1;
        const double t = ady / adx;  // where the ray crosses column i1, in rows from j
        const double r1 = rho_[j * nx_ + i1];
        const int j2 = dy > 0 ? j - 1 : j + 1;
        prev = (t > 0 && j2 >= 0 && j2 < ny_) ? r1 + t * (rho_[j2 * nx_ + i1] - r1) : r1;
      }
    } else {
      if (ady < 1) {
        prev = rho_o_;
      } else {
        const int j1 = dy > 0 ? j - 1 : j + 1;
        const double t = adx / ady;
        const double r1 = rho_[j1 * nx_ + i];
        const int i2 = dx > 0 ? i - 1 : i + 1;
        prev = (t > 0 && i2 >= 0 && i2 < nx_) ? r1 + t * (rho_[j1 * nx_ + i2] - r1) : r1;
      }
    }
    const int k = j * nx_ + i;
    rho_[k] = std::min(prev, std::clamp(phi_[k], -band_, band_));
  }

  // Column i, rows outward from b (up first, then down): in-column
  // neighbours come before the cells that read them.
  void Column(int i) const {
    for (int j = row_up_; j < ny_; ++j) Update(i, j);
    for (int j = row_up_ - 1; j >= 0; --j) Update(i, j);
  }

  void Run() {
    row_up_ = std::clamp(static_cast<int>(std::ceil(b_)), 0, ny_);
    // The columns within one step of the vantage point (|i - a| < 1) read
    // each other across x = a: sweep them together, row by row.
    const int s_lo = std::max(0, static_cast<int>(std::floor(a_ - 1)) + 1);
    const int s_hi = std::min(nx_ - 1, static_cast<int>(std::ceil(a_ + 1)) - 1);
    for (int j = row_up_; j < ny_; ++j)
      for (int i = s_lo; i <= s_hi; ++i) Update(i, j);
    for (int j = row_up_ - 1; j >= 0; --j)
      for (int i = s_lo; i <= s_hi; ++i) Update(i, j);
    // Then outward column by column on either side.
    for (int i = s_hi + 1; i < nx_; ++i) Column(i);
    for (int i = s_lo - 1; i >= 0; --i) Column(i);
  }

 private:
  const double* phi_;
  double* rho_;
  int nx_, ny_;
  double a_, b_, rho_o_, band_;
  int row_up_ = 0;
};

// The edge refinement (docs/visibility.md, decision "exact shadow
// edges"): cells at the sweep's visible/hidden transitions are re-decided by
// marching the segment to the vantage point through the free space that the
// samples certify. The samples are exact signed distances at the cell
// centres c, so each open disc B(c, varrho(c)) with varrho(c) > 0 is free;
// the segment is called clear iff the discs of the 4 x 4 samples around each
// point reached cover it (equivalently the Lipschitz lower bound
// L(p) = max_c (varrho(c) - |p - c|) <= varrho(p) stays > 0 on it). That is
// exact at a convex corner (a sample in the corner's Voronoi region has the
// corner on its circle), which the bilinear interpolant rounds by up to a
// third of a cell. Each step goes to the farthest exit of the ray from a disc
// containing the current point, so a ray grazing a corner crosses the
// corner's disc in one step. Index coordinates (centres at integers),
// distances in cells.
class EdgeTracer {
 public:
  EdgeTracer(const double* phi, int nx, int ny, double inv_h, double a, double b)
      : phi_(phi), nx_(nx), ny_(ny), inv_h_(inv_h), a_(a), b_(b) {}

  bool Inside(int k) const { return phi_[k] < 0; }

  // Decides the cells `next()` hands out (-1: none left) and calls
  // done(k, clear) for each, clear = 1 iff the segment cell k -> vantage
  // point is covered. kLanes rays are marched together, one step each in
  // turn, so that their (latency-bound) steps overlap; a lane whose ray ends
  // takes the next cell at once. Each ray's steps are those of marching it
  // alone, so the decisions do not depend on the lanes.
  static constexpr int kLanes = 8;
  template <class Next, class Done>
  void Run(Next next, Done done) const {
    double x0[kLanes], y0[kLanes], ux[kLanes], uy[kLanes], len[kLanes], t[kLanes], step[kLanes], px[kLanes],
        py[kLanes];
    int cell[kLanes];
    int live = 0;
    // Lanes 0 .. live-1 march; a finished lane is refilled or swapped with the last.
    auto fill = [&](int l) {
      for (int k; (k = next()) >= 0;) {
        x0[l] = k % nx_;
        y0[l] = k / nx_;
        const double dx = a_ - x0[l], dy = b_ - y0[l];
        len[l] = std::sqrt(dx * dx + dy * dy);
        if (!(len[l] > 0)) {  // the cell at the vantage point: clear unless inside
          done(k, static_cast<std::uint8_t>(!Inside(k)));
          continue;
        }
        cell[l] = k;
        t[l] = 0;
        ux[l] = dx / len[l];
        uy[l] = dy / len[l];
        return true;
      }
      return false;
    };
    while (live < kLanes && fill(live)) ++live;
    while (live > 0) {
      // The nearest sample's exit for every lane, without a branch.
      for (int l = 0; l < live; ++l) {
        px[l] = x0[l] + t[l] * ux[l];
        py[l] = y0[l] + t[l] * uy[l];
        step[l] = NearestExit(px[l], py[l], ux[l], uy[l]);
      }
      for (int l = 0; l < live; ++l) {
        if (step[l] < kFar) step[l] = std::max(step[l], WindowExit(px[l], py[l], ux[l], uy[l]));
        t[l] += step[l];
      }
      for (int l = 0; l < live;) {
        if (!(step[l] < kHit || t[l] >= len[l])) {
          ++l;
          continue;
        }
        done(cell[l], static_cast<std::uint8_t>(step[l] >= kHit));
        if (fill(l)) {
          ++l;
          continue;
        }
        --live;  // no cell left: move the last lane here
        if (l < live) {
          x0[l] = x0[live];
          y0[l] = y0[live];
          ux[l] = ux[live];
          uy[l] = uy[live];
          len[l] = len[live];
          t[l] = t[live];
          step[l] = step[live];
          cell[l] = cell[live];
        }
      }
    }
  }

 private:
  // How far the ray p + s (ux, uy) runs inside the disc of radius r around
  // the sample c, w = p - c; -inf if p is not inside it.
  double Exit(double wx, double wy, double r, double ux, double uy) const {
    const double b = wx * ux + wy * uy, q = wx * wx + wy * wy - r * r;
    return q < 0 && r > 0 ? std::sqrt(b * b - q) - b : -std::numeric_limits<double>::infinity();
  }

  // The exit from the nearest sample's disc. x, y >= -0.5 on the segment:
  // truncating x + 0.5 rounds.
  double NearestExit(double x, double y, double ux, double uy) const {
    const int i = std::min(static_cast<int>(x + 0.5), nx_ - 1);
    const int j = std::min(static_cast<int>(y + 0.5), ny_ - 1);
    return Exit(x - i, y - j, phi_[j * nx_ + i] * inv_h_, ux, uy);
  }

  // The farthest exit over the 4 x 4 samples around (x, y); inside the grid
  // one row of four at a time.
  double WindowExit(double x, double y, double ux, double uy) const {
    const int i0 = static_cast<int>(std::floor(x)) - 1, j0 = static_cast<int>(std::floor(y)) - 1;
    double best = -std::numeric_limits<double>::infinity();
    if (i0 >= 0 && j0 >= 0 && i0 + 3 < nx_ && j0 + 3 < ny_) {
      using A4 = Eigen::Array4d;
      const A4 wx = x - (i0 + A4(0, 1, 2, 3));
      const A4 wx2 = wx.square(), bx = wx * ux;
      for (int j = j0; j < j0 + 4; ++j) {
        const A4 r = Eigen::Map<const A4>(phi_ + static_cast<size_t>(j) * nx_ + i0) * inv_h_;
        const double wy = y - j;
        const A4 b = bx + wy * uy, q = wx2 + wy * wy - r * r;
        const A4 exit = (b.square() - q).max(0.0).sqrt() - b;
        best = std::max(best, ((q < 0) && (r > 0)).select(exit, -std::numeric_limits<double>::infinity()).maxCoeff());
      }
      return best;
    }
    for (int j = std::max(j0, 0); j <= std::min(j0 + 3, ny_ - 1); ++j)
      for (int i = std::max(i0, 0); i <= std::min(i0 + 3, nx_ - 1); ++i)
        best = std::max(best, Exit(x - i, y - j, phi_[j * nx_ + i] * inv_h_, ux, uy));
    return best;
  }

  static constexpr double kFar = 1.0;   // [cells] a longer step from the nearest disc is taken as is
  static constexpr double kHit = 1e-3;  // [cells] a shorter step counts as blocked
  const double* phi_;
  int nx_, ny_;
  double inv_h_, a_, b_;
};

// Re-decides the cells on either side of every transition of `visible` by
// EdgeTracer; a cell that changes brings its 8 neighbours in, so an edge the
// sweep put several cells off is followed to where the tracer puts it.
void RefineEdges(const EdgeTracer& tracer, int nx, int ny, VisibilityMap* m) {
  std::vector<std::uint8_t>& vis = m->visible;
  std::vector<std::uint8_t>& queued = m->refined;
  std::vector<int>& stack = m->work;
  queued.assign(vis.size(), 0);
  stack.clear();
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int k = j * nx + i;
      if (tracer.Inside(k)) continue;
      auto differs = [&](int q) { return vis[q] != vis[k] && !tracer.Inside(q); };
      const bool edge = (i + 1 < nx && differs(k + 1)) || (i > 0 && differs(k - 1)) ||
                        (j + 1 < ny && differs(k + nx)) || (j > 0 && differs(k - nx));
      if (edge) {
        queued[k] = 1;
        stack.push_back(k);
      }
    }
  // A cell that changes brings its neighbours onto the stack; which cells
  // are traced, and so the map, does not depend on the order they come in.
  auto next = [&]() {
    if (stack.empty()) return -1;
    const int k = stack.back();
    stack.pop_back();
    return k;
  };
  auto done = [&](int k, std::uint8_t clear) {
    if (clear == vis[k]) return;
    vis[k] = clear;
    m->rho_m[k] = clear ? 0.0 : -1e-3 * m->cell_m;  // on a shadow edge
    const int i = k % nx, j = k / nx;
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int ii = i + di, jj = j + dj;
        if (ii < 0 || jj < 0 || ii >= nx || jj >= ny || queued[jj * nx + ii]) continue;
        queued[jj * nx + ii] = 1;
        stack.push_back(jj * nx + ii);
      }
  };
  tracer.Run(next, done);
}

}  // namespace

void ComputeVisibility(const SdfGrid& sdf, const Eigen::Vector2d& vantage_m, VisibilityMap* out,
                       const VisibilityOptions& options) {
  if (!(options.band_cells > 0)) throw PlannerError("ComputeVisibility: band_cells must be > 0 (infinity: no truncation)");
  const double h = sdf.cell();
  const Eigen::Vector2d lo = sdf.origin();
  const Eigen::Vector2d hi = lo + h * Eigen::Vector2d(sdf.nx(), sdf.ny());
  if (!vantage_m.allFinite() || (vantage_m.array() < lo.array()).any() || (vantage_m.array() > hi.array()).any())
    throw PlannerError("ComputeVisibility: vantage point (" + std::to_string(vantage_m.x()) + ", " +
                       std::to_string(vantage_m.y()) + ") must be finite and inside the grid [" +
                       std::to_string(lo.x()) + ", " + std::to_string(hi.x()) + "] x [" + std::to_string(lo.y()) +
                       ", " + std::to_string(hi.y()) + "]");
  VisibilityMap& m = *out;
  m.origin_m = lo;
  m.cell_m = h;
  m.nx = sdf.nx();
  m.ny = sdf.ny();
  m.vantage_m = vantage_m;
  const size_t n = static_cast<size_t>(m.nx) * m.ny;
  m.rho_m.resize(n);
  m.visible.resize(n);
  const double a = (vantage_m.x() - lo.x()) / h - 0.5;
  const double b = (vantage_m.y() - lo.y()) / h - 0.5;
  Sweep sweep(sdf.values().data(), m.rho_m.data(), m.nx, m.ny, a, b, sdf.Distance(vantage_m.x(), vantage_m.y()),
              options.band_cells * h);
  sweep.Run();
  for (size_t k = 0; k < n; ++k) m.visible[k] = m.rho_m[k] >= 0 ? 1 : 0;
  if (options.refine_edges)
    RefineEdges(EdgeTracer(sdf.values().data(), m.nx, m.ny, 1 / h, a, b), m.nx, m.ny, &m);
  else
    m.refined.assign(n, 0);
}

VisibilityMap ComputeVisibility(const SdfGrid& sdf, const Eigen::Vector2d& vantage_m,
                                const VisibilityOptions& options) {
  VisibilityMap m;
  ComputeVisibility(sdf, vantage_m, &m, options);
  return m;
}

void CommonVisibility(std::span<const VisibilityMap> maps, std::span<const std::uint8_t> alive,
                      std::vector<std::uint8_t>* out) {
  if (alive.size() != maps.size())
    throw PlannerError("CommonVisibility: " + std::to_string(maps.size()) + " maps but " +
                       std::to_string(alive.size()) + " alive flags");
  if (maps.empty()) throw PlannerError("CommonVisibility: needs at least one map for the grid layout");
  const int nx = maps[0].nx, ny = maps[0].ny;
  for (const auto& m : maps)
    if (m.nx != nx || m.ny != ny || m.visible.size() != static_cast<size_t>(nx) * ny)
      throw PlannerError("CommonVisibility: maps of different sizes (" + std::to_string(nx) + "x" +
                         std::to_string(ny) + " and " + std::to_string(m.nx) + "x" + std::to_string(m.ny) + ")");
  const size_t n = static_cast<size_t>(nx) * ny;
  out->assign(n, 0);
  std::uint8_t* e = out->data();
  // (2.15): rho_e = 0 iff rho_j < 0 for every live threat j.
  for (size_t j = 0; j < maps.size(); ++j) {
    if (!alive[j]) continue;
    const std::uint8_t* v = maps[j].visible.data();
    for (size_t k = 0; k < n; ++k) e[k] |= v[k];
  }
}

std::vector<std::uint8_t> CommonVisibility(std::span<const VisibilityMap> maps, std::span<const std::uint8_t> alive) {
  std::vector<std::uint8_t> out;
  CommonVisibility(maps, alive, &out);
  return out;
}

}  // namespace mrsim::planners
