#include "sim/visibility_reference.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace mrsim::sim {

std::vector<std::uint8_t> ExactVisibility(const Geometry& geometry, const planners::SdfGrid& grid,
                                          const Eigen::Vector2d& vantage_m, double z_m) {
  return ExactVisibility(geometry, planners::LayoutOf(grid), vantage_m, z_m);
}

std::vector<std::uint8_t> ExactVisibility(const Geometry& geometry, const planners::MapLayout& layout,
                                          const Eigen::Vector2d& vantage_m, double z_m) {
  if (!vantage_m.allFinite() || !std::isfinite(z_m)) throw SimError("ExactVisibility: vantage point is not finite");
  const int nx = layout.nx, ny = layout.ny;
  const double h = layout.cell_m;
  const Eigen::Vector2d o = layout.origin_m;
  const Eigen::Vector3d p_WV(vantage_m.x(), vantage_m.y(), z_m);
  std::vector<std::uint8_t> visible(static_cast<size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector3d p_WC(o.x() + (i + 0.5) * h, o.y() + (j + 0.5) * h, z_m);
      visible[static_cast<size_t>(j) * nx + i] = geometry.LineOfSight(p_WC, p_WV) ? 1 : 0;
    }
  return visible;
}

VisibilityAgreement& VisibilityAgreement::operator+=(const VisibilityAgreement& o) {
  cells += o.cells;
  agree += o.agree;
  disagree += o.disagree;
  false_visible += o.false_visible;
  off_boundary += o.off_boundary;
  max_boundary_distance = std::max(max_boundary_distance, o.max_boundary_distance);
  return *this;
}

namespace {
constexpr int kMaxRing = 32;
}  // namespace

VisibilityAgreement CompareVisibility(std::span<const std::uint8_t> exact, std::span<const std::uint8_t> approx,
                                      int nx, int ny) {
  const size_t n = static_cast<size_t>(nx) * ny;
  if (nx <= 0 || ny <= 0 || exact.size() != n || approx.size() != n)
    throw SimError("CompareVisibility: maps must both have " + std::to_string(nx) + " x " + std::to_string(ny) +
                   " cells (got " + std::to_string(exact.size()) + " and " + std::to_string(approx.size()) + ")");
  VisibilityAgreement r;
  r.cells = static_cast<long>(n);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const size_t k = static_cast<size_t>(j) * nx + i;
      if ((exact[k] != 0) == (approx[k] != 0)) {
        ++r.agree;
        continue;
      }
      ++r.disagree;
      if (approx[k] != 0) ++r.false_visible;
      // Distance to the nearest cell of the other exact value, ring by ring.
      int dist = kMaxRing + 1;
      for (int ring = 1; ring <= kMaxRing && dist > kMaxRing; ++ring)
        for (int dj = -ring; dj <= ring && dist > kMaxRing; ++dj)
          for (int di = -ring; di <= ring; ++di) {
            if (std::max(std::abs(di), std::abs(dj)) != ring) continue;
            const int ii = i + di, jj = j + dj;
            if (ii < 0 || jj < 0 || ii >= nx || jj >= ny) continue;
            if ((exact[static_cast<size_t>(jj) * nx + ii] != 0) != (exact[k] != 0)) {
              dist = ring;
              break;
            }
          }
      if (dist > 1) ++r.off_boundary;
      r.max_boundary_distance = std::max(r.max_boundary_distance, dist);
    }
  return r;
}

}  // namespace mrsim::sim
