#include "planners/trajectory_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <numbers>

#include "planners/error.h"
#include "planners/rng.h"

namespace mrsim::planners {
namespace {

// CheckTrajectory's tolerances: the path starts within kStartTolM of the
// start and ends within kGoalTolM of the goal; obstacles are probed every
// kProbeStepM along each segment.
constexpr double kStartTolM = 0.01;
constexpr double kGoalTolM = 0.02;
constexpr double kProbeStepM = 0.005;

bool Finite(const TimedState& s) {
  return std::isfinite(s.t_s) && std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.theta_rad) &&
         std::isfinite(s.v_mps) && std::isfinite(s.w_radps);
}

std::string Fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// Throws PlannerError when the request itself is malformed.
void ValidateRequest(const TrajectoryRequest& r) {
  const bool finite = std::isfinite(r.start.x) && std::isfinite(r.start.y) && std::isfinite(r.start.theta) &&
                      std::isfinite(r.t0_s) && r.goal.allFinite() && r.bounds_min.allFinite() &&
                      r.bounds_max.allFinite() && std::isfinite(r.body_tolerance_m) &&
                      (!r.arrival_time_s || std::isfinite(*r.arrival_time_s)) &&
                      (!r.arrival_heading_rad || std::isfinite(*r.arrival_heading_rad));
  if (!finite) throw PlannerError("trajectory request: non-finite start, goal, time, heading or bounds");
  if (!(r.limits.v_max_mps > 0) || !(r.limits.w_max_radps > 0) || !std::isfinite(r.limits.v_max_mps) ||
      !std::isfinite(r.limits.w_max_radps)) {
    throw PlannerError("trajectory request: v_max and w_max must be positive and finite");
  }
  if (!(r.bounds_max.array() > r.bounds_min.array()).all())
    throw PlannerError("trajectory request: bounds_max must exceed bounds_min in x and y");
}

}  // namespace

DesiredState TimedPath::At(double t) const {
  if (states_.empty()) return {};
  auto rest = [](const TimedState& s) { return DesiredState{s.x_m, s.y_m, s.theta_rad, 0, 0}; };
  if (t < states_.front().t_s) return rest(states_.front());
  if (t >= states_.back().t_s) return rest(states_.back());
  const auto it = std::upper_bound(states_.begin(), states_.end(), t,
                                   [](double tt, const TimedState& s) { return tt < s.t_s; });
  const TimedState& b = *it;
  const TimedState& a = *(it - 1);
  const double f = (t - a.t_s) / (b.t_s - a.t_s);
  const double dth = WrapAngle(b.theta_rad - a.theta_rad);
  return {a.x_m + f * (b.x_m - a.x_m), a.y_m + f * (b.y_m - a.y_m), WrapAngle(a.theta_rad + f * dth), a.v_mps,
          a.w_radps};
}

double TimedPath::Length() const {
  double L = 0;
  for (size_t k = 1; k < states_.size(); ++k)
    L += std::hypot(states_[k].x_m - states_[k - 1].x_m, states_[k].y_m - states_[k - 1].y_m);
  return L;
}

void PlannerRegistry::Add(const std::string& name, const std::string& description, Factory factory) {
  if (name.empty()) throw PlannerError("planner registry: empty planner name");
  if (!factory) throw PlannerError("planner registry: planner \"" + name + "\" has no factory");
  if (Has(name)) throw PlannerError("planner registry: planner \"" + name + "\" is registered twice");
  entries_[name] = {description, std::move(factory)};
}

std::vector<std::string> PlannerRegistry::Names() const {
  std::vector<std::string> out;
  for (const auto& [name, e] : entries_) out.push_back(name);
  return out;
}

std::unique_ptr<TrajectoryPlanner> PlannerRegistry::Make(const std::string& name) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) {
    std::string known;
    for (const std::string& n : Names()) known += (known.empty() ? "" : ", ") + n;
    throw PlannerError("unknown planner \"" + name + "\"; registered planners: " + known);
  }
  std::unique_ptr<TrajectoryPlanner> p = it->second.factory();
  if (!p) throw PlannerError("planner registry: the factory of \"" + name + "\" returned no planner");
  return p;
}

