// A planner of one's own in mrsim's registry, driven through mrsim's
// rendezvous mission (the same tracking controller and measurements as
// `mrsim run WORLD --planner NAME`).
//
//   custom_planner [--world FILE] [--out DIR] [--kinematic] [--broken nan|building]
//
// "two-leg" goes straight to the goal when the line is clear, else through
// the one via point (on a 5 cm grid) that gives the shortest clear two-leg
// path; it turns on the spot at the corners and is time-scaled to t_d.
// --broken registers a planner that returns a non-finite value or a path
// through a building instead, which mrsim rejects with a reported failure.
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <string>

#include "experiments/missions.h"
#include "planners/error.h"
#include "planners/trajectory_planner.h"
#include "sim/mesh.h"
#include "sim/model.h"

namespace {

using namespace mrsim;

class TwoLegPlanner final : public planners::TrajectoryPlanner {
 public:
  planners::TrajectoryPlan Plan(const planners::TrajectoryRequest& r) override {
    const Eigen::Vector2d a(r.start.x, r.start.y), b = r.goal;
    auto clear = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
      const int n = std::max(1, static_cast<int>(std::ceil((q - p).norm() / 0.005)));
      for (int i = 0; i <= n; ++i) {
        const Eigen::Vector2d x = p + (q - p) * (static_cast<double>(i) / n);
        if (r.obstacles && r.obstacles->Margin(x.x(), x.y()) < 0) return false;
      }
      return true;
    };
    std::vector<Eigen::Vector2d> corners{a};
    if (!clear(a, b)) {
      double best = std::numeric_limits<double>::infinity();
      Eigen::Vector2d via;
      for (double x = r.bounds_min.x(); x <= r.bounds_max.x(); x += 0.05) {
        for (double y = r.bounds_min.y(); y <= r.bounds_max.y(); y += 0.05) {
          const Eigen::Vector2d v(x, y);
          const double len = (v - a).norm() + (b - v).norm();
          if (len < best && clear(a, v) && clear(v, b)) {
            best = len;
            via = v;
          }
        }
      }
      if (!std::isfinite(best)) return {false, "no clear two-leg path", {}};
      corners.push_back(via);
    }
    corners.push_back(b);
    // Poses: at each corner, turn on the spot to the next leg's direction.
    std::vector<planners::Pose2> poses{r.start};
    for (size_t k = 0; k + 1 < corners.size(); ++k) {
      const Eigen::Vector2d d = corners[k + 1] - corners[k];
      const double heading = std::atan2(d.y(), d.x());
      poses.push_back({corners[k].x(), corners[k].y(), heading});
      poses.push_back({corners[k + 1].x(), corners[k + 1].y(), heading});
    }
    return {true, "", planners::TimeScalePath(poses, r.limits, r.t0_s, r.arrival_time_s)};
  }
};

// What a broken plug-in might return: NaN halfway, or a straight line
// through the building nearest the middle of the way.
class BrokenPlanner final : public planners::TrajectoryPlanner {
 public:
  BrokenPlanner(bool nan, Eigen::Vector2d building) : nan_(nan), building_(building) {}
  planners::TrajectoryPlan Plan(const planners::TrajectoryRequest& r) override {
    const double x = nan_ ? std::nan("") : building_.x();
    return {true, "", planners::TimedPath({{r.t0_s, r.start.x, r.start.y, r.start.theta, 0.1, 0},
                                           {r.t0_s + 10, x, building_.y(), 0, 0.1, 0},
                                           {r.t0_s + 20, r.goal.x(), r.goal.y(), 0, 0, 0}})};
  }

 private:
  bool nan_;
  Eigen::Vector2d building_;
};

}  // namespace

int main(int argc, char** argv) {
  experiments::StationaryRendezvousRun run;
  run.world = MRSIM_DEFAULT_WORLD;
  run.out = "out/custom_planner";
  std::string broken;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--world" && i + 1 < argc) run.world = argv[++i];
    else if (a == "--out" && i + 1 < argc) run.out = argv[++i];
    else if (a == "--kinematic") run.physics = sim::PhysicsBackend::kKinematic;
    else if (a == "--broken" && i + 1 < argc) broken = argv[++i];
    else {
      std::cerr << "usage: custom_planner [--world FILE] [--out DIR] [--kinematic] [--broken nan|building]\n";
      return 2;
    }
  }
  std::cerr << "custom_planner: built against mrsim " << MRSIM_PACKAGE_VERSION << "\n";
  // The installed package's models: the worlds there include its e-puck.
  sim::SetModelsDir(MRSIM_DEFAULT_MODELS_DIR);
  try {
    const std::shared_ptr<const sim::Model> model = sim::Model::Load(run.world);
    planners::PlannerRegistry registry;
    planners::RegisterBuiltinPlanners(&registry);
    registry.Add("two-leg", "straight, or through one via point; turns on the spot",
                 [] { return std::make_unique<TwoLegPlanner>(); });
    if (!broken.empty()) {
      const Eigen::Vector2d building = model->def().obstacles.at(0).X_WS.translation().head<2>();
      registry.Add("broken", "returns a bad path",
                   [=] { return std::make_unique<BrokenPlanner>(broken == "nan", building); });
    }
    run.registry = &registry;
    run.planner = broken.empty() ? "two-leg" : "broken";
    return experiments::RunStationaryRendezvous(model, run);
  } catch (const mrsim::Error& e) {
    std::cerr << e.Message("custom_planner") << "\n";
    return e.exit_code();
  }
}
