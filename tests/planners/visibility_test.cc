#include "planners/visibility.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "planners/error.h"

namespace mrsim::planners {
namespace {

using Eigen::Vector2d;

// The thesis's scheme without truncation or edge refinement: rho_h is
// (2.14) itself.
VisibilityOptions Untruncated() {
  VisibilityOptions o;
  o.band_cells = std::numeric_limits<double>::infinity();
  o.refine_edges = false;
  return o;
}

struct Disc {
  Vector2d c;
  double r;
  double Sdf(const Vector2d& p) const { return (p - c).norm() - r; }
  // Closed form of (2.12): min over the segment a-b of |p - c| - r is the
  // distance from c to the segment minus r.
  double RhoExact(const Vector2d& a, const Vector2d& b) const {
    const Vector2d d = b - a;
    const double t = d.squaredNorm() > 0 ? std::clamp((c - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    return (a + t * d - c).norm() - r;
  }
  bool Blocks(const Vector2d& a, const Vector2d& b) const { return RhoExact(a, b) < 0; }
};

struct Box {
  Vector2d lo, hi;
  double Sdf(const Vector2d& p) const {
    const Vector2d c = 0.5 * (lo + hi), e = 0.5 * (hi - lo);
    const Vector2d q = (p - c).cwiseAbs() - e;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  }
  // Slab test: does the segment a-b meet the closed box?
  bool Blocks(const Vector2d& a, const Vector2d& b) const {
    double t0 = 0, t1 = 1;
    const Vector2d d = b - a;
    for (int k = 0; k < 2; ++k) {
      if (std::abs(d[k]) < 1e-300) {
        if (a[k] < lo[k] || a[k] > hi[k]) return false;
        continue;
      }
      double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return false;
    }
    return true;
  }
};

using SdfFn = std::function<double(const Vector2d&)>;
using BlockFn = std::function<bool(const Vector2d&, const Vector2d&)>;

SdfGrid Grid(const SdfFn& sdf, double h, Vector2d lo = {-1, -1}, Vector2d hi = {1, 1}) {
  return SdfGrid::Sample([&](double x, double y) { return sdf({x, y}); }, lo, hi, h, 0.06);  // the safe distance is not used by visibility
}

Vector2d Centre(const VisibilityMap& m, int i, int j) {
  return m.origin_m + m.cell_m * Vector2d(i + 0.5, j + 0.5);
}

// The exact map: cell centre to vantage point, segment against the shapes.
std::vector<std::uint8_t> Exact(const VisibilityMap& m, const BlockFn& blocked) {
  std::vector<std::uint8_t> v(static_cast<size_t>(m.nx) * m.ny);
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) v[m.index(i, j)] = blocked(Centre(m, i, j), m.vantage_m) ? 0 : 1;
  return v;
}

struct Stats {
  long cells = 0, disagree = 0, off_boundary = 0;
};

// Disagreements and those not within one cell (8-neighbourhood) of a
// visible/hidden transition of the exact map.
Stats Compare(const VisibilityMap& m, const std::vector<std::uint8_t>& exact) {
  Stats s;
  s.cells = static_cast<long>(exact.size());
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) {
      const int k = m.index(i, j);
      if (m.visible[k] == exact[k]) continue;
      ++s.disagree;
      bool edge = false;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int ii = i + di, jj = j + dj;
          if (ii >= 0 && jj >= 0 && ii < m.nx && jj < m.ny && exact[m.index(ii, jj)] != exact[k]) edge = true;
        }
      if (!edge) ++s.off_boundary;
    }
  return s;
}

TEST(Visibility, DiscShadowMatchesClosedForm) {
  const Disc disc{{0.2, 0.1}, 0.15};
  const SdfGrid sdf = Grid([&](const Vector2d& p) { return disc.Sdf(p); }, 0.01);
  for (const Vector2d& v : {Vector2d(-0.5, -0.3), Vector2d(0.83, -0.61), Vector2d(0.2, 0.6), Vector2d(-0.9, 0.1)}) {
    const VisibilityMap m = ComputeVisibility(sdf, v);
    ASSERT_EQ(m.nx, 200);
    ASSERT_EQ(m.ny, 200);
    const auto exact = Exact(m, [&](const Vector2d& a, const Vector2d& b) { return disc.Blocks(a, b); });
    const Stats s = Compare(m, exact);
    EXPECT_LE(s.disagree, s.cells / 100) << "vantage " << v.transpose();
    EXPECT_EQ(s.off_boundary, 0) << "vantage " << v.transpose();
    // The shadow is really there: about (area behind the disc) hidden.
    long hidden = 0;
    for (auto e : exact) hidden += e == 0;
    EXPECT_GT(hidden, 1000);
  }
}

TEST(Visibility, RhoIsFirstOrderAccurateAwayFromShadowEdges) {
  // rho_h against the closed form min_t |x_o + t (x - x_o) - c| - r, on
  // cells whose exact rho is clear of 0: the error is O(h).
  const Disc disc{{0.1, -0.05}, 0.2};
  const Vector2d v(-0.55, 0.35);
  double err_coarse = 0, err_fine = 0;
  for (double h : {0.02, 0.005}) {
    const SdfGrid sdf = Grid([&](const Vector2d& p) { return disc.Sdf(p); }, h);
    const VisibilityMap m = ComputeVisibility(sdf, v, Untruncated());
    const VisibilityMap truncated = ComputeVisibility(sdf, v);
    double err = 0;
    for (int j = 0; j < m.ny; ++j)
      for (int i = 0; i < m.nx; ++i) {
        const double exact = disc.RhoExact(v, Centre(m, i, j));
        err = std::max(err, std::abs(m.Rho(i, j) - exact));
        // The truncated map carries clamp(rho, -h, h).
        EXPECT_NEAR(truncated.Rho(i, j), std::clamp(exact, -h, h), 3 * h);
      }
    (h > 0.01 ? err_coarse : err_fine) = err;
    EXPECT_LT(err, 3 * h) << "h = " << h;
  }
  EXPECT_LT(err_fine, 0.5 * err_coarse);
}

TEST(Visibility, BoxShadowMatchesSlabTest) {
  const Box a{{-0.3, 0.1}, {-0.1, 0.45}}, b{{0.25, -0.5}, {0.6, -0.35}};
  auto sdf_fn = [&](const Vector2d& p) { return std::min(a.Sdf(p), b.Sdf(p)); };
  const SdfGrid sdf = Grid(sdf_fn, 0.01);
  for (const Vector2d& v : {Vector2d(0.05, 0.0), Vector2d(-0.8, -0.8), Vector2d(0.9, 0.7)}) {
    const VisibilityMap m = ComputeVisibility(sdf, v);
    const auto exact = Exact(m, [&](const Vector2d& p, const Vector2d& q) { return a.Blocks(p, q) || b.Blocks(p, q); });
    const Stats s = Compare(m, exact);
    EXPECT_LE(s.disagree, s.cells / 100) << "vantage " << v.transpose();
    EXPECT_EQ(s.off_boundary, 0) << "vantage " << v.transpose();
  }
}

TEST(Visibility, EdgeRefinementFollowsACornerCloseToTheVantage) {
  // A box corner 5 cells from the vantage point, 0.3 cell off the sample
  // lines: the sweep rounds the corner by a fraction of a cell, so its
  // shadow edges end up a cell off over their whole length; the refined map
  // matches the slab test except at a few cells next to the exact edges.
  const Box box{{-0.313, 0.087}, {-0.053, 0.347}};  // corner (-0.053, 0.087)
  const Vector2d v(-0.0167, 0.0157);                // 0.08 m from the corner
  const SdfGrid sdf = Grid([&](const Vector2d& p) { return box.Sdf(p); }, 0.01);
  VisibilityOptions plain;
  plain.refine_edges = false;
  const VisibilityMap swept = ComputeVisibility(sdf, v, plain);
  const VisibilityMap refined = ComputeVisibility(sdf, v);
  const auto exact = Exact(refined, [&](const Vector2d& p, const Vector2d& q) { return box.Blocks(p, q); });
  const Stats s0 = Compare(swept, exact), s1 = Compare(refined, exact);
  EXPECT_EQ(s1.off_boundary, 0);
  EXPECT_GE(s0.disagree, 30);  // measured 43
  EXPECT_LE(s1.disagree, 6);   // measured 3
  long hidden = 0, traced = 0;
  for (size_t k = 0; k < exact.size(); ++k) {
    hidden += exact[k] == 0;
    traced += refined.refined[k];
    EXPECT_EQ(swept.refined[k], 0);
  }
  EXPECT_GT(hidden, 3000);
  // Only cells along the transitions are traced.
  EXPECT_GT(traced, 0);
  EXPECT_LT(traced, static_cast<long>(exact.size()) / 20);
  // Refined cells keep rho_h and the flag consistent.
  for (size_t k = 0; k < exact.size(); ++k) EXPECT_EQ(refined.visible[k], refined.rho_m[k] >= 0 ? 1 : 0);
}

TEST(Visibility, DisagreementShrinksWithCellSize) {
  // docs/decisions.md: first order, the disagreeing fraction of plain (2.14) falls
  // about linearly with h.
  const Disc disc{{0.15, 0.2}, 0.18};
  const Vector2d v(-0.6, -0.45);
  std::vector<double> frac;
  for (double h : {0.02, 0.01, 0.005}) {
    const SdfGrid sdf = Grid([&](const Vector2d& p) { return disc.Sdf(p); }, h);
    const VisibilityMap m = ComputeVisibility(sdf, v, Untruncated());
    const auto exact = Exact(m, [&](const Vector2d& p, const Vector2d& q) { return disc.Blocks(p, q); });
    const Stats s = Compare(m, exact);
    EXPECT_EQ(s.off_boundary, 0) << "h = " << h;
    // The default (truncated) map stays within 0.1 % and on the boundary.
    const Stats st = Compare(ComputeVisibility(sdf, v), exact);
    EXPECT_EQ(st.off_boundary, 0) << "h = " << h;
    EXPECT_LE(st.disagree, st.cells / 1000) << "h = " << h;
    frac.push_back(static_cast<double>(s.disagree) / static_cast<double>(s.cells));
  }
  EXPECT_LT(frac[1], 0.75 * frac[0]);
  EXPECT_LT(frac[2], 0.75 * frac[1]);
}

// A 7 x 5 grid of unit cells with hand-set signed distances: a two-cell
// obstacle at (3, 2) and (3, 3), everything else positive and uneven so that
// the interpolation of (2.14) is visible in the values.
std::vector<double> HandPhi() {
  std::vector<double> phi(7 * 5);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 7; ++i) phi[j * 7 + i] = 1.0 + 0.3 * i - 0.2 * j + 0.1 * ((i * j) % 3);
  phi[2 * 7 + 3] = -0.5;
  phi[3 * 7 + 3] = -0.2;
  phi[0 * 7 + 6] = 0.0;  // on an obstacle surface: rho = 0 is still visible
  return phi;
}