const std::string& PlannerRegistry::Description(const std::string& name) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) throw PlannerError("unknown planner \"" + name + "\"");
  return it->second.description;
}

std::string CheckTrajectory(const TrajectoryRequest& r, const TimedPath& path) {
  const std::vector<TimedState>& s = path.states();
  if (s.size() < 2) return "the path has " + std::to_string(s.size()) + " samples (at least 2 expected)";
  for (size_t k = 0; k < s.size(); ++k) {
    if (!Finite(s[k])) return "sample " + std::to_string(k) + " has a non-finite value";
    if (k > 0 && !(s[k].t_s > s[k - 1].t_s))
      return "sample " + std::to_string(k) + Fmt(": time %.6g s does not increase (previous %.6g s)", s[k].t_s,
                                                 s[k - 1].t_s);
  }
  if (s.front().t_s < r.t0_s - 1e-9) return Fmt("the path starts at t = %.6g s, before t0 = %.6g s", s.front().t_s, r.t0_s);
  const double d0 = std::hypot(s.front().x_m - r.start.x, s.front().y_m - r.start.y);
  if (d0 > kStartTolM) return Fmt("the path starts %.3g m from the robot (at most %.3g m expected)", d0, kStartTolM);
  const double df = std::hypot(s.back().x_m - r.goal.x(), s.back().y_m - r.goal.y());
  if (df > kGoalTolM) return Fmt("the path ends %.3g m from the goal (at most %.3g m expected)", df, kGoalTolM);
  if (!r.obstacles) return "";
  for (size_t k = 0; k + 1 < s.size(); ++k) {
    const double L = std::hypot(s[k + 1].x_m - s[k].x_m, s[k + 1].y_m - s[k].y_m);
    const int n = std::max(1, static_cast<int>(std::ceil(L / kProbeStepM)));
    for (int i = 0; i <= n; ++i) {
      const double f = static_cast<double>(i) / n;
      const double x = s[k].x_m + f * (s[k + 1].x_m - s[k].x_m), y = s[k].y_m + f * (s[k + 1].y_m - s[k].y_m);
      if (r.obstacles->Margin(x, y) < -r.body_tolerance_m) {
        return "the path passes through an obstacle at" + Fmt(" (%.3f, %.3f) m, t = %.3f s", x, y,
                                                              s[k].t_s + f * (s[k + 1].t_s - s[k].t_s));
      }
    }
  }
  return "";
}

TrajectoryPlan PlanAndCheck(TrajectoryPlanner& planner, const TrajectoryRequest& request) {
  ValidateRequest(request);
  TrajectoryPlan plan;
  try {
    plan = planner.Plan(request);
  } catch (const PlannerError&) {
    throw;
  } catch (const std::exception& e) {
    return {false, std::string("the planner failed: ") + e.what(), {}};
  }
  if (!plan.ok) {
    if (plan.failure.empty()) plan.failure = "the planner found no path";
    return plan;
  }
  const std::string why = CheckTrajectory(request, plan.path);
  if (!why.empty()) return {false, "invalid path: " + why, std::move(plan.path)};
  return plan;
}

double ClosestApproach(const TimedPath& a, const TimedPath& b) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  std::vector<double> times;
  times.reserve(a.states().size() + b.states().size());
  for (const TimedState& s : a.states()) times.push_back(s.t_s);
  for (const TimedState& s : b.states()) times.push_back(s.t_s);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  auto rel = [&](double t) {
    const DesiredState p = a.At(t), q = b.At(t);
    return Eigen::Vector2d(p.x - q.x, p.y - q.y);
  };
  // A TimedPath is continuous in t, so the pieces' end values are exact.
  double best = rel(times.front()).norm();
  for (size_t k = 1; k < times.size(); ++k) {
    const Eigen::Vector2d p0 = rel(times[k - 1]), p1 = rel(times[k]);
    const Eigen::Vector2d d = p1 - p0;
    const double dd = d.squaredNorm();
    const double s = dd > 0 ? std::clamp(-p0.dot(d) / dd, 0.0, 1.0) : 0.0;
    best = std::min(best, (p0 + s * d).norm());
  }
  return best;
}

