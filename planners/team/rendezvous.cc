#include "planners/team/rendezvous.h"

#include <cmath>

#include "planners/error.h"

namespace mrsim::planners::team {

RendezvousTeam::RendezvousTeam(std::vector<RendezvousRobot> robots, const ClearanceField* obstacles,
                               RendezvousOptions options, std::uint64_t seed)
    : robots_(std::move(robots)), obstacles_(obstacles), options_(std::move(options)), seed_(seed),
      arrived_(robots_.size(), false) {
  if (robots_.empty()) throw PlannerError("rendezvous: no robots");
}

void RendezvousTeam::Plan(double t, const std::vector<Pose2>& poses) {
  std::vector<VmcpsoProblem> problems;
  std::vector<int> who;
  for (size_t i = 0; i < robots_.size(); ++i) {
    if (arrived_[i]) continue;
    VmcpsoProblem p;
    p.start = {poses[i].x, poses[i].y};
    p.goal = robots_[i].target;
    p.t0_s = t;
    p.cost.v_max_mps = robots_[i].v_max_mps;
    p.cost.w_max_radps = robots_[i].w_max_radps;
    p.cost.obstacles = obstacles_;
    p.cost.weights = options_.weights;
    // A terminal time already (nearly) past becomes a minimum-time arrival.
    if (robots_[i].arrival_time_s && *robots_[i].arrival_time_s > t + 0.5) p.cost.arrival_time_s = robots_[i].arrival_time_s;
    p.cost.arrival_heading_rad = robots_[i].arrival_heading_rad;
    problems.push_back(p);
    who.push_back(static_cast<int>(i));
  }
  if (problems.empty()) return;
  // Each planning round draws from its own stream of the run's seed.
  const std::uint64_t round_seed = Rng::Derive(seed_, {static_cast<std::uint64_t>(replans_ + 1)}).NextU64();
  const std::vector<PlanResult> r = PlanDecVmcpso(problems, options_.vmcpso, round_seed);
  if (plans_.empty()) plans_.resize(robots_.size());
  refs_.clear();
  for (size_t a = 0; a < who.size(); ++a) plans_[who[a]] = r[a];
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

}  // namespace mrsim::planners::team