// (2.14) by recursion on the ray geometry, independent of any sweep order:
// rho(x_v) = min(rho(x'_v), phi(x_v)), x'_v where the ray from x_v to the
// vantage point (a, b) (index coordinates, cell centres at integers) meets the
// next grid line across its dominant axis, rho there interpolated linearly
// between the two cells on that line (the one inside the grid where the
// crossing lies beyond the last centre); within one step of the vantage
// point, x'_v = x_o and rho(x_o) = phi read bilinearly (Algorithm 1 line 2).
struct HandGrid {
  std::vector<double> phi;
  int nx, ny;
  double a, b, rho_o;

  double Rho(int i, int j) const {
    const double dx = i - a, dy = j - b;
    double prev;
    if (std::max(std::abs(dx), std::abs(dy)) < 1) {
      prev = rho_o;
    } else if (std::abs(dx) >= std::abs(dy)) {
      const int ic = dx > 0 ? i - 1 : i + 1;
      prev = OnLine(j - dy / std::abs(dx), ny, [&](int jj) { return Rho(ic, jj); });
    } else {
      const int jc = dy > 0 ? j - 1 : j + 1;
      prev = OnLine(i - dx / std::abs(dy), nx, [&](int ii) { return Rho(ii, jc); });
    }
    return std::min(prev, phi[j * nx + i]);
  }

