#include "planners/limit_cycle.h"

#include <algorithm>
#include <cmath>

#include "planners/error.h"
#include "planners/vmc.h"

namespace mrsim::planners {

namespace {
double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
}  // namespace

LimitCycleNavigator::LimitCycleNavigator(std::vector<Eigen::Vector2d> waypoints_m, bool loop,
                                         const LimitCycleOptions& options)
    : wp_(std::move(waypoints_m)), loop_(loop), opt_(options) {
  if (wp_.empty()) throw PlannerError("limit-cycle navigation: no waypoints");
  for (const auto& w : wp_)
    if (!w.allFinite()) throw PlannerError("limit-cycle navigation: non-finite waypoint");
  if (!(std::isfinite(opt_.radius_m) && opt_.radius_m > 0)) throw PlannerError("limit-cycle navigation: radius_m must be > 0");
  if (!(std::isfinite(opt_.switch_factor) && opt_.switch_factor > 1))
    throw PlannerError("limit-cycle navigation: switch_factor must be > 1");
  if (!(std::isfinite(opt_.heading_gain_per_s) && opt_.heading_gain_per_s > 0))
    throw PlannerError("limit-cycle navigation: heading_gain_per_s must be > 0");
  if (!(std::isfinite(opt_.max_turn_rate_radps) && opt_.max_turn_rate_radps > 0))
    throw PlannerError("limit-cycle navigation: max_turn_rate_radps must be > 0");
  const int n = static_cast<int>(wp_.size());
  dir_.assign(n, -1.0);
  for (int i = 0; i < n; ++i) {
    const bool has_prev = i > 0 || loop_;
    const bool has_next = i + 1 < n || loop_;
    if (!has_prev || !has_next || n < 2) continue;
    const Eigen::Vector2d& prev = wp_[(i + n - 1) % n];
    const Eigen::Vector2d& next = wp_[(i + 1) % n];
    dir_[i] = Cross(wp_[i] - prev, next - wp_[i]) > 0 ? -1.0 : 1.0;
  }
}

void LimitCycleNavigator::SetStart(const Eigen::Vector2d& p_m) {
  if (wp_.size() < 2) return;
  dir_[0] = Cross(wp_[0] - p_m, wp_[1] - wp_[0]) > 0 ? -1.0 : 1.0;
}

Eigen::Vector2d LimitCycleNavigator::FieldDirection(const Eigen::Vector2d& p_m) const {
  const Eigen::Vector2d q = (p_m - wp_[current_]) / opt_.radius_m;
  const double s = dir_[current_];
  const double g = 1.0 - q.squaredNorm();
  const Eigen::Vector2d f(s * q.y() + q.x() * g, -s * q.x() + q.y() * g);
  const double n = f.norm();
  if (!(n > 1e-12)) return Eigen::Vector2d::Zero();
  return f / n;
}

double LimitCycleNavigator::HeadingRate(const UavTrajectoryState& s) const {
  const Eigen::Vector2d d = FieldDirection(Eigen::Vector2d(s.x_m, s.y_m));
  if (d.squaredNorm() == 0) return 0;
  const double psi_lc = std::atan2(d.y(), d.x());
  const double u = opt_.heading_gain_per_s * WrapAngle(psi_lc - s.psi_rad);
  return std::clamp(u, -opt_.max_turn_rate_radps, opt_.max_turn_rate_radps);
}

bool LimitCycleNavigator::Step(UavTrajectoryState* s, double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0)) throw PlannerError("limit-cycle navigation: dt_s must be > 0");
  const double u = HeadingRate(*s);
  // (2.1) integrated exactly over the step for constant v and u.
  const double psi1 = s->psi_rad + u * dt_s;
  if (std::abs(u) > 1e-9) {
    s->x_m += s->v_mps / u * (std::sin(psi1) - std::sin(s->psi_rad));
    s->y_m += -s->v_mps / u * (std::cos(psi1) - std::cos(s->psi_rad));
  } else {
    s->x_m += s->v_mps * dt_s * std::cos(s->psi_rad);
    s->y_m += s->v_mps * dt_s * std::sin(s->psi_rad);
  }
  s->psi_rad = WrapAngle(psi1);
  if (done_) return false;
  const Eigen::Vector2d p(s->x_m, s->y_m);
  if ((p - wp_[current_]).norm() > opt_.switch_factor * opt_.radius_m) return false;
  ++reached_;
  const int n = static_cast<int>(wp_.size());
  if (current_ + 1 < n) {
    ++current_;
  } else if (loop_) {
    current_ = 0;
  } else {
    done_ = true;
  }
  return true;
}

}  // namespace mrsim::planners
