// Fuzz target: exact outline visibility (planners/outline_visibility.h) on
// shapes read from the input, checked cell by cell against the brute-force
// answer (tests/planners/outline_brute_force.h); a disagreement away from a
// tie traps. Coordinates are multiples of 1/8192 m and the cells 1/16 m from
// (-1, -1), so shared vertices, walls collinear with the vantage point and
// vantage points on a row of cell centres are common.
//
// Input: byte 0: number of discs (b % 4), bit 7 puts a NaN into the first
// segment (must end in PlannerError), bit 6 selects decimal cells (below);
// bytes 1, 2: nx, ny = 4 + b % 37; with bit 6, byte 3: cells of
// 0.01 (1 + b % 9) m from (-1.05, -0.95), and with bit 5 of byte 0 also the
// vantage point's y moved onto row (b / 16) % ny's cell centres, computed in
// floating point (so that the row's y relative to it is 0 only up to
// rounding); then little-endian int16 values v (v / 8192 m): the vantage
// point (2), the discs (3 each: centre, radius |v| / 8192 m), the segments
// (4 each, at most 64).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "planners/error.h"
#include "planners/outline_visibility.h"
#include "tests/planners/outline_brute_force.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using mrsim::planners::PlanarOutline;
  if (size < 7) return 0;
  const int n_discs = data[0] % 4;
  const bool nan = (data[0] & 0x80) != 0, decimal = (data[0] & 0x40) != 0, on_row = (data[0] & 0x20) != 0;
  mrsim::planners::MapLayout layout{Eigen::Vector2d(-1, -1), 1.0 / 16, 4 + data[1] % 37, 4 + data[2] % 37};
  std::size_t first = 3;
  if (decimal) {
    layout.origin_m = Eigen::Vector2d(-1.05, -0.95);
    layout.cell_m = 0.01 * (1 + data[3] % 9);
    first = 4;
  }
  std::vector<double> v;
  for (std::size_t k = first; k + 1 < size; k += 2)
    v.push_back(static_cast<std::int16_t>(data[k] | (data[k + 1] << 8)) / 8192.0);
  if (v.size() < 2) return 0;
  Eigen::Vector2d vantage(v[0], v[1]);
  if (decimal && on_row) vantage.y() = layout.origin_m.y() + ((data[3] / 16) % layout.ny + 0.5) * layout.cell_m;
  PlanarOutline o;
  std::size_t at = 2;
  for (int d = 0; d < n_discs && at + 3 <= v.size(); ++d, at += 3)
    o.discs.push_back({Eigen::Vector2d(v[at], v[at + 1]), std::abs(v[at + 2])});
  for (; at + 4 <= v.size() && o.segments.size() < 64; at += 4)
    o.segments.push_back({Eigen::Vector2d(v[at], v[at + 1]), Eigen::Vector2d(v[at + 2], v[at + 3])});
  if (nan && !o.segments.empty()) o.segments[0].b.x() = std::nan("");
  mrsim::planners::VisibilityMap m;
  try {
    mrsim::planners::ComputeOutlineVisibility(o, layout, vantage, &m);
  } catch (const mrsim::planners::PlannerError&) {
    return 0;
  }
  if (nan && !o.segments.empty()) {
    std::fprintf(stderr, "a NaN segment was accepted\n");
    std::abort();
  }
  for (int j = 0; j < layout.ny; ++j)
    for (int i = 0; i < layout.nx; ++i) {
      const Eigen::Vector2d p = layout.origin_m + layout.cell_m * Eigen::Vector2d(i + 0.5, j + 0.5);
      const int want = mrsim::planners::test::BruteForceVisible(o, p, vantage);
      if (want >= 0 && m.Visible(i, j) != (want == 1)) {
        std::fprintf(stderr, "cell (%d, %d) at (%.17g, %.17g) from (%.17g, %.17g): map %d, brute force %d\n", i, j,
                     p.x(), p.y(), vantage.x(), vantage.y(), m.Visible(i, j) ? 1 : 0, want);
        std::abort();
      }
    }
  return 0;
}
