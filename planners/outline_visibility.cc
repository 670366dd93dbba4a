#include "planners/outline_visibility.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "planners/error.h"

namespace mrsim::planners {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Everything below is in coordinates relative to the vantage point v, so a
// point p is hidden by a shape iff the segment [0, p] touches it. Row j of
// the grid is the line y = Y_j.

// Every shadow interval is widened by this much [m] on each side. Two
// segments sharing a vertex each end their shadow on the ray through it; in
// floating point the two ends can miss each other by rounding and let a cell
// centre lying exactly on that ray through (a leak into the middle of a
// shadow). Widening closes such gaps and makes a ray that touches a shape
// blocked, as FCL line of sight calls it; it is far below any cell size.
constexpr double kWiden = 1e-9;

// Input limits (ComputeOutlineVisibility's documentation): with them every
// relative coordinate and 1 / cell is finite, so no NaN reaches a cast.
constexpr double kMaxCoordinate = 1e9;  // [m]
constexpr double kMinCell = 1e-9;       // [m]

// Marks the cells of one row whose centre x' lies in [xlo, xhi] (widened by
// kWiden): +1 at the first, -1 after the last, in the row's difference array
// (nx + 1 entries). x0 is the x' of cell 0's centre.
inline void MarkRow(int* diff, int nx, double x0, double inv_h, double xlo, double xhi) {
  if (!(xlo <= xhi)) return;
  const double u0 = std::clamp((xlo - kWiden - x0) * inv_h, -1.0, static_cast<double>(nx));
  const double u1 = std::clamp((xhi + kWiden - x0) * inv_h, -1.0, static_cast<double>(nx));
  const int i0 = std::max(0, static_cast<int>(std::ceil(u0)));
  const int i1 = std::min(nx - 1, static_cast<int>(std::floor(u1)));
  if (i0 > i1) return;
  ++diff[i0];
  --diff[i1 + 1];
}

// The shadow of segment q(s) = a + s d, s in [0, 1], on the row y' = Y != 0:
// the points p = q / lambda, lambda in (0, 1], i.e. x' = Y q_x / q_y over the
// s with 0 < sign(Y) q_y(s) <= |Y|. That set of s is an interval and x'(s) is
// a Moebius map without a pole on it, so the shadow is the interval between
// the values at its ends; an end where q_y = 0 is open and x' runs to
// sign(q_x) infinity there (the segment reaches the line y' = 0 through v).
// The bound |Y| is widened by kWiden, as the x intervals are: a wall lying
// on the row itself hides the row's cells on it whatever the rounding, and
// at that end x' = q_x (q_y = Y up to the widening).
inline bool SegmentRow(double ax, double ay, double dx, double dy, double Y, double* xlo, double* xhi) {
  const double sg = Y > 0 ? 1.0 : -1.0;
  const double absY = std::abs(Y) + kWiden;
  const double f0 = sg * ay, f1 = sg * dy;  // sign(Y) q_y(s) = f0 + s f1
  double lo = 0, hi = 1;
  bool lo_open = false, hi_open = false, lo_row = false, hi_row = false;
  if (f1 == 0) {
    if (!(f0 > 0 && f0 <= absY)) return false;
  } else {
    const double sz = -f0 / f1, sy = (absY - f0) / f1;
    if (f1 > 0) {  // valid s: (sz, sy]
      if (sz >= 0) {
        lo = sz;
        lo_open = true;
      }
      if (sy < hi) {
        hi = sy;
        hi_row = true;
      }
    } else {  // valid s: [sy, sz)
      if (sy > lo) {
        lo = sy;
        lo_row = true;
      }
      if (sz <= 1) {
        hi = sz;
        hi_open = true;
      }
    }
    if (lo > hi || ((lo_open || hi_open) && lo >= hi)) return false;
  }
  auto at = [&](double s, bool open, bool on_row) {
    const double qx = ax + s * dx;
    if (on_row) return qx;
    if (!open) return Y * qx / (ay + s * dy);
    if (qx != 0) return qx > 0 ? kInf : -kInf;
    return Y * dx / dy;  // the segment passes through v: the limit is finite
  };
  const double x0 = at(lo, lo_open, lo_row), x1 = at(hi, hi_open, hi_row);
  *xlo = std::min(x0, x1);
  *xhi = std::max(x0, x1);
  return true;
}

// The shadow of segment a + s d on the row through v (Y = 0): the part of
// the line beyond the point where the segment crosses it.
inline bool SegmentRowThrough(double ax, double ay, double dx, double dy, double* xlo, double* xhi) {
  double near_lo, near_hi;  // x' range of the segment's points on the line
  if (dy != 0) {
    const double s = -ay / dy;
    if (s < 0 || s > 1) return false;
    near_lo = near_hi = ax + s * dx;
  } else {
    if (ay != 0) return false;
    near_lo = std::min(ax, ax + dx);
    near_hi = std::max(ax, ax + dx);
  }
  if (near_lo > 0) {
    *xlo = near_lo;
    *xhi = kInf;
  } else if (near_hi < 0) {
    *xlo = -kInf;
    *xhi = near_hi;
  } else {  // through v: every ray along the line touches it
    *xlo = -kInf;
    *xhi = kInf;
  }
  return true;
}

// Whether the segment from v (the origin) to (x, y) touches the disc of
// centre c and radius r.
inline bool DiscHides(const Eigen::Vector2d& c, double r, double x, double y) {
  const double p2 = x * x + y * y;
  const double t = p2 > 0 ? std::clamp((c.x() * x + c.y() * y) / p2, 0.0, 1.0) : 0.0;
  const double ex = t * x - c.x(), ey = t * y - c.y();
  return ex * ex + ey * ey <= r * r;
}

// Whether every coordinate of p lies in [-kMaxCoordinate, kMaxCoordinate]
// (false for NaN).
inline bool InRange(const Eigen::Vector2d& p) { return (p.array().abs() <= kMaxCoordinate).all(); }

void CheckInput(const PlanarOutline& outline, const MapLayout& layout, const Eigen::Vector2d& v) {
  const std::string range = " within " + std::to_string(static_cast<long long>(kMaxCoordinate)) + " m of the origin";
  if (!InRange(v)) throw PlannerError("ComputeOutlineVisibility: the vantage point must be finite and" + range);
  if (!(layout.cell_m >= kMinCell) || !(layout.cell_m <= kMaxCoordinate) || !InRange(layout.origin_m))
    throw PlannerError("ComputeOutlineVisibility: the layout needs an origin" + range +
                       " and a cell size of at least 1e-9 m");
  if (layout.nx <= 0 || layout.ny <= 0)
    throw PlannerError("ComputeOutlineVisibility: the layout has no cells (" + std::to_string(layout.nx) + " x " +
                       std::to_string(layout.ny) + ")");
  if (!InRange(layout.origin_m + layout.cell_m * Eigen::Vector2d(layout.nx, layout.ny)))
    throw PlannerError("ComputeOutlineVisibility: the layout must lie" + range);
  for (size_t k = 0; k < outline.segments.size(); ++k)
    if (!InRange(outline.segments[k].a) || !InRange(outline.segments[k].b))
      throw PlannerError("ComputeOutlineVisibility: segment " + std::to_string(k) + " must be finite and" + range);
  for (size_t k = 0; k < outline.discs.size(); ++k)
    if (!InRange(outline.discs[k].center) || !(outline.discs[k].radius_m >= 0) ||
        !(outline.discs[k].radius_m <= kMaxCoordinate))
      throw PlannerError("ComputeOutlineVisibility: disc " + std::to_string(k) + " needs a centre" + range +
                         " and a radius in [0, " + std::to_string(static_cast<long long>(kMaxCoordinate)) + "] m");
}

}  // namespace