  template <class F>
  static double OnLine(double q, int n, const F& rho) {
    const int q0 = static_cast<int>(std::floor(q));
    const double f = q - q0;
    if (f == 0) return rho(q0);
    if (q0 < 0) return rho(0);
    if (q0 + 1 >= n) return rho(n - 1);
    return (1 - f) * rho(q0) + f * rho(q0 + 1);
  }
};

TEST(Visibility, SweepOnAHandGridMatchesEq214) {
  const std::vector<double> phi = HandPhi();
  const SdfGrid sdf({0, 0}, 1.0, 7, 5, phi, 0.1);
  // Vantage at the centre of cell (1, 2): rho_o = phi(1, 2) = 1.3 - 0.4 + 0.2 = 1.1.
  const VisibilityMap m = ComputeVisibility(sdf, {1.5, 2.5}, Untruncated());
  // The vantage row, by hand: rho(i, 2) = min(phi(1, 2), ..., phi(i, 2)).
  EXPECT_NEAR(m.Rho(1, 2), 1.1, 1e-12);
  EXPECT_NEAR(m.Rho(2, 2), 1.1, 1e-12);   // phi(2, 2) = 1.6 - 0.4 + 0.1 = 1.3
  EXPECT_NEAR(m.Rho(0, 2), 0.6, 1e-12);   // phi(0, 2) = 1 - 0.4
  EXPECT_NEAR(m.Rho(3, 2), -0.5, 1e-12);  // the obstacle
  for (int i = 4; i < 7; ++i) {           // the shadow behind it
    EXPECT_NEAR(m.Rho(i, 2), -0.5, 1e-12) << i;
    EXPECT_FALSE(m.Visible(i, 2)) << i;
  }
  // (5, 3): dx = 4, dy = 1, the ray crosses column 4 a quarter row down:
  // rho = min(phi(5, 3), 0.75 rho(4, 3) + 0.25 rho(4, 2)) = 0.75 rho(4, 3) - 0.125.
  EXPECT_NEAR(m.Rho(5, 3), std::min(phi[3 * 7 + 5], 0.75 * m.Rho(4, 3) + 0.25 * -0.5), 1e-12);
  EXPECT_EQ(m.Rho(6, 0), 0.0);
  EXPECT_TRUE(m.Visible(6, 0));
  EXPECT_TRUE(m.Visible(0, 4));
  for (const Vector2d& v : {Vector2d(1.5, 2.5), Vector2d(2.2, 1.9), Vector2d(5.9, 4.6), Vector2d(0.3, 0.8)}) {
    const VisibilityMap mv = ComputeVisibility(sdf, v, Untruncated());
    const double a = v.x() - 0.5, b = v.y() - 0.5;
    // Bilinear phi at the vantage point (centres at integers in index coordinates).
    const int i0 = std::clamp(static_cast<int>(std::floor(a)), 0, 5), j0 = std::clamp(static_cast<int>(std::floor(b)), 0, 3);
    const double fx = std::clamp(a - i0, 0.0, 1.0), fy = std::clamp(b - j0, 0.0, 1.0);
    auto at = [&](int i, int j) { return phi[j * 7 + i]; };
    const double rho_o = (1 - fy) * ((1 - fx) * at(i0, j0) + fx * at(i0 + 1, j0)) +
                         fy * ((1 - fx) * at(i0, j0 + 1) + fx * at(i0 + 1, j0 + 1));
    const HandGrid ref{phi, 7, 5, a, b, rho_o};
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 7; ++i) {
        const double want = ref.Rho(i, j);
        EXPECT_NEAR(mv.Rho(i, j), want, 1e-12) << i << ", " << j << " vantage " << v.transpose();
        EXPECT_EQ(mv.Visible(i, j), want >= 0) << i << ", " << j << " vantage " << v.transpose();
      }
  }
}

