#include "planners/grid_path.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <string>

#include "planners/error.h"

namespace mrsim::planners {

GridPath GridShortestPath(const ClearanceField& field, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                          const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell_m, double margin_m,
                          bool shortcut) {
  if (!(cell_m > 0) || !std::isfinite(cell_m) || !lo.allFinite() || !hi.allFinite() || !a.allFinite() ||
      !b.allFinite() || !(hi.array() > lo.array()).all())
    throw PlannerError("grid path: expected finite points, a box with hi > lo and a cell > 0");
  const double cells = std::ceil((hi.x() - lo.x()) / cell_m) * std::ceil((hi.y() - lo.y()) / cell_m);
  if (cells > 4e7) throw PlannerError("grid path: more than 4e7 cells (" + std::to_string(cells) + ")");
  const int nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_m)));
  const int ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_m)));
  auto centre = [&](int i, int j) { return Eigen::Vector2d(lo.x() + (i + 0.5) * cell_m, lo.y() + (j + 0.5) * cell_m); };
  std::vector<std::uint8_t> free(static_cast<size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector2d c = centre(i, j);
      free[static_cast<size_t>(j) * nx + i] = field.Margin(c.x(), c.y()) >= margin_m;
    }
  auto is_free = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < nx && j < ny && free[static_cast<size_t>(j) * nx + i];
  };
  auto cell_of = [&](const Eigen::Vector2d& p, int* i, int* j) {
    *i = static_cast<int>(std::floor((p.x() - lo.x()) / cell_m));
    *j = static_cast<int>(std::floor((p.y() - lo.y()) / cell_m));
    return is_free(*i, *j);
  };
  GridPath out;
  int ai, aj, bi, bj;
  if (!cell_of(a, &ai, &aj) || !cell_of(b, &bi, &bj)) return out;
  struct Move {
    int di, dj;
    double len;
  };
  std::vector<Move> moves;
  for (int di = -2; di <= 2; ++di)
    for (int dj = -2; dj <= 2; ++dj) {
      const int m = std::max(std::abs(di), std::abs(dj));
      if (m == 0 || (m == 2 && std::abs(di) != 1 && std::abs(dj) != 1)) continue;
      moves.push_back({di, dj, cell_m * std::hypot(di, dj)});
    }
  auto passable = [&](int i, int j, const Move& mv) {
    if (!is_free(i + mv.di, j + mv.dj)) return false;
    const int adi = std::abs(mv.di), adj = std::abs(mv.dj);
    const int si = (mv.di > 0) - (mv.di < 0), sj = (mv.dj > 0) - (mv.dj < 0);
    if (adi == 1 && adj == 1) return is_free(i + si, j) && is_free(i, j + sj);
    if (adi == 2) return is_free(i + si, j) && is_free(i + si, j + sj);
    if (adj == 2) return is_free(i, j + sj) && is_free(i + si, j + sj);
    return true;
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(free.size(), inf);
  std::vector<int> parent(free.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const int src = aj * nx + ai, dst = bj * nx + bi;
  dist[static_cast<size_t>(src)] = 0.0;
  open.push({0.0, src});
  while (!open.empty()) {
    const auto [d, c] = open.top();
    open.pop();
    if (d > dist[static_cast<size_t>(c)]) continue;
    if (c == dst) break;
    const int i = c % nx, j = c / nx;
    for (const Move& mv : moves) {
      if (!passable(i, j, mv)) continue;
      const int n = (j + mv.dj) * nx + (i + mv.di);
      const double nd = d + mv.len;
      if (nd < dist[static_cast<size_t>(n)]) {
        dist[static_cast<size_t>(n)] = nd;
        parent[static_cast<size_t>(n)] = c;
        open.push({nd, n});
      }
    }
  }
  if (!std::isfinite(dist[static_cast<size_t>(dst)])) return out;
  std::vector<Eigen::Vector2d> pts{b};
  for (int c = dst; c >= 0; c = parent[static_cast<size_t>(c)]) pts.push_back(centre(c % nx, c / nx));
  pts.push_back(a);
  std::reverse(pts.begin(), pts.end());
  if (shortcut) {
    auto clear = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
      const int steps = std::max(1, static_cast<int>(std::ceil((q - p).norm() / (0.5 * cell_m))));
      for (int s = 1; s < steps; ++s) {
        const Eigen::Vector2d x = p + (q - p) * (static_cast<double>(s) / steps);
        if (field.Margin(x.x(), x.y()) < margin_m) return false;
      }
      return true;
    };
    std::vector<Eigen::Vector2d> pulled{pts.front()};
    size_t at = 0;
    while (at + 1 < pts.size()) {
      size_t next = at + 1;
      while (next + 1 < pts.size() && clear(pts[at], pts[next + 1])) ++next;
      pulled.push_back(pts[next]);
      at = next;
    }
    pts = std::move(pulled);
  }
  out.points = std::move(pts);
  for (size_t k = 1; k < out.points.size(); ++k) out.length_m += (out.points[k] - out.points[k - 1]).norm();
  return out;
}

}  // namespace mrsim::planners
