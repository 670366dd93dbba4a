#include "planners_ompl/ompl_planners.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/config.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "planners/error.h"

namespace mrsim::planners_ompl {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// A state is valid inside the workspace bounds and outside every obstacle's
// safe distance (the ClearanceField's margin >= 0).
class ClearanceChecker final : public ob::StateValidityChecker {
 public:
  ClearanceChecker(const ob::SpaceInformationPtr& si, const planners::ClearanceField* field)
      : ob::StateValidityChecker(si), field_(field) {}
  bool isValid(const ob::State* state) const override {
    if (!si_->satisfiesBounds(state)) return false;
    const auto* s = state->as<ob::SE2StateSpace::StateType>();
    return !field_ || field_->Margin(s->getX(), s->getY()) >= 0.0;
  }

 private:
  const planners::ClearanceField* field_;
};

// What one search returns: the geometric path (or why not), its Dubins length
// and the iterations used.
struct Search {
  bool ok = false;
  std::string failure;
  std::vector<planners::Pose2> poses;
  double length_m = 0;
  unsigned iterations = 0;
};

// The search itself (in the planning child process, see Plan).
Search RunSearch(OmplAlgorithm algorithm, const OmplBudget& budget, const planners::TrajectoryRequest& r) {
  // OMPL draws every planner's and sampler's seed from one process-wide
  // generator that can be seeded only before the first one exists; each
  // search runs in a fresh child of a process that never made one, so the
  // request's seed seeds it and the search depends on the request alone.
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(r.seed % 4294967291ULL) + 1);
  const double radius_m = r.limits.v_max_mps / r.limits.w_max_radps;
  auto space = std::make_shared<ob::DubinsStateSpace>(radius_m);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, r.bounds_min.x());
  bounds.setLow(1, r.bounds_min.y());
  bounds.setHigh(0, r.bounds_max.x());
  bounds.setHigh(1, r.bounds_max.y());
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<ClearanceChecker>(si, r.obstacles));
  si->setStateValidityCheckingResolution(budget.check_resolution_m / space->getMaximumExtent());
  si->setup();

  ob::ScopedState<ob::SE2StateSpace> start(space), goal(space);
  start->setXY(r.start.x, r.start.y);
  start->setYaw(r.start.theta);
  // Without gamma_d the goal heading is the direction from start to goal.
  const double gamma = r.arrival_heading_rad.value_or(std::atan2(r.goal.y() - r.start.y, r.goal.x() - r.start.x));
  goal->setXY(r.goal.x(), r.goal.y());
  goal->setYaw(gamma);
  space->enforceBounds(start.get());  // headings into OMPL's [-pi, pi)
  space->enforceBounds(goal.get());

  Search out;
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal, budget.goal_tolerance_m);
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  ob::PlannerPtr planner;
  if (algorithm == OmplAlgorithm::kRrtStar) {
    planner = std::make_shared<og::RRTstar>(si);
  } else {
    planner = std::make_shared<og::BITstar>(si);
  }
  planner->setProblemDefinition(pdef);
  planner->setup();
  ob::IterationTerminationCondition iterations(budget.iterations);
  const ob::PlannerTerminationCondition ptc =
      ob::plannerOrTerminationCondition(iterations, ob::timedPlannerTerminationCondition(budget.time_cap_s));
  planner->solve(ptc);
  out.iterations = iterations.getTimesCalled();
  if (!pdef->hasExactSolution()) {
    out.failure = "no exact solution within " + std::to_string(budget.iterations) + " iterations";
    return out;
  }
  og::PathGeometric path(*pdef->getSolutionPath()->as<og::PathGeometric>());
  out.length_m = path.length();
  path.interpolate(std::max<unsigned>(2, static_cast<unsigned>(std::ceil(path.length() / budget.check_resolution_m))));
  for (const ob::State* st : path.getStates()) {
    const auto* se2 = st->as<ob::SE2StateSpace::StateType>();
    out.poses.push_back({se2->getX(), se2->getY(), se2->getYaw()});
  }
  out.ok = true;
  return out;
}

// The child's answer over a pipe: ok, iterations, length, failure text, poses.
void WriteAll(int fd, const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t k = write(fd, p, n);
    if (k <= 0) {
      if (k < 0 && errno == EINTR) continue;
      return;
    }
    p += k;
    n -= static_cast<size_t>(k);
  }
}
bool ReadAll(int fd, void* data, size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t k = read(fd, p, n);
    if (k <= 0) {
      if (k < 0 && errno == EINTR) continue;
      return false;
    }
    p += k;
    n -= static_cast<size_t>(k);
  }
  return true;
}

}  // namespace

OmplBudget OmplDefaultBudget(OmplAlgorithm algorithm) {
  OmplBudget b;
  b.iterations = algorithm == OmplAlgorithm::kRrtStar ? 500 : 1000;
  return b;
}

