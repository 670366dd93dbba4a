#include "planners/dec_vmcpso.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "planners/error.h"

namespace mrsim::planners {

PlanResult PlanDecVmcpsoRobot(const VmcpsoProblem& robot, const std::vector<TeammatePath>& earlier, size_t position,
                              const VmcpsoOptions& options, const Lgl& lgl, std::uint64_t seed) {
  VmcpsoProblem p = robot;
  for (const TeammatePath& m : earlier) p.cost.teammates.push_back(m);  // receive P_j, j < i
  Rng rng = Rng::Derive(seed, {position});
  return PlanVmcpso(p, options, lgl, rng);
}

std::vector<PlanResult> PlanDecVmcpso(const std::vector<VmcpsoProblem>& robots, const VmcpsoOptions& options,
                                      std::uint64_t seed, int sweeps) {
  if (sweeps < 1) throw PlannerError("Dec-VMCPSO: sweeps must be >= 1");
  const Lgl lgl = MakeLgl(options.nodes);
  std::vector<PlanResult> plans;
  std::vector<TeammatePath> broadcast;  // what the network carries, rebuilt by the receivers
  plans.reserve(robots.size());
  for (size_t i = 0; i < robots.size(); ++i) {
    plans.push_back(PlanDecVmcpsoRobot(robots[i], broadcast, i, options, lgl, seed));
    broadcast.push_back(ReconstructPath(plans.back().info));  // broadcast P_i
  }
  for (int r = 1; r < sweeps; ++r) {
    for (size_t i = 0; i < robots.size(); ++i) {
      VmcpsoProblem p = robots[i];
      for (size_t j = 0; j < robots.size(); ++j)
        if (j != i) p.cost.teammates.push_back(broadcast[j]);
      p.initial_guesses.push_back(plans[i].decision);
      Rng rng = Rng::Derive(seed, {i, static_cast<std::uint64_t>(r)});
      plans[i] = PlanVmcpso(p, options, lgl, rng);
      broadcast[i] = ReconstructPath(plans[i].info);
    }
  }
  return plans;
}

namespace {

// Least centre distance of two broadcast paths at equal times, every 0.05 s
// from the earlier start to the later end (at rest at their goals after).
double ClosestApproach(const TeammatePath& a, const TeammatePath& b) {
  const double t0 = std::min(a.t(0), b.t(0)), t1 = std::max(a.t(a.t.size() - 1), b.t(b.t.size() - 1));
  const int n = std::max(2, static_cast<int>(std::ceil((t1 - t0) / 0.05)) + 1);
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k) {
    const double t = t0 + (t1 - t0) * k / (n - 1);
    best = std::min(best, (a.At(t) - b.At(t)).norm());
  }
  return best;
}

// Robot i's cost with the given teammates (its plan's path as it stands).
void Rescore(const VmcpsoProblem& robot, const std::vector<TeammatePath>& mates, PlanResult* plan) {
  CostSpec spec = robot.cost;
  for (const TeammatePath& m : mates) spec.teammates.push_back(m);
  plan->terms = EvaluateCost(plan->path, spec);
  plan->cost = plan->terms.total();
}

// Time at which a VMC path of geometry g and final time tf passes the ray
// from x_r through P: t0 + h (tf - t0), x_r + mu (P - x_r) = x_p(h) (4.16).
double RayTime(const VmcGeometry& g, double tf_s, const Eigen::Vector2d& P) {
  Eigen::Matrix2d A;
  A.col(0) = P - g.reference;
  A.col(1) = -(g.goal - g.start);
  const Eigen::Vector2d mu_h = A.colPivHouseholderQr().solve(g.start - g.reference);
  return g.t0_s + mu_h(1) * (tf_s - g.t0_s);
}

// Gives `robot` the reference point (HeadingReferencePoint, arrival-speed
// ratios 0.6 to 1.4 in steps of 0.005, at least min_reference_distance prey
// lengths from the prey line) whose rays make a path with t_f = t_d pass P
// closest to target_s; false without arrival time or heading, with a
// reference point already set, or if no ratio gives such a point.
bool RetimeAt(VmcpsoProblem* robot, const Eigen::Vector2d& P, double target_s, const PairRefinementOptions& pair) {
  if (!robot->cost.arrival_time_s || !robot->cost.arrival_heading_rad || robot->reference_point) return false;
  VmcGeometry g;
  g.start = robot->start;
  g.goal = robot->goal;
  g.t0_s = robot->t0_s;
  const Eigen::Vector2d fallback = DefaultReferencePoint(g.start, g.goal);
  double err_best = std::numeric_limits<double>::infinity();
  bool found = false;
  for (int m = 0; m <= 160; ++m) {
    const double k = 0.6 + 0.005 * m;
    g.reference = HeadingReferencePoint(g.start, g.goal, *robot->cost.arrival_heading_rad, k, pair.min_reference_distance);
    if (g.reference == fallback) continue;
    const double t = RayTime(g, *robot->cost.arrival_time_s, P);
    if (std::isfinite(t) && std::abs(t - target_s) < err_best) {
      err_best = std::abs(t - target_s);
      robot->reference_point = g.reference;
      found = true;
    }
  }
  return found;
}

}  // namespace

