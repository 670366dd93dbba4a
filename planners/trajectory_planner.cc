#include "planners/trajectory_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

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

TrajectoryPlan VmcpsoTrajectoryPlanner::Plan(const TrajectoryRequest& r) {
  VmcpsoProblem p;
  p.start = {r.start.x, r.start.y};
  p.goal = r.goal;
  p.t0_s = r.t0_s;
  p.cost.v_max_mps = r.limits.v_max_mps;
  p.cost.w_max_radps = r.limits.w_max_radps;
  p.cost.obstacles = r.obstacles;
  p.cost.weights = weights_;
  // A terminal time already (nearly) past becomes a minimum-time arrival (as the rendezvous team does).
  if (r.arrival_time_s && *r.arrival_time_s > r.t0_s + 0.5) p.cost.arrival_time_s = r.arrival_time_s;
  p.cost.arrival_heading_rad = r.arrival_heading_rad;
  p.cost.start_heading_rad = r.start.theta;
  if ((p.goal - p.start).norm() < 1e-6) return {false, "start and goal coincide", {}};
  Rng rng(r.seed);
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
