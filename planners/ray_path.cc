#include "planners/ray_path.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "planners/error.h"

namespace mrsim::planners {
namespace {
// Penalty per metre of excess speed-time or of intrusion into a safe radius:
// far above any speed cost a clear chain can have.
constexpr double kBig = 1e4;

void Require(bool ok, const std::string& what) {
  if (!ok) throw PlannerError(what);
}
}  // namespace

Eigen::Matrix<double, Eigen::Dynamic, 2> RayDirections(const Lgl& lgl, const VmcGeometry& g) {
  Eigen::Matrix<double, Eigen::Dynamic, 2> u(lgl.N + 1, 2);
  for (int k = 0; k <= lgl.N; ++k) {
    const double h = 0.5 * (lgl.tau(k) + 1.0);
    u.row(k) = (g.start + h * (g.goal - g.start) - g.reference).transpose();
  }
  return u;
}

Eigen::VectorXd RayPathLambdas(const Lgl& lgl, const VmcGeometry& g, double duration_s, double v_max_mps,
                               double w_max_radps, const ClearanceField* obstacles, const std::vector<std::pair<int, double>>& pinned,
                               const RayPathOptions& o) {
  const int N = lgl.N;
  Require(N >= 2, "RayPathLambdas: N must be >= 2");
  Require(std::isfinite(duration_s) && duration_s > 0, "RayPathLambdas: duration must be finite and > 0");
  Require(std::isfinite(v_max_mps) && v_max_mps > 0, "RayPathLambdas: v_max must be finite and > 0");
  Require(std::isfinite(w_max_radps) && w_max_radps > 0, "RayPathLambdas: w_max must be finite and > 0");
  Require(o.samples >= 2 && std::isfinite(o.lambda_lo) && std::isfinite(o.lambda_hi) && o.lambda_lo < o.lambda_hi,
          "RayPathLambdas: need samples >= 2 and a finite range lambda_lo < lambda_hi");
  Require(std::isfinite(o.segment_step_m) && o.segment_step_m > 0 && std::isfinite(o.node_margin_m),
          "RayPathLambdas: the segment step must be finite and > 0");
  const Eigen::Matrix<double, Eigen::Dynamic, 2> rays = RayDirections(lgl, g);
  // Candidate lambdas per node.
  std::vector<std::vector<double>> cand(static_cast<size_t>(N + 1));
  cand[0] = {1.0};
  cand[static_cast<size_t>(N)] = {1.0};
  for (int k = 1; k < N; ++k) {
    auto& c = cand[static_cast<size_t>(k)];
    const auto pin = std::find_if(pinned.begin(), pinned.end(), [k](const auto& p) { return p.first == k; });
    if (pin != pinned.end()) {
      Require(std::isfinite(pin->second), "RayPathLambdas: a pinned lambda must be finite");
      c = {pin->second};
      continue;
    }
    // The part of the ray the robot can reach from the start by t_k and the
    // goal from by the final time at v_max (a disc around each), so that the
    // samples are as fine as the nodes are close; the whole range when that
    // part is empty.
    const double h = 0.5 * (lgl.tau(k) + 1.0);
    const Eigen::Vector2d u = rays.row(k).transpose();
    double lo = o.lambda_lo, hi = o.lambda_hi;
    auto clip = [&](const Eigen::Vector2d& centre, double radius) {
      // |x_r + lambda u - centre|^2 <= radius^2
      const Eigen::Vector2d r = g.reference - centre;
      const double a = u.squaredNorm(), b = 2.0 * r.dot(u), cc = r.squaredNorm() - radius * radius;
      const double disc = b * b - 4.0 * a * cc;
      if (disc < 0) {
        lo = 1.0;
        hi = 0.0;
        return;
      }
      lo = std::max(lo, (-b - std::sqrt(disc)) / (2.0 * a));
      hi = std::min(hi, (-b + std::sqrt(disc)) / (2.0 * a));
    };
    clip(g.start, v_max_mps * h * duration_s);
    clip(g.goal, v_max_mps * (1.0 - h) * duration_s);
    if (!(lo < hi)) {
      lo = o.lambda_lo;
      hi = o.lambda_hi;
    }
    c.resize(static_cast<size_t>(o.samples));
    for (int i = 0; i < o.samples; ++i) c[static_cast<size_t>(i)] = lo + (hi - lo) * i / (o.samples - 1.0);
  }
  auto position = [&](int k, double lambda) -> Eigen::Vector2d {
    return g.reference + lambda * rays.row(k).transpose();
  };
  for (const auto& [c, r] : o.keep_out)
    Require(c.allFinite() && std::isfinite(r) && r >= 0, "RayPathLambdas: keep-out discs must be finite");
  const bool any_field = obstacles || !o.keep_out.empty();
  auto intrusion = [&](const Eigen::Vector2d& p, double margin) {
    double m = obstacles ? obstacles->Margin(p.x(), p.y()) : std::numeric_limits<double>::infinity();
    for (const auto& [c, r] : o.keep_out) m = std::min(m, (p - c).norm() - r);
    return std::max(0.0, margin - m);
  };
  // Viterbi: best[k][i] is the least cost of a chain from node 0 to
  // candidate i of node k; from[k][i] its predecessor and dir[k][i] the unit
  // direction of its last segment (zero for a segment of no length). The turn
  // at node k - 1 is charged against that chain's incoming direction: the
  // chain is first order, its turn term an approximation.
  std::vector<std::vector<double>> best(static_cast<size_t>(N + 1));
  std::vector<std::vector<int>> from(static_cast<size_t>(N + 1));
  std::vector<std::vector<Eigen::Vector2d>> dir(static_cast<size_t>(N + 1));
  best[0] = {0.0};
  from[0] = {-1};
  dir[0] = {Eigen::Vector2d::Zero()};
  std::vector<Eigen::Vector2d> prev_pos{position(0, 1.0)};
  std::vector<double> base;
  for (int k = 1; k <= N; ++k) {
    const auto& c = cand[static_cast<size_t>(k)];
    const double dt = 0.5 * (lgl.tau(k) - lgl.tau(k - 1)) * duration_s;
    const double dt_prev = k >= 2 ? 0.5 * (lgl.tau(k - 1) - lgl.tau(k - 2)) * duration_s : dt;
    const double dt_turn = 0.5 * (dt + dt_prev);
    const double turn_scale = 1.0 / (dt_turn * dt_turn * w_max_radps * w_max_radps);
    std::vector<Eigen::Vector2d> pos(c.size());
    auto& bk = best[static_cast<size_t>(k)];
    auto& fk = from[static_cast<size_t>(k)];
    auto& dk = dir[static_cast<size_t>(k)];
    bk.assign(c.size(), std::numeric_limits<double>::infinity());
    fk.assign(c.size(), -1);
    dk.assign(c.size(), Eigen::Vector2d::Zero());
    const auto& bprev = best[static_cast<size_t>(k - 1)];
    const auto& dprev = dir[static_cast<size_t>(k - 1)];
    base.resize(prev_pos.size());
    for (size_t i = 0; i < c.size(); ++i) {
      pos[i] = position(k, c[i]);
      const double node_cost = (k < N ? kBig * intrusion(pos[i], o.node_margin_m) : 0.0);
      // Every predecessor's cost without its segment's samples; then the
      // cheapest is taken, its samples checked, and so on until no remaining
      // one can win (usually the first is clear).
      for (size_t j = 0; j < prev_pos.size(); ++j) {
        base[j] = std::numeric_limits<double>::infinity();
        if (!std::isfinite(bprev[j])) continue;
        const Eigen::Vector2d d = pos[i] - prev_pos[j];
        const double len = d.norm();
        const double ratio = len / (dt * v_max_mps);
        double cost = bprev[j] + node_cost + dt * ratio * ratio * ratio * ratio;
        if (ratio > 1.0) cost += kBig * (len - dt * v_max_mps);
        if (len > 0 && dprev[j].squaredNorm() > 0) {
          // The turn theta through 2 (1 - cos theta) ~ theta^2.
          const double wr2 = 2.0 * (1.0 - dprev[j].dot(d) / len) * turn_scale;
          cost += dt_turn * wr2 * wr2;
          if (wr2 > 1.0) cost += kBig * v_max_mps * dt_turn * (std::sqrt(wr2) - 1.0);
        }
        base[j] = cost;
      }
      while (true) {
        const size_t j = static_cast<size_t>(std::min_element(base.begin(), base.end()) - base.begin());
        double cost = base[j];
        if (!(cost < bk[i])) break;
        base[j] = std::numeric_limits<double>::infinity();
        const Eigen::Vector2d d = pos[i] - prev_pos[j];
        if (any_field) {
          // Segment samples strictly between the nodes.
          const int n = static_cast<int>(std::ceil(d.norm() / o.segment_step_m));
          double worst = 0.0;
          for (int s = 1; s < n; ++s) worst = std::max(worst, intrusion(prev_pos[j] + (s / double(n)) * d, 0.0));
          cost += kBig * worst;
          if (cost >= bk[i]) continue;
        }
        bk[i] = cost;
        fk[i] = static_cast<int>(j);
        dk[i] = d.squaredNorm() > 0 ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d::Zero();
      }
    }
    prev_pos = std::move(pos);
  }
  Eigen::VectorXd lambda(N + 1);
  int i = 0;
  for (int k = N; k >= 0; --k) {
    lambda(k) = cand[static_cast<size_t>(k)][static_cast<size_t>(i)];
    i = from[static_cast<size_t>(k)][static_cast<size_t>(i)];
  }
  return lambda;
}

Eigen::VectorXd SmoothRayLambdas(const Lgl& lgl, const VmcGeometry& g, const Eigen::VectorXd& lambda_hat,
                                 const std::vector<bool>& fixed, double alpha) {
  const int N = lgl.N;
  Require(lambda_hat.size() == N + 1 && static_cast<int>(fixed.size()) == N + 1,
          "SmoothRayLambdas: needs N + 1 lambdas and N + 1 flags");
  Require(std::isfinite(alpha) && alpha >= 0, "SmoothRayLambdas: alpha must be finite and >= 0");
  const Eigen::Matrix<double, Eigen::Dynamic, 2> rays = RayDirections(lgl, g);
  const Eigen::VectorXd ux = rays.col(0), uy = rays.col(1);
  // x_a''(tau) = D2 (x_r + lambda u) = D2 diag(u) lambda (D2 annihilates constants).
  const Eigen::MatrixXd Ax = lgl.D2 * ux.asDiagonal(), Ay = lgl.D2 * uy.asDiagonal();
  const Eigen::MatrixXd H = Ax.transpose() * lgl.weights.asDiagonal() * Ax + Ay.transpose() * lgl.weights.asDiagonal() * Ay;
  std::vector<int> free;
  for (int k = 0; k <= N; ++k)
    if (!fixed[static_cast<size_t>(k)]) free.push_back(k);
  const Eigen::Index F = static_cast<Eigen::Index>(free.size());
  Eigen::VectorXd out = lambda_hat;
  if (F == 0) return out;
  Eigen::MatrixXd A(F, F);
  Eigen::VectorXd b(F);
  for (Eigen::Index i = 0; i < F; ++i) {
    const int k = free[static_cast<size_t>(i)];
    const double wk = ux(k) * ux(k) + uy(k) * uy(k);
    b(i) = wk * lambda_hat(k);
    for (int j = 0; j <= N; ++j)
      if (fixed[static_cast<size_t>(j)]) b(i) -= alpha * H(k, j) * lambda_hat(j);
    for (Eigen::Index jj = 0; jj < F; ++jj) A(i, jj) = alpha * H(k, free[static_cast<size_t>(jj)]);
    A(i, i) += wk;
  }
  const Eigen::VectorXd lf = A.ldlt().solve(b);
  for (Eigen::Index i = 0; i < F; ++i) out(free[static_cast<size_t>(i)]) = lf(i);
  return out;
}
}  // namespace mrsim::planners