namespace {
// Rescores every plan as Dec-VMCPSO scores it (robot i against the broadcast
// paths of robots j < i) and returns the total.
double ScoreInOrder(const std::vector<VmcpsoProblem>& robots, const std::vector<TeammatePath>& paths,
                    std::vector<PlanResult>* plans) {
  double total = 0.0;
  std::vector<TeammatePath> earlier;
  for (size_t i = 0; i < robots.size(); ++i) {
    Rescore(robots[i], earlier, &(*plans)[i]);
    total += (*plans)[i].cost;
    earlier.push_back(paths[i]);
  }
  return total;
}
}  // namespace

double DecVmcpsoTotalCost(const std::vector<VmcpsoProblem>& robots, const std::vector<PlanResult>& plans) {
  if (robots.size() != plans.size()) throw PlannerError("Dec-VMCPSO: one plan per robot expected");
  std::vector<TeammatePath> paths;
  for (const PlanResult& p : plans) paths.push_back(ReconstructPath(p.info));
  std::vector<PlanResult> scored = plans;
  return ScoreInOrder(robots, paths, &scored);
}

std::vector<PlanResult> RefineConflictingPairs(const std::vector<VmcpsoProblem>& robots, std::vector<PlanResult> plans,
                                               const VmcpsoOptions& options, std::uint64_t seed,
                                               const PairRefinementOptions& pair) {
  const size_t n = robots.size();
  if (plans.size() != n) throw PlannerError("Dec-VMCPSO: one plan per robot expected");
  if (n < 2 || pair.max_pairs <= 0) return plans;
  const Lgl lgl = MakeLgl(options.nodes);
  VmcpsoOptions joint = options;
  if (pair.particles > 0) joint.particles = pair.particles;
  if (pair.iterations > 0) joint.iterations = pair.iterations;
  VmcpsoOptions retime = options;
  if (pair.retime_restarts > 0) retime.restarts = pair.retime_restarts;
  std::vector<TeammatePath> paths;
  for (const PlanResult& p : plans) paths.push_back(ReconstructPath(p.info));
  // Candidates (a before b): close at the same time, and b pays for it.
  struct Candidate {
    double distance;
    size_t a, b;
  };
  std::vector<Candidate> candidates;
  for (size_t b = 1; b < n; ++b) {
    const CostWeights& w = robots[b].cost.weights;
    const double paid = plans[b].terms.time * (robots[b].cost.arrival_time_s ? 1.0 : 0.0) + plans[b].terms.risk;
    if (paid < pair.min_cost) continue;
    for (size_t a = 0; a < b; ++a) {
      const double d = ClosestApproach(paths[a], paths[b]);
      if (d < pair.trigger_factor * w.separation_m) candidates.push_back({d, a, b});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& x, const Candidate& y) { return x.distance < y.distance; });
  if (candidates.size() > static_cast<size_t>(pair.max_pairs)) candidates.resize(pair.max_pairs);
  double total = DecVmcpsoTotalCost(robots, plans);
  for (const Candidate& c : candidates) {
    // Each of the pair against every other robot's current path.
    auto against_others = [&](size_t i) {
      VmcpsoProblem p = robots[i];
      for (size_t k = 0; k < n; ++k)
        if (k != c.a && k != c.b) p.cost.teammates.push_back(paths[k]);
      return p;
    };
    VmcpsoProblem pa = against_others(c.a), pb = against_others(c.b);
    // The re-planned robots keep the start direction of the plans at hand
    // (the I_S term): a re-timed path may otherwise set off at an angle the
    // robot must first turn to while its reference leaves.
    for (auto [p, i] : {std::pair{&pa, c.a}, std::pair{&pb, c.b}})
      if (pair.keep_start_direction && !p->cost.start_heading_rad)
        p->cost.start_heading_rad = std::atan2(plans[i].path.vy(0), plans[i].path.vx(0));
    Rng rng = Rng::Derive(seed, {c.a, c.b, 7});
    // Re-plans of b with time-reparametrised variants of its reference
    // point. In VMC (4.16) x_a(t) lies on the ray from x_r through the prey
    // x_p(t), so the time a robot passes a point P is fixed by x_r and t_f
    // alone: t0 + h (t_f - t0), where the ray through P meets the prey line
    // at fraction h; with HeadingReferencePoint's x_r, b can pass later only
    // by arriving later. Conflict point P: b's position at the closest
    // approach, which b, late, passes at t_b. Variant: b on the reference
    // point (other arrival-speed ratio) with which a path ending at t_d
    // passes P at t_b + delay, i.e. b is behind early and on time at the
    // end; b then gives way to a as in Dec-VMCPSO.
    std::vector<PlanResult> best = plans;
    double best_total = total;
    const TeammatePath& ma = paths[c.a];
    const TeammatePath& mb = paths[c.b];
    double t_close = mb.t(0), d_close = std::numeric_limits<double>::infinity();
    for (double t = std::min(ma.t(0), mb.t(0)); t <= mb.t(mb.t.size() - 1); t += 0.05) {
      const double d = (ma.At(t) - mb.At(t)).norm();
      if (d < d_close) {
        d_close = d;
        t_close = t;
      }
    }
    const Eigen::Vector2d P = mb.At(t_close);
    for (double delay : pair.retime_delays_s) {
      VmcpsoProblem vb = pb;
      if (!RetimeAt(&vb, P, t_close + delay, pair)) continue;
      vb.cost.teammates.push_back(paths[c.a]);
      std::vector<PlanResult> trial = plans;
      trial[c.b] = PlanVmcpso(vb, retime, lgl, rng);
      const double t = DecVmcpsoTotalCost(robots, trial);
      if (t < best_total) {
        best_total = t;
        best = std::move(trial);
      }
    }
    pa.reference_point = best[c.a].info.geometry.reference;
    pb.reference_point = best[c.b].info.geometry.reference;
    std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> guesses = {{best[c.a].decision, best[c.b].decision}};
    // The same with one robot's final time moved by each shift: the swarm
    // also starts with one robot further ahead of the other at their crossing.
    const Eigen::Index tf = options.nodes - 1;
    for (double shift : pair.time_shifts_s) {
      for (int who = 0; who < 2; ++who) {
        Eigen::VectorXd xa = best[c.a].decision, xb = best[c.b].decision;
        (who == 0 ? xa : xb)(tf) += shift;
        guesses.emplace_back(std::move(xa), std::move(xb));
      }
    }
    PairPlanResult r = PlanVmcpsoPair(pa, pb, guesses, joint, lgl, rng);
    std::vector<PlanResult> trial = best;
    trial[c.a] = std::move(r.a);
    trial[c.b] = std::move(r.b);
    double t = DecVmcpsoTotalCost(robots, trial);
    if (t >= best_total) {
      trial = std::move(best);
      t = best_total;
    }
    if (t < total) {
      total = t;
      plans = std::move(trial);
      paths[c.a] = ReconstructPath(plans[c.a].info);
      paths[c.b] = ReconstructPath(plans[c.b].info);
    }
  }
  ScoreInOrder(robots, paths, &plans);  // every plan scored as Dec-VMCPSO scores it
  return plans;
}

