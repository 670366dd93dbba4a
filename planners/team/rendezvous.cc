#include "planners/team/rendezvous.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "planners/error.h"

namespace mrsim::planners::team {

RendezvousTeam::RendezvousTeam(std::vector<RendezvousRobot> robots, const ClearanceField* obstacles,
                               RendezvousOptions options, std::uint64_t seed)
    : robots_(std::move(robots)), obstacles_(obstacles), options_(std::move(options)), seed_(seed),
      arrived_(robots_.size(), false) {
  if (robots_.empty()) throw PlannerError("rendezvous: no robots");
  if (options_.jobs < 1) throw PlannerError("rendezvous: jobs must be >= 1");
  if (!(options_.standoff_m >= 0) || !std::isfinite(options_.standoff_m) || !(options_.arrival_radius_m > 0)) {
    throw PlannerError("rendezvous: stand-off must be >= 0 and the arrival radius > 0");
  }
}

Eigen::Vector2d RendezvousTeam::goal(int i) const {
  const RendezvousRobot& r = robots_[i];
  if (!r.arrival_heading_rad || options_.standoff_m == 0.0) return r.target;
  const double g = *r.arrival_heading_rad;
  return r.target - options_.standoff_m * Eigen::Vector2d(std::cos(g), std::sin(g));
}

void RendezvousTeam::Plan(double t, const std::vector<Pose2>& poses) {
  std::vector<VmcpsoProblem> problems(robots_.size());
  for (size_t i = 0; i < robots_.size(); ++i) {
    VmcpsoProblem& p = problems[i];
    p.start = {poses[i].x, poses[i].y};
    p.goal = goal(static_cast<int>(i));
    p.t0_s = t;
    p.cost.v_max_mps = robots_[i].v_max_mps;
    p.cost.w_max_radps = robots_[i].w_max_radps;
    p.cost.obstacles = obstacles_;
    p.cost.weights = options_.weights;
    // A terminal time already (nearly) past becomes a minimum-time arrival.
    if (robots_[i].arrival_time_s && *robots_[i].arrival_time_s > t + 0.5) p.cost.arrival_time_s = robots_[i].arrival_time_s;
    p.cost.arrival_heading_rad = robots_[i].arrival_heading_rad;
  }
  // Each planning round draws from its own stream of the run's seed.
  const std::uint64_t round_seed = Rng::Derive(seed_, {static_cast<std::uint64_t>(replans_ + 1)}).NextU64();
  // Plans the robots not yet arrived in `order`; returns their plans by robot index and the total J.
  // The problems of the robots not yet arrived, in `order`, and who they are.
  auto active_in = [&](const std::vector<int>& order, std::vector<VmcpsoProblem>* ps, std::vector<int>* who) {
    for (int i : order) {
      if (arrived_[i]) continue;
      ps->push_back(problems[i]);
      who->push_back(i);
    }
  };
  // The swarms of each plan run on options_.jobs threads (the restarts);
  // the plans do not depend on the count.
  VmcpsoOptions vo = options_.vmcpso;
  vo.jobs = options_.jobs;
  auto plan_in = [&](const std::vector<int>& order, std::vector<PlanResult>* by_robot) {
    std::vector<VmcpsoProblem> ps;
    std::vector<int> who;
    active_in(order, &ps, &who);
    const std::vector<PlanResult> r = PlanDecVmcpso(ps, vo, round_seed, options_.sweeps);
    double total = 0.0;
    for (size_t a = 0; a < who.size(); ++a) {
      (*by_robot)[who[a]] = r[a];
      total += r[a].cost;
    }
    return total;
  };
  if (order_.empty()) {
    order_.resize(robots_.size());
    for (size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<int>(i);
  }
  if (plans_.empty()) plans_.resize(robots_.size());
  std::vector<PlanResult> next = plans_;
  if (options_.search_planning_order && replans_ < 0 && robots_.size() <= kMaxOrderSearchRobots) {
    std::vector<int> perm = order_;  // ascending: the first permutation
    double best = std::numeric_limits<double>::infinity();
    if (options_.sweeps == 1) {
      // Dec-VMCPSO's first sweep plans the robot at position a against the
      // robots before it, from a stream of a alone (PlanDecVmcpsoRobot), so
      // orders with a common prefix share the plans of that prefix: each
      // prefix is planned once. And since every J is >= 0, an order whose
      // partial total already reaches the best total so far cannot win (ties
      // go to the earlier order) and is not planned further. Both give the
      // order and plans of planning every order in full.
      const Lgl lgl = MakeLgl(vo.nodes);
      struct Planned {
        PlanResult plan;
        TeammatePath path;
      };
      std::map<std::vector<int>, Planned> memo;
      do {
        std::vector<VmcpsoProblem> ps;
        std::vector<int> who;
        active_in(perm, &ps, &who);
        std::vector<TeammatePath> earlier;
        std::vector<const PlanResult*> chosen;  // by position (std::map entries stay put)
        double partial = 0.0;
        bool beaten = false;
        for (size_t a = 0; a < who.size() && !beaten; ++a) {
          const std::vector<int> prefix(who.begin(), who.begin() + static_cast<long>(a) + 1);
          auto it = memo.find(prefix);
          if (it == memo.end()) {
            PlanResult plan = PlanDecVmcpsoRobot(ps[a], earlier, a, vo, lgl, round_seed);
            TeammatePath path = ReconstructPath(plan.info);
            it = memo.emplace(prefix, Planned{std::move(plan), std::move(path)}).first;
          }
          partial += it->second.plan.cost;
          earlier.push_back(it->second.path);
          chosen.push_back(&it->second.plan);
          beaten = partial >= best;
        }
        if (partial < best) {  // false when the order was beaten
          best = partial;
          order_ = perm;
          next = plans_;
          for (size_t a = 0; a < who.size(); ++a) next[who[a]] = *chosen[a];
        }
      } while (std::next_permutation(perm.begin(), perm.end()));
    } else {
      do {
        std::vector<PlanResult> trial = plans_;
        const double total = plan_in(perm, &trial);
        if (total < best) {
          best = total;
          order_ = perm;
          next = std::move(trial);
        }
      } while (std::next_permutation(perm.begin(), perm.end()));
    }
  } else {
    plan_in(order_, &next);
  }
  if (options_.refine_pairs) {
    std::vector<VmcpsoProblem> ps;
    std::vector<int> who;
    active_in(order_, &ps, &who);
    std::vector<PlanResult> current;
    for (int i : who) current.push_back(next[i]);
    std::vector<PlanResult> refined =
        RefineConflictingPairs(ps, std::move(current), vo, round_seed, options_.pair_refinement);
    for (size_t a = 0; a < who.size(); ++a) next[who[a]] = std::move(refined[a]);
  }
  plans_ = std::move(next);
  refs_.clear();
  for (const PlanResult& p : plans_) refs_.emplace_back(p.info);
  if (first_plans_.empty()) first_plans_ = plans_;
  last_plan_t_ = t;
  ++replans_;
}

DesiredState RendezvousTeam::Desired(int i, double t) const {
  if (refs_.empty()) return {};
  if (arrived_[i]) {
    DesiredState d = refs_[i].At(refs_[i].tf() + 1.0);
    d.v = d.w = 0;
    return d;
  }
  return refs_[i].At(t);
}

std::vector<Command> RendezvousTeam::Act(double t, const std::vector<Pose2>& poses) {
  if (poses.size() != robots_.size()) throw PlannerError("rendezvous: one pose per robot expected");
  for (size_t i = 0; i < robots_.size(); ++i) {
    if (!std::isfinite(poses[i].x) || !std::isfinite(poses[i].y) || !std::isfinite(poses[i].theta)) {
      throw PlannerError("rendezvous: non-finite pose of robot " + std::to_string(i));
    }
    if (!arrived_[i] && (Eigen::Vector2d(poses[i].x, poses[i].y) - robots_[i].target).norm() < options_.arrival_radius_m) {
      arrived_[i] = true;
    }
  }
  bool replan = refs_.empty();
  if (!replan && t - last_plan_t_ >= options_.min_replan_interval_s) {
    for (size_t i = 0; i < robots_.size(); ++i) {
      if (arrived_[i]) continue;
      const bool frozen = robots_[i].arrival_time_s && *robots_[i].arrival_time_s - t < options_.freeze_replan_s;
      const DesiredState d = refs_[i].At(t);
      if (!frozen && std::hypot(d.x - poses[i].x, d.y - poses[i].y) > options_.replan_tolerance_m) replan = true;
    }
  }
  if (replan) Plan(t, poses);
  std::vector<Command> out(robots_.size());
  for (size_t i = 0; i < robots_.size(); ++i) {
    if (arrived_[i]) continue;  // stop at the target
    KanayamaGains g = options_.gains;
    g.v_max_mps = robots_[i].v_max_mps;
    g.w_max_radps = robots_[i].w_max_radps;
    const Eigen::Vector2d u = KanayamaControl(poses[i], refs_[i].At(t), g);
    out[i] = {u(0), u(1)};
  }
  return out;
}

Commands RendezvousTeam::Act(const Observation& obs) {
  std::vector<Pose2> poses(obs.ugvs.size());
  for (size_t i = 0; i < poses.size(); ++i) poses[i] = obs.ugvs[i].pose;
  Commands out;
  out.ugvs = Act(obs.t_s, poses);
  return out;
}

}  // namespace mrsim::planners::team
