#include "planners/dec_vmcpso.h"

#include <cmath>
#include <limits>

#include "planners/error.h"

namespace mrsim::planners {

std::vector<PlanResult> PlanDecVmcpso(const std::vector<VmcpsoProblem>& robots, const VmcpsoOptions& options,
                                      std::uint64_t seed, int sweeps) {
  if (sweeps < 1) throw PlannerError("Dec-VMCPSO: sweeps must be >= 1");
  const Lgl lgl = MakeLgl(options.nodes);
  std::vector<PlanResult> plans;
  std::vector<TeammatePath> broadcast;  // what the network carries, rebuilt by the receivers
  plans.reserve(robots.size());
  for (size_t i = 0; i < robots.size(); ++i) {
    VmcpsoProblem p = robots[i];
    for (const TeammatePath& m : broadcast) p.cost.teammates.push_back(m);  // receive P_j, j < i
    Rng rng = Rng::Derive(seed, {i});
    plans.push_back(PlanVmcpso(p, options, lgl, rng));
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
      last_local_(goals_.size()) {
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
  std::vector<PathInfo> local_info;
  for (size_t i = 0; i < robots.size(); ++i) {
    if (active && !(*active)[i]) continue;
    const Pose2& pose = robots[i];
    const MovingTargetGoal& goal = goals_[i];
    const Eigen::Vector2d x(pose.x, pose.y);
    Eigen::Vector2d aim = target.position;
    if (options_.predict_target) aim += target.velocity * std::max(0.0, goal.arrival_time_s - t);
    aim -= goal.standoff_m * Eigen::Vector2d(std::cos(goal.arrival_heading_rad), std::sin(goal.arrival_heading_rad));

    // GPP: (4.31) to the target with the remaining time, risk vs global plans of j < i.
    VmcpsoProblem gpp;
    gpp.start = x;
    gpp.goal = aim;
    gpp.t0_s = t;
    gpp.cost = base_;
    // Once t_d has (nearly) passed, arrive as soon as possible: minimum time
    // with the terminal heading, instead of a terminal time in the past.
    const bool late = goal.arrival_time_s - t < options_.late_margin_s;
    if (!late) gpp.cost.arrival_time_s = goal.arrival_time_s;
    gpp.cost.arrival_heading_rad = goal.arrival_heading_rad;
    gpp.cost.start_heading_rad.reset();  // the global plan need not start along the robot
    if (!options_.gpp_obstacles) gpp.cost.obstacles = nullptr;
    // (4.31) has no risk term: teammates aiming at the same target at the same
    // time is the point of the rendezvous, not a collision to avoid.
    if (last_global_[i].size()) gpp.initial_guesses.push_back(last_global_[i]);
    Rng rg = Rng::Derive(seed_, {step_, i, 0});
    GppLppPlan& plan = out[i];
    plan.planned = true;
    plan.global = PlanVmcpso(gpp, options_.gpp, lgl_gpp_, rg);

    plan.target_in_reach = InReachableSet(pose, aim, options_.boundary);
    VmcpsoProblem lpp;
    lpp.start = x;
    lpp.t0_s = t;
    lpp.cost = base_;
    lpp.cost.start_heading_rad = pose.theta;
    if (plan.target_in_reach) {
      // LPP takes GPP's objective (4.31) and terminal point.
      lpp.goal = aim;
      if (!late) lpp.cost.arrival_time_s = goal.arrival_time_s;
      lpp.cost.arrival_heading_rad = goal.arrival_heading_rad;
      plan.boundary_point = aim;
    } else {
      // LPP: (4.30) minimum time to Algorithm 7's boundary point.
      const PathReference gref(plan.global.info);
      const Eigen::Vector2d ahead = PointAtArcLength(gref, options_.boundary.lookahead_m);
      plan.boundary_point = SetBoundaryPoint(pose, ahead, base_, options_.boundary);
      lpp.goal = plan.boundary_point;
    }
    if (!plan.target_in_reach) {  // (4.30): risk against the local plans of robots j < i
      for (const PathInfo& info : local_info) lpp.cost.teammates.push_back(ReconstructPath(info));
    }
    if (last_local_[i].size()) lpp.initial_guesses.push_back(last_local_[i]);
    Rng rl = Rng::Derive(seed_, {step_, i, 1});
    plan.local = PlanVmcpso(lpp, options_.lpp, lgl_lpp_, rl);
    last_global_[i] = plan.global.decision;
    last_local_[i] = plan.local.decision;
    local_info.push_back(plan.local.info);
  }
  ++step_;
  return out;
}

}  // namespace mrsim::planners
