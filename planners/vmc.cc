#include "planners/vmc.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "planners/error.h"
#include "planners/vmc_kernels.h"

namespace mrsim::planners {

double WrapAngle(double a) {
  constexpr double kPi = std::numbers::pi, k2Pi = 2.0 * std::numbers::pi;
  if (a > -kPi && a <= kPi) return a;  // the common case, no division
  if (!std::isfinite(a)) return a;
  a = std::remainder(a, k2Pi);  // [-pi, pi]
  return a <= -kPi ? a + k2Pi : a;
}

using kernels::AtanSeriesPoly;

double FastAtan2(double y, double x) {
  constexpr double kPi = std::numbers::pi;
  const double ax = std::abs(x), ay = std::abs(y);
  if (ax == 0.0 && ay == 0.0) return std::atan2(y, x);  // signed zeros as libm
  if (!std::isfinite(ax) || !std::isfinite(ay)) return std::atan2(y, x);
  const bool swap = ay > ax;
  double t = swap ? ax / ay : ay / ax;  // in [0, 1]
  double base = 0.0;
  constexpr double kTan15 = 0.2679491924311227;  // tan(pi/12)
  constexpr double kSqrt3 = 1.7320508075688772;
  if (t > kTan15) {  // atan(t) = pi/6 + atan((sqrt3 t - 1) / (sqrt3 + t))
    t = (kSqrt3 * t - 1.0) / (kSqrt3 + t);
    base = kPi / 6.0;
  }
  const double t2 = t * t;
  // atan(t) = t - t^3/3 + t^5/5 - ...; |t| <= 0.268, 11 terms: error < 1e-14.
  const double p = AtanSeriesPoly(t2);
  double a = base - p * t;  // atan of the reduced ratio, in [0, pi/4]
  if (swap) a = kPi / 2.0 - a;
  if (x < 0.0) a = kPi - a;
  return y < 0.0 ? -a : a;
}

Eigen::Vector2d DefaultReferencePoint(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                      double distance_factor) {
  const Eigen::Vector2d d = goal - start;
  const Eigen::Vector2d right(d.y(), -d.x());  // d rotated by -90 deg, |right| = |d|
  return 0.5 * (start + goal) + distance_factor * right;
}

Eigen::Vector2d HeadingReferencePoint(const Eigen::Vector2d& start, const Eigen::Vector2d& goal, double gamma,
                                      double k, double min_distance_factor) {
  const Eigen::Vector2d d = goal - start;
  const double L = d.norm();
  const Eigen::Vector2d dir = d / L;                 // prey velocity direction (its speed cancels out)
  const Eigen::Vector2d u = k * Eigen::Vector2d(std::cos(gamma), std::sin(gamma));
  const Eigen::Vector2d a = u - dir;                 // goal - x_r must be parallel to this
  const Eigen::Vector2d mid = 0.5 * (start + goal);
  const Eigen::Vector2d perp(dir.y(), -dir.x());
  // Solve goal + s a = mid + r perp.
  Eigen::Matrix2d A;
  A << a.x(), -perp.x(), a.y(), -perp.y();
  const double det = A.determinant();
  if (a.norm() < 1e-6 || std::abs(det) < 1e-9 * std::max(1.0, a.norm())) return DefaultReferencePoint(start, goal);
  const Eigen::Vector2d sr = A.inverse() * (mid - goal);
  const Eigen::Vector2d xr = mid + sr.y() * perp;
  if (std::abs(sr.y()) < min_distance_factor * L || !xr.allFinite()) return DefaultReferencePoint(start, goal);
  return xr;
}

void VmcPath::Resize(int n) {
  for (Eigen::VectorXd* v : {&t, &x, &y, &vx, &vy, &ax, &ay, &v, &theta, &w})
    if (v->size() != n) v->resize(n);
}

namespace {

// The node loop of (4.16)–(4.20), (4.25), (4.27) on raw arrays, so that it
// vectorises (the compiler cannot see through Eigen members here).
struct PathScalars {
  double s, s2, T, t0, dxp, dyp, pvx, pvy, rx, ry, sx, sy;
};
void PathNodes(int n, const double* __restrict tau, const double* __restrict lam, const double* __restrict dlam,
               const double* __restrict ddlam, const PathScalars c, double* __restrict ot, double* __restrict ox,
               double* __restrict oy, double* __restrict ovx, double* __restrict ovy, double* __restrict oax,
               double* __restrict oay, double* __restrict ov, double* __restrict ow) {
  for (int k = 0; k < n; ++k) {
    const double h = 0.5 * (tau[k] + 1.0);
    const double ex = c.sx + h * c.dxp;  // x_p(k) - x_r
    const double ey = c.sy + h * c.dyp;
    const double l = lam[k], l1 = c.s * dlam[k], l2 = c.s2 * ddlam[k];
    ot[k] = c.t0 + h * c.T;
    ox[k] = c.rx + l * ex;                    // (4.16)
    oy[k] = c.ry + l * ey;
    const double vx = l1 * ex + l * c.pvx;    // (4.19)
    const double vy = l1 * ey + l * c.pvy;
    const double ax = l2 * ex + 2.0 * l1 * c.pvx;  // (4.20)
    const double ay = l2 * ey + 2.0 * l1 * c.pvy;
    ovx[k] = vx;
    ovy[k] = vy;
    oax[k] = ax;
    oay[k] = ay;
    const double q = vx * vx + vy * vy;
    ov[k] = std::sqrt(q);                     // (4.25)
    // (4.27); where x_a' = 0 the numerator is 0 too and w is defined as 0.
    ow[k] = (vx * ay - vy * ax) / std::max(q, 1e-300);
  }
}

}  // namespace

void EvaluateVmcPathFromDerivatives(const Lgl& lgl, const VmcGeometry& g, const double* lambda,
                                    const double* dl, const double* ddl, double tf_s, VmcPath* out,
                                    bool headings) {
  const int n = lgl.N + 1;
  out->Resize(n);
  PathScalars c;
  c.T = tf_s - g.t0_s;
  c.t0 = g.t0_s;
  c.s = 2.0 / c.T;  // d tau / dt (4.15)
  c.s2 = c.s * c.s;
  c.dxp = g.goal.x() - g.start.x();
  c.dyp = g.goal.y() - g.start.y();
  c.pvx = c.dxp / c.T;  // x_p' (uniform prey), x_p'' = 0
  c.pvy = c.dyp / c.T;
  c.rx = g.reference.x();
  c.ry = g.reference.y();
  c.sx = g.start.x() - c.rx;
  c.sy = g.start.y() - c.ry;
  PathNodes(n, lgl.tau.data(), lambda, dl, ddl, c, out->t.data(), out->x.data(), out->y.data(), out->vx.data(),
            out->vy.data(), out->ax.data(), out->ay.data(), out->v.data(), out->w.data());
  if (headings)
    for (int k = 0; k < n; ++k) out->theta(k) = std::atan2(out->vy(k), out->vx(k));  // (4.26)
}

void EvaluateVmcPath(const Lgl& lgl, const VmcGeometry& g, const Eigen::VectorXd& lambda, double tf_s,
                     VmcPath* out) {
  if (lambda.size() != lgl.N + 1) throw PlannerError("VMC: lambda must have N+1 entries");
  if (!(tf_s > g.t0_s)) throw PlannerError("VMC: final time must exceed the initial time");
  const Eigen::VectorXd dl = lgl.D * lambda;
  const Eigen::VectorXd ddl = lgl.D2 * lambda;
  EvaluateVmcPathFromDerivatives(lgl, g, lambda.data(), dl.data(), ddl.data(), tf_s, out);
}

namespace {

double MaxRateRatio(int n, const double* __restrict v, const double* __restrict w, double iv, double iw) {
  double r = 1.0;
  for (int k = 0; k < n; ++k) {
    const double a = v[k] * iv, b = std::abs(w[k]) * iw;
    const double m = a > b ? a : b;
    r = m > r ? m : r;
  }
  return r;
}

void ScaleRates(int n, double t0, double r, double* __restrict t, double* __restrict vx, double* __restrict vy,
                double* __restrict v, double* __restrict ax, double* __restrict ay, double* __restrict w) {
  const double ir = 1.0 / r, ir2 = ir * ir;
  for (int k = 0; k < n; ++k) {
    t[k] = t0 + (t[k] - t0) * r;
    vx[k] *= ir;
    vy[k] *= ir;
    v[k] *= ir;
    ax[k] *= ir2;
    ay[k] *= ir2;
    w[k] *= ir;
  }
}

}  // namespace

double RepairFinalTime(VmcPath* p, double t0, double v_max, double w_max) {
  const int n = static_cast<int>(p->t.size());
  double r = MaxRateRatio(n, p->v.data(), p->w.data(), 1.0 / v_max, 1.0 / w_max);
  if (r <= 1.0) return 1.0;
  r *= 1.0 + 1e-12;  // land inside the limits despite round-off
  ScaleRates(n, t0, r, p->t.data(), p->vx.data(), p->vy.data(), p->v.data(), p->ax.data(), p->ay.data(), p->w.data());
  return r;
}

double CollisionRisk(const VmcPath& p, const TeammatePath& m, double l, double tau, double ignore_r) {
  constexpr double kCut = 50.0;
  const Eigen::Index last = p.t.size() - 1;
  const double gx = p.x(last), gy = p.y(last), ig2 = ignore_r * ignore_r;
  const double cut2 = (kCut * l) * (kCut * l);
  const double il = 1.0 / l, it = 1.0 / tau;
  double sum = 0.0;
  const Eigen::Index n = p.t.size(), nm = m.t.size();
  for (Eigen::Index k = 0; k < n; ++k) {
    for (Eigen::Index j = 0; j < nm; ++j) {
      const double dx = p.x(k) - m.x(j), dy = p.y(k) - m.y(j);
      const double d2 = dx * dx + dy * dy;
      if (d2 >= cut2) continue;
      if (ig2 > 0.0) {
        const double ax = p.x(k) - gx, ay = p.y(k) - gy, bx = m.x(j) - gx, by = m.y(j) - gy;
        if (ax * ax + ay * ay < ig2 && bx * bx + by * by < ig2) continue;
      }
      const double e = std::sqrt(d2) * il + std::abs(p.t(k) - m.t(j)) * it;
      if (e < kCut) sum += std::exp(-e);
    }
  }
  return sum;
}

Eigen::Vector2d TeammatePath::At(double t_s) const {
  const Eigen::Index M = dense_x.size();
  if (M == 1) return {dense_x(0), dense_y(0)};
  if (M > 1 && dense_dt_s > 0) {
    const double f = std::clamp((t_s - dense_t0_s) / dense_dt_s, 0.0, static_cast<double>(M - 1));
    const Eigen::Index i = std::min<Eigen::Index>(static_cast<Eigen::Index>(f), M - 2);
    const double a = f - static_cast<double>(i);
    return {dense_x(i) + a * (dense_x(i + 1) - dense_x(i)), dense_y(i) + a * (dense_y(i + 1) - dense_y(i))};
  }
  const Eigen::Index n = t.size();
  if (t_s <= t(0)) return {x(0), y(0)};
  if (t_s >= t(n - 1)) return {x(n - 1), y(n - 1)};
  const Eigen::Index k = std::upper_bound(t.data(), t.data() + n, t_s) - t.data();  // t(k-1) <= t_s < t(k)
  const double a = (t_s - t(k - 1)) / (t(k) - t(k - 1));
  return {x(k - 1) + a * (x(k) - x(k - 1)), y(k - 1) + a * (y(k) - y(k - 1))};
}

double TeammatePath::SpeedBound() const {
  const Eigen::Index M = dense_x.size();
  if (M == 1) return 0.0;
  double best = 0.0;
  if (M > 1 && dense_dt_s > 0) {
    for (Eigen::Index i = 1; i < M; ++i) {
      const double dx = dense_x(i) - dense_x(i - 1), dy = dense_y(i) - dense_y(i - 1);
      best = std::max(best, dx * dx + dy * dy);
    }
    return std::sqrt(best) / dense_dt_s;
  }
  for (Eigen::Index k = 1; k < t.size(); ++k) {
    const double dx = x(k) - x(k - 1), dy = y(k) - y(k - 1);
    const double len = std::hypot(dx, dy), dt = t(k) - t(k - 1);
    if (len == 0.0) continue;
    if (!(dt > 0.0)) return std::numeric_limits<double>::infinity();
    best = std::max(best, len / dt);
  }
  return best;
}

TeammatePath::Bounds TeammatePath::ComputedBounds() const {
  const bool dense = dense_x.size() > 0;
  const Eigen::VectorXd& bx = dense ? dense_x : x;
  const Eigen::VectorXd& by = dense ? dense_y : y;
  Bounds b;
  if (bx.size() == 0) {
    b.lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    b.hi = -b.lo;
  } else {
    b.lo = {bx.minCoeff(), by.minCoeff()};
    b.hi = {bx.maxCoeff(), by.maxCoeff()};
  }
  b.speed_mps = SpeedBound();
  return b;
}

void TeammatePath::ComputeBounds() { bounds = ComputedBounds(); }

bool TeammatePath::StandsStill() const {
  return dense_x.size() == 0 && x.size() > 0 && (x.array() == x(0)).all() && (y.array() == y(0)).all();
}

namespace {
double MaxDenseStep(const VmcPath& p) {
  double s2 = 0.0;
  for (Eigen::Index k = 1; k < p.dense_x.size(); ++k) {
    const double dx = p.dense_x(k) - p.dense_x(k - 1), dy = p.dense_y(k) - p.dense_y(k - 1);
    s2 = std::max(s2, dx * dx + dy * dy);
  }
  return std::sqrt(s2);
}
}  // namespace

PathSpan SpanOf(const VmcPath& p, bool with_step) {
  PathSpan s;
  const bool dense = p.dense_x.size() > 1;
  const Eigen::VectorXd& px = dense ? p.dense_x : p.x;
  const Eigen::VectorXd& py = dense ? p.dense_y : p.y;
  if (px.size() > 0) {
    s.lo = {px.minCoeff(), py.minCoeff()};
    s.hi = {px.maxCoeff(), py.maxCoeff()};
  }
  s.max_dense_step_m = with_step ? MaxDenseStep(p) : -1.0;
  return s;
}

double SeparationRisk(const VmcPath& p, const TeammatePath& m, double separation_m) {
  return SeparationRisk(p, SpanOf(p), m, separation_m);
}

namespace {

constexpr int kMaxScreenedSamples = 256;

// Samples k of p's dense samples that may lie within the separation of the
// teammate at their time: the teammate's position from a reciprocal instead
// of At()'s divisions, which moves it by far less than the margin of
// 1e-6 (1 + separation) m, so no sample within the separation is missed;
// one loop without a dependency between samples. Writes their indices in
// increasing order to `near` and returns their number, or -1 when this
// screening does not apply (teammate interpolated between nodes, too many
// samples, non-finite steps): then the caller walks the samples itself.
int ScreenSamples(const VmcPath& p, const TeammatePath& m, bool still, const Eigen::Vector2d& q_still,
                  double separation_m, int* near) {
  const Eigen::Index M = p.dense_x.size(), Mm = m.dense_x.size();
  if (M > kMaxScreenedSamples) return -1;
  const bool uniform = Mm > 1 && m.dense_dt_s > 0;
  if (!still && Mm != 1 && !uniform) return -1;
  if (uniform && Mm > (1 << 30)) return -1;
  const Eigen::Index n = p.t.size();
  const double t0 = p.t(0), T = p.t(n - 1) - p.t(0);
  const double step = T / static_cast<double>(M - 1);
  const double inv_dt = uniform ? 1.0 / m.dense_dt_s : 0.0;
  if (!std::isfinite(step) || !std::isfinite(inv_dt) || !std::isfinite(t0)) return -1;
  const double loose = kernels::ReachOf(separation_m).loose;
  const double loose2 = loose * loose;
  const double* px = p.dense_x.data();
  const double* py = p.dense_y.data();
  int count = 0;
  if (!uniform) {
    const Eigen::Vector2d q = still ? q_still : Eigen::Vector2d(m.dense_x(0), m.dense_y(0));
    for (Eigen::Index k = 0; k < M; ++k) {
      const double dx = px[k] - q.x(), dy = py[k] - q.y();
      near[count] = static_cast<int>(k);
      count += dx * dx + dy * dy <= loose2 ? 1 : 0;
    }
    return count;
  }
  const double* mx = m.dense_x.data();
  const double* my = m.dense_y.data();
  const double last = static_cast<double>(Mm - 1);
  const int imax = static_cast<int>(Mm - 2);
  const double mt0 = m.dense_t0_s;
  // Three loops: the segment and fraction of every sample and the distance
  // vectorise; the loads of the teammate's samples between them do not.
  double a[kMaxScreenedSamples], x0[kMaxScreenedSamples], x1[kMaxScreenedSamples], y0[kMaxScreenedSamples],
      y1[kMaxScreenedSamples];
  int seg[kMaxScreenedSamples];
  const int Mi = static_cast<int>(M);
  for (int k = 0; k < Mi; ++k) {
    const double t = t0 + step * static_cast<double>(k);
    double f = (t - mt0) * inv_dt;
    f = f > 0.0 ? (f < last ? f : last) : 0.0;
    seg[k] = std::min(static_cast<int>(f), imax);
    a[k] = f - static_cast<double>(seg[k]);
  }
  for (int k = 0; k < Mi; ++k) {
    x0[k] = mx[seg[k]];
    x1[k] = mx[seg[k] + 1];
    y0[k] = my[seg[k]];
    y1[k] = my[seg[k] + 1];
  }
  double d2[kMaxScreenedSamples];
  for (int k = 0; k < Mi; ++k) {
    const double dx = px[k] - (x0[k] + a[k] * (x1[k] - x0[k]));
    const double dy = py[k] - (y0[k] + a[k] * (y1[k] - y0[k]));
    d2[k] = dx * dx + dy * dy;
  }
  // Compaction without a branch: whether a sample is near follows no
  // pattern the branch predictor could learn.
  for (int k = 0; k < Mi; ++k) {
    near[count] = k;
    count += d2[k] <= loose2 ? 1 : 0;
  }
  return count;
}

}  // namespace

double SeparationRisk(const VmcPath& p, const PathSpan& span, const TeammatePath& m, double separation_m) {
  const double inv_sep = 1.0 / separation_m;
  // Beyond the separation a sample adds exactly 0; the squared test (with a
  // margin far above rounding) skips hypot there without changing the sum.
  const double far2 = kernels::ReachOf(separation_m).far2;
  // A teammate standing still (no dense samples, every node at one point)
  // is at that point whatever the time: At() is skipped.
  const bool still = m.StandsStill();
  const Eigen::Vector2d q_still = still ? Eigen::Vector2d(m.x(0), m.y(0)) : Eigen::Vector2d::Zero();
  auto term = [&](double t, double x, double y) {
    const Eigen::Vector2d q = still ? q_still : m.At(t);
    const double dx = x - q.x(), dy = y - q.y();
    if (dx * dx + dy * dy > far2) return 0.0;
    return kernels::SeparationTerm(dx, dy, inv_sep);
  };
  double sum = 0.0;
  const Eigen::Index n = p.t.size();
  // Exact shortcut: every term is 0 when the path's bounding box and the
  // teammate's lie more than the separation apart along x or y.
  const TeammatePath::Bounds mb = m.bounds ? *m.bounds : m.ComputedBounds();
  if (span.lo.x() <= span.hi.x() && mb.lo.x() <= mb.hi.x()) {
    const double gap = separation_m * (1.0 + 1e-9);
    if (span.lo.x() - mb.hi.x() > gap || mb.lo.x() - span.hi.x() > gap || span.lo.y() - mb.hi.y() > gap ||
        mb.lo.y() - span.hi.y() > gap)
      return 0.0;
  }
  if (p.dense_x.size() > 1) {
    const Eigen::Index M = p.dense_x.size();
    const double t0 = p.t(0), T = p.t(n - 1) - p.t(0);
    int near[kMaxScreenedSamples];
    const int n_near = ScreenSamples(p, m, still, q_still, separation_m, near);
    if (n_near >= 0) {
      // The exact terms of the screened samples, in sample order: the sum of
      // every sample within the separation, as the loop below gives it.
      for (int c = 0; c < n_near; ++c) {
        const Eigen::Index k = near[c];
        const double t = t0 + T * static_cast<double>(k) / static_cast<double>(M - 1);
        const Eigen::Vector2d q = still ? q_still : m.At(t);
        const double dx = p.dense_x(k) - q.x(), dy = p.dense_y(k) - q.y();
        if (dx * dx + dy * dy <= far2) sum += kernels::SeparationTerm(dx, dy, inv_sep);
      }
      return sum;
    }
    // Exact skipping: from a sample at distance d > the separation, the next
    // j samples are at least d - j (s_p + V_m dt) away, s_p the largest step
    // between consecutive samples of this path, V_m a bound of the teammate's
    // speed along At() and dt the time between samples. Samples that provably
    // stay beyond the separation add exactly 0, so they are not evaluated; the
    // sum is the same, bit for bit, as evaluating every sample.
    const double v_mate = still ? 0.0 : mb.speed_mps;
    const double s_p = span.max_dense_step_m >= 0 ? span.max_dense_step_m : MaxDenseStep(p);
    const double step = (s_p + v_mate * std::abs(T) / static_cast<double>(M - 1)) * (1.0 + 1e-6) + 1e-12;
    const double reach = separation_m * (1.0 + 1e-6) + 1e-12;
    for (Eigen::Index k = 0; k < M;) {
      const double t = t0 + T * static_cast<double>(k) / static_cast<double>(M - 1);
      const Eigen::Vector2d q = still ? q_still : m.At(t);
      const double dx = p.dense_x(k) - q.x(), dy = p.dense_y(k) - q.y();
      const double d2 = dx * dx + dy * dy;
      if (d2 <= far2) {
        sum += kernels::SeparationTerm(dx, dy, inv_sep);
        ++k;
        continue;
      }
      const double room = std::sqrt(d2) - reach;  // > 0 up to rounding
      const double j = std::isfinite(step) && room > 0.0 ? std::floor(room / step) : 0.0;
      if (j >= static_cast<double>(M - k)) break;
      k += 1 + static_cast<Eigen::Index>(j);
    }
  } else {
    for (Eigen::Index k = 0; k < n; ++k) sum += term(p.t(k), p.x(k), p.y(k));
  }
  return sum;
}

Eigen::MatrixXd DenseInterpolation(const Lgl& lgl) {
  Eigen::VectorXd tau(kDenseSamples);
  for (int m = 0; m < kDenseSamples; ++m) tau(m) = -1.0 + 2.0 * m / (kDenseSamples - 1);
  return InterpolationMatrix(lgl, tau);
}

void EvaluateDensePositions(const VmcGeometry& g, const double* lambda_dense, VmcPath* out) {
  if (out->dense_x.size() != kDenseSamples) {
    out->dense_x.resize(kDenseSamples);
    out->dense_y.resize(kDenseSamples);
  }
  const Eigen::Vector2d d = g.goal - g.start;
  for (int m = 0; m < kDenseSamples; ++m) {
    const double h = static_cast<double>(m) / (kDenseSamples - 1);  // x_p uniform in time
    const double px = g.start.x() + h * d.x(), py = g.start.y() + h * d.y();
    out->dense_x(m) = g.reference.x() + lambda_dense[m] * (px - g.reference.x());  // (4.16)
    out->dense_y(m) = g.reference.y() + lambda_dense[m] * (py - g.reference.y());
  }
}

namespace {

// Sum over k of (4.31)'s |gamma_err(k)| for the chords (dx_k, dy_k).
double AngleErrorSum(int n, const double* __restrict dx, const double* __restrict dy, double ux, double uy) {
  double sum = 0.0;
  for (int k = 0; k < n; ++k) sum += kernels::ChordAngleError(dx[k], dy[k], ux, uy);
  return sum;
}

}  // namespace

double TerminalAngleError(const VmcPath& p, double gamma_d, int n_terms) {
  return TerminalAngleError(p, Eigen::Vector2d(std::cos(gamma_d), std::sin(gamma_d)), n_terms);
}

double TerminalAngleError(const VmcPath& p, const Eigen::Vector2d& u, int n_terms) {
  constexpr int kMaxTerms = 64;
  const Eigen::Index N = p.t.size() - 1;
  const Eigen::Index k0 = std::max<Eigen::Index>(0, N - std::min(n_terms, kMaxTerms));
  double dx[kMaxTerms], dy[kMaxTerms];
  const int m = static_cast<int>(N - k0);
  for (int i = 0; i < m; ++i) {
    dx[i] = p.x(N) - p.x(k0 + i);
    dy[i] = p.y(N) - p.y(k0 + i);
  }
  return AngleErrorSum(m, dx, dy, u.x(), u.y());
}

CostTerms EvaluateCost(const VmcPath& p, const CostSpec& spec) {
  const double g = spec.arrival_heading_rad.value_or(0.0);
  return EvaluateCost(p, spec, Eigen::Vector2d(std::cos(g), std::sin(g)));
}

CostTerms EvaluateCost(const VmcPath& p, const CostSpec& spec, const Eigen::Vector2d& arrival_unit) {
  const CostWeights& c = spec.weights;
  const Eigen::Index n = p.t.size();
  const double T = p.t(n - 1) - p.t(0);
  CostTerms r;
  r.time = spec.arrival_time_s ? c.I_T * std::abs(*spec.arrival_time_s - p.t(n - 1)) : T;
  if (spec.arrival_heading_rad) {
    const double g = *spec.arrival_heading_rad;
    r.angle = c.I_A * TerminalAngleError(p, arrival_unit, c.angle_nodes);
    if (c.I_F != 0.0) r.angle += c.I_F * std::abs(WrapAngle(g - FastAtan2(p.vy(n - 1), p.vx(n - 1))));
  }
  if (spec.start_heading_rad) {
    r.start_heading = c.I_S * std::abs(WrapAngle(FastAtan2(p.vy(0), p.vx(0)) - *spec.start_heading_rad));
  }
  if (c.C0 != 0.0) {
    double risk = 0.0;
    const bool separation = c.risk_model == CostWeights::RiskModel::kSeparation;
    // The longest dense step is needed only where the screening does not apply.
    const PathSpan span = separation && !spec.teammates.empty() ? SpanOf(p, /*with_step=*/false) : PathSpan{};
    for (const TeammatePath& m : spec.teammates) {
      risk += separation ? SeparationRisk(p, span, m, c.separation_m)
                         : CollisionRisk(p, m, c.risk_length_m, c.risk_time_s, c.risk_ignore_radius_m);
    }
    r.risk = c.C0 * risk;
  }
  double sv = 0.0, sw = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    sv += std::max(0.0, std::abs(p.v(k)) - spec.v_max_mps);
    sw += std::max(0.0, std::abs(p.w(k)) - spec.w_max_radps);
  }
  r.speed = c.C1 * sv / c.speed_length_scale_m;
  r.turn = c.C2 * sw;
  if (spec.obstacles) {
    double pen = spec.obstacles->InversePenalty(p.x.data(), p.y.data(), static_cast<int>(n));
    if (c.dense_obstacles && p.dense_x.size() > 0) {
      pen += spec.obstacles->InversePenalty(p.dense_x.data(), p.dense_y.data(), static_cast<int>(p.dense_x.size()));
    }
    r.obstacle = c.C3 * c.obstacle_length_scale_m * pen;
  }
  return r;
}

