#include "sim/point_physics.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim/error.h"
#include "sim/model.h"

namespace mrsim::sim {

struct PointPhysics::Impl {
  struct Robot {
    const std::string* name = nullptr;
    double v_max = 0;
    double speed = 0;  // commanded, saturated
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    Eigen::Vector2d goal = Eigen::Vector2d::Zero();
    double stop = 0;
    bool has_goal = false;
    double v = 0;      // speed of the last step
    double theta = 0;  // the start pose's yaw: a point robot does not turn
    Eigen::Quaterniond R = Eigen::Quaterniond::Identity();
  };
  std::vector<Robot> robots;
  double dt = 0;
  long steps = 0;
  std::uint32_t generation = 0;
  int moved = 0;

  Robot& at(RobotId id) {
    if (id.generation != generation || id.index >= robots.size())
      throw SimError("point physics: invalid robot id " + std::to_string(id.index));
    return robots[id.index];
  }
  const Robot& at(RobotId id) const { return const_cast<Impl*>(this)->at(id); }
};

PointPhysics::PointPhysics(const Model& model, const PhysicsOptions& options) : impl_(std::make_unique<Impl>()) {
  const double dt = options.dt_s > 0 ? options.dt_s : model.def().dt_s;
  if (!(std::isfinite(dt) && dt > 0)) throw SimError("point physics: dt_s must be finite and positive");
  impl_->dt = dt;
  impl_->generation = internal::NextGeneration();
  for (const UgvModel& m : model.ugvs()) {
    Impl::Robot r;
    r.name = &m.def.name;
    r.v_max = m.def.v_max_mps;
    r.p = m.def.pose.xyz_m.head<2>();
    r.theta = m.def.pose.rpy_rad.z();
    r.R = Eigen::Quaterniond(Eigen::AngleAxisd(r.theta, Eigen::Vector3d::UnitZ()));
    impl_->robots.push_back(r);
  }
}

PointPhysics::~PointPhysics() = default;

int PointPhysics::ugv_count() const { return static_cast<int>(impl_->robots.size()); }

RobotId PointPhysics::ugv(int i) const {
  if (i < 0 || i >= ugv_count()) throw SimError("point physics: UGV index " + std::to_string(i) + " out of range");
  return {static_cast<std::uint32_t>(i), impl_->generation};
}

const std::string& PointPhysics::ugv_name(RobotId id) const { return *impl_->at(id).name; }

void PointPhysics::SetCommand(RobotId id, double v_mps, double w_radps) {
  Impl::Robot& r = impl_->at(id);
  if (!std::isfinite(v_mps) || !std::isfinite(w_radps))
    throw SimError("point physics: non-finite command for UGV \"" + *r.name + "\"");
  r.speed = std::min(std::abs(v_mps), r.v_max);
  if (v_mps == 0 && w_radps == 0) r.has_goal = false;
}

void PointPhysics::SetGoal(RobotId id, const Eigen::Vector2d& goal_m, double stop_m) {
  Impl::Robot& r = impl_->at(id);
  r.has_goal = goal_m.allFinite() && std::isfinite(stop_m);
  if (r.has_goal) r.goal = goal_m, r.stop = stop_m;
}

void PointPhysics::Step() {
  Impl& m = *impl_;
  m.moved = 0;
  for (Impl::Robot& r : m.robots) {
    r.v = 0;
    if (!r.has_goal) continue;
    const Eigen::Vector2d d = r.goal - r.p;
    const double dist = d.norm();
    const double move = std::min(r.speed * m.dt, dist - r.stop);
    if (move > 1e-9) {
      r.p += d * (move / dist);
      r.v = move / m.dt;
      ++m.moved;
    }
  }
  ++m.steps;
}

UgvState PointPhysics::ugv_state(RobotId id) const {
  const Impl::Robot& r = impl_->at(id);
  const planners::Pose2 pose{r.p.x(), r.p.y(), r.theta};
  // Ideal: odometry is exact. (Built in one go: the World reads this every step.)
  return UgvState{pose, Eigen::Vector3d(r.p.x(), r.p.y(), 0), r.R, r.v, 0.0, pose, false, {}};
}

int PointPhysics::moved_count() const { return impl_->moved; }

Eigen::Vector2d PointPhysics::ugv_xy(RobotId id) const { return impl_->at(id).p; }

double PointPhysics::time_s() const { return static_cast<double>(impl_->steps) * impl_->dt; }
double PointPhysics::dt_s() const { return impl_->dt; }

std::uint64_t PointPhysics::state_hash() const {
  internal::Hasher h;
  h.Add(static_cast<std::uint64_t>(impl_->steps));
  for (const Impl::Robot& r : impl_->robots) {
    h.Add(r.p.x());
    h.Add(r.p.y());
    h.Add(r.v);
    h.Add(r.has_goal ? r.goal.x() : 0.0);
    h.Add(r.has_goal ? r.goal.y() : 0.0);
    h.Add(r.has_goal ? r.stop : -1.0);
    h.Add(r.speed);
  }
  return h.value();
}

}  // namespace mrsim::sim
