#include "planners/tracking.h"

#include <algorithm>
#include <cmath>

#include "planners/error.h"

namespace mrsim::planners {

Algorithm6Reference::Algorithm6Reference(VmcPath path, double dt_s) : path_(std::move(path)), dt_(dt_s) {
  if (!(dt_s > 0)) throw PlannerError("Algorithm 6: time step must be > 0");
  if (path_.t.size() < 2) throw PlannerError("Algorithm 6: path needs at least two nodes");
}

int Algorithm6Reference::Steps(int k) const {
  return static_cast<int>(std::floor((path_.t(k + 1) - path_.t(k)) / dt_));  // line 6
}

DesiredState Algorithm6Reference::Next() {
  const int N = static_cast<int>(path_.t.size()) - 1;
  DesiredState d;
  if (k_ >= N) {  // past the last node: hold the goal
    d.x = path_.x(N);
    d.y = path_.y(N);
    d.theta = path_.theta(N);
    return d;
  }
  int n = Steps(k_);
  if (n != 0) {  // lines 12–22
    if (p_ > n) {
      ++k_;
      p_ = 0;
      if (k_ >= N) return Next();
      d.v = path_.v(k_);
      d.w = path_.w(k_);
    } else {
      ++p_;
      d.v = path_.v(k_);
      d.w = 0.0;
    }
    const double f = static_cast<double>(p_) / n;
    d.x = path_.x(k_) + (path_.x(k_ + 1) - path_.x(k_)) * f;
    d.y = path_.y(k_) + (path_.y(k_ + 1) - path_.y(k_)) * f;
    d.theta = std::atan2(path_.y(k_ + 1) - path_.y(k_), path_.x(k_ + 1) - path_.x(k_));
  } else {  // lines 24–30: skip segments shorter than one step
    int kk = 0;
    p_ = 0;
    while (n == 0 && k_ < N - 1) {
      ++k_;
      ++kk;
      n = Steps(k_);
    }
    if (n == 0) {  // ran into the last node
      ++k_;
      ++kk;
    }
    d.v = path_.v(k_ - kk);
    d.w = path_.w(k_ - kk);
    d.x = path_.x(k_);
    d.y = path_.y(k_);
    d.theta = std::atan2(path_.y(k_) - path_.y(k_ - kk), path_.x(k_) - path_.x(k_ - kk));
  }
  return d;
}

PathReference::PathReference(const PathInfo& info) : info_(info) {
  const int N = static_cast<int>(info.lambda.size()) - 1;
  if (N < 2) throw PlannerError("PathReference: needs at least 3 PCP nodes");
  if (!info.lambda.allFinite() || !std::isfinite(info.tf_s) || !(info.tf_s > info.geometry.t0_s)) {
    throw PlannerError("PathReference: path information must be finite with t_f > t0");
  }
  lgl_ = MakeLgl(N);
  bary_ = BarycentricWeights(lgl_);
  dl_ = lgl_.D * info.lambda;
  ddl_ = lgl_.D2 * info.lambda;
}

double PathReference::Interp(const Eigen::VectorXd& f, double tau) const {
  double num = 0.0, den = 0.0;
  for (Eigen::Index j = 0; j < f.size(); ++j) {
    const double diff = tau - lgl_.tau(j);
    if (diff == 0.0) return f(j);
    const double c = bary_(j) / diff;
    num += c * f(j);
    den += c;
  }
  return num / den;
}

DesiredState PathReference::At(double t_s) const {
  const VmcGeometry& g = info_.geometry;
  const double T = info_.tf_s - g.t0_s;
  const double tc = std::clamp(t_s, g.t0_s, info_.tf_s);
  const double tau = 2.0 * (tc - g.t0_s) / T - 1.0;
  const double s = 2.0 / T;
  const double l = Interp(info_.lambda, tau), l1 = s * Interp(dl_, tau), l2 = s * s * Interp(ddl_, tau);
  const double h = 0.5 * (tau + 1.0);
  const Eigen::Vector2d xp = g.start + h * (g.goal - g.start);
  const Eigen::Vector2d vp = (g.goal - g.start) / T;
  const Eigen::Vector2d e = xp - g.reference;
  const Eigen::Vector2d xa = g.reference + l * e;               // (4.16)
  const Eigen::Vector2d va = l1 * e + l * vp;                   // (4.19)
  const Eigen::Vector2d aa = l2 * e + 2.0 * l1 * vp;            // (4.20)
  DesiredState d;
  d.x = xa.x();
  d.y = xa.y();
  const double q = va.squaredNorm();
  d.theta = std::atan2(va.y(), va.x());                         // (2.4)
  if (t_s >= g.t0_s && t_s <= info_.tf_s) {
    d.v = std::sqrt(q);                                         // (2.3)
    d.w = q > 0 ? (va.x() * aa.y() - va.y() * aa.x()) / q : 0;  // (2.5)
  }
  return d;
}

Eigen::Vector2d KanayamaControl(const Pose2& p, const DesiredState& r, const KanayamaGains& k) {
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  const double dx = r.x - p.x, dy = r.y - p.y;
  const double ex = c * dx + s * dy;
  const double ey = -s * dx + c * dy;
  const double eth = WrapAngle(r.theta - p.theta);
  double v = r.v * std::cos(eth) + k.kx * ex;
  double w = r.w + r.v * (k.ky * ey + k.ktheta * std::sin(eth));
  v = std::clamp(v, -k.v_max_mps, k.v_max_mps);
  w = std::clamp(w, -k.w_max_radps, k.w_max_radps);
  return {v, w};
}

Pose2 IntegrateUnicycle(const Pose2& p, double v, double w, double dt) {
  Pose2 q = p;
  if (std::abs(w) < 1e-9) {
    q.x += v * dt * std::cos(p.theta);
    q.y += v * dt * std::sin(p.theta);
  } else {
    const double th = p.theta + w * dt;
    q.x += v / w * (std::sin(th) - std::sin(p.theta));
    q.y -= v / w * (std::cos(th) - std::cos(p.theta));
    q.theta = th;
  }
  q.theta = WrapAngle(q.theta);
  return q;
}

}  // namespace mrsim::planners