Violations CheckConstraints(const VmcPath& p, const CostSpec& spec) {
  Violations v;
  v.min_margin_m = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < p.t.size(); ++k) {
    const double ev = std::abs(p.v(k)) - spec.v_max_mps;
    const double ew = std::abs(p.w(k)) - spec.w_max_radps;
    const double m = spec.obstacles ? spec.obstacles->Margin(p.x(k), p.y(k)) : std::numeric_limits<double>::infinity();
    v.max_speed_excess_mps = std::max(v.max_speed_excess_mps, ev);
    v.max_turn_excess_radps = std::max(v.max_turn_excess_radps, ew);
    v.min_margin_m = std::min(v.min_margin_m, m);
    // A tiny tolerance absorbs round-off on constraints the optimiser drives to their limit.
    if (ev > 1e-9 || ew > 1e-9 || m < -1e-9) ++v.violating_nodes;
  }
  if (spec.obstacles && spec.weights.dense_obstacles) {
    for (Eigen::Index k = 0; k < p.dense_x.size(); ++k) {
      const double m = spec.obstacles->Margin(p.dense_x(k), p.dense_y(k));
      v.min_margin_m = std::min(v.min_margin_m, m);
      if (m < -1e-9) ++v.violating_nodes;
    }
  }
  return v;
}

}  // namespace mrsim::planners