SeparatedPlan PlanClearOfTeammates(TrajectoryPlanner& planner, const TrajectoryRequest& request,
                                   const std::vector<TimedPath>& teammates, double separation_m, int attempts) {
  if (!(attempts >= 1)) throw PlannerError("separated planning: attempts must be at least 1");
  if (!(separation_m >= 0) || !std::isfinite(separation_m))
    throw PlannerError("separated planning: the separation must be finite and >= 0");
  SeparatedPlan best;
  bool have = false;
  std::vector<TimedState> previous;
  auto same = [](const std::vector<TimedState>& x, const std::vector<TimedState>& y) {
    return x.size() == y.size() && std::equal(x.begin(), x.end(), y.begin(), [](const TimedState& p, const TimedState& q) {
             return p.t_s == q.t_s && p.x_m == q.x_m && p.y_m == q.y_m && p.theta_rad == q.theta_rad;
           });
  };
  for (int k = 1; k <= attempts; ++k) {
    TrajectoryRequest r = request;
    if (k > 1) r.seed = Rng::Derive(request.seed, {static_cast<std::uint64_t>(k)}).NextU64();
    TrajectoryPlan plan = PlanAndCheck(planner, r);
    best.attempts = k;
    if (!plan.ok) {
      if (!have) best.plan = std::move(plan);
      continue;
    }
    if (have && same(plan.path.states(), previous)) break;  // the seed changes nothing
    previous = plan.path.states();
    double closest = std::numeric_limits<double>::infinity();
    for (const TimedPath& m : teammates) closest = std::min(closest, ClosestApproach(plan.path, m));
    if (!have || closest > best.closest_m) {
      best.plan = std::move(plan);
      best.closest_m = closest;
      have = true;
    }
    if (best.closest_m >= separation_m) break;
  }
  if (!have) best.closest_m = 0;
  return best;
}

TimedPath TimeScalePath(const std::vector<Pose2>& poses, const PlannerLimits& limits, double t0_s,
                        std::optional<double> arrival_time_s) {
  if (poses.size() < 2) throw PlannerError("time scaling: at least 2 poses expected");
  for (const Pose2& p : poses)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta))
      throw PlannerError("time scaling: non-finite pose");
  if (!(limits.v_max_mps > 0) || !(limits.w_max_radps > 0) || !std::isfinite(t0_s))
    throw PlannerError("time scaling: limits must be positive and t0 finite");
  const size_t n = poses.size() - 1;
  std::vector<double> ds(n), dth(n);
  for (size_t k = 0; k < n; ++k) {
    ds[k] = std::hypot(poses[k + 1].x - poses[k].x, poses[k + 1].y - poses[k].y);
    dth[k] = WrapAngle(poses[k + 1].theta - poses[k].theta);
  }
  auto total = [&](double v) {
    double T = 0;
    for (size_t k = 0; k < n; ++k) T += std::max(ds[k] / v, std::abs(dth[k]) / limits.w_max_radps);
    return T;
  };
  double v = limits.v_max_mps;
  if (arrival_time_s && *arrival_time_s - t0_s > total(v)) {
    // total(v) decreases in v: bisect for total(v) = t_d - t0.
    const double want = *arrival_time_s - t0_s;
    double lo = 0, hi = v;
    for (int it = 0; it < 200 && hi - lo > 1e-9 * hi; ++it) {
      const double mid = 0.5 * (lo + hi);
      (mid > 0 && total(mid) > want ? lo : hi) = mid;
    }
    v = hi;
  }
  std::vector<TimedState> out(poses.size());
  double t = t0_s;
  for (size_t k = 0; k <= n; ++k) {
    out[k] = {t, poses[k].x, poses[k].y, poses[k].theta, 0, 0};
    if (k == n) break;
    double dt = std::max(ds[k] / v, std::abs(dth[k]) / limits.w_max_radps);
    if (!(dt > 0)) dt = 1e-6;  // a repeated pose: keep the times increasing
    out[k].v_mps = ds[k] / dt;
    out[k].w_radps = dth[k] / dt;
    t += dt;
  }
  return TimedPath(std::move(out));
}

