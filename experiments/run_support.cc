#include "experiments/run_support.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "experiments/plan_problem.h"
#include "planners/vmc.h"
#include "sim/uav.h"
#include "sim/world_file.h"

namespace mrsim::experiments {

const sim::ArrivalDef* FindArrival(const sim::WorldDef& def, const std::string& name) {
  for (const sim::ArrivalDef& a : def.mission.arrivals)
    if (a.robot == name) return &a;
  return nullptr;
}

planners::team::Commands TimedPolicy::Act(const planners::team::Observation& obs) {
  const auto t0 = std::chrono::steady_clock::now();
  planners::team::Commands out = inner_.Act(obs);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (calls_++ == 0) first_ms_ = ms;
  total_ms_ += ms;
  return out;
}

sim::PhysicsBackend ParsePhysicsFlag(const std::string& flag, const std::string& value) {
  if (value == "bullet") return sim::PhysicsBackend::kBullet;
  if (value == "kinematic") return sim::PhysicsBackend::kKinematic;
  throw InputError(flag + ": expected bullet or kinematic, got \"" + value + "\"");
}

bool ArrivalDetector::Update(double t, double d, double h) {
  if (arrived_) return false;
  if (d <= radius_) {
    double f = 1.0;  // fraction of the step at which the radius was crossed
    if (has_prev_ && prev_d_ > d) f = std::clamp((prev_d_ - radius_) / (prev_d_ - d), 0.0, 1.0);
    if (!has_prev_) f = 1.0;
    const double t_prev = has_prev_ ? prev_t_ : t;
    const double h_prev = has_prev_ ? prev_h_ : h;
    time_ = t_prev + f * (t - t_prev);
    heading_ = planners::WrapAngle(h_prev + f * planners::WrapAngle(h - h_prev));
    arrived_ = true;
    return true;
  }
  prev_t_ = t;
  prev_d_ = d;
  prev_h_ = h;
  has_prev_ = true;
  return false;
}

ArrivalDetector PlannedArrival(const planners::PathReference& ref, const Eigen::Vector2d& target, double radius,
                               double dt) {
  return PlannedArrival(ref, [&](double) { return target; }, radius, dt);
}

namespace {
// The arrival rule on any reference `at` sampled every dt from t0 to tf (+ one step).
template <class Reference>
ArrivalDetector PlannedArrivalOn(const Reference& at, double t0, double tf,
                                 const std::function<Eigen::Vector2d(double)>& target_at, double radius, double dt) {
  ArrivalDetector a(radius);
  const long steps = static_cast<long>(std::ceil((tf - t0) / dt)) + 1;
  for (long k = 0; k <= steps && !a.arrived(); ++k) {
    const double t = t0 + k * dt;
    const planners::DesiredState s = at.At(t);
    const Eigen::Vector2d p = target_at(t);
    a.Update(t, std::hypot(s.x - p.x(), s.y - p.y()), s.theta);
  }
  return a;
}
}  // namespace

ArrivalDetector PlannedArrival(const planners::PathReference& ref,
                               const std::function<Eigen::Vector2d(double)>& target_at, double radius, double dt) {
  return PlannedArrivalOn(ref, ref.t0(), ref.tf(), target_at, radius, dt);
}

ArrivalDetector PlannedArrival(const planners::TimedPath& path, const Eigen::Vector2d& target, double radius,
                               double dt) {
  return PlannedArrivalOn(path, path.t0(), path.tf(), [&](double) { return target; }, radius, dt);
}

namespace {
// Single-quoted for /bin/sh; a quote inside becomes '\''.
std::string ShellQuote(const std::string& s) {
  std::string q(1, '\'');
  for (char c : s) {
    if (c == '\'') {
      q.append("'\\''");
    } else {
      q.push_back(c);
    }
  }
  q.push_back('\'');
  return q;
}
}  // namespace

bool RunPlotScript(const std::string& script, const std::vector<std::string>& args) {
  // The first python3 that has matplotlib: the one on PATH, else Debian's
  // (python3-matplotlib, `make deps`) when PATH starts with another install.
  std::string python;
  for (const char* p : {"python3", "/usr/bin/python3"}) {
    if (std::system((std::string(p) + " -c 'import matplotlib' > /dev/null 2>&1").c_str()) == 0) {
      python = p;
      break;
    }
  }
  if (python.empty()) {
    std::cerr << "note: python3 with matplotlib not found (make deps installs python3-matplotlib); "
                 "CSV files written, plots skipped\n";
    return false;
  }
  std::string cmd = python;
  std::vector<std::string> words{PlotsDir() + "/" + script};
  words.insert(words.end(), args.begin(), args.end());
  for (const std::string& w : words) {
    cmd.push_back(' ');
    cmd.append(ShellQuote(w));
  }
  if (std::system(cmd.c_str()) != 0) {
    std::cerr << "note: plot script " << script << " failed; CSV files written, plots may be missing\n";
    return false;
  }
  return true;
}

MeanCi MeanWithCi95(const std::vector<double>& x) {
  MeanCi s;
  const double n = static_cast<double>(x.size());
  for (double v : x) s.mean += v / n;
  double var = 0;
  for (double v : x) var += (v - s.mean) * (v - s.mean);
  s.sd = x.size() > 1 ? std::sqrt(var / (n - 1)) : 0.0;
  const double h = 1.96 * s.sd / std::sqrt(n);
  s.lo = s.mean - h;
  s.hi = s.mean + h;
  return s;
}

void CheckSnapshotTimes(const std::vector<double>& times_s, double end_s) {
  for (double t : times_s)
    if (t > end_s + 1e-9) {
      char msg[200];
      std::snprintf(msg, sizeof msg, "--snapshots: %g s is after the end of the mission at %g s (--duration sets it)", t,
                    end_s);
      throw InputError(msg);
    }
}

bool MarkRendezvousOutcome(nlohmann::json* summary, double duration_s) {
  bool all = true;
  for (nlohmann::json& r : (*summary)["robots"]) {
    std::vector<std::string> why;
    if (r.at("arrival_time_s").is_null()) {
      char b[96];
      std::snprintf(b, sizeof b, "did not arrive within the mission's %.1f s", duration_s);
      why.emplace_back(b);
    }
    const int collisions = r.at("collisions").get<int>();
    if (collisions > 0) {
      std::string c = std::to_string(collisions);
      c.append(collisions == 1 ? " collision" : " collisions");
      why.push_back(std::move(c));
    }
    std::string failure;
    for (const std::string& w : why) {
      if (!failure.empty()) failure.append("; ");
      failure.append(w);
    }
    r["success"] = why.empty();
    r["failure"] = why.empty() ? nlohmann::json(nullptr) : nlohmann::json(failure);
    all = all && why.empty();
  }
  (*summary)["success"] = all;
  return all;
}

int OutcomeExitCode(const nlohmann::json& summary, bool success) {
  if (success) return 0;
  std::string line = "mission failed:";
  for (const nlohmann::json& r : summary.at("robots"))
    if (!r.at("success").get<bool>())
      line.append(" ").append(r.at("name").get<std::string>()).append(" ").append(r.at("failure").get<std::string>()).append(".");
  std::cerr << line << "\n";
  return 1;
}

std::string DataDir(const char* env_var, const char* installed_name, const char* source_dir) {
  const char* env = std::getenv(env_var);
  if (env && *env) return env;
  // An installed mrsim (cmake --install) finds its data beside its own
  // executable, P/bin/mrsim -> P/share/mrsim/NAME, before the source tree
  // it was built from, which may be gone.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share" / "mrsim" / installed_name;
    if (std::filesystem::is_directory(installed, ec)) return installed.string();
  }
  return source_dir;
}

std::shared_ptr<const sim::Model> LoadWorldModel(const std::string& path) {
  std::shared_ptr<const sim::Model> model = sim::Model::Load(path);
  for (const sim::Diagnostic& d : model->def().warnings) std::cerr << d.ToString() << "\n";
  return model;
}

std::string ModelsDir() { return DataDir("MRSIM_MODELS_DIR", "models", MRSIM_MODELS_DIR); }

std::string PlotsDir() { return DataDir("MRSIM_PLOTS_DIR", "plots", MRSIM_PLOTS_DIR); }

planners::team::UavPatrol MakeUavPatrol(const sim::Model& model, double dt_s) {
  std::vector<planners::team::UavPatrol::Route> routes;
  for (const sim::UavDef& u : model.uavs()) routes.push_back({u.waypoints_m, u.loop, sim::InitialReference(u)});
  return planners::team::UavPatrol(routes, dt_s);
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace mrsim::experiments
