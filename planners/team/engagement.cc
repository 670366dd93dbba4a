#include "planners/team/engagement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "planners/dec_vmcpso.h"
#include "planners/error.h"
#include "planners/parallel.h"
#include "planners/team/assignment.h"

namespace mrsim::planners::team {

namespace {

constexpr int kHideTarget = -2;  // last_target_ of a robot concealing itself

SdfGrid Resample(const SdfGrid& field, Eigen::Vector2d lo, Eigen::Vector2d hi, double cell_m) {
  if (!(cell_m > 0) || !std::isfinite(cell_m)) throw PlannerError("engagement team: visibility_cell_m must be > 0");
  return SdfGrid::Sample([&](double x, double y) { return field.Distance(x, y); }, lo, hi, cell_m,
                         field.safe_distance());
}

}  // namespace

ThreatVisibility::ThreatVisibility(const SdfGrid& obstacles, Eigen::Vector2d lo, Eigen::Vector2d hi, double cell_m)
    : sdf_(Resample(obstacles, lo, hi, cell_m)) {
  common_.assign(static_cast<size_t>(sdf_.nx()) * sdf_.ny(), 0);
}

void ThreatVisibility::Update(const std::vector<ThreatObservation>& known, int jobs) {
  int n = 0;
  for (const ThreatObservation& k : known) n = std::max(n, k.id + 1);
  if (static_cast<int>(maps_.size()) < n) {
    maps_.resize(n);
    at_.resize(n, Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
    has_.resize(n, 0);
  }
  std::vector<std::uint8_t> alive(maps_.size(), 0);
  std::vector<std::pair<int, Eigen::Vector2d>> todo;  // (id, vantage point)
  const Eigen::Vector2d lo = sdf_.origin();
  const Eigen::Vector2d hi = lo + sdf_.cell() * Eigen::Vector2d(sdf_.nx(), sdf_.ny());
  for (const ThreatObservation& k : known) {
    // An estimate outside the grid is seen from the nearest point inside it.
    const Eigen::Vector2d p = k.p_m.cwiseMax(lo).cwiseMin(hi - Eigen::Vector2d::Constant(1e-9));
    if (!has_[k.id] || (at_[k.id] - p).norm() > sdf_.cell()) todo.emplace_back(k.id, p);
    alive[k.id] = k.alive;
  }
  ParallelFor(static_cast<long>(todo.size()), std::max(1, jobs), [&](long q, int) {
    const auto& [id, p] = todo[q];
    ComputeVisibility(sdf_, p, &maps_[id]);
    at_[id] = p;
  });
  for (const auto& item : todo) has_[item.first] = 1;
  // (2.15) over the live known threats that have a map; unchanged when no
  // map and no alive flag changed.
  if (todo.empty() && alive == alive_) return;
  alive_ = std::move(alive);
  std::fill(common_.begin(), common_.end(), 0);
  for (size_t j = 0; j < maps_.size(); ++j) {
    if (!alive_[j] || !has_[j]) continue;
    const std::uint8_t* v = maps_[j].visible.data();
    for (size_t c = 0; c < common_.size(); ++c) common_[c] |= v[c];
  }
}

bool ThreatVisibility::HiddenAround(int i, int j, int k) const {
  const int nx = sdf_.nx(), ny = sdf_.ny();
  for (int b = std::max(0, j - k); b <= std::min(ny - 1, j + k); ++b)
    for (int a = std::max(0, i - k); a <= std::min(nx - 1, i + k); ++a)
      if (common_[static_cast<size_t>(b) * nx + a]) return false;
  return true;
}

int ThreatVisibility::MarginCells(double margin_m) const {
  return static_cast<int>(std::ceil(margin_m / sdf_.cell() - 1e-9));
}

bool ThreatVisibility::Hidden(const Eigen::Vector2d& p_m, double margin_m) const {
  const double h = sdf_.cell();
  const int i = std::clamp(static_cast<int>(std::floor((p_m.x() - sdf_.origin().x()) / h)), 0, sdf_.nx() - 1);
  const int j = std::clamp(static_cast<int>(std::floor((p_m.y() - sdf_.origin().y()) / h)), 0, sdf_.ny() - 1);
  return HiddenAround(i, j, MarginCells(margin_m));
}

const VisibilityMap* ThreatVisibility::map(int id) const {
  return id >= 0 && id < static_cast<int>(maps_.size()) && has_[id] ? &maps_[id] : nullptr;
}

bool ThreatVisibility::Sees(int id, const Eigen::Vector2d& p_m) const {
  const VisibilityMap* m = map(id);
  return m && m->VisibleAt(p_m);
}

std::optional<Eigen::Vector2d> ThreatVisibility::NearestHidden(const Eigen::Vector2d& p_m, double clearance_m,
                                                              double margin_m) const {
  std::optional<Eigen::Vector2d> best;
  double best_d2 = std::numeric_limits<double>::infinity();
  const double h = sdf_.cell();
  const int k = MarginCells(margin_m);
  // Hidden, free, and with every cell within the margin hidden too, so that
  // a robot stopping near the cell is still out of sight.
  for (int j = 0; j < sdf_.ny(); ++j)
    for (int i = 0; i < sdf_.nx(); ++i) {
      const size_t c = static_cast<size_t>(j) * sdf_.nx() + i;
      if (common_[c] || sdf_.values()[c] < clearance_m) continue;
      const Eigen::Vector2d q = sdf_.origin() + h * Eigen::Vector2d(i + 0.5, j + 0.5);
      const double d2 = (q - p_m).squaredNorm();
      if (d2 < best_d2 && HiddenAround(i, j, k)) best_d2 = d2, best = q;
    }
  return best;
}

EngagementTeam::EngagementTeam(const SdfGrid* obstacles, Eigen::Vector2d lo, Eigen::Vector2d hi,
                               EngagementTeamOptions options, BehaviourPolicy* behaviour, std::vector<double> v_max,
                               std::vector<double> w_max, std::uint64_t seed)
    : obstacles_(obstacles), lo_(lo), hi_(hi), options_(std::move(options)), behaviour_(behaviour),
      v_max_(std::move(v_max)), w_max_(std::move(w_max)), seed_(seed),
      visibility_(*obstacles, lo, hi, options_.visibility_cell_m) {
  if (!obstacles_ || !behaviour_) throw PlannerError("engagement team: needs an obstacle field and a behaviour policy");
  if (v_max_.empty() || v_max_.size() != w_max_.size()) throw PlannerError("engagement team: one v_max, w_max per robot");
  if (!(options_.planning_period_s > 0) || !(options_.engagement_speed_fraction > 0) ||
      !(options_.standoff_fraction >= 0) || !(options_.arrive_radius_m > 0) || options_.max_tasks < 1)
    throw PlannerError("engagement team: bad options");
  const size_t n = v_max_.size();
  option_.assign(n, Option::kStandby);
  clocks_.assign(n, OptionClock(options_.max_option_steps));
  features_.resize(n);
  paths_.resize(n);
  aim_.resize(n);
  plans_.resize(n);
  has_plan_.assign(n, 0);
  refs_.resize(n);
  fire_at_.assign(n, Command::kHoldFire);
  plan_v_max_.assign(n, 0.0);
  last_aim_.resize(n);
  last_target_.assign(n, -1);
  last_target_p_.assign(n, Eigen::Vector2d::Zero());
  reported_alive_.assign(n, 1);
  reported_first_.assign(n, -1);
  reported_kills_.assign(n, 0);
}

RobotFeatures EngagementTeam::Features(const Observation& obs, int i, int first) const {
  const UgvObservation& u = obs.ugvs[i];
  const EngagementRules& R = options_.rules;
  const Eigen::Vector2d x(u.pose.x, u.pose.y);
  RobotFeatures f;
  f.W = u.W;
  f.A = u.A;
  f.V = u.V;
  f.alive = u.alive;
  f.elapsed_s = obs.t_s;
  f.robot_type = u.type;
  f.own_range_m = R.UgvRange(u.type);
  f.goal_distance_m = options_.goal_m ? (*options_.goal_m - x).norm() : 0.0;
  for (const ThreatObservation& k : obs.known_threats) {
    if (k.id == first) {
      f.first_target_type = k.type;
      f.first_target_distance_m = (k.p_m - x).norm();
      f.first_target_alive = k.alive;
    }
    if (!k.alive) continue;
    const double d = (k.p_m - x).norm();
    if (d < f.closest_threat_distance_m) {
      f.closest_threat_distance_m = d;
      f.closest_threat_type = k.type;
      f.closest_threat_range_m = R.ThreatRange(k.type);
    }
    if (d <= f.own_range_m) ++f.enemies_in_range;
    if (R.ThreatKill(k.type, u.type) > 0 && R.UgvKill(u.type, k.type) == 0 && d <= R.ThreatRange(k.type) &&
        visibility_.Sees(k.id, x))
      f.threatened_by_unbeatable = true;
  }
  return f;
}

SmdpStep EngagementTeam::Report(const Observation& obs, int i, int target_id) const {
  const UgvObservation& u = obs.ugvs[i];
  SmdpStep step;
  step.t_s = obs.t_s;
  step.robot_m = Eigen::Vector2d(u.pose.x, u.pose.y);
  step.target_m = last_aim_[i] ? *last_aim_[i] : step.robot_m;
  if (options_.goal_m) step.goal_m = *options_.goal_m;
  double closest = std::numeric_limits<double>::infinity();
  for (const ThreatObservation& k : obs.known_threats) {
    if (k.id == target_id) step.first_target_m = k.p_m;
    if (k.id == reported_first_[i] && !k.alive) step.first_target_destroyed = true;
    if (k.alive && (k.p_m - step.robot_m).norm() < closest) {
      closest = (k.p_m - step.robot_m).norm();
      step.closest_threat_m = k.p_m;
    }
  }
  step.destroyed = !u.alive;
  step.kills = u.kills - reported_kills_[i];
  return step;
}

void EngagementTeam::FinalStep(const Observation& obs) {
  const int n = static_cast<int>(v_max_.size());
  if (static_cast<int>(obs.ugvs.size()) != n) throw PlannerError("engagement team: one observation per robot expected");
  for (int i = 0; i < n; ++i) {
    if (!reported_alive_[i]) continue;
    reported_alive_[i] = obs.ugvs[i].alive;
    const int first = reported_first_[i];
    SmdpStep step = Report(obs, i, first);
    reported_kills_[i] = obs.ugvs[i].kills;
    step.decision = step.final = true;
    behaviour_->Step(i, Features(obs, i, first), step);
  }
  behaviour_->EndStep(obs.t_s);
}

void EngagementTeam::PlanningStep(const Observation& obs) {
  const int n = static_cast<int>(v_max_.size());
  const double t = obs.t_s;
  visibility_.Update(obs.known_threats, options_.jobs);
  // Sect. 3.1: the live robots auction the live known threats.
  CbbaSettings cbba;
  cbba.max_tasks = options_.max_tasks;
  cbba.scoring = options_.scoring;
  const std::vector<std::vector<int>> idx = AssignThreats(obs.ugvs, obs.known_threats, cbba);
  std::vector<const ThreatObservation*> first(n, nullptr);
  for (int i = 0; i < n; ++i) {
    paths_[i].clear();
    for (int j : idx[i]) paths_[i].push_back(obs.known_threats[j].id);
    if (!idx[i].empty()) first[i] = &obs.known_threats[idx[i].front()];
  }
  // Decisions (the SMDP step), then each robot's aim.
  std::vector<VmcpsoProblem> problems;
  std::vector<int> who, kept;
  for (int i = 0; i < n; ++i) {
    const UgvObservation& u = obs.ugvs[i];
    const int first_id = first[i] ? first[i]->id : -1;
    // The first task of the last auction, if it has just been destroyed (S_j1 = 0).
    int target_id = first_id;
    if (first_id < 0 && !paths_[i].empty()) target_id = paths_[i].front();
    features_[i] = Features(obs, i, target_id);
    const bool had_plan = has_plan_[i];
    has_plan_[i] = 0;
    aim_[i].reset();
    fire_at_[i] = Command::kHoldFire;
    if (!reported_alive_[i]) continue;
    // The SMDP step's report for the behaviour (a learner's rewards).
    SmdpStep step = Report(obs, i, target_id);
    reported_first_[i] = first_id;
    reported_kills_[i] = u.kills;
    if (!u.alive) {
      reported_alive_[i] = 0;
      step.destroyed = step.decision = true;
      behaviour_->Step(i, features_[i], step);
      continue;
    }
    step.decision = clocks_[i].Step(features_[i], first_id);
    behaviour_->Step(i, features_[i], step);
    if (step.decision) {
      option_[i] = behaviour_->Choose(i, features_[i]);
      clocks_[i].Start(features_[i], first_id);
      decisions_.push_back({t, i, option_[i]});
    }
    const Eigen::Vector2d x(u.pose.x, u.pose.y);
    const double range = options_.rules.UgvRange(u.type);
    double v_max = v_max_[i];
    switch (option_[i]) {
      case Option::kEngagement:
      case Option::kMoveToTarget:
        if (first[i]) {
          // The stand-off point on the line from the threat to the robot,
          // fixed while the target and its estimate stay the same.
          const double s = options_.standoff_fraction * range;
          if (last_aim_[i] && last_target_[i] == first[i]->id && (last_target_p_[i] - first[i]->p_m).norm() < 1e-3) {
            aim_[i] = last_aim_[i];
          } else {
            const Eigen::Vector2d d = x - first[i]->p_m;
            aim_[i] = d.norm() > s ? Eigen::Vector2d(first[i]->p_m + d * (s / d.norm())) : x;
          }
          last_target_[i] = first[i]->id;
          last_target_p_[i] = first[i]->p_m;
        }
        if (option_[i] == Option::kEngagement) {
          v_max *= options_.engagement_speed_fraction;
          if (first[i]) fire_at_[i] = first[i]->id;
        }
        break;
      case Option::kConcealment:
        // The hiding place, kept while it stays hidden.
        if (last_aim_[i] && last_target_[i] == kHideTarget && visibility_.Hidden(*last_aim_[i], options_.hide_margin_m))
          aim_[i] = last_aim_[i];
        else
          aim_[i] = visibility_.NearestHidden(x, options_.hide_clearance_m, options_.hide_margin_m);
        last_target_[i] = kHideTarget;
        break;
      case Option::kMoveToGoal:
        aim_[i] = options_.goal_m;
        last_target_[i] = -1;
        break;
      case Option::kStandby:
        last_target_[i] = -1;
        break;
    }
    last_aim_[i] = aim_[i];
    if (!aim_[i] || (*aim_[i] - x).norm() < options_.arrive_radius_m) continue;
    const bool same_aim = refs_[i] && (plans_[i].info.geometry.goal - *aim_[i]).norm() < 1e-3 && plan_v_max_[i] == v_max;
    if (options_.keep_plan_drift_m > 0 && had_plan && same_aim && t < refs_[i]->tf()) {
      const DesiredState d = refs_[i]->At(t);
      if (std::hypot(d.x - x.x(), d.y - x.y()) < options_.keep_plan_drift_m) {
        has_plan_[i] = 1;  // keeps its plan (and broadcasts it as before)
        kept.push_back(i);
        continue;
      }
    }
    VmcpsoProblem p;
    p.start = x;
    p.goal = *aim_[i];
    p.t0_s = t;
    p.cost.v_max_mps = v_max;
    p.cost.w_max_radps = w_max_[i];
    p.cost.start_heading_rad = u.pose.theta;
    p.cost.obstacles = obstacles_;
    p.cost.weights = options_.weights;
    // Re-planning towards the same aim starts from the last solution.
    if (same_aim) p.initial_guesses.push_back(plans_[i].decision);
    problems.push_back(std::move(p));
    who.push_back(i);
  }
  behaviour_->EndStep(t);
  if (!problems.empty()) {
    // Robots that stay (holding, in Standby, destroyed) are obstacles to the
    // others: stationary teammates in the separation risk. Robots that keep their plans are teammates on those plans.
    std::vector<std::uint8_t> moving(n, 0);
    for (int i : who) moving[i] = 1;
    std::vector<TeammatePath> still;
    for (int i : kept) {
      moving[i] = 1;
      still.push_back(ReconstructPath(plans_[i].info));
    }
    for (int i = 0; i < n; ++i) {
      if (moving[i]) continue;
      TeammatePath m;
      m.t = Eigen::Vector2d(t, t + 1e6);
      m.x = Eigen::Vector2d::Constant(obs.ugvs[i].pose.x);
      m.y = Eigen::Vector2d::Constant(obs.ugvs[i].pose.y);
      m.ComputeBounds();
      still.push_back(std::move(m));
    }
    for (VmcpsoProblem& p : problems) p.cost.teammates = still;
    const std::uint64_t round = Rng::Derive(seed_, {static_cast<std::uint64_t>(planning_steps_)}).NextU64();
    std::vector<PlanResult> r = PlanDecVmcpso(problems, options_.vmcpso, round);
    for (size_t a = 0; a < who.size(); ++a) {
      const int i = who[a];
      plans_[i] = std::move(r[a]);
      refs_[i] = std::make_unique<PathReference>(plans_[i].info);
      plan_v_max_[i] = problems[a].cost.v_max_mps;
      has_plan_[i] = 1;
    }
  }
  ++planning_steps_;
}

Commands EngagementTeam::Act(const Observation& obs) {
  const int n = static_cast<int>(v_max_.size());
  if (static_cast<int>(obs.ugvs.size()) != n) throw PlannerError("engagement team: one observation per robot expected");
  for (const UgvObservation& u : obs.ugvs)
    if (!std::isfinite(u.pose.x) || !std::isfinite(u.pose.y) || !std::isfinite(u.pose.theta))
      throw PlannerError("engagement team: non-finite robot pose");
  if (obs.t_s + 1e-9 >= next_plan_t_) {
    PlanningStep(obs);
    next_plan_t_ = options_.planning_period_s * planning_steps_;
  }
  Commands out;
  out.ugvs.resize(n);
  for (int i = 0; i < n; ++i) {
    out.ugvs[i].fire_at = fire_at_[i];
    if (!obs.ugvs[i].alive || !has_plan_[i]) continue;
    KanayamaGains g = options_.gains;
    g.v_max_mps = plan_v_max_[i];
    g.w_max_radps = w_max_[i];
    const Eigen::Vector2d u = KanayamaControl(obs.ugvs[i].pose, refs_[i]->At(obs.t_s), g);
    out.ugvs[i].v_mps = u(0);
    out.ugvs[i].w_radps = u(1);
  }
  return out;
}

}  // namespace mrsim::planners::team