VmcpsoTrajectoryPlanner::VmcpsoTrajectoryPlanner(VmcpsoOptions options, CostWeights weights, double sample_dt_s)
    : options_(options), weights_(weights), sample_dt_s_(sample_dt_s) {
  if (!(sample_dt_s > 0)) throw PlannerError("vmcpso planner: sample_dt_s must be > 0");
}

namespace {

// The via-point route of VmcpsoTrajectoryPlanner (docs/planners.md "VMCPSO
// behind the interface"). A single VMC path cannot arrive with a heading much
// more than 90 deg away from its prey line's direction: x_a(t) stays on the
// ray from x_r through x_p(t), so the arrival tangent lambda'(N) (goal - x_r)
// + x_p' always has x_p''s component along the normal of goal - x_r.
constexpr double kViaHeadingTolRad = 10.0 * std::numbers::pi / 180.0;  // single path good enough
constexpr double kViaRadiiInTurningRadii[] = {5.0, 8.0};  // |goal - w| in units of v_max / w_max
constexpr double kViaKeepOutFraction = 0.6;  // leg 1 keeps this fraction of |goal - w| from the goal
constexpr double kViaProbeStepM = 0.01;      // the line w -> goal is probed every 1 cm
// Via directions phi off gamma_d, in the order tried (0: the last leg is
// straight); a route is planned for at most kViaMaxRoutes free via points, and
// the search stops once a route is within 10 deg and kViaGoodTimeErrS.
constexpr double kViaAnglesDeg[] = {0.0, 30.0, -30.0, 60.0, -60.0};
constexpr int kViaMaxRoutes = 4;
constexpr double kViaGoodTimeErrS = 0.25;
constexpr double kViaBorderM = 0.05;  // via points keep this far inside the workspace
constexpr double kViaInfeasiblePenalty = 1e6;

// An obstacle field plus one disc (the thesis's safe-radius model): the
// first leg of a via route must not pass through the goal it returns to.
class KeepOutField final : public ClearanceField {
 public:
  KeepOutField(const ClearanceField* base, Eigen::Vector2d center, double radius)
      : base_(base), c_(center), r_(radius) {}
  double InversePenalty(const double* x, const double* y, int n) const override {
    double pen = base_ ? base_->InversePenalty(x, y, n) : 0.0;
    for (int k = 0; k < n; ++k) {
      const double d = std::max(std::hypot(x[k] - c_.x(), y[k] - c_.y()), 1e-3);
      if (d < r_) pen += 1.0 / d - 1.0 / r_;
    }
    return pen;
  }
  void InversePenaltyEach(const double* x, const double* y, int n, double* pen) const override {
    if (base_) base_->InversePenaltyEach(x, y, n, pen);
    for (int k = 0; k < n; ++k) {
      const double d = std::max(std::hypot(x[k] - c_.x(), y[k] - c_.y()), 1e-3);
      if (d < r_) pen[k] += 1.0 / d - 1.0 / r_;
    }
  }
  double Margin(double x, double y) const override {
    const double m = std::hypot(x - c_.x(), y - c_.y()) - r_;
    return base_ ? std::min(base_->Margin(x, y), m) : m;
  }

 private:
  const ClearanceField* base_;
  Eigen::Vector2d c_;
  double r_;
};

// (4.31)'s terminal weights applied to a finished path: I_T |t_d - t_f| +
// I_A |gamma_d - theta_f| (theta_f: the last segment's direction), plus a
// large penalty when the path fails CheckTrajectory.
double RouteScore(const TrajectoryRequest& r, const TimedPath& path, const CostWeights& w) {
  double score = CheckTrajectory(r, path).empty() ? 0.0 : kViaInfeasiblePenalty;
  if (r.arrival_time_s) score += w.I_T * std::abs(*r.arrival_time_s - path.tf());
  if (r.arrival_heading_rad) {
    const std::vector<TimedState>& st = path.states();
    double theta = st.back().theta_rad;
    for (size_t k = st.size() - 1; k-- > 0;) {
      const double dx = st.back().x_m - st[k].x_m, dy = st.back().y_m - st[k].y_m;
      if (std::hypot(dx, dy) > 1e-3) {
        theta = std::atan2(dy, dx);
        break;
      }
    }
    score += w.I_A * std::abs(WrapAngle(*r.arrival_heading_rad - theta));
  }
  return score;
}

}  // namespace

