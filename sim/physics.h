#pragma once
/// @file
/// Physics backends behind one interface: `bullet` (rigid bodies with wheel
/// contact), `kinematic` (unicycle integration, FCL collision stops the
/// robot) and `point` (holonomic go-to points at battlefield scale,
/// sim/point_physics.h; not offered by ParsePhysicsBackend). All step with the fixed dt_s of the world, never read a clock,
/// create bodies in canonical order (robots sorted by name, obstacles in
/// file order) and hash their state for replay checks. UAVs are simulated
/// by sim/uav.h (UavSim, its own Bullet world stepped with the same dt).

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "planners/tracking.h"
#include "sim/world_def.h"

namespace mrsim::sim {

enum class PhysicsBackend { kBullet, kKinematic, kPoint };

/// "bullet", "kinematic" or "point".
const char* PhysicsBackendName(PhysicsBackend b);
/// Parses a backend name; throws SimError on anything else.
PhysicsBackend ParsePhysicsBackend(std::string_view name);

/// A robot handle: index in canonical order plus the generation of the world
/// that issued it (ids from another world are rejected).
struct RobotId {
  std::uint32_t index = 0;
  std::uint32_t generation = 0;
  friend bool operator==(const RobotId&, const RobotId&) = default;
};

/// Measured state of a UGV.
struct UgvState {
  planners::Pose2 pose;                 ///< Base frame: x, y [m], heading [rad].
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();       ///< Base origin [m].
  Eigen::Quaterniond R_WB = Eigen::Quaterniond::Identity();
  double v_mps = 0;       ///< Forward speed of the base origin.
  double w_radps = 0;     ///< Yaw rate.
  planners::Pose2 odometry;  ///< Wheel odometry (from the start pose).
  bool blocked = false;   ///< Kinematic: the last step was stopped by a collision.
  /// Wheel joint positions, left and right [rad], about each wheel joint's
  /// URDF axis, wrapped to (-pi, pi] (drawing only: a joint axis along +y
  /// of the base turns positive when driving forward). Bullet: the angle of
  /// the angle integrated from the rate the wheel's motor holds (with
  /// PhysicsOptions::wheel_bodies, of the wheel body relative to the chassis)
  /// since the start; kinematic:
  /// integrated from the wheel speeds of the executed (v, w); point: 0.
  std::array<double, 2> wheel_angles_rad{};
};

struct PhysicsOptions {
  double dt_s = 0;  ///< Step; 0 takes WorldDef::dt_s.
  /// Bullet's sequential-impulse iterations, 4 (Bullet's default is 10). With
  /// massless wheels the steady-state e-puck (v, w) and the start-up lag over
  /// 0.5 m (0.41 mm) are the same for 4 and 10; with wheel bodies 4 leave
  /// (v, w) errors below 0.4 % (10: below 0.1 %) and a lag of 6.4 mm (2.4 mm)
  /// at ~40 % fewer instructions per step (docs/speed.md).
  int solver_iterations = 4;
  /// Bullet's e-puck wheels. false (default): massless wheels, their mass
  /// carried by the chassis, each touching the ground at one contact whose
  /// friction drives the ground under it at the rim speed its motor holds
  /// (one body and 6 solver rows per robot). true: each wheel a rigid body on
  /// a hinge motor (3 bodies and 16 rows per robot, ~3x the instructions of a
  /// step; docs/speed.md compares the two).
  bool wheel_bodies = false;
};

class Physics {
 public:
  virtual ~Physics() = default;
  virtual PhysicsBackend backend() const = 0;
  virtual int ugv_count() const = 0;
  /// Id of the i-th UGV in canonical (name) order.
  virtual RobotId ugv(int i) const = 0;
  virtual const std::string& ugv_name(RobotId id) const = 0;
  /// Sets the unicycle command held until the next call. Saturated at the
  /// robot's v_max, w_max. Throws SimError on a non-finite command or bad id.
  virtual void SetCommand(RobotId id, double v_mps, double w_radps) = 0;
  /// Point backend only (sim/point_physics.h): drive toward goal_m and halt
  /// stop_m short of it. The other backends throw SimError.
  virtual void SetGoal(RobotId id, const Eigen::Vector2d& goal_m, double stop_m);
  /// Advances by dt_s().
  virtual void Step() = 0;
  virtual UgvState ugv_state(RobotId id) const = 0;
  /// The base origin's (x, y): ugv_state(id).pose's, at less cost where a
  /// backend can (the World's engagement reads it every step).
  virtual Eigen::Vector2d ugv_xy(RobotId id) const;
  virtual double time_s() const = 0;
  virtual double dt_s() const = 0;
  /// Hash of every body's position, orientation, velocities and the time.
  virtual std::uint64_t state_hash() const = 0;
};

class Model;

/// Builds a backend from a compiled model (its URDFs and meshes; no file is
/// read). Throws SimError on bad input before any state exists, and when a
/// UGV without a URDF is given to any backend but `point`.
std::unique_ptr<Physics> MakePhysics(PhysicsBackend backend, const Model& model, const PhysicsOptions& options = {});
/// As above for a WorldDef, compiled on the spot (its files are read).
std::unique_ptr<Physics> MakePhysics(PhysicsBackend backend, const WorldDef& def, const PhysicsOptions& options = {});

namespace internal {
/// FNV-1a over 64-bit words.
class Hasher {
 public:
  void Add(std::uint64_t x);
  void Add(double x);
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};
/// Next world generation number (ids are valid only in their world).
std::uint32_t NextGeneration();
}  // namespace internal

}  // namespace mrsim::sim
