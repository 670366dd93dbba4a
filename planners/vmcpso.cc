#include "planners/vmcpso.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <numbers>
#include <string>

#include <Eigen/SVD>

#include "planners/error.h"
#include "planners/grid_path.h"
#include "planners/ray_path.h"
#include "planners/parallel.h"
#include "planners/tracking.h"
#include "planners/vmc_kernels.h"

namespace mrsim::planners {
namespace {

constexpr double kTeammateSampleDt = 0.05;  // [s] dense teammate samples (separation risk)

void Require(bool ok, const std::string& what) {
  if (!ok) throw PlannerError("VMCPSO: " + what);
}

void ValidateProblem(const VmcpsoProblem& p, const VmcpsoOptions& o) {
  Require(o.nodes >= 2, "nodes (N) must be >= 2, got " + std::to_string(o.nodes));
  Require(o.particles >= 1, "particles (S) must be >= 1");
  Require(o.iterations >= 1, "iterations must be >= 1");
  Require(o.harmonics >= 0, "harmonics (M) must be >= 0");
  Require(std::isfinite(o.amplitude) && o.amplitude >= 0, "amplitude (A) must be finite and >= 0");
  Require(std::isfinite(o.lambda_half_width) && o.lambda_half_width >= 0, "lambda_half_width must be >= 0");
  Require(std::isfinite(o.tf_upper_factor) && o.tf_upper_factor > 1, "tf_upper_factor must be > 1");
  Require(p.start.allFinite() && p.goal.allFinite(), "start and goal must be finite");
  Require((p.goal - p.start).norm() > 1e-9, "start and goal must differ");
  Require(std::isfinite(p.t0_s), "t0 must be finite");
  if (p.reference_point) Require(p.reference_point->allFinite(), "reference point must be finite");
  const CostSpec& c = p.cost;
  Require(std::isfinite(c.v_max_mps) && c.v_max_mps > 0, "v_max must be > 0");
  Require(std::isfinite(c.w_max_radps) && c.w_max_radps > 0, "w_max must be > 0");
  if (c.arrival_time_s) Require(std::isfinite(*c.arrival_time_s), "arrival time must be finite");
  if (c.arrival_heading_rad) Require(std::isfinite(*c.arrival_heading_rad), "arrival heading must be finite");
  if (c.start_heading_rad) Require(std::isfinite(*c.start_heading_rad), "start heading must be finite");
  const CostWeights& w = c.weights;
  for (double v : {w.C0, w.C1, w.C2, w.C3, w.I_T, w.I_A, w.I_S, w.I_F})
    Require(std::isfinite(v) && v >= 0, "cost weights must be finite and >= 0");
  Require(w.speed_length_scale_m > 0 && w.obstacle_length_scale_m > 0 && w.risk_length_m > 0 && w.risk_time_s > 0 &&
              w.separation_m > 0, "cost scales must be > 0");
  for (const TeammatePath& m : c.teammates) {
    Require(m.t.size() == m.x.size() && m.t.size() == m.y.size() && m.t.size() > 0, "teammate path sizes differ");
    Require(m.t.allFinite() && m.x.allFinite() && m.y.allFinite(), "teammate path must be finite");
  }
}

}  // namespace

VmcBatchCost::VmcBatchCost(const Lgl& lgl, const VmcGeometry& geometry, const CostSpec& spec,
                           bool repair_final_time, Eigen::MatrixXd basis, bool dense_positions,
                           std::vector<std::pair<int, double>> pinned)
    : lgl_(lgl),
      geometry_(geometry),
      spec_(spec),
      repair_(repair_final_time),
      basis_(std::move(basis)),
      pinned_(std::move(pinned)) {
  const int N = lgl.N;
  path_.Resize(N + 1);
  if (spec.arrival_heading_rad) arrival_unit_ = {std::cos(*spec.arrival_heading_rad), std::sin(*spec.arrival_heading_rad)};
  // Interior-node map: identity (node coordinates) or the harmonic basis.
  const Eigen::MatrixXd B = basis_.size() ? basis_ : Eigen::MatrixXd::Identity(N - 1, N - 1);
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(N + 1, N - 1);  // lambda - 1 at all nodes
  full.middleRows(1, N - 1) = B;
  // A pinned node's lambda - 1 does not depend on the decision: its row of
  // the map is 0 and its value enters as a constant offset.
  Eigen::VectorXd offset;
  if (!pinned_.empty()) {
    offset = Eigen::VectorXd::Zero(N + 1);
    for (const auto& [k, lambda_k] : pinned_) {
      Require(k >= 1 && k < N && std::isfinite(lambda_k), "pinned PCP node out of range or not finite");
      full.row(k).setZero();
      offset(k) = lambda_k - 1.0;
    }
  }
  const CostWeights& w = spec.weights;
  const bool dense = dense_positions || (w.risk_model == CostWeights::RiskModel::kSeparation && w.C0 != 0.0 && !spec.teammates.empty()) ||
                     (w.dense_obstacles && spec.obstacles != nullptr);
  if (dense) dense_ = DenseInterpolation(lgl);
  stacked_.resize(3 * (N + 1) + dense_.rows(), N - 1);
  stacked_.topRows(N + 1) = full;
  stacked_.middleRows(N + 1, N + 1) = lgl.D * full;
  stacked_.middleRows(2 * (N + 1), N + 1) = lgl.D2 * full;
  if (dense) stacked_.bottomRows(dense_.rows()) = dense_ * full;
  if (offset.size()) {
    pinned_offset_.resize(stacked_.rows());
    pinned_offset_.head(N + 1) = offset;
    pinned_offset_.segment(N + 1, N + 1) = lgl.D * offset;
    pinned_offset_.segment(2 * (N + 1), N + 1) = lgl.D2 * offset;
    if (dense) pinned_offset_.tail(dense_.rows()) = dense_ * offset;
  }
  row_offset_ = Eigen::VectorXd::Zero(stacked_.rows());
  row_offset_.head(N + 1).array() += 1.0;
  if (dense) row_offset_.tail(dense_.rows()).array() += 1.0;  // interpolation reproduces constants
  if (pinned_offset_.size()) row_offset_ += pinned_offset_;
  SetUpSplit();
  if (w.C0 != 0.0) SetUpMates();
}

void VmcBatchCost::SetUpMates() {
  const bool separation = spec_.weights.risk_model == CostWeights::RiskModel::kSeparation;
  const Eigen::Index M = dense_.rows();
  mates_.clear();
  for (const TeammatePath& m : spec_.teammates) {
    MateScreen ms;
    const Eigen::Index Mm = m.dense_x.size();
    ms.still = m.StandsStill();
    ms.uniform = Mm > 1 && m.dense_dt_s > 0;
    ms.inv_dt = ms.uniform ? 1.0 / m.dense_dt_s : 0.0;
    ms.batched = separation && M > 1 && M <= 256 && (ms.still || Mm == 1 || (ms.uniform && Mm <= (1 << 30))) &&
                 std::isfinite(ms.inv_dt) && std::isfinite(geometry_.t0_s);
    ms.q_fixed = ms.still ? Eigen::Vector2d(m.x(0), m.y(0))
                          : (Mm >= 1 ? Eigen::Vector2d(m.dense_x(0), m.dense_y(0)) : Eigen::Vector2d::Zero());
    if (ms.uniform)
      for (Eigen::Index b0 = 0; b0 < Mm; b0 += kScreenBlock) {
        const Eigen::Index len = std::min<Eigen::Index>(kScreenBlock, Mm - b0);
        ms.blocks.emplace_back(m.dense_x.segment(b0, len).minCoeff(), m.dense_x.segment(b0, len).maxCoeff(),
                               m.dense_y.segment(b0, len).minCoeff(), m.dense_y.segment(b0, len).maxCoeff());
      }
    mates_.push_back(std::move(ms));
  }
}

void VmcBatchCost::SetUpSplit() {
  // Decision: the LGL nodes, the dense samples and sin(m pi h) are symmetric
  // under the reflection tau -> -tau (node k -> N - k): the harmonic of mode m
  // is even (m odd) or odd (m even) about the middle of the path, D flips the
  // parity and D^2 keeps it. So every row of stacked_ has a mirrored row equal
  // to it up to one sign per column parity, and the swarm's product needs only
  // one row of each pair, with the decision rows split by parity: about half
  // the multiply-adds. The symmetry is checked, not assumed (pinned nodes
  // break it, node coordinates mix the columns), to 1e-9 of each row's
  // largest entry: what LGL's rounding leaves.
  split_ = false;
  const int N = lgl_.N;
  const Eigen::Index R = stacked_.rows(), C = stacked_.cols();
  std::vector<Eigen::Index> mirror(static_cast<size_t>(R));
  for (int b = 0; b < 3; ++b)
    for (int k = 0; k <= N; ++k) mirror[static_cast<size_t>(b * (N + 1) + k)] = b * (N + 1) + (N - k);
  const Eigen::Index nd = dense_.rows();
  for (Eigen::Index m = 0; m < nd; ++m) mirror[static_cast<size_t>(3 * (N + 1) + m)] = 3 * (N + 1) + (nd - 1 - m);
  constexpr double kTol = 1e-9;
  auto close = [](double a, double b, double scale) { return std::abs(a - b) <= kTol * scale; };
  // Column parities from the lambda rows: +1 even (lambda_{N-k} = lambda_k), -1 odd.
  std::vector<double> parity(static_cast<size_t>(C), 0.0);
  for (Eigen::Index c = 0; c < C; ++c) {
    Eigen::Index kb = 0;
    for (Eigen::Index k = 1; 2 * k < N; ++k)
      if (std::abs(stacked_(k, c)) > std::abs(stacked_(kb, c))) kb = k;
    const double g = stacked_(kb, c);
    if (g == 0.0) return;
    const double ratio = stacked_(N - kb, c) / g;
    if (close(ratio, 1.0, 1.0)) {
      parity[static_cast<size_t>(c)] = 1.0;
    } else if (close(ratio, -1.0, 1.0)) {
      parity[static_cast<size_t>(c)] = -1.0;
    } else {
      return;
    }
  }
  // Every mirrored pair: one sign sigma with row r' = sigma parity(c) row r.
  std::vector<double> sigma(static_cast<size_t>(R), 1.0);
  for (Eigen::Index r = 0; r < R; ++r) {
    const Eigen::Index q = mirror[static_cast<size_t>(r)];
    if (q <= r) continue;
    const double scale = std::max(stacked_.row(r).cwiseAbs().maxCoeff(), stacked_.row(q).cwiseAbs().maxCoeff());
    if (scale == 0.0) continue;
    Eigen::Index cb = 0;
    stacked_.row(r).cwiseAbs().maxCoeff(&cb);
    const double sg = stacked_(q, cb) / (parity[static_cast<size_t>(cb)] * stacked_(r, cb)) > 0 ? 1.0 : -1.0;
    for (Eigen::Index c = 0; c < C; ++c)
      if (!close(stacked_(q, c), sg * parity[static_cast<size_t>(c)] * stacked_(r, c), scale)) return;
    sigma[static_cast<size_t>(q)] = sg;
  }
  plus_cols_.clear();
  minus_cols_.clear();
  for (Eigen::Index c = 0; c < C; ++c) (parity[static_cast<size_t>(c)] > 0 ? plus_cols_ : minus_cols_).push_back(static_cast<int>(c));
  if (plus_cols_.empty() || minus_cols_.empty()) return;
  std::vector<Eigen::Index> reps;
  rep_.assign(static_cast<size_t>(R), 0);
  sign_plus_.assign(static_cast<size_t>(R), 1.0);
  sign_minus_.assign(static_cast<size_t>(R), 1.0);
  for (Eigen::Index r = 0; r < R; ++r) {
    if (mirror[static_cast<size_t>(r)] < r) continue;
    rep_[static_cast<size_t>(r)] = static_cast<int>(reps.size());
    reps.push_back(r);
  }
  for (Eigen::Index r = 0; r < R; ++r) {
    const Eigen::Index q = mirror[static_cast<size_t>(r)];
    if (q >= r) continue;  // a representative
    // value(r) = sigma (P(q) - M(q)) where value(q) = P(q) + M(q).
    rep_[static_cast<size_t>(r)] = rep_[static_cast<size_t>(q)];
    sign_plus_[static_cast<size_t>(r)] = sigma[static_cast<size_t>(r)];
    sign_minus_[static_cast<size_t>(r)] = -sigma[static_cast<size_t>(r)];
  }
  const Eigen::Index H = static_cast<Eigen::Index>(reps.size());
  g_plus_.resize(static_cast<Eigen::Index>(plus_cols_.size()), H);
  g_minus_.resize(static_cast<Eigen::Index>(minus_cols_.size()), H);
  for (Eigen::Index h = 0; h < H; ++h) {
    for (size_t j = 0; j < plus_cols_.size(); ++j) g_plus_(static_cast<Eigen::Index>(j), h) = stacked_(reps[static_cast<size_t>(h)], plus_cols_[j]);
    for (size_t j = 0; j < minus_cols_.size(); ++j) g_minus_(static_cast<Eigen::Index>(j), h) = stacked_(reps[static_cast<size_t>(h)], minus_cols_[j]);
  }
  split_ = true;
}

void VmcBatchCost::Decode(const Eigen::VectorXd& x, Eigen::VectorXd* lambda, double* tf_s, VmcPath* path) const {
  const int N = lgl_.N;
  lambda->resize(N + 1);
  (*lambda)(0) = 1.0;
  (*lambda)(N) = 1.0;
  if (basis_.size()) {
    lambda->segment(1, N - 1) = (basis_ * x.head(N - 1)).array() + 1.0;
  } else {
    lambda->segment(1, N - 1) = x.head(N - 1).array() + 1.0;
  }
  for (const auto& [k, lambda_k] : pinned_) (*lambda)(k) = lambda_k;
  EvaluateVmcPath(lgl_, geometry_, *lambda, x(N - 1), path);
  if (dense_.size()) {
    const Eigen::VectorXd ld = dense_ * *lambda;
    EvaluateDensePositions(geometry_, ld.data(), path);
  }
  if (repair_) RepairFinalTime(path, geometry_.t0_s, spec_.v_max_mps, spec_.w_max_radps);
  *tf_s = path->t(N);
}

void VmcBatchCost::operator()(const Eigen::MatrixXd& X, Eigen::VectorXd& J) {
  if (X.cols() == 0) return;
  EvaluateSwarm(X, J);
}

namespace {

// One row of stacked_ * X + offset for every particle: a p[s] + b m[s] + off
// (the split's two parities, or one full product with b = 0).
struct SwarmRow {
  const double* p;
  const double* m;
  double a, b, off;
};

// Per-particle scratch columns of VmcBatchCost::particle_: the sums and
// maxima that start at zero first (kZeroed of them), then the outputs.
enum ParticleColumn {
  kRate2, kTangent, kChord, kStart, kPen, kPenDense, kSpeed, kTurn, kZeroed = kTurn + 1,
  kUx = kZeroed, kUy, kQ, kW, kTr, kRisk, kParticleScratch
};
constexpr int kScreenColumns = 8;

// (4.16), (4.19), (4.20), (4.25), (4.27) at one node for every particle, with
// the final time factored out: in tau, x_a' = u / T and x_a'' = a / T^2 with
// u = 2 lambda_tau e + lambda (goal - start), a = 4 lambda_tautau e +
// 4 lambda_tau (goal - start), e = x_p(t_k) - x_r, T = t_f - t0 (4.15). So
// v = |u| / T and w = (u x a) / (|u|^2 T): the node's rate ratio
// max(v / v_max, |w| / w_max) is rho / T with rho independent of T.
// rate2 keeps max_k rho^2 (where u = 0 the numerator is 0 too and w is 0, as
// EvaluateVmcPath). kRates: also leave |u|^2 and (u x a) / |u|^2 in q and wq
// (the limit penalties without the repair). kDir: also leave u.
template <bool kRates, bool kDir>
void SwarmNode(Eigen::Index S, SwarmRow L, SwarmRow L1, SwarmRow L2, double ex, double ey, double dxp, double dyp,
               double rx, double ry, double iv2, double iw2, double* __restrict x, double* __restrict y,
               double* __restrict rate2, double* __restrict ux_out, double* __restrict uy_out, double* __restrict q_out,
               double* __restrict wq_out) {
  for (Eigen::Index s = 0; s < S; ++s) {
    const double l = L.a * L.p[s] + L.b * L.m[s] + L.off;
    const double d1 = 2.0 * (L1.a * L1.p[s] + L1.b * L1.m[s] + L1.off);
    const double d2 = 4.0 * (L2.a * L2.p[s] + L2.b * L2.m[s] + L2.off);
    const double ux = d1 * ex + l * dxp, uy = d1 * ey + l * dyp;
    const double ax = d2 * ex + 2.0 * d1 * dxp, ay = d2 * ey + 2.0 * d1 * dyp;
    const double q = ux * ux + uy * uy;
    const double wq = (ux * ay - uy * ax) / std::max(q, 1e-300);
    rate2[s] = std::max(rate2[s], std::max(q * iv2, wq * wq * iw2));
    x[s] = rx + l * ex;  // (4.16)
    y[s] = ry + l * ey;
    if constexpr (kRates) {
      q_out[s] = q;
      wq_out[s] = wq;
    }
    if constexpr (kDir) {
      ux_out[s] = ux;
      uy_out[s] = uy;
    }
  }
}

// d2[s]: the squared distance from sample (dx, dy) to the teammate's position
// interpolated between (x0, y0) and (x1, y1) at fraction a (ScreenSamples).
void SwarmScreen(Eigen::Index S, const double* __restrict dx, const double* __restrict dy, const double* __restrict a,
                 const double* __restrict x0, const double* __restrict x1, const double* __restrict y0,
                 const double* __restrict y1, double* __restrict d2) {
  for (Eigen::Index s = 0; s < S; ++s) {
    const double ex = dx[s] - (x0[s] + a[s] * (x1[s] - x0[s]));
    const double ey = dy[s] - (y0[s] + a[s] * (y1[s] - y0[s]));
    d2[s] = ex * ex + ey * ey;
  }
}

// chord[s] += |gamma_err| of the chord from node k to the goal (4.31).
void SwarmChords(Eigen::Index S, const double* __restrict xN, const double* __restrict yN, const double* __restrict xk,
                 const double* __restrict yk, double ux, double uy, double* __restrict chord) {
  for (Eigen::Index s = 0; s < S; ++s) chord[s] += kernels::ChordAngleError(xN[s] - xk[s], yN[s] - yk[s], ux, uy);
}

}  // namespace

void VmcBatchCost::EvaluateSwarm(const Eigen::MatrixXd& X, Eigen::VectorXd& J) {
  const int N = lgl_.N, n = N + 1;
  const Eigen::Index S = X.cols();
  const CostWeights& w = spec_.weights;
  if (split_) {
    // The parities' coordinates with the particles down the columns (S x
    // columns), so the product's packing copies contiguous columns.
    x_plus_.resize(S, static_cast<Eigen::Index>(plus_cols_.size()));
    x_minus_.resize(S, static_cast<Eigen::Index>(minus_cols_.size()));
    auto gather = [&](const std::vector<int>& cols, Eigen::MatrixXd& out) {
      for (size_t j = 0; j < cols.size(); ++j) {
        const double* src = X.data() + cols[j];
        double* dst = out.col(static_cast<Eigen::Index>(j)).data();
        for (Eigen::Index s = 0; s < S; ++s) dst[s] = src[s * X.rows()];
      }
    };
    gather(plus_cols_, x_plus_);
    gather(minus_cols_, x_minus_);
    y_plus_.noalias() = x_plus_ * g_plus_;  // S x representatives
    y_minus_.noalias() = x_minus_ * g_minus_;
  } else {
    y_plus_.noalias() = X.topRows(N - 1).transpose() * stacked_.transpose();  // S x rows
  }
  auto row = [&](Eigen::Index r) -> SwarmRow {
    if (split_) {
      const Eigen::Index h = rep_[static_cast<size_t>(r)];
      return {y_plus_.col(h).data(), y_minus_.col(h).data(), sign_plus_[static_cast<size_t>(r)],
              sign_minus_[static_cast<size_t>(r)], row_offset_(r)};
    }
    return {y_plus_.col(r).data(), y_plus_.col(r).data(), 1.0, 0.0, row_offset_(r)};
  };
  px_.resize(S, n);
  py_.resize(S, n);
  particle_.resize(S, kParticleScratch);
  particle_.leftCols(kZeroed).setZero();
  if (smooth_kappa_ > 0) {
    rho_v_.resize(S, n);
    rho_w_.resize(S, n);
  }
  double* rate2 = particle_.col(kRate2).data();
  double* ux = particle_.col(kUx).data();
  double* uy = particle_.col(kUy).data();
  double* tangent = particle_.col(kTangent).data();
  double* start = particle_.col(kStart).data();
  double* pen = particle_.col(kPen).data();
  double* pen_dense = particle_.col(kPenDense).data();
  double* speed = particle_.col(kSpeed).data();
  double* turn = particle_.col(kTurn).data();
  double* q = particle_.col(kQ).data();
  double* wq = particle_.col(kW).data();
  const VmcGeometry& g = geometry_;
  const double dxp = g.goal.x() - g.start.x(), dyp = g.goal.y() - g.start.y();
  const double rx = g.reference.x(), ry = g.reference.y();
  const double sx = g.start.x() - rx, sy = g.start.y() - ry;
  const double iv2 = 1.0 / (spec_.v_max_mps * spec_.v_max_mps), iw2 = 1.0 / (spec_.w_max_radps * spec_.w_max_radps);
  const double t0 = g.t0_s;
  const double* tf = X.row(N - 1).data();  // stride X.rows()
  const Eigen::Index xs = X.rows();
  // The nodes whose direction u a term reads: the start heading (I_S) and
  // the arrival tangent (I_F).
  const bool start_term = spec_.start_heading_rad.has_value();
  const bool tangent_term = spec_.arrival_heading_rad && w.I_F != 0.0;
  for (int k = 0; k < n; ++k) {
    const double h = 0.5 * (lgl_.tau(k) + 1.0);
    const double ex = sx + h * dxp, ey = sy + h * dyp;  // x_p(t_k) - x_r
    const SwarmRow L = row(k), L1 = row(n + k), L2 = row(2 * n + k);
    const bool dir = (k == 0 && start_term) || (k == N && tangent_term);
    double* xk = px_.col(k).data();
    double* yk = py_.col(k).data();
    if (smooth_kappa_ > 0) {
      SwarmNode<true, true>(S, L, L1, L2, ex, ey, dxp, dyp, rx, ry, iv2, iw2, xk, yk, rate2, ux, uy, q, wq);
      double* rv = rho_v_.col(k).data();
      double* rw = rho_w_.col(k).data();
      const double iw = std::sqrt(iw2), iv = std::sqrt(iv2);
      for (Eigen::Index s = 0; s < S; ++s) {
        rv[s] = std::sqrt(q[s]) * iv;
        rw[s] = std::abs(wq[s]) * iw;
      }
    } else if (repair_) {
      if (dir) {
        SwarmNode<false, true>(S, L, L1, L2, ex, ey, dxp, dyp, rx, ry, iv2, iw2, xk, yk, rate2, ux, uy, q, wq);
      } else {
        SwarmNode<false, false>(S, L, L1, L2, ex, ey, dxp, dyp, rx, ry, iv2, iw2, xk, yk, rate2, ux, uy, q, wq);
      }
    } else {
      SwarmNode<true, true>(S, L, L1, L2, ex, ey, dxp, dyp, rx, ry, iv2, iw2, xk, yk, rate2, ux, uy, q, wq);
      // The limit penalties of EvaluateCost at the requested final time.
      for (Eigen::Index s = 0; s < S; ++s) {
        const double T = tf[s * xs] - t0;
        speed[s] += std::max(0.0, std::sqrt(q[s]) / T - spec_.v_max_mps);
        turn[s] += std::max(0.0, std::abs(wq[s]) / T - spec_.w_max_radps);
      }
    }
    if (k == 0 && start_term) {
      const double h0 = *spec_.start_heading_rad;
      for (Eigen::Index s = 0; s < S; ++s) start[s] = w.I_S * std::abs(WrapAngle(FastAtan2(uy[s], ux[s]) - h0));
    }
    if (k == N && tangent_term) {
      const double gd = *spec_.arrival_heading_rad;
      for (Eigen::Index s = 0; s < S; ++s) tangent[s] = w.I_F * std::abs(WrapAngle(gd - FastAtan2(uy[s], ux[s])));
    }
  }
  // (4.31)'s chords from the last nodes to the goal, as TerminalAngleError.
  double* chord = particle_.col(kChord).data();
  if (spec_.arrival_heading_rad) {
    constexpr int kMaxTerms = 64;
    const int k0 = std::max(0, N - std::min(w.angle_nodes, kMaxTerms));
    const double* xN = px_.col(N).data();
    const double* yN = py_.col(N).data();
    const double gx = arrival_unit_.x(), gy = arrival_unit_.y();
    for (int k = k0; k < N; ++k) {
      const double* xk = px_.col(k).data();
      const double* yk = py_.col(k).data();
      SwarmChords(S, xN, yN, xk, yk, gx, gy, chord);
    }
  }
  // Dense positions (particles along the rows), as EvaluateDensePositions,
  // where the obstacle term or the separation risk reads them.
  const bool risk = w.C0 != 0.0 && !spec_.teammates.empty();
  const bool separation = w.risk_model == CostWeights::RiskModel::kSeparation;
  const bool dense_obstacles = spec_.obstacles && w.dense_obstacles && dense_.size();
  const Eigen::Index nd = dense_.rows();
  if (dense_.size() && (dense_obstacles || (risk && separation))) {
    pdx_.resize(S, nd);
    pdy_.resize(S, nd);
    for (Eigen::Index m = 0; m < nd; ++m) {
      const SwarmRow D = row(3 * n + m);
      const double h = static_cast<double>(m) / (kDenseSamples - 1);
      const double ex = g.start.x() + h * dxp - rx, ey = g.start.y() + h * dyp - ry;
      double* dx = pdx_.col(m).data();
      double* dy = pdy_.col(m).data();
      for (Eigen::Index s = 0; s < S; ++s) {
        const double l = D.a * D.p[s] + D.b * D.m[s] + D.off;
        dx[s] = rx + l * ex;
        dy[s] = ry + l * ey;
      }
    }
  }
  // (4.28)'s obstacle term at the nodes (and the dense samples).
  if (spec_.obstacles) {
    for (int k = 0; k < n; ++k)
      spec_.obstacles->InversePenaltyEach(px_.col(k).data(), py_.col(k).data(), static_cast<int>(S), pen);
    if (dense_obstacles)
      for (Eigen::Index m = 0; m < nd; ++m)
        spec_.obstacles->InversePenaltyEach(pdx_.col(m).data(), pdy_.col(m).data(), static_cast<int>(S), pen_dense);
  }
  // The final time after the repair (RepairFinalTime: the least time at
  // which every node is within the limits, when t_f is shorter), and J with
  // EvaluateCost's terms in CostTerms::total()'s order.
  const double c_obstacle = w.C3 * w.obstacle_length_scale_m;
  const double c_speed = w.C1 / w.speed_length_scale_m;
  double* tr = particle_.col(kTr).data();
  if (smooth_kappa_ > 0) {
    for (Eigen::Index s = 0; s < S; ++s) {
      const double T = tf[s * xs] - t0, beta = smooth_kappa_ / T;
      double m = T;
      for (int k = 0; k < n; ++k) m = std::max({m, rho_v_(s, k), rho_w_(s, k)});
      double sum = std::exp(beta * (T - m));
      for (int k = 0; k < n; ++k) sum += std::exp(beta * (rho_v_(s, k) - m)) + std::exp(beta * (rho_w_(s, k) - m));
      tr[s] = m + std::log(sum) / beta;
    }
  } else {
    for (Eigen::Index s = 0; s < S; ++s) {
      const double T = tf[s * xs] - t0;
      tr[s] = T;
      if (repair_) {
        const double r = std::sqrt(rate2[s]) / T;
        if (r > 1.0) tr[s] = T * (r * (1.0 + 1e-12));
      }
    }
  }
  double* risk_sum = particle_.col(kRisk).data();
  if (risk) SwarmRisk(S, tr, risk_sum);
  for (Eigen::Index s = 0; s < S; ++s) {
    const double t_end = t0 + tr[s];
    const double time = spec_.arrival_time_s ? w.I_T * std::abs(*spec_.arrival_time_s - t_end) : t_end - t0;
    const double angle = spec_.arrival_heading_rad ? w.I_A * chord[s] + tangent[s] : 0.0;
    const double obstacle = spec_.obstacles ? c_obstacle * (pen[s] + pen_dense[s]) : 0.0;
    const double risk_term = risk ? w.C0 * risk_sum[s] : 0.0;
    J(s) = time + angle + start[s] + risk_term + c_speed * speed[s] + w.C2 * turn[s] + obstacle;
  }
}

void VmcBatchCost::SetRepairSmoothing(double kappa) {
  Require(std::isfinite(kappa) && kappa >= 0, "repair smoothing: kappa must be finite and >= 0");
  Require(kappa == 0 || repair_, "repair smoothing: needs the final-time repair");
  smooth_kappa_ = kappa;
}

void VmcBatchCost::SwarmRisk(Eigen::Index S, const double* tr, double* risk) {
  // The sum over teammates of EvaluateCost's risk terms, per particle, on
  // its node times t0 + h_k T_r and positions and its dense samples.
  const CostWeights& w = spec_.weights;
  const int N = lgl_.N, n = N + 1;
  const double t0 = geometry_.t0_s;
  const bool separation = w.risk_model == CostWeights::RiskModel::kSeparation;
  const Eigen::Index M = dense_.rows();
  auto scalar_risk = [&](Eigen::Index s, const TeammatePath& m) {
    VmcPath& p = path_;
    p.Resize(n);
    for (int k = 0; k < n; ++k) {
      p.t(k) = t0 + 0.5 * (lgl_.tau(k) + 1.0) * tr[s];
      p.x(k) = px_(s, k);
      p.y(k) = py_(s, k);
    }
    if (separation && M > 0) {
      p.dense_x = pdx_.row(s).transpose();
      p.dense_y = pdy_.row(s).transpose();
    } else {
      p.dense_x.resize(0);
      p.dense_y.resize(0);
    }
    return separation ? SeparationRisk(p, SpanOf(p, /*with_step=*/false), m, w.separation_m)
                      : CollisionRisk(p, m, w.risk_length_m, w.risk_time_s, w.risk_ignore_radius_m);
  };
  std::fill(risk, risk + S, 0.0);
  screen_.resize(S, kScreenColumns);
  seg_.resize(static_cast<size_t>(S));
  double* tsum = screen_.col(0).data();
  double* tspan = screen_.col(1).data();
  double* frac = screen_.col(2).data();
  double* qx0 = screen_.col(3).data();
  double* qx1 = screen_.col(4).data();
  double* qy0 = screen_.col(5).data();
  double* qy1 = screen_.col(6).data();
  double* d2 = screen_.col(7).data();
  int* seg = seg_.data();
  near_.resize(static_cast<size_t>(S));
  for (Eigen::Index s = 0; s < S; ++s)
    tspan[s] = (t0 + 0.5 * (lgl_.tau(N) + 1.0) * tr[s]) - (t0 + 0.5 * (lgl_.tau(0) + 1.0) * tr[s]);
  for (size_t i = 0; i < spec_.teammates.size(); ++i) {
    // SeparationRisk's screening (ScreenSamples) and exact terms, sample by
    // sample with the particles side by side; the same sums in the same
    // order. Elsewhere (the kernel model, a teammate interpolated between
    // its nodes) particle by particle.
    const TeammatePath& m = spec_.teammates[i];
    const MateScreen& ms = mates_[i];
    if (!ms.batched) {
      for (Eigen::Index s = 0; s < S; ++s) risk[s] += scalar_risk(s, m);
      continue;
    }
    const bool still = ms.still, uniform = ms.uniform;
    const double inv_dt = ms.inv_dt;
    const Eigen::Vector2d& q_fixed = ms.q_fixed;
    const Eigen::Index Mm = m.dense_x.size();
    const double inv_sep = 1.0 / w.separation_m;
    const kernels::SeparationReach reach = kernels::ReachOf(w.separation_m);
    const double far2 = reach.far2, loose = reach.loose, loose2 = loose * loose;
    const double last = static_cast<double>(Mm - 1), mt0 = m.dense_t0_s;
    const int imax = static_cast<int>(Mm - 2);
    const double* mx = m.dense_x.data();
    const double* my = m.dense_y.data();
    std::fill(tsum, tsum + S, 0.0);
    // A sample k whose positions over all particles lie in a box more than
    // the screening margin away from every position the teammate takes in
    // the window of the particles' times for k flags no particle: skipped.
    // The window's teammate positions lie in the box of its samples
    // seg_lo - 1 .. seg_hi + 2 (the boxes of MateScreen::blocks).
    const double gap = loose * (1.0 + 1e-9) + 1e-9;
    const double span_lo = *std::min_element(tspan, tspan + S), span_hi = *std::max_element(tspan, tspan + S);
    const std::vector<Eigen::Vector4d>& blocks = ms.blocks;
    for (Eigen::Index k = 0; k < M; ++k) {
      const double* dx = pdx_.col(k).data();
      const double* dy = pdy_.col(k).data();
      Eigen::Vector4d mate_box(q_fixed.x(), q_fixed.x(), q_fixed.y(), q_fixed.y());
      if (uniform) {
        const double f_lo = (t0 + span_lo / static_cast<double>(M - 1) * static_cast<double>(k) - mt0) * inv_dt;
        const double f_hi = (t0 + span_hi / static_cast<double>(M - 1) * static_cast<double>(k) - mt0) * inv_dt;
        if (!std::isfinite(f_lo) || !std::isfinite(f_hi)) {
          mate_box = Eigen::Vector4d(-INFINITY, INFINITY, -INFINITY, INFINITY);
        } else {
          const double lo = std::clamp(std::floor(f_lo) - 1.0, 0.0, last), hi = std::clamp(std::floor(f_hi) + 2.0, 0.0, last);
          const Eigen::Index b_lo = static_cast<Eigen::Index>(lo) / kScreenBlock;
          const Eigen::Index b_hi = static_cast<Eigen::Index>(hi) / kScreenBlock;
          mate_box = blocks[static_cast<size_t>(b_lo)];
          for (Eigen::Index b = b_lo + 1; b <= b_hi; ++b) {
            const Eigen::Vector4d& q = blocks[static_cast<size_t>(b)];
            mate_box = Eigen::Vector4d(std::min(mate_box(0), q(0)), std::max(mate_box(1), q(1)),
                                       std::min(mate_box(2), q(2)), std::max(mate_box(3), q(3)));
          }
        }
      }
      double x_lo = dx[0], x_hi = dx[0], y_lo = dy[0], y_hi = dy[0];
      for (Eigen::Index s = 1; s < S; ++s) {
        x_lo = std::min(x_lo, dx[s]);
        x_hi = std::max(x_hi, dx[s]);
        y_lo = std::min(y_lo, dy[s]);
        y_hi = std::max(y_hi, dy[s]);
      }
      if (x_lo - mate_box(1) > gap || mate_box(0) - x_hi > gap || y_lo - mate_box(3) > gap ||
          mate_box(2) - y_hi > gap)
        continue;
      if (uniform) {
        for (Eigen::Index s = 0; s < S; ++s) {
          const double t = t0 + tspan[s] / static_cast<double>(M - 1) * static_cast<double>(k);
          double f = (t - mt0) * inv_dt;
          f = f > 0.0 ? (f < last ? f : last) : 0.0;
          seg[s] = std::min(static_cast<int>(f), imax);
          frac[s] = f - static_cast<double>(seg[s]);
        }
        for (Eigen::Index s = 0; s < S; ++s) {
          qx0[s] = mx[seg[s]];
          qx1[s] = mx[seg[s] + 1];
          qy0[s] = my[seg[s]];
          qy1[s] = my[seg[s] + 1];
        }
        SwarmScreen(S, dx, dy, frac, qx0, qx1, qy0, qy1, d2);
      } else {
        for (Eigen::Index s = 0; s < S; ++s) {
          const double ex = dx[s] - q_fixed.x(), ey = dy[s] - q_fixed.y();
          d2[s] = ex * ex + ey * ey;
        }
      }
      int count = 0;
      for (Eigen::Index s = 0; s < S; ++s) {
        near_[static_cast<size_t>(count)] = static_cast<int>(s);
        count += d2[s] <= loose2 ? 1 : 0;
      }
      for (int c = 0; c < count; ++c) {
        const Eigen::Index s = near_[static_cast<size_t>(c)];
        const double t = t0 + tspan[s] * static_cast<double>(k) / static_cast<double>(M - 1);
        const Eigen::Vector2d q = still ? q_fixed : m.At(t);
        const double ex = dx[s] - q.x(), ey = dy[s] - q.y();
        if (ex * ex + ey * ey <= far2) tsum[s] += kernels::SeparationTerm(ex, ey, inv_sep);
      }
    }
    for (Eigen::Index s = 0; s < S; ++s) risk[s] += tsum[s];
  }
}

void VmcBatchCost::Prepare(const Eigen::MatrixXd& X) {
  const int N = lgl_.N;
  const Eigen::Index S = X.cols();
  if (out_.cols() != S) out_.resize(stacked_.rows(), S);
  // All particles' PCP nodes and derivatives (4.15) in one matrix product;
  // D annihilates constants, so lambda = 1 + B c gives D lambda = (D B) c.
  out_.noalias() = stacked_ * X.topRows(N - 1);
  if (pinned_offset_.size()) out_.colwise() += pinned_offset_;
  out_.topRows(N + 1).array() += 1.0;
  if (dense_.size()) out_.bottomRows(dense_.rows()).array() += 1.0;  // interpolation reproduces constants
}

double VmcBatchCost::Evaluate(const Eigen::MatrixXd& X, Eigen::Index s) {
  const int N = lgl_.N;
  const double* col = out_.col(s).data();
  EvaluateVmcPathFromDerivatives(lgl_, geometry_, col, col + (N + 1), col + 2 * (N + 1), X(N - 1, s), &path_,
                                 /*headings=*/false);
  if (dense_.size()) EvaluateDensePositions(geometry_, col + 3 * (N + 1), &path_);
  if (repair_) RepairFinalTime(&path_, geometry_.t0_s, spec_.v_max_mps, spec_.w_max_radps);
  return EvaluateCost(path_, spec_, arrival_unit_).total();
}

namespace {
Eigen::VectorXd WeightFractions(const Lgl& lgl) {
  Eigen::VectorXd frac(lgl.N + 1);  // w_{0:k} / w_{0:N}
  double acc = 0.0;
  const double total = lgl.weights.sum();
  for (int k = 0; k <= lgl.N; ++k) {
    acc += lgl.weights(k);
    frac(k) = acc / total;
  }
  return frac;
}
}  // namespace

std::optional<Eigen::VectorXd> ApproachLineLambdas(const Lgl& lgl, const VmcGeometry& g, double gamma_d_rad, int n) {
  const int N = lgl.N;
  Require(n >= 1 && n <= N - 1, "approach line: the number of pinned nodes must be in 1..N-1");
  Require(std::isfinite(gamma_d_rad), "approach line: gamma_d must be finite");
  const Eigen::Vector2d d(std::cos(gamma_d_rad), std::sin(gamma_d_rad));
  const Eigen::Vector2d b = g.goal - g.reference;
  Eigen::VectorXd lam(n);
  double s_prev = std::numeric_limits<double>::infinity();
  for (int j = 0; j < n; ++j) {
    const int k = N - n + j;
    const double h = 0.5 * (lgl.tau(k) + 1.0);
    const Eigen::Vector2d u = g.start + h * (g.goal - g.start) - g.reference;  // x_p(t_k) - x_r
    // lambda u + s d = goal - x_r, by Cramer's rule.
    const double det = u.x() * d.y() - u.y() * d.x();
    if (!(std::abs(det) > 1e-9 * u.norm())) return std::nullopt;  // ray (nearly) parallel to the line
    const double lambda = (b.x() * d.y() - b.y() * d.x()) / det;
    const double s = (u.x() * b.y() - u.y() * b.x()) / det;
    if (!(lambda > 0 && s > 0 && s < s_prev) || !std::isfinite(lambda)) return std::nullopt;
    lam(j) = lambda;
    s_prev = s;
  }
  return lam;
}

Eigen::MatrixXd HarmonicBasis(const Lgl& lgl) {
  const int N = lgl.N;
  Eigen::MatrixXd B(N - 1, N - 1);
  for (int k = 1; k < N; ++k) {
    const double h = 0.5 * (lgl.tau(k) + 1.0);  // normalised time of node k
    for (int m = 1; m < N; ++m) B(k - 1, m - 1) = std::sin(m * std::numbers::pi * h);
  }
  return B;
}

Eigen::MatrixXd HarmonicInitialLambdas(const Lgl& lgl, int particles, int harmonics, double amplitude, Rng& rng) {
  const int N = lgl.N;
  const Eigen::VectorXd frac = WeightFractions(lgl);
  Eigen::MatrixXd L(N - 1, particles);
  std::vector<double> r(harmonics + 1);
  for (int s = 0; s < particles; ++s) {
    for (double& v : r) v = rng.Uniform(-1.0, 1.0);
    for (int k = 1; k < N; ++k) {
      double sum = 0.0;
      for (int m = 0; m <= harmonics; ++m) sum += r[m] * amplitude * std::sin(m * std::numbers::pi * frac(k));
      L(k - 1, s) = 1.0 + sum;  // (4.22)
    }
  }
  return L;
}

namespace {
// `restarts` independent runs of `once(stream, r)`, each from its own stream
// derived from one draw of rng, on up to `jobs` threads; the result of least
// cost (ties: the lowest r), so neither the thread count nor the order the
// runs finish in changes it.
// With a stop cost, the runs go in rounds of kRestartRound (whatever `jobs`),
// and no further round starts once a run has reached it: the runs made, and
// so the result, still do not depend on the thread count.
constexpr int kRestartRound = 2;
template <class Result, class Once>
Result BestOfRestarts(int restarts, int jobs, Rng& rng, Once once, double stop_cost = -1.0) {
  const std::uint64_t base = rng.NextU64();
  std::vector<Result> runs(static_cast<size_t>(restarts));
  const int round = stop_cost >= 0 ? kRestartRound : restarts;
  int done = 0;
  while (done < restarts) {
    const int from = done, n = std::min(round, restarts - done);
    ParallelFor(n, jobs, [&](long i, int) {
      const long r = from + i;
      Rng stream = Rng::Derive(base, {static_cast<std::uint64_t>(r)});
      runs[static_cast<size_t>(r)] = once(stream, static_cast<int>(r));
    });
    done += n;
    if (std::any_of(runs.begin() + from, runs.begin() + done, [&](const Result& x) { return x.cost <= stop_cost; }))
      break;
  }
  size_t best = 0;
  for (size_t r = 1; r < static_cast<size_t>(done); ++r)
    if (runs[r].cost < runs[best].cost) best = r;
  return std::move(runs[best]);
}
}  // namespace

namespace {
// The particles a swarm seeds besides the problem's warm starts: none, the
// grid-path guess (VmcpsoOptions::path_guess), or the ray-chain guesses of a
// pinned search (RayGuessDecisions).
enum class Seeds { kNone, kGridPath, kRayChains };
// The ray-chain guesses of a problem's pinned searches, made by the first
// search that needs them and reused by the later ones (they depend on the
// problem and the box only, not on the stream).
using ChainCache = std::optional<std::vector<Eigen::VectorXd>>;
}  // namespace

// One swarm of Algorithm 5 (PlanVmcpso runs options.restarts of them).
// chains: where kRayChains takes its guesses from, and leaves them.
PlanResult PlanVmcpsoOnce(const VmcpsoProblem& problem, const VmcpsoOptions& options, const Lgl& lgl, Rng& rng,
                          Seeds seeds, ChainCache* chains = nullptr);

PlanResult PlanVmcpso(const VmcpsoProblem& problem, const VmcpsoOptions& options, Rng& rng) {
  Require(options.nodes >= 2, "nodes (N) must be >= 2, got " + std::to_string(options.nodes));
  return PlanVmcpso(problem, options, MakeLgl(options.nodes), rng);
}

namespace {
bool ExactTerminalApplies(const VmcpsoProblem& problem, const VmcpsoOptions& options, const Lgl& lgl);
// options.restarts swarms of PlanVmcpsoOnce, the best kept.
// seeds applies to the first swarm only; the grid-path guess only with
// options.path_guess.
PlanResult PlanVmcpsoSwarms(const VmcpsoProblem& problem, const VmcpsoOptions& options, const Lgl& lgl, Rng& rng,
                            Seeds seeds, ChainCache* chains = nullptr);
// The decision vector, without pinned nodes, of the path of plan r.
Eigen::VectorXd FreeDecision(const PlanResult& r, const Lgl& lgl, const VmcpsoOptions& options);
// One swarm of `options` in a box of options.local_width times its width
// around `center` (clamped to the box), with `center` as its first particle.
PlanResult PlanLocalSwarm(const VmcpsoProblem& problem, const VmcpsoOptions& options, const Lgl& lgl, Rng& rng,
                          const Eigen::VectorXd& center);
}  // namespace

PlanResult PlanVmcpso(const VmcpsoProblem& problem, const VmcpsoOptions& options, const Lgl& lgl, Rng& rng) {
  Require(options.restarts >= 1, "restarts must be >= 1, got " + std::to_string(options.restarts));
  Require(options.jobs >= 1, "jobs must be >= 1, got " + std::to_string(options.jobs));
  Require(options.pinned_attempts >= 1, "pinned_attempts must be >= 1, got " + std::to_string(options.pinned_attempts));
  Require(options.fallback_restarts >= 0,
          "fallback_restarts must be >= 0, got " + std::to_string(options.fallback_restarts));
  Require(options.local_iterations >= 0,
          "local_iterations must be >= 0, got " + std::to_string(options.local_iterations));
  Require(std::isfinite(options.local_width) && options.local_width > 0 && options.local_width <= 1,
          "local_width must be in (0, 1]");
  ValidateProblem(problem, options);
  if (!options.exact_terminal || !ExactTerminalApplies(problem, options, lgl)) {
    // SetUpSwarm pins exactly when options.exact_terminal is set.
    VmcpsoOptions plain = options;
    plain.exact_terminal = false;
    return PlanVmcpsoSwarms(problem, plain, lgl, rng, Seeds::kGridPath);
  }
  // `best` becomes the better of itself and `next` (ties: best), carrying the
  // evaluations of both.
  auto keep_better = [](PlanResult& best, PlanResult next) {
    next.evaluations += best.evaluations;
    if (next.cost < best.cost) {
      best = std::move(next);
    } else {
      best.evaluations = next.evaluations;
    }
  };
  PlanResult pinned = PlanVmcpsoSwarms(problem, options, lgl, rng, Seeds::kGridPath);
  // Every attempt's best path, (cost, decision without pins), for the full search.
  std::vector<std::pair<double, Eigen::VectorXd>> attempts{
      {pinned.cost, FreeDecision(pinned, lgl, options)}};
  ChainCache chains;
  for (int a = 1; a < options.pinned_attempts && !(pinned.cost <= options.stop_cost); ++a) {
    // Later attempts search from the problem's warm starts, the ray-chain
    // guesses and (4.22)'s random paths (only the first has the grid-path
    // guess). The chains cost dynamic programmes, so they are made only once
    // the first attempt has failed, and once.
    VmcpsoOptions again = options;
    again.path_guess = false;
    PlanResult p = PlanVmcpsoSwarms(problem, again, lgl, rng, Seeds::kRayChains, &chains);
    attempts.emplace_back(p.cost, FreeDecision(p, lgl, options));
    keep_better(pinned, std::move(p));
  }
  if (pinned.cost <= options.stop_cost) return pinned;
  // No path met the terminal conditions exactly (they may not be met by any
  // path clear of the obstacles and within the limits): search the full
  // decision vector as well, from the pinned search's best path (clamped to
  // the box like any warm start: the pinned nodes can need harmonics beyond
  // its tail's bounds), and keep the better plan.
  VmcpsoOptions free = options;
  free.exact_terminal = false;
  if (options.fallback_restarts > 0) free.restarts = options.fallback_restarts;
  VmcpsoProblem warm = problem;
  std::stable_sort(attempts.begin(), attempts.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  for (size_t i = attempts.size(); i-- > 0;)
    warm.initial_guesses.insert(warm.initial_guesses.begin(), attempts[i].second);
  PlanResult full = PlanVmcpsoSwarms(warm, free, lgl, rng, Seeds::kGridPath);
  const bool full_won = full.cost < pinned.cost;
  keep_better(pinned, std::move(full));
  if (options.local_iterations > 0) {
    // The local swarm, in the full search's coordinates, around the best
    // plan so far: the full search's own decision, or a pinned plan's path
    // without its pins.
    VmcpsoOptions local = free;
    local.iterations = options.local_iterations;
    const Eigen::VectorXd center = full_won ? pinned.decision : FreeDecision(pinned, lgl, options);
    keep_better(pinned, PlanLocalSwarm(problem, local, lgl, rng, center));
  }
  return pinned;
}

namespace {
PlanResult PlanVmcpsoSwarms(const VmcpsoProblem& problem, const VmcpsoOptions& options, const Lgl& lgl, Rng& rng,
                            Seeds seeds, ChainCache* chains) {
  if (seeds == Seeds::kGridPath && !options.path_guess) seeds = Seeds::kNone;
  if (options.restarts == 1) return PlanVmcpsoOnce(problem, options, lgl, rng, seeds, chains);
  // The grid-path guess seeds the first swarm only; the others search from
  // (4.22)'s random paths alone, so that another homotopy class can win.
  std::vector<long> evaluations(static_cast<size_t>(options.restarts), 0);
  PlanResult best = BestOfRestarts<PlanResult>(
      options.restarts, options.jobs, rng,
      [&](Rng& stream, int r) {
        // Only swarm 0 has the seeds, so only its thread touches `chains`.
        PlanResult p = PlanVmcpsoOnce(problem, options, lgl, stream, r == 0 ? seeds : Seeds::kNone,
                                      r == 0 ? chains : nullptr);
        evaluations[static_cast<size_t>(r)] = p.evaluations;
        return p;
      },
      options.stop_cost);
  long total = 0;
  for (long e : evaluations) total += e;
  best.evaluations = total;
  return best;
}
}  // namespace

namespace {

Eigen::Vector2d ReferencePointOf(const VmcpsoProblem& problem) {
  if (problem.reference_point) return *problem.reference_point;
  if (problem.cost.arrival_heading_rad)
    return HeadingReferencePoint(problem.start, problem.goal, *problem.cost.arrival_heading_rad);
  return DefaultReferencePoint(problem.start, problem.goal);
}

// Whether exact terminal conditions apply: t_d is given (t_f is pinned),
// (4.31)'s angle nodes can be pinned where gamma_d is given, and no term of
// J stays positive on every path, so that J can reach the level of rounding
// and the stop cost: no start-heading term (I_S), no arrival-tangent term
// (I_F), and no teammate kernel risk (4.29), which is > 0 for every path.
bool ExactTerminalApplies(const VmcpsoProblem& problem, const VmcpsoOptions& options, const Lgl& lgl) {
  const CostSpec& spec = problem.cost;
  const CostWeights& w = spec.weights;
  if (!spec.arrival_time_s || !options.repair_final_time) return false;
  if (spec.start_heading_rad && w.I_S != 0) return false;
  if (spec.arrival_heading_rad && w.I_F != 0) return false;
  if (!spec.teammates.empty() && w.C0 != 0 && w.risk_model == CostWeights::RiskModel::kKernel) return false;
  if (spec.arrival_heading_rad) {
    const int n = w.angle_nodes;
    if (!(n >= 1 && n <= std::min(lgl.N - 1, 64) && w.I_A > 0)) return false;
    VmcGeometry g;
    g.start = problem.start;
    g.goal = problem.goal;
    g.reference = ReferencePointOf(problem);
    g.t0_s = problem.t0_s;
    return ApproachLineLambdas(lgl, g, *spec.arrival_heading_rad, n).has_value();
  }
  return true;
}

// Geometry, bounds and initial swarm of one VMCPSO problem (Algorithm 5
// lines 1–5), with the problem's warm starts in the first columns.
struct SwarmSetup {
  VmcGeometry g;
  Eigen::VectorXd lb, ub;
  Eigen::MatrixXd X0, basis;
  std::vector<std::pair<int, double>> pinned;  ///< VmcpsoOptions::exact_terminal's nodes
  double lambda_half = 0;                      ///< lambda's range for node guesses: 1 +- this
};

// The factorised normal equations of the ridge fit of harmonic coordinates
// c to node values: min |B c - d|^2 + kRidge sum_m (c_m / ub_m)^2, solved by
// .solve(B^T d). Each mode's penalty is relative to its bound, so the tail's
// high modes, whose bounds are small, are used only where they must be.
Eigen::LDLT<Eigen::MatrixXd> RidgeSystem(const Eigen::MatrixXd& B, const Eigen::VectorXd& ub) {
  constexpr double kRidge = 1e-6;
  Eigen::MatrixXd A = B.transpose() * B;
  A.diagonal() += kRidge * ub.array().square().inverse().matrix();
  return Eigen::LDLT<Eigen::MatrixXd>(A);
}

// The upper bounds of the harmonic coordinates c_1..c_{N-1} (the lower ones
// are their negatives): (4.22)'s amplitude A kappa for modes m <= M, a
// decaying tail beyond.
Eigen::VectorXd HarmonicUpperBounds(const VmcGeometry& g, const VmcpsoOptions& options, int N) {
  const double prey_length = (g.goal - g.start).norm();
  const double d_ref = (0.5 * (g.start + g.goal) - g.reference).norm();
  const int M = std::max(options.harmonics, 1);
  const double kappa = prey_length / (2.0 * M * d_ref);
  const double a = options.amplitude * kappa;
  Eigen::VectorXd ub(N - 1);
  for (int m = 1; m < N; ++m) {
    const double am = m <= M ? a : a * std::pow(static_cast<double>(M) / m, options.tail_exponent);
    ub(m - 1) = 2.0 * std::max(am, 1e-12);
  }
  return ub;
}

// With options.exact_terminal (set only where ExactTerminalApplies), the
// angle nodes are pinned and t_f is fixed at t_d.
SwarmSetup SetUpSwarm(const VmcpsoProblem& problem, const VmcpsoOptions& options, const Lgl& lgl, Rng& rng) {
  ValidateProblem(problem, options);
  Require(lgl.N == options.nodes, "LGL rule does not match options.nodes");
  const int N = options.nodes;
  const CostSpec& spec = problem.cost;
  SwarmSetup st;
  VmcGeometry& g = st.g;
  g.start = problem.start;
  g.goal = problem.goal;
  g.t0_s = problem.t0_s;
  g.reference = ReferencePointOf(problem);

  // Bounds: lambda in 1 ± half-width; t_f from the straight-line time upward.
  const double prey_length = (g.goal - g.start).norm();
  const double d_ref = (0.5 * (g.start + g.goal) - g.reference).norm();
  Require(d_ref > 1e-9, "reference point must not lie on the prey line's midpoint");
  const double kappa = prey_length / (2.0 * std::max(options.harmonics, 1) * d_ref);  // amplitude decision
  const double half = options.lambda_half_width > 0
                          ? options.lambda_half_width
                          : std::max(2.0 * options.harmonics * options.amplitude * kappa, 1e-6);
  st.lambda_half = half;
  const double tf_lo = (g.goal - g.start).norm() / spec.v_max_mps;
  const double target = spec.arrival_time_s ? std::max(tf_lo, *spec.arrival_time_s - g.t0_s) : tf_lo;
  const double tf_hi = options.tf_upper_factor * target;
  Eigen::VectorXd& lb = st.lb;
  Eigen::VectorXd& ub = st.ub;
  lb.resize(N);
  ub.resize(N);
  Eigen::MatrixXd& X0 = st.X0;
  X0.resize(N, options.particles);
  if (options.harmonic_coordinates) {
    // Coordinates c_m of (4.22)'s harmonics; modes m <= M exactly as (4.22),
    // higher modes with a decaying amplitude.
    st.basis = HarmonicBasis(lgl);
    ub.head(N - 1) = HarmonicUpperBounds(g, options, N);
    lb.head(N - 1) = -ub.head(N - 1);
    for (int s = 0; s < options.particles; ++s)
      for (int m = 1; m < N; ++m) X0(m - 1, s) = rng.Uniform(-1.0, 1.0) * 0.5 * ub(m - 1);
  } else {
    // Node coordinates: the decision vector is lambda - 1 at the interior nodes.
    lb.head(N - 1).setConstant(-half);
    ub.head(N - 1).setConstant(half);
    X0.topRows(N - 1) =
        HarmonicInitialLambdas(lgl, options.particles, options.harmonics, options.amplitude * kappa, rng).array() - 1.0;
  }
  lb(N - 1) = g.t0_s + tf_lo;
  ub(N - 1) = g.t0_s + tf_hi;

  // Initial t_f uniform around the target duration.
  const double t_init_lo = std::max(tf_lo, 0.75 * target), t_init_hi = std::max(t_init_lo, 1.5 * target);
  for (int s = 0; s < options.particles; ++s) X0(N - 1, s) = g.t0_s + rng.Uniform(t_init_lo, t_init_hi);
  if (options.exact_terminal) {
    const int n = spec.weights.angle_nodes;
    if (spec.arrival_heading_rad)
      if (const auto lam = ApproachLineLambdas(lgl, g, *spec.arrival_heading_rad, n))
        for (int j = 0; j < n; ++j) st.pinned.emplace_back(N - n + j, (*lam)(j));
    // t_f = t_d: for one robot the best t_f of every path shape; with
    // teammates a restriction (the risk depends on the timing), which a J at
    // the level of rounding makes harmless and the full search otherwise
    // lifts. The drawn t_f above is kept out of the streams' use: only the
    // bound moves.
    const double tf = std::clamp(*spec.arrival_time_s, lb(N - 1), ub(N - 1));
    lb(N - 1) = ub(N - 1) = tf;
    X0.row(N - 1).setConstant(tf);
  }
  for (size_t i = 0; i < problem.initial_guesses.size() && i < static_cast<size_t>(options.particles); ++i) {
    const Eigen::VectorXd& x = problem.initial_guesses[i];
    Require(x.size() == N && x.allFinite(), "initial guess must be a finite decision vector of size N");
    X0.col(static_cast<Eigen::Index>(i)) = x.cwiseMax(lb).cwiseMin(ub);
  }
  return st;
}

// The plan of decision x: its path, the terms of `spec`'s cost and the checks.
PlanResult FinishPlan(const Eigen::VectorXd& x, const CostSpec& spec, const VmcGeometry& g,
                      const VmcBatchCost& batch) {
  PlanResult r;
  r.decision = x;
  batch.Decode(x, &r.info.lambda, &r.info.tf_s, &r.path);
  r.info.geometry = g;
  r.terms = EvaluateCost(r.path, spec);
  r.cost = r.terms.total();
  r.violations = CheckConstraints(r.path, spec);
  const Eigen::Index N = r.path.t.size() - 1;
  if (spec.arrival_time_s) r.t_err_s = *spec.arrival_time_s - r.path.t(N);
  if (spec.arrival_heading_rad) {
    r.gamma_err_sum_rad = TerminalAngleError(r.path, *spec.arrival_heading_rad, spec.weights.angle_nodes);
    r.heading_err_rad = std::abs(WrapAngle(*spec.arrival_heading_rad - r.path.theta(N)));
  }
  return r;
}

PsoOptions SwarmPsoOptions(const VmcpsoOptions& options) {
  PsoOptions po;
  po.iterations = options.iterations;
  if (options.stop_cost >= 0) po.stop_cost = options.stop_cost;
  po.record_particle_history = options.record_particle_history;
  return po;
}

}  // namespace

void SlidePolishDecision(VmcBatchCost& batch, const ClearanceField& obstacles, const Eigen::VectorXd& lb,
                         const Eigen::VectorXd& ub, int iterations, Rng* rng, Eigen::VectorXd* x, double* J,
                         long* evaluations) {
  const int N = batch.nodes();
  Require(x->size() == N && lb.size() == N && ub.size() == N, "slide polish: the decision must have N entries");
  constexpr double kTouch = 2e-3;  // [m] a node this close to a safe radius touches it
  std::vector<bool> is_pinned(static_cast<size_t>(N + 1), false);
  for (const auto& pin : batch.pinned()) is_pinned[static_cast<size_t>(pin.first)] = true;
  const Eigen::MatrixXd B = batch.basis().size() ? batch.basis() : Eigen::MatrixXd::Identity(N - 1, N - 1);
  for (int round = 0; round < 3 && std::isfinite(*J); ++round) {
    Eigen::VectorXd lam;
    double tf = 0;
    VmcPath path;
    batch.Decode(*x, &lam, &tf, &path);
    std::vector<int> touching;
    for (int k = 1; k < N; ++k)
      if (!is_pinned[static_cast<size_t>(k)] && obstacles.Margin(path.x(k), path.y(k)) < kTouch) touching.push_back(k);
    if (touching.empty()) return;
    // lambda_k - 1 = B_k c at interior node k: keep B_k c for the touching k.
    Eigen::MatrixXd A(static_cast<Eigen::Index>(touching.size()), N - 1);
    for (size_t i = 0; i < touching.size(); ++i) A.row(static_cast<Eigen::Index>(i)) = B.row(touching[i] - 1);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
    const Eigen::VectorXd& sv = svd.singularValues();
    const double tol = 1e-10 * std::max(1.0, sv.size() ? sv(0) : 0.0);
    Eigen::Index rank = 0;
    for (Eigen::Index i = 0; i < sv.size(); ++i) rank += sv(i) > tol ? 1 : 0;
    const Eigen::Index m = (N - 1) - rank;
    if (m < 1) return;
    const Eigen::MatrixXd Z = svd.matrixV().rightCols(m);  // orthonormal null space of A
    // Coordinates y = (null-space coefficients, t_f offset) about x, in a box
    // of half the largest coefficient range and t_f's own range; points are
    // clamped to [lb, ub] like any decision.
    const Eigen::VectorXd x0 = *x;
    const double W = 0.5 * (ub.head(N - 1) - lb.head(N - 1)).maxCoeff();
    Eigen::VectorXd ylb(m + 1), yub(m + 1);
    ylb.head(m).setConstant(-W);
    yub.head(m).setConstant(W);
    ylb(m) = lb(N - 1) - x0(N - 1);
    yub(m) = ub(N - 1) - x0(N - 1);
    Eigen::MatrixXd X;
    auto to_x = [&](const Eigen::MatrixXd& Y) {
      X.resize(N, Y.cols());
      X.topRows(N - 1) = (Z * Y.topRows(m)).colwise() + x0.head(N - 1);
      X.row(N - 1) = Y.row(m).array() + x0(N - 1);
      for (Eigen::Index c = 0; c < Y.cols(); ++c) X.col(c) = X.col(c).cwiseMax(lb).cwiseMin(ub);
    };
    auto cost = [&](const Eigen::MatrixXd& Y, Eigen::VectorXd& Jy) {
      to_x(Y);
      batch(X, Jy);
    };
    double Jbest = *J;
    Eigen::VectorXd ybest = PolishDecision(cost, Eigen::VectorXd::Zero(m + 1), *J, ylb, yub, iterations, rng,
                                           &Jbest, evaluations);
    // The repair's maximum over the nodes is the other kink: continuation on
    // its log-sum-exp, from the polish's result.
    Eigen::VectorXd ys = ybest, Jt(1);
    for (double kappa : {300.0, 3000.0, 30000.0}) {
      batch.SetRepairSmoothing(kappa);
      cost(ys, Jt);
      double Js = Jt(0);
      ys = PolishDecision(cost, ys, Js, ylb, yub, iterations, nullptr, &Js, evaluations);
      batch.SetRepairSmoothing(0.0);
      cost(ys, Jt);
      *evaluations += 2;
      if (Jt(0) < Jbest) {
        Jbest = Jt(0);
        ybest = ys;
      }
    }
    if (!(Jbest < *J)) return;
    to_x(ybest);
    *x = X.col(0);
    *J = Jbest;
  }
}

Eigen::VectorXd PolishDecision(const BatchCost& cost, const Eigen::VectorXd& x0, double J0, const Eigen::VectorXd& lb,
                               const Eigen::VectorXd& ub, int iterations, Rng* rng, double* J_out,
                               long* evaluations) {
  const Eigen::Index n = x0.size();
  Require(lb.size() == n && ub.size() == n, "polish: bounds must match the decision vector");
  // Scaled coordinates z in [0, 1]^n: x = lb + w z.
  const Eigen::VectorXd w = (ub - lb).cwiseMax(1e-300);
  auto to_x = [&](const auto& z) { return lb + w.cwiseProduct(z); };  // an expression: no temporary
  auto to_z = [&](const auto& x) { return ((x - lb).cwiseQuotient(w)).cwiseMax(0.0).cwiseMin(1.0); };
  // The best of a batch's costs (non-finite ones never win unless all are).
  auto best_of = [](const Eigen::VectorXd& J) {
    Eigen::Index kb = 0;
    for (Eigen::Index k = 1; k < J.size(); ++k)
      if (J(k) < J(kb) || !std::isfinite(J(kb))) kb = k;
    return kb;
  };
  Eigen::VectorXd z = to_z(x0);
  double J = std::isfinite(J0) ? J0 : std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_x = x0;
  const double h = 1e-7;                 // forward-difference step in z
  constexpr int kSteps = 12;             // step lengths per line search
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(n, n);
  bool identity = true;                  // H is (a multiple of) the identity
  Eigen::VectorXd g(n), g_prev(n), z_prev(n), d(n), Jg(n), Jl(kSteps), zi(n);
  Eigen::MatrixXd Xg(n, n), Xl(n, kSteps);
  Eigen::VectorXd sign(n);
  bool have_prev = false;
  long evals = 0;
  for (int it = 0; it < iterations && std::isfinite(J); ++it) {
    // Gradient: one batch of n evaluations (backward where z_i + h > 1).
    for (Eigen::Index i = 0; i < n; ++i) {
      zi = z;
      sign(i) = z(i) + h <= 1.0 ? 1.0 : -1.0;
      zi(i) += sign(i) * h;
      Xg.col(i) = to_x(zi);
    }
    cost(Xg, Jg);
    evals += n;
    for (Eigen::Index i = 0; i < n; ++i) g(i) = std::isfinite(Jg(i)) ? (Jg(i) - J) / (sign(i) * h) : 0.0;
    if (have_prev) {
      const Eigen::VectorXd s = z - z_prev, y = g - g_prev;
      const double sy = s.dot(y);
      if (sy > 1e-12 * s.norm() * y.norm() && sy > 0) {
        if (identity) H *= sy / y.squaredNorm();  // Nocedal & Wright (6.20)
        const double rho = 1.0 / sy;
        const Eigen::VectorXd Hy = H * y;
        // Inverse BFGS update (Nocedal & Wright (6.17)), expanded.
        H += rho * ((1.0 + rho * y.dot(Hy)) * (s * s.transpose()) - (Hy * s.transpose()) - (s * Hy.transpose()));
        identity = false;
      }
    }
    // Coordinates held at a bound by the gradient do not move.
    auto active = [&](Eigen::Index i) { return (z(i) <= 0.0 && g(i) > 0) || (z(i) >= 1.0 && g(i) < 0); };
    d = -(H * g);
    for (Eigen::Index i = 0; i < n; ++i)
      if (active(i)) d(i) = 0.0;
    if (!(d.dot(g) < 0)) {  // not a descent direction: steepest descent
      H.setIdentity();
      identity = true;
      d = -g;
      for (Eigen::Index i = 0; i < n; ++i)
        if (active(i)) d(i) = 0.0;
    }
    const double dmax = d.cwiseAbs().maxCoeff();
    if (!(dmax > 0) || !std::isfinite(dmax)) break;
    // Step lengths: from a quasi-Newton step of 2 down by halves; along the
    // gradient, from a move of 5 % of the box down by factors of 2.5.
    double alpha = identity ? 0.05 / dmax : 2.0;
    const double factor = identity ? 2.5 : 2.0;
    for (int k = 0; k < kSteps; ++k, alpha /= factor)
      Xl.col(k) = to_x((z + alpha * d).cwiseMax(0.0).cwiseMin(1.0));
    cost(Xl, Jl);
    evals += kSteps;
    const Eigen::Index kb = best_of(Jl);
    const double Jn = Jl(kb);
    if (!(std::isfinite(Jn) && Jn < J)) {
      if (identity) break;  // no step along the gradient helps either
      H.setIdentity();
      identity = true;
      have_prev = false;
      continue;
    }
    const double gain = J - Jn;
    z_prev = z;
    g_prev = g;
    have_prev = true;
    z = to_z(Xl.col(kb));
    best_x = Xl.col(kb);
    J = Jn;
    if (gain < 1e-12 * (1.0 + std::abs(J))) break;
  }
  // Pattern search from where the quasi-Newton phase stopped, for the
  // kinks of the cost (|t_err|, the final-time repair's max, the hinge
  // penalties) where gradients mislead: poll z +- delta q_i over a random
  // orthonormal basis (a Householder reflection of a Gaussian vector) each
  // step, move to the best improving point and double delta, else halve it
  // (a mesh-adaptive direct search with random directions).
  if (rng && std::isfinite(J)) {
    double delta = 0.01;
    Eigen::MatrixXd Xp(n, 2 * n);
    Eigen::VectorXd Jp(2 * n), v(n), q(n);
    for (int it = 0; it < iterations && delta > 1e-9; ++it) {
      for (Eigen::Index i = 0; i < n; ++i) v(i) = rng->Normal();
      const double vv = v.squaredNorm();
      if (!(vv > 0)) continue;
      for (Eigen::Index i = 0; i < n; ++i) {
        q = -2.0 * v(i) / vv * v;
        q(i) += 1.0;
        Xp.col(2 * i) = to_x((z + delta * q).cwiseMax(0.0).cwiseMin(1.0));
        Xp.col(2 * i + 1) = to_x((z - delta * q).cwiseMax(0.0).cwiseMin(1.0));
      }
      cost(Xp, Jp);
      evals += 2 * n;
      const Eigen::Index kb = best_of(Jp);
      if (std::isfinite(Jp(kb)) && Jp(kb) < J - 1e-15 * (1.0 + std::abs(J))) {
        J = Jp(kb);
        best_x = Xp.col(kb);
        z = to_z(best_x);
        delta = std::min(2.0 * delta, 0.1);
      } else {
        delta *= 0.5;
      }
    }
  }
  if (evaluations) *evaluations += evals;
  if (J_out) *J_out = J;
  return best_x;
}

namespace {

// A x = b by Gaussian elimination with partial pivoting (A square, small).
// Written out rather than Eigen's PartialPivLU: an executable that
// instantiates PartialPivLU<MatrixXd> with mrsim's compiler flags exports it,
// and libompl's own calls (its determinant in ProlateHyperspheroid) bind to
// that copy and corrupt the heap (docs/decisions.md, "Eigen templates and
// libompl").
Eigen::VectorXd SolveSquare(Eigen::MatrixXd A, Eigen::VectorXd b) {
  const Eigen::Index n = A.rows();
  for (Eigen::Index c = 0; c < n; ++c) {
    Eigen::Index p = c;
    for (Eigen::Index r = c + 1; r < n; ++r)
      if (std::abs(A(r, c)) > std::abs(A(p, c))) p = r;
    if (p != c) {
      A.row(p).swap(A.row(c));
      std::swap(b(p), b(c));
    }
    const double piv = A(c, c);
    if (!(std::abs(piv) > 1e-300)) return Eigen::VectorXd::Constant(n, std::nan(""));
    for (Eigen::Index r = c + 1; r < n; ++r) {
      const double f = A(r, c) / piv;
      if (f == 0.0) continue;
      for (Eigen::Index k = c; k < n; ++k) A(r, k) -= f * A(c, k);
      b(r) -= f * b(c);
    }
  }
  Eigen::VectorXd x(n);
  for (Eigen::Index r = n - 1; r >= 0; --r) {
    double acc = b(r);
    for (Eigen::Index k = r + 1; k < n; ++k) acc -= A(r, k) * x(k);
    x(r) = acc / A(r, r);
  }
  return x;
}

Eigen::VectorXd FreeDecision(const PlanResult& r, const Lgl& lgl, const VmcpsoOptions& options) {
  const bool harmonic = options.harmonic_coordinates;
  const int N = lgl.N;
  Eigen::VectorXd x = r.decision;
  const Eigen::VectorXd dl = r.info.lambda.segment(1, N - 1).array() - 1.0;
  if (harmonic) {
    // The ridge fit, not the exact solve: the pinned nodes need the tail's
    // high modes far beyond their bounds, and clamping those leaves another
    // path; the ridge fit stays near the box and near the path.
    const Eigen::MatrixXd B = HarmonicBasis(lgl);
    x.head(N - 1) = RidgeSystem(B, HarmonicUpperBounds(r.info.geometry, options, N)).solve(B.transpose() * dl);
  } else {
    x.head(N - 1) = dl;
  }
  return x.allFinite() ? x : r.decision;
}

// The decision vector whose path follows the grid shortest path from start
// to goal (GridShortestPath around spec.obstacles, string-pulled): PCP node k
// is where the ray from x_r through the prey's position x_p(t_k) first
// crosses that polyline after node k-1's crossing, so lambda_k is the ray's
// parameter there; t_f is t_d when the polyline can be driven by then at
// v_max, else its length at 0.9 v_max. Empty when there is no grid path or
// a ray misses it.
std::optional<Eigen::VectorXd> PathGuessDecision(const VmcpsoProblem& problem, const Lgl& lgl, const SwarmSetup& st,
                                                 bool harmonic) {
  const CostSpec& spec = problem.cost;
  const VmcGeometry& g = st.g;
  const double L = (g.goal - g.start).norm();
  GridPath path;
  if (spec.obstacles) {
    const double pad = std::max(0.5, 0.5 * L);
    const Eigen::Vector2d lo = g.start.cwiseMin(g.goal).array() - pad, hi = g.start.cwiseMax(g.goal).array() + pad;
    // Cells of L / 40, and never more than 200 x 200 of them.
    const double cell = std::max(L / 40.0, (hi - lo).maxCoeff() / 200.0);
    for (double margin : {0.03, 0.0}) {
      path = GridShortestPath(*spec.obstacles, g.start, g.goal, lo, hi, cell, margin, /*shortcut=*/true);
      if (path.found()) break;
    }
    if (!path.found()) return std::nullopt;
  } else {
    path.points = {g.start, g.goal};
    path.length_m = L;
  }
  const int N = lgl.N;
  Eigen::VectorXd lam(N - 1);
  size_t seg = 0;
  double seg_from = 0.0;  // position on segment `seg` of the previous crossing
  for (int k = 1; k < N; ++k) {
    const double h = 0.5 * (lgl.tau(k) + 1.0);
    const Eigen::Vector2d u = g.start + h * (g.goal - g.start) - g.reference;
    bool hit = false;
    for (size_t s = seg; s + 1 < path.points.size() && !hit; ++s) {
      const Eigen::Vector2d p = path.points[s], q = path.points[s + 1], e = q - p;
      // x_r + mu u = p + nu e
      const double det = u.x() * (-e.y()) - u.y() * (-e.x());
      if (std::abs(det) < 1e-15) continue;
      const Eigen::Vector2d r = p - g.reference;
      const double mu = (r.x() * (-e.y()) - r.y() * (-e.x())) / det;
      const double nu = (u.x() * r.y() - u.y() * r.x()) / det;
      const double nu_min = s == seg ? seg_from : 0.0;
      if (mu > 0 && nu >= nu_min - 1e-12 && nu <= 1.0 + 1e-12) {
        lam(k - 1) = mu;
        seg = s;
        seg_from = nu;
        hit = true;
      }
    }
    if (!hit) return std::nullopt;
  }
  Eigen::VectorXd x(N);
  const Eigen::VectorXd dl = lam.array() - 1.0;
  if (harmonic) {
    x.head(N - 1) = SolveSquare(st.basis, dl);
  } else {
    x.head(N - 1) = dl;
  }
  const double drive = path.length_m / spec.v_max_mps;
  const double duration = spec.arrival_time_s && *spec.arrival_time_s - g.t0_s >= drive ? *spec.arrival_time_s - g.t0_s
                                                                                       : drive / 0.9;
  x(N - 1) = g.t0_s + duration;
  if (!x.allFinite()) return std::nullopt;
  return x.cwiseMax(st.lb).cwiseMin(st.ub);
}


// The ray-chain guesses of a pinned search (exact terminal conditions: t_f =
// t_d and the approach nodes in st.pinned; docs/planner_reliability.md,
// "Ray-chain guesses"): the least-cost chains over the rays of (4.16)
// (RayPathLambdas) for the turn-rate limit w_max, w_max / 4 and w_max / 16,
// the last two for paths that turn more gently than the limit, since the
// interpolant through a sharp corner rings and needs more turn rate than the
// chain's corner. For each, a second chain keeps out of a disc of a quarter
// of the prey line's length around the first chain's middle free node, so
// that it goes another way round. Each chain is smoothed towards the least
// acceleration (SmoothRayLambdas) at four weights; the swarm's cost picks
// among the 24 guesses. In harmonic coordinates the pinned rows of the basis
// are overridden, so only the free nodes constrain c: c is the ridge solution
// (RidgeSystem) of B_f c = lambda_f - 1, which keeps the guess inside
// the box instead of calling on the tail's high modes to fit the chain
// exactly; then it is clamped like any warm start.
std::vector<Eigen::VectorXd> RayGuessDecisions(const VmcpsoProblem& problem, const Lgl& lgl, const SwarmSetup& st,
                                               bool harmonic) {
  const CostSpec& spec = problem.cost;
  std::vector<Eigen::VectorXd> out;
  if (!spec.arrival_time_s || !(*spec.arrival_time_s - st.g.t0_s > 0)) return out;
  const int N = lgl.N;
  const double duration = *spec.arrival_time_s - st.g.t0_s;
  std::vector<bool> fixed(static_cast<size_t>(N + 1), false);
  fixed.front() = fixed.back() = true;
  for (const auto& pin : st.pinned) fixed[static_cast<size_t>(pin.first)] = true;
  std::vector<int> free_nodes;
  for (int k = 1; k < N; ++k)
    if (!fixed[static_cast<size_t>(k)]) free_nodes.push_back(k);
  if (free_nodes.empty()) return out;
  const Eigen::Index F = static_cast<Eigen::Index>(free_nodes.size());
  Eigen::MatrixXd Bf;
  Eigen::LDLT<Eigen::MatrixXd> ridge;
  if (harmonic) {
    Bf.resize(F, N - 1);
    for (Eigen::Index i = 0; i < F; ++i) Bf.row(i) = st.basis.row(free_nodes[static_cast<size_t>(i)] - 1);
    ridge = RidgeSystem(Bf, st.ub.head(N - 1));
  }
  auto add = [&](const Eigen::VectorXd& chain) {
    for (double alpha : {1e-5, 1e-4, 1e-3, 1e-2}) {
      const Eigen::VectorXd lam = SmoothRayLambdas(lgl, st.g, chain, fixed, alpha);
      Eigen::VectorXd x(N);
      if (harmonic) {
        Eigen::VectorXd dlf(F);
        for (Eigen::Index i = 0; i < F; ++i) dlf(i) = lam(free_nodes[static_cast<size_t>(i)]) - 1.0;
        x.head(N - 1) = ridge.solve(Bf.transpose() * dlf);
      } else {
        x.head(N - 1) = lam.segment(1, N - 1).array() - 1.0;
      }
      x(N - 1) = st.g.t0_s + duration;
      if (x.allFinite()) out.push_back(x.cwiseMax(st.lb).cwiseMin(st.ub));
    }
  };
  RayPathOptions ro;
  ro.samples = 48;
  ro.lambda_lo = 1.0 - st.lambda_half;
  ro.lambda_hi = 1.0 + st.lambda_half;
  const int mid = free_nodes[free_nodes.size() / 2];
  const Eigen::Vector2d ray = RayDirections(lgl, st.g).row(mid).transpose();
  for (double turn_divisor : {1.0, 4.0, 16.0}) {
    const double w_max = spec.w_max_radps / turn_divisor;
    const Eigen::VectorXd first = RayPathLambdas(lgl, st.g, duration, spec.v_max_mps, w_max, spec.obstacles, st.pinned, ro);
    add(first);
    RayPathOptions other = ro;
    other.keep_out.emplace_back(st.g.reference + first(mid) * ray, 0.25 * (st.g.goal - st.g.start).norm());
    add(RayPathLambdas(lgl, st.g, duration, spec.v_max_mps, w_max, spec.obstacles, st.pinned, other));
  }
  return out;
}
}  // namespace

namespace {
// The swarm of `st` (MinimizePso), its polish and its plan.
PlanResult RunSwarm(const VmcpsoProblem& problem, const VmcpsoOptions& options, const Lgl& lgl, Rng& rng,
                    SwarmSetup st) {
  VmcBatchCost batch(lgl, st.g, problem.cost, options.repair_final_time, std::move(st.basis),
                     /*dense_positions=*/false, std::move(st.pinned));
  PsoResult pr = MinimizePso([&batch](const Eigen::MatrixXd& X, Eigen::VectorXd& J) { batch(X, J); }, st.X0, st.lb,
                             st.ub, SwarmPsoOptions(options), rng);
  if (options.polish_iterations > 0 && !(pr.best_cost <= options.stop_cost)) {
    pr.best = PolishDecision([&batch](const Eigen::MatrixXd& X, Eigen::VectorXd& Jx) { batch(X, Jx); }, pr.best,
                             pr.best_cost, st.lb, st.ub, options.polish_iterations, &rng, &pr.best_cost,
                             &pr.evaluations);
    if (options.slide_polish && options.repair_final_time && problem.cost.obstacles &&
        !(pr.best_cost <= options.stop_cost))
      SlidePolishDecision(batch, *problem.cost.obstacles, st.lb, st.ub, options.polish_iterations, &rng, &pr.best,
                          &pr.best_cost, &pr.evaluations);
  }
  PlanResult r = FinishPlan(pr.best, problem.cost, st.g, batch);
  r.cost_history = std::move(pr.best_cost_history);
  r.particle_history = std::move(pr.particle_history);
  r.iterations = pr.iterations;
  r.evaluations = pr.evaluations;
  return r;
}
}  // namespace

PlanResult PlanVmcpsoOnce(const VmcpsoProblem& problem, const VmcpsoOptions& options, const Lgl& lgl, Rng& rng,
                          Seeds seeds, ChainCache* chains) {
  SwarmSetup st = SetUpSwarm(problem, options, lgl, rng);
  size_t k = problem.initial_guesses.size();
  if (seeds == Seeds::kGridPath && k < static_cast<size_t>(options.particles)) {
    if (const auto x = PathGuessDecision(problem, lgl, st, options.harmonic_coordinates))
      st.X0.col(static_cast<Eigen::Index>(k)) = *x;
  } else if (seeds == Seeds::kRayChains) {
    ChainCache local;
    ChainCache& cache = chains ? *chains : local;
    if (!cache) cache = RayGuessDecisions(problem, lgl, st, options.harmonic_coordinates);
    for (const Eigen::VectorXd& x : *cache) {
      if (k >= static_cast<size_t>(options.particles)) break;
      st.X0.col(static_cast<Eigen::Index>(k++)) = x;
    }
  }
  return RunSwarm(problem, options, lgl, rng, std::move(st));
}

namespace {
PlanResult PlanLocalSwarm(const VmcpsoProblem& problem, const VmcpsoOptions& options, const Lgl& lgl, Rng& rng,
                          const Eigen::VectorXd& center) {
  VmcpsoProblem plain = problem;
  plain.initial_guesses.clear();
  SwarmSetup st = SetUpSwarm(plain, options, lgl, rng);
  Require(center.size() == st.lb.size() && center.allFinite(), "local swarm: the centre must be a finite decision");
  for (Eigen::Index d = 0; d < st.lb.size(); ++d) {
    const double c = std::clamp(center(d), st.lb(d), st.ub(d));
    const double half = 0.5 * options.local_width * (st.ub(d) - st.lb(d));
    st.lb(d) = std::max(st.lb(d), c - half);
    st.ub(d) = std::min(st.ub(d), c + half);
    for (Eigen::Index s = 0; s < st.X0.cols(); ++s) st.X0(d, s) = rng.Uniform(st.lb(d), st.ub(d));
  }
  st.X0.col(0) = center.cwiseMax(st.lb).cwiseMin(st.ub);
  return RunSwarm(plain, options, lgl, rng, std::move(st));
}
}  // namespace

namespace {

// One swarm over the concatenated decisions of two robots (PlanVmcpsoPair).
PairPlanResult PlanVmcpsoPairOnce(const VmcpsoProblem& a, const VmcpsoProblem& b,
                                  const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& guesses,
                                  const VmcpsoOptions& options, const Lgl& lgl, Rng& rng) {
  const int N = options.nodes;
  VmcpsoProblem pa = a, pb = b;
  pa.initial_guesses.clear();
  pb.initial_guesses.clear();
  // The joint swarm has no full search to fall back on: nothing is pinned.
  VmcpsoOptions free = options;
  free.exact_terminal = false;
  SwarmSetup sa = SetUpSwarm(pa, free, lgl, rng);
  SwarmSetup sb = SetUpSwarm(pb, free, lgl, rng);
  Eigen::VectorXd lb(2 * N), ub(2 * N);
  lb << sa.lb, sb.lb;
  ub << sa.ub, sb.ub;
  Eigen::MatrixXd X0(2 * N, options.particles);
  X0 << sa.X0, sb.X0;
  for (size_t i = 0; i < guesses.size() && i < static_cast<size_t>(options.particles); ++i) {
    const auto& [ga, gb] = guesses[i];
    Require(ga.size() == N && gb.size() == N && ga.allFinite() && gb.allFinite(),
            "pair guess must be two finite decision vectors of size N");
    Eigen::VectorXd x(2 * N);
    x << ga, gb;
    X0.col(static_cast<Eigen::Index>(i)) = x.cwiseMax(lb).cwiseMin(ub);
  }
  VmcBatchCost ca(lgl, sa.g, a.cost, options.repair_final_time, std::move(sa.basis), /*dense_positions=*/true);
  VmcBatchCost cb(lgl, sb.g, b.cost, options.repair_final_time, std::move(sb.basis), /*dense_positions=*/true);
  const CostWeights& w = b.cost.weights;
  Eigen::MatrixXd Xa, Xb;
  TeammatePath mate;  // robot a's candidate as b's teammate
  auto cost = [&](const Eigen::MatrixXd& X, Eigen::VectorXd& J) {
    Xa = X.topRows(N);
    Xb = X.bottomRows(N);
    ca.Prepare(Xa);
    cb.Prepare(Xb);
    for (Eigen::Index s = 0; s < X.cols(); ++s) {
      const double ja = ca.Evaluate(Xa, s);
      const VmcPath& p = ca.path();
      mate.t = p.t;
      mate.x = p.x;
      mate.y = p.y;
      mate.dense_x = p.dense_x;
      mate.dense_y = p.dense_y;
      mate.dense_t0_s = p.t(0);
      mate.dense_dt_s = (p.t(N) - p.t(0)) / (kDenseSamples - 1);
      const double jb = cb.Evaluate(Xb, s);
      double risk = 0.0;
      if (w.C0 != 0.0) {
        risk = w.risk_model == CostWeights::RiskModel::kSeparation
                   ? SeparationRisk(cb.path(), mate, w.separation_m)
                   : CollisionRisk(cb.path(), mate, w.risk_length_m, w.risk_time_s, w.risk_ignore_radius_m);
      }
      J(s) = ja + jb + w.C0 * risk;
    }
  };
  PsoResult pr = MinimizePso(cost, X0, lb, ub, SwarmPsoOptions(options), rng);
  PairPlanResult r;
  r.a = FinishPlan(pr.best.head(N), a.cost, sa.g, ca);
  // b's plan is scored as Dec-VMCPSO scores a later robot: with a's
  // broadcast path among its teammates (Algorithm 8).
  CostSpec spec_b = b.cost;
  spec_b.teammates.push_back(ReconstructPath(r.a.info));
  r.b = FinishPlan(pr.best.tail(N), spec_b, sb.g, cb);
  r.a.iterations = r.b.iterations = pr.iterations;
  r.a.evaluations = r.b.evaluations = pr.evaluations;
  r.cost = r.a.cost + r.b.cost;
  return r;
}

}  // namespace

PairPlanResult PlanVmcpsoPair(const VmcpsoProblem& a, const VmcpsoProblem& b,
                              const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& guesses,
                              const VmcpsoOptions& options, const Lgl& lgl, Rng& rng) {
  Require(options.restarts >= 1, "restarts must be >= 1, got " + std::to_string(options.restarts));
  Require(options.jobs >= 1, "jobs must be >= 1, got " + std::to_string(options.jobs));
  return BestOfRestarts<PairPlanResult>(options.restarts, options.jobs, rng, [&](Rng& stream, int) {
    return PlanVmcpsoPairOnce(a, b, guesses, options, lgl, stream);
  });
}

VmcPath ReconstructVmcPath(const PathInfo& info) {
  const int N = static_cast<int>(info.lambda.size()) - 1;
  Require(N >= 2, "path information needs at least 3 PCP nodes");
  Require(info.lambda.allFinite() && std::isfinite(info.tf_s), "path information must be finite");
  const Lgl lgl = MakeLgl(N);
  VmcPath p;
  EvaluateVmcPath(lgl, info.geometry, info.lambda, info.tf_s, &p);
  return p;
}

TeammatePath ReconstructPath(const PathInfo& info) {
  VmcPath p = ReconstructVmcPath(info);
  TeammatePath m;
  m.t = std::move(p.t);
  m.x = std::move(p.x);
  m.y = std::move(p.y);
  // Dense samples of the exact continuous path for the separation risk.
  const PathReference ref(info);
  const double T = ref.tf() - ref.t0();
  const int n = std::max(2, static_cast<int>(std::ceil(T / kTeammateSampleDt)) + 1);
  m.dense_t0_s = ref.t0();
  m.dense_dt_s = T / (n - 1);
  m.dense_x.resize(n);
  m.dense_y.resize(n);
  for (int i = 0; i < n; ++i) {
    const DesiredState d = ref.At(ref.t0() + m.dense_dt_s * i);
    m.dense_x(i) = d.x;
    m.dense_y(i) = d.y;
  }
  m.ComputeBounds();
  return m;
}

}  // namespace mrsim::planners