TrajectoryPlan VmcpsoTrajectoryPlanner::PlanLeg(const Pose2& start, double t0_s, const Eigen::Vector2d& goal,
                                                std::optional<double> arrival_time_s,
                                                std::optional<double> arrival_heading_rad,
                                                const PlannerLimits& limits, const ClearanceField* obstacles,
                                                std::uint64_t seed) {
  VmcpsoProblem p;
  p.start = {start.x, start.y};
  p.goal = goal;
  p.t0_s = t0_s;
  p.cost.v_max_mps = limits.v_max_mps;
  p.cost.w_max_radps = limits.w_max_radps;
  p.cost.obstacles = obstacles;
  p.cost.weights = weights_;
  // A terminal time already (nearly) past becomes a minimum-time arrival (as the rendezvous team does).
  if (arrival_time_s && *arrival_time_s > t0_s + 0.5) p.cost.arrival_time_s = arrival_time_s;
  p.cost.arrival_heading_rad = arrival_heading_rad;
  p.cost.start_heading_rad = start.theta;
  if ((p.goal - p.start).norm() < 1e-6) return {false, "start and goal coincide", {}};
  Rng rng(seed);
  last_ = PlanVmcpso(p, options_, rng);
  if (!std::isfinite(last_.cost)) return {false, "VMCPSO returned a non-finite cost", {}};
  const PathReference ref(last_.info);
  std::vector<TimedState> states;
  const int n = std::max(2, static_cast<int>(std::ceil((ref.tf() - ref.t0()) / sample_dt_s_)) + 1);
  for (int k = 0; k < n; ++k) {
    const double t = k + 1 == n ? ref.tf() : ref.t0() + k * sample_dt_s_;
    const DesiredState d = ref.At(t);
    states.push_back({t, d.x, d.y, d.theta, d.v, d.w});
  }
  return {true, "", TimedPath(std::move(states))};
}

TrajectoryPlan VmcpsoTrajectoryPlanner::PlanVia(const TrajectoryRequest& r, const Eigen::Vector2d& via,
                                                bool straight, std::uint64_t seed) {
  const double gamma = *r.arrival_heading_rad;
  const Eigen::Vector2d start(r.start.x, r.start.y);
  const double last_len = (r.goal - via).norm(), first_len = (via - start).norm();
  const double bearing1 = std::atan2(via.y() - start.y(), via.x() - start.x());
  const double bearing2 = std::atan2(r.goal.y() - via.y(), r.goal.x() - via.x());
  // Leg 1's terminal time shares t_d - t0 (less the expected turn at w) in
  // proportion to the two legs' lengths.
  std::optional<double> t1;
  if (r.arrival_time_s) {
    const double budget = *r.arrival_time_s - r.t0_s - std::abs(WrapAngle(bearing2 - bearing1)) / r.limits.w_max_radps;
    t1 = r.t0_s + std::max(0.0, budget) * first_len / (first_len + last_len);
  }
  const KeepOutField keep_out(r.obstacles, r.goal, kViaKeepOutFraction * last_len);
  TrajectoryPlan leg1 = PlanLeg(r.start, r.t0_s, via, t1, std::nullopt, r.limits, &keep_out, seed);
  if (!leg1.ok) return leg1;
  std::vector<TimedState> states = leg1.path.states();
  const TimedState end1 = states.back();
  // Turn on the spot at w to face the goal; then either the straight line
  // to the goal time-scaled to t_d (w on gamma_d's line), or a second VMCPSO
  // path from w that arrives on gamma_d at t_d.
  std::vector<Pose2> poses{{end1.x_m, end1.y_m, end1.theta_rad}, {end1.x_m, end1.y_m, bearing2}};
  if (straight) poses.push_back({r.goal.x(), r.goal.y(), gamma});
  const TimedPath turn = TimeScalePath(poses, r.limits, end1.t_s, straight ? r.arrival_time_s : std::nullopt);
  states.back() = turn.states().front();
  states.insert(states.end(), turn.states().begin() + 1, turn.states().end());
  if (!straight) {
    const TimedState& s2 = states.back();
    TrajectoryPlan leg2 = PlanLeg({s2.x_m, s2.y_m, s2.theta_rad}, s2.t_s, r.goal, r.arrival_time_s, gamma, r.limits,
                                  r.obstacles, Rng::Derive(seed, {1}).NextU64());
    if (!leg2.ok) return leg2;
    states.back().v_mps = leg2.path.states().front().v_mps;
    states.back().w_radps = leg2.path.states().front().w_radps;
    states.insert(states.end(), leg2.path.states().begin() + 1, leg2.path.states().end());
  }
  return {true, "", TimedPath(std::move(states))};
}