OmplTrajectoryPlanner::OmplTrajectoryPlanner(OmplAlgorithm algorithm, OmplBudget budget)
    : algorithm_(algorithm), budget_(budget) {
  if (budget_.iterations == 0) budget_.iterations = OmplDefaultBudget(algorithm).iterations;
  if (!(budget_.time_cap_s > 0) || !(budget_.goal_tolerance_m > 0) || !(budget_.check_resolution_m > 0))
    throw planners::PlannerError("OMPL planner: the time cap, goal tolerance and check resolution must be > 0");
}

planners::TrajectoryPlan OmplTrajectoryPlanner::Plan(const planners::TrajectoryRequest& r) {
  // The request's own positions (enforceBounds would clamp them).
  auto valid = [&](double x, double y) {
    return (r.bounds_min.array() <= Eigen::Array2d(x, y)).all() && (Eigen::Array2d(x, y) <= r.bounds_max.array()).all() &&
           (!r.obstacles || r.obstacles->Margin(x, y) >= 0.0);
  };
  if (!valid(r.start.x, r.start.y)) return {false, "the start is inside an obstacle's safe distance or out of bounds", {}};
  if (!valid(r.goal.x(), r.goal.y())) return {false, "the goal is inside an obstacle's safe distance or out of bounds", {}};
  // Debian's OMPL 1.5 keeps its assertions, and DubinsStateSpace aborts on
  // some state pairs (dubinsLSR's tolerance check); so the search runs in a
  // child process, and a child that dies is a reported failure.
  int fds[2];
  if (pipe(fds) != 0) throw planners::PlannerError(std::string("OMPL planner: pipe: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    throw planners::PlannerError(std::string("OMPL planner: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    close(fds[0]);
    Search s;
    try {
      s = RunSearch(algorithm_, budget_, r);
    } catch (const std::exception& e) {
      s.failure = std::string("OMPL: ") + e.what();
    }
    const char ok = s.ok ? 1 : 0;
    const std::uint64_t n_fail = s.failure.size(), n_poses = s.poses.size();
    WriteAll(fds[1], &ok, 1);
    WriteAll(fds[1], &s.iterations, sizeof s.iterations);
    WriteAll(fds[1], &s.length_m, sizeof s.length_m);
    WriteAll(fds[1], &n_fail, sizeof n_fail);
    WriteAll(fds[1], s.failure.data(), n_fail);
    WriteAll(fds[1], &n_poses, sizeof n_poses);
    WriteAll(fds[1], s.poses.data(), n_poses * sizeof(planners::Pose2));
    close(fds[1]);
    _exit(0);
  }
  close(fds[1]);
  Search s;
  char ok = 0;
  std::uint64_t n_fail = 0, n_poses = 0;
  bool got = ReadAll(fds[0], &ok, 1) && ReadAll(fds[0], &s.iterations, sizeof s.iterations) &&
             ReadAll(fds[0], &s.length_m, sizeof s.length_m) && ReadAll(fds[0], &n_fail, sizeof n_fail) &&
             n_fail < (1u << 20);
  if (got) {
    s.failure.resize(n_fail);
    got = ReadAll(fds[0], s.failure.data(), n_fail) && ReadAll(fds[0], &n_poses, sizeof n_poses) && n_poses < (1u << 26);
  }
  if (got) {
    s.poses.resize(n_poses);
    got = ReadAll(fds[0], s.poses.data(), n_poses * sizeof(planners::Pose2));
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!got || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFSIGNALED(status) ? "was killed by signal " + std::to_string(WTERMSIG(status))
                                                : "exited without an answer";
    return {false, "the OMPL search " + how + " (an OMPL assertion; see stderr)", {}};
  }
  last_iterations_ = s.iterations;
  last_length_m_ = s.length_m;
  if (!ok) return {false, s.failure, {}};
  return {true, "", planners::TimeScalePath(s.poses, r.limits, r.t0_s, r.arrival_time_s)};
}

void RegisterOmplPlanners(planners::PlannerRegistry* registry) {
  registry->Add("ompl-rrtstar", "OMPL RRT* on the Dubins space, 500 iterations (5 s cap), time-scaled to t_d",
                [] { return std::make_unique<OmplTrajectoryPlanner>(OmplAlgorithm::kRrtStar); });
  registry->Add("ompl-bitstar", "OMPL BIT* on the Dubins space, 1000 iterations (5 s cap), time-scaled to t_d",
                [] { return std::make_unique<OmplTrajectoryPlanner>(OmplAlgorithm::kBitStar); });
}

std::string OmplVersion() {
  return std::to_string(OMPL_MAJOR_VERSION) + "." + std::to_string(OMPL_MINOR_VERSION) + "." +
         std::to_string(OMPL_PATCH_VERSION);
}

}  // namespace mrsim::planners_ompl
