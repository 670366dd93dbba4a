#include "sim/kinematic_physics.h"

#include <algorithm>
#include <cmath>

#include "planners/vmc.h"
#include "sim/error.h"
#include "sim/geometry.h"
#include "sim/model.h"

namespace mrsim::sim {

namespace {

struct Robot {
  std::string name;
  RobotShape shape;
  double v_max = 0, w_max = 0;
  double v_cmd = 0, w_cmd = 0;
  planners::Pose2 pose;
  double v = 0, w = 0;
  bool blocked = false;
  // Wheels, for drawing: radius, axle length, joint axis signs, positions.
  double wheel_radius = 0.02, axle = 0.05;
  double axis_sign[2] = {1, 1};
  double wheel_angle[2] = {0, 0};
  // Clearance cache: no obstacle within free_m of the robot's cylinder when
  // it stood at anchor; moves that stay within free_m skip the FCL query.
  Eigen::Vector2d anchor = Eigen::Vector2d::Zero();
  double free_m = -1;
};

Eigen::Isometry3d BasePose(const planners::Pose2& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p.x, p.y, 0);
  X.linear() = Eigen::AngleAxisd(p.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

}  // namespace

struct KinematicPhysics::Impl {
  Geometry geometry;
  double dt = 0, t = 0;
  std::uint32_t generation = 0;
  std::vector<Robot> robots;
  // Uniform grid over the robots for robot–robot checks, rebuilt every step.
  Eigen::Vector2d grid_lo = Eigen::Vector2d::Zero();
  double cell = 1;
  int nx = 1, ny = 1;
  std::vector<int> cell_start, cell_items, robot_cell;

  explicit Impl(const Model& model) : geometry(model) {}

  const Robot& at(RobotId id) const {
    if (id.generation != generation || id.index >= robots.size())
      throw SimError("kinematic physics: invalid robot id " + std::to_string(id.index));
    return robots[id.index];
  }

  int CellOf(double x, double y) const {
    const int i = std::clamp(static_cast<int>(std::floor((x - grid_lo.x()) / cell)), 0, nx - 1);
    const int j = std::clamp(static_cast<int>(std::floor((y - grid_lo.y()) / cell)), 0, ny - 1);
    return j * nx + i;
  }

  // Up to this many robots the robot–robot check loops over all of them
  // (the same answer: robots outside the neighbouring cells are farther than
  // any two radii) instead of rebuilding the grid every step.
  static constexpr int kGridFrom = 24;
  bool use_grid() const { return static_cast<int>(robots.size()) >= kGridFrom; }

  void BuildGrid() {
    const int n = static_cast<int>(robots.size());
    if (n < kGridFrom) return;
    std::fill(cell_start.begin(), cell_start.end(), 0);
    for (int k = 0; k < n; ++k) {
      robot_cell[k] = CellOf(robots[k].pose.x, robots[k].pose.y);
      ++cell_start[robot_cell[k] + 1];
    }
    for (size_t c = 1; c < cell_start.size(); ++c) cell_start[c] += cell_start[c - 1];
    std::vector<int>& fill = scratch;
    fill.assign(cell_start.begin(), cell_start.end() - 1);
    for (int k = 0; k < n; ++k) cell_items[fill[robot_cell[k]]++] = k;
  }
  std::vector<int> scratch;

  bool HitsRobot(int k, const planners::Pose2& p) const {
    const Robot& r = robots[k];
    if (!use_grid()) {
      for (int o = 0; o < static_cast<int>(robots.size()); ++o)
        if (o != k && Blocks(r, p, robots[o])) return true;
      return false;
    }
    const int c = CellOf(p.x, p.y);
    const int ci = c % nx, cj = c / nx;
    for (int j = std::max(0, cj - 1); j <= std::min(ny - 1, cj + 1); ++j)
      for (int i = std::max(0, ci - 1); i <= std::min(nx - 1, ci + 1); ++i) {
        const int cc = j * nx + i;
        for (int s = cell_start[cc]; s < cell_start[cc + 1]; ++s) {
          const int o = cell_items[s];
          if (o != k && Blocks(r, p, robots[o])) return true;
        }
      }
    return false;
  }

