// The held-out problem generator and the reference-cost summary of
// `mrsim exp planner-reliability` (docs/planner_reliability.md).
#include "experiments/planner_reliability.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "experiments/run_support.h"
#include "planners/grid_path.h"
#include "planners/rng.h"
#include "planners/vmc.h"

namespace mrsim::experiments {
namespace {

constexpr double kBorderM = 0.1;        // buildings' centres, start and goal keep off the edge
constexpr double kFreeMarginM = 0.05;   // start and goal beyond every safe radius
constexpr double kGridCellM = 0.01;     // shortest-path grid
constexpr double kVmax = 0.13;          // e-puck, Table 4.1
constexpr double kWmaxDeg = 135.0;
constexpr int kMaxTries = 1000;
constexpr double kApproachM = 0.15;        // straight approach along gamma_d kept clear ...
constexpr double kApproachMarginM = 0.02;  // ... by this margin beyond the safe radii

}  // namespace

ReliabilityProblem GenerateReliabilityProblem(std::uint64_t seed, int index) {
  planners::Rng rng = planners::Rng::Derive(seed, {static_cast<std::uint64_t>(index)});
  for (int attempt = 0; attempt < kMaxTries; ++attempt) {
    const double side = rng.Uniform(1.5, 3.0);
    const double h = 0.5 * side - kBorderM;
    const int buildings = static_cast<int>(std::lround(rng.Uniform(2.5, 4.5) * side * side));
    planners::SafeRadiusObstacles obstacles;
    nlohmann::json obs = nlohmann::json::array();
    for (int k = 0; k < buildings; ++k) {
      const Eigen::Vector2d c(rng.Uniform(-h, h), rng.Uniform(-h, h));
      const double r = rng.Uniform(0.10, 0.20);
      obstacles.Add(c, r);
      obs.push_back({{"center", {c.x(), c.y()}}, {"radius", r}});
    }
    auto free_point = [&](Eigen::Vector2d* p) {
      for (int k = 0; k < 1000; ++k) {
        *p = Eigen::Vector2d(rng.Uniform(-h, h), rng.Uniform(-h, h));
        if (obstacles.Margin(p->x(), p->y()) >= kFreeMarginM) return true;
      }
      return false;
    };
    Eigen::Vector2d start, goal;
    if (!free_point(&start) || !free_point(&goal)) continue;
    if ((goal - start).norm() < 0.5 * side) continue;
    // Paths may leave the arena (there are no walls in this model), so the
    // grid extends half a metre beyond it.
    const Eigen::Vector2d lo = Eigen::Vector2d::Constant(-0.5 * side - 0.5);
    const Eigen::Vector2d hi = Eigen::Vector2d::Constant(0.5 * side + 0.5);
    const planners::GridPath path = planners::GridShortestPath(obstacles, start, goal, lo, hi, kGridCellM);
    if (!path.found()) continue;
    const double sp = path.length_m;
    const double td = rng.Uniform(1.2, 2.0) * sp / kVmax;
    // gamma_d within 90 deg of the start-goal bearing, with a clear straight
    // approach: VMC with one reference point cannot turn back at the goal
    // (docs/planner_reliability.md).
    const double bearing = std::atan2(goal.y() - start.y(), goal.x() - start.x()) * 180.0 / std::numbers::pi;
    const double gamma = planners::WrapAngle((bearing + rng.Uniform(-90.0, 90.0)) * std::numbers::pi / 180.0) * 180.0 / std::numbers::pi;
    {
      const double gr = gamma * std::numbers::pi / 180.0;
      bool clear = true;
      for (int k = 0; k <= 15 && clear; ++k) {
        const Eigen::Vector2d q = goal - (kApproachM * k / 15) * Eigen::Vector2d(std::cos(gr), std::sin(gr));
        clear = obstacles.Margin(q.x(), q.y()) >= kApproachMarginM;
      }
      if (!clear) continue;
    }
    ReliabilityProblem p;
    p.seed = seed;
    p.index = index;
    p.arena_side_m = side;
    p.shortest_path_m = sp;
    p.json = {{"comment", "mrsim exp planner-reliability generator (docs/planner_reliability.md), seed " +
                              std::to_string(seed) + ", problem " + std::to_string(index)},
              {"start", {start.x(), start.y()}},
              {"goal", {goal.x(), goal.y()}},
              {"v_max", kVmax},
              {"w_max_deg", kWmaxDeg},
              {"arrival_time_s", td},
              {"arrival_heading_deg", gamma},
              {"obstacles", obs}};
    return p;
  }
  throw std::runtime_error("planner-reliability generator: no valid problem in " + std::to_string(kMaxTries) +
                           " draws (seed " + std::to_string(seed) + ", problem " + std::to_string(index) + ")");
}

namespace {
// "PREFIX:a:b:..." with `count` integers of at most 6 digits -> v; false
// when `name` is not of that form.
bool ParseIntegers(const std::string& name, const std::string& prefix, int count, int* v) {
  if (name.rfind(prefix, 0) != 0) return false;
  std::stringstream ss(name.substr(prefix.size()));
  std::string item;
  int k = 0;
  while (std::getline(ss, item, ':')) {
    if (k >= count || item.empty() || item.size() > 6 || item.find_first_not_of("0123456789") != std::string::npos)
      return false;
    v[k++] = std::stoi(item);
  }
  return k == count;
}

// "exact:A:F" -> {A, F}: the default with A pinned attempts and F fallback swarms.
bool ParseExactPreset(const std::string& name, int v[2]) {
  return ParseIntegers(name, "exact:", 2, v) && v[0] >= 1 && v[0] <= 100 && v[1] >= 1 && v[1] <= 100;
}

// "local:L" -> {L}: the default with L iterations of the local swarm (0: none).
bool ParseLocalPreset(const std::string& name, int v[1]) {
  return ParseIntegers(name, "local:", 1, v) && v[0] <= 100000;
}

// "slide:B" -> {B}: the default with the slide along the safe radii on (1) or off (0).
bool ParseSlidePreset(const std::string& name, int v[1]) {
  return ParseIntegers(name, "slide:", 1, v) && v[0] <= 1;
}

// "swarm:S:I:R:P:G" -> {S, I, R, P, G}; false when `name` is not of that form.
bool ParseSwarmPreset(const std::string& name, int v[5]) {
  return ParseIntegers(name, "swarm:", 5, v) && v[0] >= 1 && v[1] >= 1 && v[2] >= 1 && v[2] <= 100 && v[3] <= 10000 && v[4] <= 1 &&
         static_cast<double>(v[0]) * v[1] * v[2] <= 1e7;
}
}  // namespace

bool ReliabilityPlanner::Known(const std::string& name) {
  int v[5];
  return name == "thesis" || name == "default" || name == "previous" || ParseSwarmPreset(name, v) ||
         ParseExactPreset(name, v) || ParseLocalPreset(name, v) || ParseSlidePreset(name, v);
}

void ReliabilityPlanner::Apply(planners::VmcpsoOptions* o) const {
  int v[5];
  if (name == "thesis") {
    // Algorithm 5 with Table 4.1's S = 200 (the problem's own S when it sets one).
    if (o->particles == kPlanDefaults.particles) o->particles = 200;
    o->restarts = 1;
    o->polish_iterations = 0;
    o->path_guess = false;
    o->exact_terminal = false;
    o->stop_cost = -1;
  } else if (name == "previous") {
    // mrsim plan's defaults before exact terminal conditions (and the slide).
    o->exact_terminal = false;
    o->stop_cost = -1;
    o->slide_polish = false;
  } else if (ParseExactPreset(name, v)) {
    o->pinned_attempts = v[0];
    o->fallback_restarts = v[1];
  } else if (ParseLocalPreset(name, v)) {
    o->local_iterations = v[0];
  } else if (ParseSlidePreset(name, v)) {
    o->slide_polish = v[0] != 0;
  } else if (ParseSwarmPreset(name, v)) {
    o->particles = v[0];
    o->iterations = v[1];
    o->restarts = v[2];
    o->polish_iterations = v[3];
    o->path_guess = v[4] != 0;
  } else if (name != "default") {
    throw std::invalid_argument("unknown planner preset \"" + name + "\"");
  }
}

std::vector<ReliabilitySummary> SummariseReliability(const std::vector<ReliabilityRun>& runs,
                                                      const std::vector<std::string>& planners, int problems,
                                                      double rel_tol, double time_tol_s, double abs_tol,
                                                      std::vector<double>* reference) {
  std::vector<double> ref(static_cast<size_t>(problems), std::numeric_limits<double>::infinity());
  for (const ReliabilityRun& r : runs)
    if (std::isfinite(r.cost)) ref[static_cast<size_t>(r.problem)] = std::min(ref[static_cast<size_t>(r.problem)], r.cost);
  std::vector<ReliabilitySummary> out(planners.size());
  std::vector<std::vector<double>> ms(planners.size()), ratio(planners.size()), evals(planners.size());
  for (size_t p = 0; p < planners.size(); ++p) out[p].planner = planners[p];
  for (const ReliabilityRun& r : runs) {
    ReliabilitySummary& s = out[static_cast<size_t>(r.planner)];
    const double jr = ref[static_cast<size_t>(r.problem)];
    ++s.runs;
    if (std::isfinite(r.cost) && r.cost <= (1.0 + rel_tol) * jr) s.within_cost += 1;
    if (std::isfinite(r.cost) && r.cost <= (1.0 + rel_tol) * jr + abs_tol) s.within_cost_abs += 1;
    if (std::abs(r.t_err_s) <= time_tol_s) s.within_time += 1;
    if (r.feasible) s.feasible += 1;
    ms[static_cast<size_t>(r.planner)].push_back(r.plan_time_ms);
    evals[static_cast<size_t>(r.planner)].push_back(static_cast<double>(r.evaluations));
    ratio[static_cast<size_t>(r.planner)].push_back(jr > 0 ? r.cost / jr : (r.cost > 0 ? 1e300 : 1.0));
  }
  for (size_t p = 0; p < planners.size(); ++p) {
    ReliabilitySummary& s = out[p];
    if (s.runs > 0) {
      s.within_cost /= s.runs;
      s.within_cost_abs /= s.runs;
      s.within_time /= s.runs;
      s.feasible /= s.runs;
    }
    s.median_plan_ms = Median(ms[p]);
    s.median_evaluations = Median(evals[p]);
    s.median_cost_ratio = Median(ratio[p]);
    s.worst_cost_ratio = ratio[p].empty() ? std::nan("") : *std::max_element(ratio[p].begin(), ratio[p].end());
  }
  if (reference) *reference = ref;
  return out;
}

}  // namespace mrsim::experiments
