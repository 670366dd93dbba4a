#include "experiments/plan_problem.h"

#include "experiments/json_input.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

namespace mrsim::experiments {
namespace {

using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr PlanLimits kLimits;
constexpr double kMaxTime = 1e6;       // [s] any time in a problem
constexpr double kMaxAngleDeg = 3600;  // [deg] any heading

}  // namespace

PlanProblem ParsePlanProblem(const std::string& text, const std::string& source) {
  const json j = ParseJsonText(text, source);
  Reader rd(source);
  if (!j.is_object()) rd.Fail("(top level)", "expected a JSON object");
  rd.OnlyKeys(j,
              {"start", "start_heading_deg", "goal", "arrival_time_s", "arrival_heading_deg", "v_max", "w_max_deg",
               "obstacles", "nodes", "particles", "iterations", "harmonics", "amplitude", "reference_point",
               "teammates", "weights", "t0_s", "comment", "harmonic_coordinates", "tail_exponent",
               "repair_final_time", "restarts", "polish_iterations", "path_guess", "dense_obstacles", "exact_terminal",
               "stop_cost", "pinned_attempts", "fallback_restarts", "local_iterations", "slide_polish"},
              "");
  PlanProblem out;
  planners::VmcpsoProblem& p = out.problem;
  planners::CostSpec& c = p.cost;
  p.start = rd.Point(rd.Required(j, "start"), "start");
  p.goal = rd.Point(rd.Required(j, "goal"), "goal");
  if ((p.goal - p.start).norm() < 1e-9) rd.Fail("goal", "must differ from start");
  if (j.contains("t0_s")) p.t0_s = rd.NumberIn(j["t0_s"], "t0_s", -kMaxTime, kMaxTime);
  if (j.contains("start_heading_deg"))
    c.start_heading_rad = rd.NumberIn(j["start_heading_deg"], "start_heading_deg", -kMaxAngleDeg, kMaxAngleDeg) * kDeg;
  if (j.contains("arrival_time_s")) {
    c.arrival_time_s = rd.NumberIn(j["arrival_time_s"], "arrival_time_s", -kMaxTime, kMaxTime);
    if (!(*c.arrival_time_s > p.t0_s)) rd.Fail("arrival_time_s", "must be later than t0_s");
  }
  if (j.contains("arrival_heading_deg"))
    c.arrival_heading_rad = rd.NumberIn(j["arrival_heading_deg"], "arrival_heading_deg", -kMaxAngleDeg, kMaxAngleDeg) * kDeg;
  c.v_max_mps = rd.Positive(rd.Required(j, "v_max"), "v_max");
  if (c.v_max_mps > kLimits.max_speed_mps) rd.Fail("v_max", "expected at most " + Reader::Short(kLimits.max_speed_mps) + " m/s");
  c.w_max_radps = rd.Positive(rd.Required(j, "w_max_deg"), "w_max_deg") * kDeg;
  if (c.w_max_radps > kLimits.max_turn_deg_s * kDeg)
    rd.Fail("w_max_deg", "expected at most " + Reader::Short(kLimits.max_turn_deg_s) + " deg/s");
  if (j.contains("reference_point")) p.reference_point = rd.Point(j["reference_point"], "reference_point");

  planners::VmcpsoOptions& o = out.options;
  if (j.contains("nodes")) o.nodes = rd.Integer(j["nodes"], "nodes", 2, kLimits.max_nodes);
  o.particles = kPlanDefaults.particles;
  if (j.contains("particles")) o.particles = rd.Integer(j["particles"], "particles", 1, kLimits.max_particles);
  if (j.contains("iterations")) o.iterations = rd.Integer(j["iterations"], "iterations", 1, kLimits.max_iterations);
  if (j.contains("harmonics")) o.harmonics = rd.Integer(j["harmonics"], "harmonics", 0, kLimits.max_harmonics);
  if (j.contains("amplitude")) o.amplitude = rd.NumberIn(j["amplitude"], "amplitude", 0, kLimits.max_amplitude);
  o.restarts = kPlanDefaults.restarts;
  o.polish_iterations = kPlanDefaults.polish_iterations;
  o.path_guess = kPlanDefaults.path_guess;
  if (j.contains("restarts")) o.restarts = rd.Integer(j["restarts"], "restarts", 1, kLimits.max_restarts);
  if (j.contains("polish_iterations"))
    o.polish_iterations = rd.Integer(j["polish_iterations"], "polish_iterations", 0, kLimits.max_polish_iterations);
  o.exact_terminal = kPlanDefaults.exact_terminal;
  o.stop_cost = kPlanDefaults.stop_cost;
  o.pinned_attempts = kPlanDefaults.pinned_attempts;
  o.fallback_restarts = kPlanDefaults.fallback_restarts;
  if (j.contains("stop_cost")) o.stop_cost = rd.NumberIn(j["stop_cost"], "stop_cost", -1, 1e12);
  if (j.contains("pinned_attempts"))
    o.pinned_attempts = rd.Integer(j["pinned_attempts"], "pinned_attempts", 1, kLimits.max_restarts);
  if (j.contains("fallback_restarts"))
    o.fallback_restarts = rd.Integer(j["fallback_restarts"], "fallback_restarts", 0, kLimits.max_restarts);
  o.local_iterations = kPlanDefaults.local_iterations;
  if (j.contains("local_iterations"))
    o.local_iterations = rd.Integer(j["local_iterations"], "local_iterations", 0, kLimits.max_iterations);
  o.slide_polish = kPlanDefaults.slide_polish;
  if (j.contains("slide_polish")) {
    if (!j["slide_polish"].is_boolean()) rd.Fail("slide_polish", "expected true or false");
    o.slide_polish = j["slide_polish"].get<bool>();
  }
  if (j.contains("exact_terminal")) {
    if (!j["exact_terminal"].is_boolean()) rd.Fail("exact_terminal", "expected true or false");
    o.exact_terminal = j["exact_terminal"].get<bool>();
    // Without it, no stop unless the file asks for one: Algorithm 5 runs
    // every iteration of every swarm.
    if (!o.exact_terminal && !j.contains("stop_cost")) o.stop_cost = -1.0;
  }
  {
    // Cost evaluations of one swarm and of its polish (at most 3 nodes + 12
    // per step: a gradient of `nodes` evaluations and 12 step lengths, or a
    // pattern-search poll of 2 nodes), each O(nodes + 1).
    // The slide along the safe radii: at most 3 rounds of 4 polishes each.
    const double polishes = o.slide_polish ? 13.0 : 1.0;
    const double evaluations = static_cast<double>(o.particles) * o.iterations +
                               polishes * static_cast<double>(o.polish_iterations) * (3.0 * o.nodes + 12.0);
    // With exact terminal conditions: up to pinned_attempts searches of
    // `restarts` swarms, then fallback_restarts (or restarts) swarms and the
    // local swarm of local_iterations.
    const bool exact = o.exact_terminal && (c.arrival_time_s || c.arrival_heading_rad);
    const double swarms = exact ? o.restarts * o.pinned_attempts +
                                                 (o.fallback_restarts > 0 ? o.fallback_restarts : o.restarts)
                                           : o.restarts;
    const double local = exact && o.local_iterations > 0
                             ? static_cast<double>(o.particles) * o.local_iterations +
                                   polishes * static_cast<double>(o.polish_iterations) * (3.0 * o.nodes + 12.0)
                             : 0.0;
    const double work = (swarms * evaluations + local) * (o.nodes + 1);
    if (work > kLimits.max_work)
      rd.Fail("particles", "(swarms x (particles x iterations + polish_iterations x (3 nodes + 12)) + the local swarm) x (nodes + 1) = " +
                               Reader::Short(work) + " exceeds the limit " + Reader::Short(kLimits.max_work) +
                               " (about a minute of planning)");
  }

  c.weights.dense_obstacles = kPlanDefaults.dense_obstacles;
  for (const auto& [key, ptr] : {std::pair<const char*, bool*>{"harmonic_coordinates", &o.harmonic_coordinates},
                                 std::pair<const char*, bool*>{"repair_final_time", &o.repair_final_time},
                                 std::pair<const char*, bool*>{"path_guess", &o.path_guess},
                                 std::pair<const char*, bool*>{"dense_obstacles", &c.weights.dense_obstacles}}) {
    if (!j.contains(key)) continue;
    if (!j[key].is_boolean()) rd.Fail(key, "expected true or false");
    *ptr = j[key].get<bool>();
  }
  if (j.contains("tail_exponent")) o.tail_exponent = rd.NumberIn(j["tail_exponent"], "tail_exponent", 0, 100);
  if (j.contains("weights")) {
    const json& w = j["weights"];
    if (!w.is_object()) rd.Fail("weights", "expected an object");
    planners::CostWeights& cw = c.weights;
    const std::pair<const char*, double*> fields[] = {
        {"C0", &cw.C0}, {"C1", &cw.C1}, {"C2", &cw.C2}, {"C3", &cw.C3}, {"I_T", &cw.I_T}, {"I_A", &cw.I_A},
        {"I_S", &cw.I_S}, {"I_F", &cw.I_F}, {"speed_length_scale_m", &cw.speed_length_scale_m},
        {"obstacle_length_scale_m", &cw.obstacle_length_scale_m}, {"risk_length_m", &cw.risk_length_m},
        {"risk_time_s", &cw.risk_time_s}};
    std::set<std::string> keys;
    for (const auto& [k, ptr] : fields) {
      keys.insert(k);
      if (w.contains(k)) {
        *ptr = rd.NumberIn(w[k], std::string("weights.") + k, 0, kLimits.max_weight);
      }
    }
    rd.OnlyKeys(w, keys, "weights.");
    for (double s : {cw.speed_length_scale_m, cw.obstacle_length_scale_m, cw.risk_length_m, cw.risk_time_s})
      if (!(s >= 1e-9)) rd.Fail("weights", "length and time scales must be >= 1e-9");
  }

  out.obstacles = std::make_unique<planners::SafeRadiusObstacles>();
  if (j.contains("obstacles")) {
    const json& obs = j["obstacles"];
    if (!obs.is_array()) rd.Fail("obstacles", "expected an array of {center, radius}");
    if (obs.size() > static_cast<size_t>(kLimits.max_obstacles))
      rd.Fail("obstacles", "more than " + std::to_string(kLimits.max_obstacles) + " obstacles (" + std::to_string(obs.size()) + ")");
    for (size_t i = 0; i < obs.size(); ++i) {
      const std::string f = "obstacles[" + std::to_string(i) + "]";
      if (!obs[i].is_object()) rd.Fail(f, "expected {\"center\": [x, y], \"radius\": r}");
      rd.OnlyKeys(obs[i], {"center", "radius"}, f + ".");
      out.obstacles->Add(rd.Point(rd.Required(obs[i], "center"), f + ".center"),
                         rd.NumberIn(rd.Required(obs[i], "radius"), f + ".radius", 1e-9, 1e6));
    }
  }
  for (int i = 0; i < out.obstacles->size(); ++i) {
    const std::string f = "obstacles[" + std::to_string(i) + "]";
    if ((p.start - out.obstacles->center(i)).norm() < out.obstacles->radius(i))
      rd.Fail("start", "lies inside the safe radius of " + f);
    if ((p.goal - out.obstacles->center(i)).norm() < out.obstacles->radius(i))
      rd.Fail("goal", "lies inside the safe radius of " + f);
  }
  c.obstacles = out.obstacles.get();

  if (j.contains("teammates")) {
    const json& tm = j["teammates"];
    if (!tm.is_array()) rd.Fail("teammates", "expected an array of node lists");
    if (tm.size() > static_cast<size_t>(kLimits.max_teammates))
      rd.Fail("teammates", "more than " + std::to_string(kLimits.max_teammates) + " teammates (" + std::to_string(tm.size()) + ")");
    size_t total = 0;
    for (const auto& t : tm) total += t.is_array() ? t.size() : 0;
    if (total > static_cast<size_t>(kLimits.max_teammate_nodes))
      rd.Fail("teammates", "more than " + std::to_string(kLimits.max_teammate_nodes) + " teammate nodes in all (" +
                               std::to_string(total) + ")");
    for (size_t m = 0; m < tm.size(); ++m) {
      const std::string f = "teammates[" + std::to_string(m) + "]";
      if (!tm[m].is_array() || tm[m].empty()) rd.Fail(f, "expected a non-empty array of {t, x, y}");
      planners::TeammatePath path;
      const auto n = static_cast<Eigen::Index>(tm[m].size());
      path.t.resize(n);
      path.x.resize(n);
      path.y.resize(n);
      for (Eigen::Index k = 0; k < n; ++k) {
        const json& node = tm[m][static_cast<size_t>(k)];
        const std::string fk = f + "[" + std::to_string(k) + "]";
        if (!node.is_object()) rd.Fail(fk, "expected {t, x, y}");
        path.t(k) = rd.NumberIn(rd.Required(node, "t"), fk + ".t", -kMaxTime, kMaxTime);
        path.x(k) = rd.NumberIn(rd.Required(node, "x"), fk + ".x", -1e6, 1e6);
        path.y(k) = rd.NumberIn(rd.Required(node, "y"), fk + ".y", -1e6, 1e6);
      }
      c.teammates.push_back(std::move(path));
    }
  }
  return out;
}

PlanProblem LoadPlanProblem(const std::string& path) { return ParsePlanProblem(ReadTextFile(path), path); }

double SegmentMargin(const planners::VmcPath& path, const planners::SafeRadiusObstacles& obstacles) {
  double best = std::numeric_limits<double>::infinity();
  const Eigen::Index n = path.x.size();
  for (int i = 0; i < obstacles.size(); ++i) {
    const Eigen::Vector2d c = obstacles.center(i);
    for (Eigen::Index k = 0; k + 1 < n; ++k) {
      const Eigen::Vector2d a(path.x(k), path.y(k)), b(path.x(k + 1), path.y(k + 1));
      const Eigen::Vector2d ab = b - a;
      const double len2 = ab.squaredNorm();
      const double t = len2 > 0 ? std::clamp((c - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      best = std::min(best, (a + t * ab - c).norm() - obstacles.radius(i));
    }
  }
  return best;
}

nlohmann::json PlanResultToJson(const planners::PlanResult& r, double plan_time_ms) {
  using nlohmann::json;
  constexpr double kRad2Deg = 180.0 / std::numbers::pi;
  json nodes = json::array();
  for (Eigen::Index k = 0; k < r.path.t.size(); ++k) {
    nodes.push_back({{"t", r.path.t(k)},
                     {"x", r.path.x(k)},
                     {"y", r.path.y(k)},
                     {"theta_deg", r.path.theta(k) * kRad2Deg},
                     {"v", r.path.v(k)},
                     {"w_deg", r.path.w(k) * kRad2Deg}});
  }
  json j;
  j["nodes"] = std::move(nodes);
  j["cost"] = r.cost;
  j["t_err_s"] = r.t_err_s ? json(*r.t_err_s) : json(nullptr);
  j["heading_err_deg"] = r.heading_err_rad ? json(*r.heading_err_rad * kRad2Deg) : json(nullptr);
  j["gamma_err_sum_deg"] = r.gamma_err_sum_rad ? json(*r.gamma_err_sum_rad * kRad2Deg) : json(nullptr);
  j["feasible"] = r.feasible();
  j["iterations"] = r.iterations;
  j["evaluations"] = r.evaluations;
  j["plan_time_ms"] = plan_time_ms;
  j["t_f"] = r.info.tf_s;
  j["lambda"] = std::vector<double>(r.info.lambda.data(), r.info.lambda.data() + r.info.lambda.size());
  j["reference_point"] = {r.info.geometry.reference.x(), r.info.geometry.reference.y()};
  j["cost_terms"] = {{"time", r.terms.time},         {"angle", r.terms.angle}, {"start_heading", r.terms.start_heading},
                     {"risk", r.terms.risk},         {"speed", r.terms.speed}, {"turn", r.terms.turn},
                     {"obstacle", r.terms.obstacle}};
  j["violations"] = {{"max_speed_excess_mps", r.violations.max_speed_excess_mps},
                     {"max_turn_excess_deg", r.violations.max_turn_excess_radps * kRad2Deg},
                     {"min_margin_m", r.violations.min_margin_m},
                     {"violating_nodes", r.violations.violating_nodes}};
  j["cost_history"] = r.cost_history;
  return j;
}

nlohmann::json SolvePlanProblem(const PlanProblem& pp, std::uint64_t seed, const std::string& source) {
  planners::Rng rng(seed);
  const auto t0 = std::chrono::steady_clock::now();
  const planners::PlanResult r = planners::PlanVmcpso(pp.problem, pp.options, rng);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // A non-finite cost or node is a failed plan, never a result (exit 1).
  bool finite = std::isfinite(r.cost) && r.path.x.allFinite() && r.path.y.allFinite() && r.path.t.allFinite();
  if (!finite) throw std::runtime_error(source + ": planning failed: the cost or a node is not finite (check amplitude and weights)");
  nlohmann::json j = PlanResultToJson(r, ms);
  // The planner checks the nodes; a segment between two nodes may still cut
  // into a safe radius: then the path is not feasible either.
  const double seg = SegmentMargin(r.path, *pp.obstacles);
  j["violations"]["min_segment_margin_m"] = std::isfinite(seg) ? nlohmann::json(seg) : nlohmann::json(nullptr);
  j["feasible"] = r.feasible() && !(seg < 0);
  j["seed"] = seed;
  return j;
}

}  // namespace mrsim::experiments