  // Robot r moving to p collides with robot q.
  static bool Blocks(const Robot& r, const planners::Pose2& p, const Robot& q) {
    const double dx = p.x - q.pose.x, dy = p.y - q.pose.y;
    const double rr = r.shape.radius_m + q.shape.radius_m;
    const double d2 = dx * dx + dy * dy;
    if (d2 >= rr * rr) return false;
    // Moving apart from an overlap is allowed.
    const double ox = r.pose.x - q.pose.x, oy = r.pose.y - q.pose.y;
    if (d2 > ox * ox + oy * oy) return false;
    return Geometry::RobotsCollide(BasePose(p), r.shape, BasePose(q.pose), q.shape);
  }

  bool HitsObstacle(Robot& r, const planners::Pose2& p) {
    if (geometry.obstacle_count() == 0) return false;
    const Eigen::Vector2d xy(p.x, p.y);
    if (r.free_m > 0 && (xy - r.anchor).norm() < r.free_m) return false;
    const Eigen::Isometry3d X = BasePose(p);
    if (geometry.RobotCollides(X, r.shape)) return true;
    r.anchor = xy;
    r.free_m = geometry.RobotClearance(X, r.shape);
    return false;
  }
};

KinematicPhysics::KinematicPhysics(const WorldDef& def, const PhysicsOptions& options) : KinematicPhysics(*Model::Compile(def), options) {}

KinematicPhysics::KinematicPhysics(const Model& model, const PhysicsOptions& options) {
  const WorldDef& def = model.def();
  const double dt = options.dt_s > 0 ? options.dt_s : def.dt_s;
  if (!(std::isfinite(dt) && dt > 0 && dt <= 0.1)) throw SimError("kinematic physics: dt_s must be in (0, 0.1]");
  const std::vector<UgvModel>& models = model.ugvs();
  auto impl = std::make_unique<Impl>(model);
  impl->dt = dt;
  impl->generation = internal::NextGeneration();
  double rmax = 0.01;
  Eigen::AlignedBox2d box(def.arena_min_m, def.arena_max_m);
  for (const auto& m : models) {
    Robot r;
    r.name = m.def.name;
    r.shape.radius_m = m.drive.body_radius_m;
    r.shape.height_m = m.drive.body_height_m;
    r.v_max = m.def.v_max_mps;
    r.w_max = m.def.w_max_radps;
    r.wheel_radius = m.drive.wheel_radius_m;
    r.axle = m.drive.axle_length_m;
    r.axis_sign[0] = m.drive.left_axis_sign;
    r.axis_sign[1] = m.drive.right_axis_sign;
    r.pose = {m.def.pose.xyz_m.x(), m.def.pose.xyz_m.y(), m.def.pose.rpy_rad.z()};
    rmax = std::max(rmax, r.shape.radius_m);
    box.extend(Eigen::Vector2d(r.pose.x, r.pose.y));
    impl->robots.push_back(r);
  }
  // Cells of at least one robot diameter plus a step, so neighbours are in
  // the 3 x 3 block; at most ~4e6 cells.
  impl->cell = 2 * rmax + 0.01;
  const Eigen::Vector2d size = box.sizes();
  while ((size.x() / impl->cell + 1) * (size.y() / impl->cell + 1) > 4e6) impl->cell *= 2;
  impl->grid_lo = box.min();
  impl->nx = std::max(1, static_cast<int>(std::ceil(size.x() / impl->cell)) + 1);
  impl->ny = std::max(1, static_cast<int>(std::ceil(size.y() / impl->cell)) + 1);
  impl->cell_start.assign(static_cast<size_t>(impl->nx) * impl->ny + 1, 0);
  impl->cell_items.assign(impl->robots.size(), 0);
  impl->robot_cell.assign(impl->robots.size(), 0);
  impl_ = std::move(impl);
}

KinematicPhysics::~KinematicPhysics() = default;

int KinematicPhysics::ugv_count() const { return static_cast<int>(impl_->robots.size()); }

RobotId KinematicPhysics::ugv(int i) const {
  if (i < 0 || i >= ugv_count()) throw SimError("kinematic physics: UGV index " + std::to_string(i) + " out of range");
  return {static_cast<std::uint32_t>(i), impl_->generation};
}

const std::string& KinematicPhysics::ugv_name(RobotId id) const { return impl_->at(id).name; }

void KinematicPhysics::SetCommand(RobotId id, double v, double w) {
  const Robot& c = impl_->at(id);
  if (!std::isfinite(v) || !std::isfinite(w))
    throw SimError("kinematic physics: non-finite command for UGV \"" + c.name + "\"");
  Robot& r = impl_->robots[id.index];
  r.v_cmd = std::clamp(v, -r.v_max, r.v_max);
  r.w_cmd = std::clamp(w, -r.w_max, r.w_max);
}

void KinematicPhysics::Step() {
  Impl& m = *impl_;
  m.BuildGrid();
  for (size_t k = 0; k < m.robots.size(); ++k) {
    Robot& r = m.robots[k];
    if (r.v_cmd == 0 && r.w_cmd == 0) {
      r.v = r.w = 0;
      r.blocked = false;
      continue;
    }
    planners::Pose2 next = planners::IntegrateUnicycle(r.pose, r.v_cmd, r.w_cmd, m.dt);
    next.theta = planners::WrapAngle(next.theta);
    const bool translated = next.x != r.pose.x || next.y != r.pose.y;
    const bool hit = translated && (m.HitsObstacle(r, next) || m.HitsRobot(static_cast<int>(k), next));
    if (hit) {
      // The translation is refused; the round base still turns in place
      // (its wheels spin in opposite directions), which never collides.
      r.pose.theta = next.theta;
      r.v = 0;
      r.w = r.w_cmd;
      r.blocked = true;
    } else {
      r.pose = next;
      r.v = r.v_cmd;
      r.w = r.w_cmd;
      r.blocked = false;
    }
    // Wheel speeds of the executed motion (a blocked robot turns in place).
    const double side[2] = {-1, 1};
    for (int i = 0; i < 2; ++i)
      r.wheel_angle[i] = planners::WrapAngle(r.wheel_angle[i] + r.axis_sign[i] * (r.v + side[i] * r.w * r.axle / 2) /
                                                                    r.wheel_radius * m.dt);
  }
  m.t += m.dt;
}

UgvState KinematicPhysics::ugv_state(RobotId id) const {
  const Robot& r = impl_->at(id);
  UgvState s;
  s.pose = r.pose;
  s.p_WB = Eigen::Vector3d(r.pose.x, r.pose.y, 0);
  s.R_WB = Eigen::Quaterniond(Eigen::AngleAxisd(r.pose.theta, Eigen::Vector3d::UnitZ()));
  s.v_mps = r.v;
  s.w_radps = r.w;
  s.odometry = r.pose;  // Ideal wheels: odometry is exact.
  s.blocked = r.blocked;
  s.wheel_angles_rad = {r.wheel_angle[0], r.wheel_angle[1]};
  return s;
}

double KinematicPhysics::time_s() const { return impl_->t; }
double KinematicPhysics::dt_s() const { return impl_->dt; }

std::uint64_t KinematicPhysics::state_hash() const {
  internal::Hasher h;
  h.Add(impl_->t);
  for (const Robot& r : impl_->robots) {
    h.Add(r.pose.x);
    h.Add(r.pose.y);
    h.Add(r.pose.theta);
    h.Add(r.v);
    h.Add(r.w);
  }
  return h.value();
}

}  // namespace mrsim::sim