void ComputeOutlineVisibility(const PlanarOutline& outline, const MapLayout& layout, const Eigen::Vector2d& vantage_m,
                              VisibilityMap* out) {
  CheckInput(outline, layout, vantage_m);
  const int nx = layout.nx, ny = layout.ny;
  const double h = layout.cell_m, inv_h = 1.0 / h;
  out->origin_m = layout.origin_m;
  out->cell_m = h;
  out->nx = nx;
  out->ny = ny;
  out->vantage_m = vantage_m;
  out->rho_m.clear();
  out->refined.clear();
  const size_t stride = static_cast<size_t>(nx) + 1;
  out->work.assign(stride * static_cast<size_t>(ny), 0);
  int* const diff = out->work.data();
  // Cell centres relative to v: x'_i = x0 + i h, y'_j = y0 + j h.
  const double x0 = layout.origin_m.x() + 0.5 * h - vantage_m.x();
  const double y0 = layout.origin_m.y() + 0.5 * h - vantage_m.y();
  // A row whose y' is 0 up to rounding (v on a row of cell centres, given
  // in decimals) is the row through v: y' = 0 exactly there, so that it is
  // handled as such, not by divisions by a q_y of the rounding's size.
  const double y_eps =
      std::min(0.25 * h, 1e-12 * (std::abs(layout.origin_m.y()) + std::abs(vantage_m.y()) + (ny + 1) * h));
  auto row_y = [&](int j) {
    const double y = y0 + j * h;
    return std::abs(y) <= y_eps ? 0.0 : y;
  };
  const double x_first = x0, x_last = x0 + (nx - 1) * h;
  // Rows j with y'_j >= y (first) and y'_j <= y (last), one row wider than
  // that so that rounding never drops a row a vertex lies on; the interval
  // of each row is then decided exactly.
  auto first_row_at_or_above = [&](double y) {
    return static_cast<int>(std::clamp(std::ceil((y - y0) * inv_h) - 1, 0.0, static_cast<double>(ny)));
  };
  auto last_row_at_or_below = [&](double y) {
    return static_cast<int>(std::clamp(std::floor((y - y0) * inv_h) + 1, -1.0, static_cast<double>(ny - 1)));
  };
  auto mark = [&](int j, double xlo, double xhi) {
    MarkRow(diff + static_cast<size_t>(j) * stride, nx, x0, inv_h, xlo, xhi);
  };
  // The row through v, if v lies on a row of cell centres (at most one row
  // is within y_eps of it).
  int j_through = -1;
  for (int j = first_row_at_or_above(0.0), j_end = std::min(j + 2, ny - 1); j <= j_end && j_through < 0; ++j)
    if (row_y(j) == 0) j_through = j;
  const size_t cells = static_cast<size_t>(nx) * ny;

  for (const auto& s : outline.segments) {
    const double ax = s.a.x() - vantage_m.x(), ay = s.a.y() - vantage_m.y();
    const double dx = s.b.x() - s.a.x(), dy = s.b.y() - s.a.y();
    if (dx == 0 && dy == 0) continue;  // a point hides no ray of positive measure
    {  // v on the segment (within the widening): every ray touches it
      const double t = std::clamp(-(ax * dx + ay * dy) / (dx * dx + dy * dy), 0.0, 1.0);
      if (std::hypot(ax + t * dx, ay + t * dy) <= kWiden) {
        out->visible.assign(cells, 0);
        return;
      }
    }
    const double ymin = std::min(ay, ay + dy), ymax = std::max(ay, ay + dy);
    double xlo, xhi;
    if (ymax > 0)  // rows above v
      for (int j = first_row_at_or_above(std::max(ymin, 0.0)); j < ny; ++j) {
        const double Y = row_y(j);
        if (Y <= 0) continue;
        if (SegmentRow(ax, ay, dx, dy, Y, &xlo, &xhi)) mark(j, xlo, xhi);
      }
    if (ymin < 0)  // rows below v
      for (int j = last_row_at_or_below(std::min(ymax, 0.0)); j >= 0; --j) {
        const double Y = row_y(j);
        if (Y >= 0) continue;
        if (SegmentRow(ax, ay, dx, dy, Y, &xlo, &xhi)) mark(j, xlo, xhi);
      }
    if (j_through >= 0 && ymin <= 0 && ymax >= 0 && SegmentRowThrough(ax, ay, dx, dy, &xlo, &xhi))
      mark(j_through, xlo, xhi);
  }

  for (const auto& disc : outline.discs) {
    const double r = disc.radius_m;
    if (r == 0) continue;
    const Eigen::Vector2d c = disc.center - vantage_m;
    const double d2 = c.squaredNorm();
    if (d2 <= r * r) {  // v inside or on the disc: every ray touches it
      out->visible.assign(cells, 0);
      return;
    }
    const double d = std::sqrt(d2);
    const double L = std::sqrt(d2 - r * r);  // distance from v to the tangent points
    // Tangent directions: c / d turned by +-alpha, sin(alpha) = r / d.
    const double ca = L / d, sa = r / d;
    const Eigen::Vector2d u = c / d;
    const Eigen::Vector2d up(ca * u.x() - sa * u.y(), sa * u.x() + ca * u.y());
    const Eigen::Vector2d um(ca * u.x() + sa * u.y(), -sa * u.x() + ca * u.y());
    // The shadow is convex: the disc and the wedge between the tangent rays
    // beyond it. It reaches y' = +-infinity iff a tangent direction points
    // that way (the rows are then decided one by one).
    const double ylo = (up.y() < 0 || um.y() < 0) ? -kInf : c.y() - r;
    const double yhi = (up.y() > 0 || um.y() > 0) ? kInf : c.y() + r;
    const double tol = 1e-9 * d;
    const int j_end = last_row_at_or_below(yhi);
    for (int j = first_row_at_or_above(ylo); j <= j_end; ++j) {
      const double Y = row_y(j);
      // Within the row's cell centres [x_first, x_last] the shadow is one
      // interval. Its ends are where the row crosses the shadow's boundary
      // (on a tangent ray beyond its tangent point or on the arc facing v)
      // or the row's own ends if they lie in the shadow. The shadow holds
      // the whole disc, so the interval runs between the extreme points
      // where the row meets the tangent rays or the circle, and the row's
      // ends in the shadow. (An end is tested directly, as an angle test of
      // the directions +-x against the wedge fails in rounding when a
      // tangent ray runs along the row.)
      double lo = kInf, hi = -kInf;
      for (const double x : {x_first, x_last})
        if (DiscHides(c, r, x, Y)) {
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
      for (const Eigen::Vector2d* t : {&up, &um}) {
        if (t->y() == 0) continue;
        const double along = Y / t->y();
        if (along >= L - tol) {
          const double x = along * t->x();
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
      }
      const double dyc = Y - c.y();
      if (dyc * dyc <= r * r) {
        const double w = std::sqrt(r * r - dyc * dyc);
        lo = std::min(lo, c.x() - w);
        hi = std::max(hi, c.x() + w);
      }
      if (lo > hi) continue;
      mark(j, lo, hi);
    }
  }

  out->visible.resize(cells);
  for (int j = 0; j < ny; ++j) {
    const int* row = diff + static_cast<size_t>(j) * stride;
    std::uint8_t* vis = out->visible.data() + static_cast<size_t>(j) * nx;
    int covered = 0;
    for (int i = 0; i < nx; ++i) {
      covered += row[i];
      vis[i] = covered == 0 ? 1 : 0;
    }
  }
}

VisibilityMap ComputeOutlineVisibility(const PlanarOutline& outline, const MapLayout& layout,
                                       const Eigen::Vector2d& vantage_m) {
  VisibilityMap m;
  ComputeOutlineVisibility(outline, layout, vantage_m, &m);
  return m;
}

}  // namespace mrsim::planners