bool InReachableSet(const Pose2& pose, const Eigen::Vector2d& p, const BoundaryOptions& o) {
  const Eigen::Vector2d d = p - Eigen::Vector2d(pose.x, pose.y);
  const double r = d.norm();
  if (r > o.w_h_m * (o.n_h + 1)) return false;
  if (r < 1e-12) return true;
  const double a = WrapAngle(std::atan2(d.y(), d.x()) - pose.theta);
  return a >= o.alpha_min_rad - 1e-12 && a <= o.alpha_max_rad + 1e-12;
}

Eigen::Vector2d SetBoundaryPoint(const Pose2& pose, const Eigen::Vector2d& goal_point, const CostSpec& spec,
                                 const BoundaryOptions& o) {
  const double scale = spec.weights.speed_length_scale_m;  // thesis cm
  double j_min = std::numeric_limits<double>::infinity();
  Eigen::Vector2d best(pose.x, pose.y);
  for (int m = 1; m <= o.m_h + 1; ++m) {  // Algorithm 7 lines 3–14
    const double alpha = o.alpha_min_rad + (o.alpha_max_rad - o.alpha_min_rad) * (m - 1) / std::max(o.m_h, 1);
    for (int n = 1; n <= o.n_h + 1; ++n) {
      const double xh = pose.x + o.w_h_m * n * std::cos(alpha + pose.theta);
      const double yh = pose.y + o.w_h_m * n * std::sin(alpha + pose.theta);
      double jh = std::hypot(xh - goal_point.x(), yh - goal_point.y()) / scale;
      if (spec.obstacles) {
        jh += spec.weights.C3 * spec.weights.obstacle_length_scale_m * spec.obstacles->InversePenalty(&xh, &yh, 1);
        if (spec.obstacles->Margin(xh, yh) < 0) jh += 1e9;  // inside a safe radius: rank last
      }
      if (jh < j_min) {
        j_min = jh;
        best = {xh, yh};
      }
    }
  }
  return best;
}