TrajectoryPlan VmcpsoTrajectoryPlanner::Plan(const TrajectoryRequest& r) {
  TrajectoryPlan best = PlanLeg(r.start, r.t0_s, r.goal, r.arrival_time_s, r.arrival_heading_rad, r.limits,
                                r.obstacles, r.seed);
  if (!r.arrival_heading_rad || !best.ok || !last_.heading_err_rad || *last_.heading_err_rad <= kViaHeadingTolRad)
    return best;
  // The single path misses gamma_d: try routes through a via point w =
  // goal - rho (cos(gamma_d + phi), sin(gamma_d + phi)) behind the goal.
  const PlanResult single = last_;
  double best_score = RouteScore(r, best.path, weights_);
  const double good_enough = weights_.I_A * kViaHeadingTolRad + weights_.I_T * kViaGoodTimeErrS;
  const double gamma = *r.arrival_heading_rad;
  const double turning_radius = r.limits.v_max_mps / r.limits.w_max_radps;
  const Eigen::Vector2d lo = r.bounds_min.array() + kViaBorderM, hi = r.bounds_max.array() - kViaBorderM;
  int planned = 0;
  std::uint64_t k = 0;
  for (double phi_deg : kViaAnglesDeg) {
    for (double f : kViaRadiiInTurningRadii) {
      ++k;
      if (planned >= kViaMaxRoutes || best_score <= good_enough) break;
      const double phi = gamma + phi_deg * std::numbers::pi / 180.0;
      const Eigen::Vector2d u(std::cos(phi), std::sin(phi));
      const double rho = f * turning_radius;
      const Eigen::Vector2d w = r.goal - rho * u;
      if ((w.array() < lo.array()).any() || (w.array() > hi.array()).any()) continue;
      bool free = true;
      for (double s = 0; free && s <= rho; s += kViaProbeStepM) {
        const Eigen::Vector2d q = w + s * u;
        free = !r.obstacles || r.obstacles->Margin(q.x(), q.y()) >= 0.0;
      }
      if (!free) continue;
      ++planned;
      TrajectoryPlan via = PlanVia(r, w, phi_deg == 0.0, Rng::Derive(r.seed, {k}).NextU64());
      if (!via.ok) continue;
      const double score = RouteScore(r, via.path, weights_);
      if (score < best_score) {
        best_score = score;
        best = std::move(via);
      }
    }
  }
  last_ = single;
  return best;
}

TrajectoryPlan StraightLinePlanner::Plan(const TrajectoryRequest& r) {
  const Eigen::Vector2d d = r.goal - Eigen::Vector2d(r.start.x, r.start.y);
  if (d.norm() < 1e-6) return {false, "start and goal coincide", {}};
  const double phi = std::atan2(d.y(), d.x());
  const std::vector<Pose2> poses{r.start, {r.start.x, r.start.y, phi}, {r.goal.x(), r.goal.y(), phi}};
  return {true, "", TimeScalePath(poses, r.limits, r.t0_s, r.arrival_time_s)};
}

void RegisterBuiltinPlanners(PlannerRegistry* registry) {
  registry->Add("vmcpso", "VMCPSO (thesis Algorithm 5), Table 4.1 settings, best of 4 swarms, dense obstacle checks",
                [] {
                  VmcpsoOptions o;
                  o.restarts = 4;
                  CostWeights w;
                  w.dense_obstacles = true;
                  return std::make_unique<VmcpsoTrajectoryPlanner>(o, w);
                });
  registry->Add("straight-line", "baseline: turn on the spot, straight line, time-scaled to t_d; ignores obstacles",
                [] { return std::make_unique<StraightLinePlanner>(); });
}

}  // namespace mrsim::planners