TEST(Visibility, EmptyWorldIsAllVisible) {
  const SdfGrid sdf = Grid([](const Vector2d&) { return 1e3; }, 0.05);
  const VisibilityMap m = ComputeVisibility(sdf, {0.13, -0.71}, Untruncated());
  const VisibilityMap t = ComputeVisibility(sdf, {0.13, -0.71});
  for (size_t k = 0; k < m.visible.size(); ++k) {
    EXPECT_EQ(m.visible[k], 1);
    EXPECT_DOUBLE_EQ(m.rho_m[k], 1e3);
    EXPECT_EQ(t.visible[k], 1);
    EXPECT_DOUBLE_EQ(t.rho_m[k], 0.05);  // band of one cell
  }
}

TEST(Visibility, VantageInsideAnObstacleSeesNothing) {
  const Disc disc{{0, 0}, 0.3};
  const SdfGrid sdf = Grid([&](const Vector2d& p) { return disc.Sdf(p); }, 0.02);
  const VisibilityMap m = ComputeVisibility(sdf, {0.05, 0.02});
  for (auto v : m.visible) EXPECT_EQ(v, 0);
}

TEST(Visibility, SymmetricSceneGivesSymmetricMap) {
  // Vantage at a cell centre and at a cell corner, four discs placed
  // symmetrically about it: the map is symmetric under both mirror flips.
  for (const Vector2d& v : {Vector2d(0.005, 0.005), Vector2d(0.0, 0.0)}) {
    std::vector<Disc> discs;
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0}) discs.push_back({v + Vector2d(sx * 0.3, sy * 0.12), 0.07});
    discs.push_back({v + Vector2d(0, 0.5), 0.1});
    discs.push_back({v + Vector2d(0, -0.5), 0.1});
    auto sdf_fn = [&](const Vector2d& p) {
      double d = 1e3;
      for (const auto& c : discs) d = std::min(d, c.Sdf(p));
      return d;
    };
    // Grid symmetric about v: cells [v - 1, v + 1] (200 x 200 when v is a corner).
    const SdfGrid sdf = Grid(sdf_fn, 0.01, v - Vector2d(1, 1), v + Vector2d(1, 1));
    const VisibilityMap m = ComputeVisibility(sdf, v);
    long hidden = 0;
    for (int j = 0; j < m.ny; ++j)
      for (int i = 0; i < m.nx; ++i) {
        hidden += !m.Visible(i, j);
        ASSERT_EQ(m.Visible(i, j), m.Visible(m.nx - 1 - i, j)) << i << ", " << j << " vantage " << v.transpose();
        ASSERT_EQ(m.Visible(i, j), m.Visible(i, m.ny - 1 - j)) << i << ", " << j << " vantage " << v.transpose();
      }
    EXPECT_GT(hidden, 2000);
  }
}