Eigen::Vector2d PointAtArcLength(const PathReference& ref, double s_m) {
  constexpr int kSamples = 200;
  const double t0 = ref.t0(), tf = ref.tf();
  DesiredState prev = ref.At(t0);
  double acc = 0.0;
  for (int i = 1; i <= kSamples; ++i) {
    const DesiredState cur = ref.At(t0 + (tf - t0) * i / kSamples);
    const double ds = std::hypot(cur.x - prev.x, cur.y - prev.y);
    if (acc + ds >= s_m && ds > 0) {
      const double f = (s_m - acc) / ds;
      return {prev.x + f * (cur.x - prev.x), prev.y + f * (cur.y - prev.y)};
    }
    acc += ds;
    prev = cur;
  }
  return {prev.x, prev.y};
}

MovingTargetPlanner::MovingTargetPlanner(MovingTargetOptions options, CostSpec base,
                                         std::vector<MovingTargetGoal> goals, std::uint64_t seed)
    : options_(std::move(options)),
      base_(std::move(base)),
      goals_(std::move(goals)),
      seed_(seed),
      lgl_gpp_(MakeLgl(options_.gpp.nodes)),
      lgl_lpp_(MakeLgl(options_.lpp.nodes)),
      last_global_(goals_.size()),
      last_local_(goals_.size()),
      last_plan_(goals_.size()) {
  if (!(options_.boundary.w_h_m > 0) || options_.boundary.n_h < 0 || options_.boundary.m_h < 0) {
    throw PlannerError("moving target: boundary grid needs w_h > 0, m_h >= 0, n_h >= 0");
  }
}