TEST(Visibility, VantageOnTheGridEdgeWorks) {
  const Box box{{-0.2, -0.2}, {0.2, 0.2}};
  const SdfGrid sdf = Grid([&](const Vector2d& p) { return box.Sdf(p); }, 0.01);
  for (const Vector2d& v : {Vector2d(-1, -1), Vector2d(1, 0.3), Vector2d(-0.4, 1)}) {
    const VisibilityMap m = ComputeVisibility(sdf, v);
    const auto exact = Exact(m, [&](const Vector2d& p, const Vector2d& q) { return box.Blocks(p, q); });
    const Stats s = Compare(m, exact);
    EXPECT_LE(s.disagree, s.cells / 100) << "vantage " << v.transpose();
    EXPECT_EQ(s.off_boundary, 0) << "vantage " << v.transpose();
  }
}

TEST(Visibility, RejectsVantageOutsideTheGridAndBadBand) {
  const SdfGrid sdf = Grid([](const Vector2d&) { return 1.0; }, 0.1);
  EXPECT_THROW(ComputeVisibility(sdf, {1.01, 0}), PlannerError);
  EXPECT_THROW(ComputeVisibility(sdf, {0, std::nan("")}), PlannerError);
  VisibilityOptions o;
  o.band_cells = 0;
  EXPECT_THROW(ComputeVisibility(sdf, {0, 0}, o), PlannerError);
}

TEST(Visibility, ReusedBuffersGiveTheSameMap) {
  const Disc disc{{0.3, 0.3}, 0.2};
  const SdfGrid sdf = Grid([&](const Vector2d& p) { return disc.Sdf(p); }, 0.02);
  VisibilityMap m;
  ComputeVisibility(sdf, {-0.5, 0.6}, &m);
  ComputeVisibility(sdf, {0.7, -0.2}, &m);
  const VisibilityMap fresh = ComputeVisibility(sdf, {0.7, -0.2});
  EXPECT_EQ(m.rho_m, fresh.rho_m);
  EXPECT_EQ(m.visible, fresh.visible);
}

TEST(CommonVisibility, HiddenOnlyWhereEveryLiveThreatIsBlocked) {
  // A wall along x = 0; threat A west of it, threat B east. (2.15).
  const Box wall{{-0.05, -0.6}, {0.05, 0.6}};
  const SdfGrid sdf = Grid([&](const Vector2d& p) { return wall.Sdf(p); }, 0.02);
  std::vector<VisibilityMap> maps = {ComputeVisibility(sdf, {-0.5, 0}), ComputeVisibility(sdf, {0.5, 0})};
  auto cell = [&](const Vector2d& p) {
    return maps[0].index(static_cast<int>((p.x() + 1) / 0.02), static_cast<int>((p.y() + 1) / 0.02));
  };
  const Vector2d east(0.7, 0.05), west(-0.7, 0.05), inside(0.0, 0.0);
  {
    const auto e = CommonVisibility(maps, std::vector<std::uint8_t>{1, 1});
    EXPECT_EQ(e[cell(east)], 1);
    EXPECT_EQ(e[cell(west)], 1);
    EXPECT_EQ(e[cell(inside)], 0);
  }
  {
    // Threat B destroyed: the east side is hidden from the only live threat.
    const auto e = CommonVisibility(maps, std::vector<std::uint8_t>{1, 0});
    EXPECT_EQ(e[cell(east)], 0);
    EXPECT_EQ(e[cell(west)], 1);
  }
  {
    const auto e = CommonVisibility(maps, std::vector<std::uint8_t>{0, 0});
    EXPECT_EQ(std::count(e.begin(), e.end(), 0), static_cast<long>(e.size()));
  }
  // Cell by cell: 0 exactly where both maps say hidden.
  const auto e = CommonVisibility(maps, std::vector<std::uint8_t>{1, 1});
  for (size_t k = 0; k < e.size(); ++k) EXPECT_EQ(e[k] == 0, !maps[0].visible[k] && !maps[1].visible[k]);
}

TEST(CommonVisibility, RejectsMismatchedInput) {
  const SdfGrid a = Grid([](const Vector2d&) { return 1.0; }, 0.1);
  const SdfGrid b = Grid([](const Vector2d&) { return 1.0; }, 0.2);
  std::vector<VisibilityMap> maps = {ComputeVisibility(a, {0, 0}), ComputeVisibility(b, {0, 0})};
  EXPECT_THROW(CommonVisibility(maps, std::vector<std::uint8_t>{1, 1}), PlannerError);
  maps.pop_back();
  EXPECT_THROW(CommonVisibility(maps, std::vector<std::uint8_t>{1, 1}), PlannerError);
  EXPECT_THROW(CommonVisibility({}, {}), PlannerError);
}

}  // namespace
}  // namespace mrsim::planners