std::vector<GppLppPlan> MovingTargetPlanner::Step(double t, const std::vector<Pose2>& robots,
                                                  const TargetState& target, const std::vector<bool>* active) {
  if (robots.size() != goals_.size()) throw PlannerError("moving target: one pose per robot goal expected");
  if (active && active->size() != robots.size()) throw PlannerError("moving target: one active flag per robot expected");
  if (!target.position.allFinite() || !target.velocity.allFinite()) throw PlannerError("moving target: target state must be finite");
  std::vector<GppLppPlan> out(robots.size());
  std::vector<Eigen::Vector2d> aims(robots.size());
  // Phase 1, GPP for every robot: (4.31) to the target with the remaining
  // time; no risk term ((4.31) has none: teammates aiming at the same target
  // at the same time is the point of the rendezvous, not a collision).
  // Robots whose approach is on track (commit_drift_m): they plan as usual
  // but keep their plan unless the new one is better by commit_cost_margin.
  std::vector<bool> committed(robots.size(), false);
  auto aim_of = [&](size_t i) {
    const MovingTargetGoal& goal = goals_[i];
    Eigen::Vector2d aim = target.position;
    if (options_.predict_target) aim += target.velocity * std::max(0.0, goal.arrival_time_s - t);
    return Eigen::Vector2d(aim - goal.standoff_m * Eigen::Vector2d(std::cos(goal.arrival_heading_rad),
                                                                   std::sin(goal.arrival_heading_rad)));
  };
  // Once t_d has (nearly) passed, arrive as soon as possible: minimum time
  // with the terminal heading, instead of a terminal time in the past.
  auto late = [&](size_t i) { return goals_[i].arrival_time_s - t < options_.late_margin_s; };
  if (options_.commit_drift_m > 0) {
    for (size_t i = 0; i < robots.size(); ++i) {
      if ((active && !(*active)[i]) || !last_plan_[i].planned || !last_plan_[i].target_in_reach) continue;
      const PathReference ref(last_plan_[i].local.info);
      const DesiredState d = ref.At(t);
      const double drift = std::hypot(robots[i].x - d.x, robots[i].y - d.y);
      const double aim_moved = (aim_of(i) - last_plan_[i].boundary_point).norm();
      // Late or not, a plan that is on track is followed to its end.
      committed[i] = drift <= options_.commit_drift_m && aim_moved <= options_.commit_drift_m && t < ref.tf();
    }
  }
  auto global_plans = [&] {
    for (size_t i = 0; i < robots.size(); ++i) {
      if (active && !(*active)[i]) continue;
      const Pose2& pose = robots[i];
      const MovingTargetGoal& goal = goals_[i];
      const Eigen::Vector2d aim = aim_of(i);
      aims[i] = aim;
      VmcpsoProblem gpp;
      gpp.start = Eigen::Vector2d(pose.x, pose.y);
      gpp.goal = aim;
      gpp.t0_s = t;
      gpp.cost = base_;
      if (!late(i)) gpp.cost.arrival_time_s = goal.arrival_time_s;
      gpp.cost.arrival_heading_rad = goal.arrival_heading_rad;
      gpp.cost.start_heading_rad.reset();  // the global plan need not start along the robot
      if (!options_.gpp_obstacles) gpp.cost.obstacles = nullptr;
      if (last_global_[i].size()) gpp.initial_guesses.push_back(last_global_[i]);
      Rng rg = Rng::Derive(seed_, {step_, i, 0});
      out[i].planned = true;
      out[i].global = PlanVmcpso(gpp, options_.gpp, lgl_gpp_, rg);
      last_global_[i] = out[i].global.decision;
    }
  };
  global_plans();
  if (options_.common_arrival_time && step_ == 0) {
    // mrsim extension: the team agrees on one arrival time, the latest of
    // t_d and of the first global plans' terminal times, and plans again.
    double t_team = 0;
    for (size_t i = 0; i < robots.size(); ++i) {
      t_team = std::max(t_team, goals_[i].arrival_time_s);
      if (out[i].planned) t_team = std::max(t_team, out[i].global.info.tf_s);
    }
    bool changed = false;
    for (MovingTargetGoal& g : goals_) {
      changed = changed || g.arrival_time_s != t_team;
      g.arrival_time_s = t_team;
    }
    if (changed) global_plans();
  }
  // Phase 2, LPP in index order: (4.30) to Algorithm 7's boundary point with
  // the risk against the local plans of robots j < i, or (4.31) to the
  // target once it is in the reachable set.
  std::vector<TeammatePath> local_paths;  // this step's local plans of robots j < i, as broadcast
  std::vector<std::optional<TeammatePath>> previous(robots.size());  // the last step's, of robots j > i
  if (options_.risk_in_reach)
    for (size_t j = 0; j < robots.size(); ++j)
      if ((!active || (*active)[j]) && last_plan_[j].planned) previous[j] = ReconstructPath(last_plan_[j].local.info);
  for (size_t i = 0; i < robots.size(); ++i) {
    if (!out[i].planned) continue;
    const Pose2& pose = robots[i];
    const MovingTargetGoal& goal = goals_[i];
    const Eigen::Vector2d x(pose.x, pose.y);
    const Eigen::Vector2d aim = aims[i];
    GppLppPlan& plan = out[i];
    // Algorithm 7: "the target lies inside the reachable set" -- the target
    // as observed now, not the predicted point the plans aim at.
    plan.target_in_reach = InReachableSet(pose, target.position, options_.boundary);
    VmcpsoProblem lpp;
    lpp.start = x;
    lpp.t0_s = t;
    lpp.cost = base_;
    lpp.cost.start_heading_rad = pose.theta;
    if (plan.target_in_reach) {
      // LPP takes GPP's objective (4.31) and terminal point.
      lpp.goal = aim;
      if (!late(i)) lpp.cost.arrival_time_s = goal.arrival_time_s;
      lpp.cost.arrival_heading_rad = goal.arrival_heading_rad;
      plan.boundary_point = aim;
      if (options_.risk_in_reach) {
        // mrsim extension: the separation risk against every teammate's
        // latest local plan (j < i: this step's; j > i: the last step's).
        lpp.cost.teammates.insert(lpp.cost.teammates.end(), local_paths.begin(), local_paths.end());
        for (size_t j = i + 1; j < robots.size(); ++j)
          if (previous[j]) lpp.cost.teammates.push_back(*previous[j]);
      }
    } else {
      // LPP: (4.30) minimum time to Algorithm 7's boundary point.
      const PathReference gref(plan.global.info);
      const Eigen::Vector2d ahead = PointAtArcLength(gref, options_.boundary.lookahead_m);
      plan.boundary_point = SetBoundaryPoint(pose, ahead, base_, options_.boundary);
      lpp.goal = plan.boundary_point;
      lpp.cost.teammates.insert(lpp.cost.teammates.end(), local_paths.begin(), local_paths.end());
    }
    if (last_local_[i].size()) lpp.initial_guesses.push_back(last_local_[i]);
    Rng rl = Rng::Derive(seed_, {step_, i, 1});
    plan.local = PlanVmcpso(lpp, options_.lpp, lgl_lpp_, rl);
    last_local_[i] = plan.local.decision;
    if (committed[i]) {
      // The kept plan's cost against the current t_d: (4.31)'s time term is
      // I_T |t_d - t_f|, the rest does not depend on t_d.
      const PlanResult& kept = last_plan_[i].local;
      double kept_cost = kept.cost;
      if (kept.t_err_s)
        kept_cost += base_.weights.I_T * (std::abs(goal.arrival_time_s - kept.info.tf_s) - std::abs(*kept.t_err_s));
      // Late, the new plan is a minimum-time one whose cost does not compare.
      const bool better = plan.target_in_reach && !late(i) && plan.local.cost < kept_cost - options_.commit_cost_margin;
      if (!better) {
        plan = last_plan_[i];
        plan.replanned = false;
      }
    }
    local_paths.push_back(ReconstructPath(plan.local.info));
  }
  for (size_t i = 0; i < robots.size(); ++i)
    if (out[i].planned) last_plan_[i] = out[i];
  if (options_.common_arrival_time) {
    // A robot whose plan to the target is good but late makes the whole team
    // later: the agreed time is raised to that plan's terminal time when the
    // plan ends more than agreement_tolerance_s after it and all of its cost
    // but commit_cost_margin is the lateness I_T |t_err|.
    double t_late = 0;
    for (size_t i = 0; i < robots.size(); ++i) {
      const GppLppPlan& p = out[i];
      if (!p.planned || !p.target_in_reach || !p.replanned || !p.local.t_err_s) continue;
      const double rest = p.local.cost - base_.weights.I_T * std::abs(*p.local.t_err_s);
      if (rest <= options_.commit_cost_margin) t_late = std::max(t_late, p.local.info.tf_s);
    }
    if (!goals_.empty() && t_late > goals_[0].arrival_time_s + options_.agreement_tolerance_s)
      for (MovingTargetGoal& g : goals_) g.arrival_time_s = t_late;
  }
  ++step_;
  return out;
}

}  // namespace mrsim::planners
