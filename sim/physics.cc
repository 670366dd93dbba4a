#include "sim/physics.h"

#include "sim/model.h"

#include <atomic>
#include <bit>

#include "sim/bullet_physics.h"
#include "sim/error.h"
#include "sim/kinematic_physics.h"
#include "sim/point_physics.h"

namespace mrsim::sim {

const char* PhysicsBackendName(PhysicsBackend b) {
  switch (b) {
    case PhysicsBackend::kBullet: return "bullet";
    case PhysicsBackend::kKinematic: return "kinematic";
    case PhysicsBackend::kPoint: return "point";
  }
  return "?";
}

PhysicsBackend ParsePhysicsBackend(std::string_view name) {
  if (name == "bullet") return PhysicsBackend::kBullet;
  if (name == "kinematic") return PhysicsBackend::kKinematic;
  throw SimError("physics: expected bullet or kinematic, got \"" + std::string(name) + "\"");
}

Eigen::Vector2d Physics::ugv_xy(RobotId id) const {
  const UgvState s = ugv_state(id);
  return {s.pose.x, s.pose.y};
}

void Physics::SetGoal(RobotId, const Eigen::Vector2d&, double) {
  throw SimError(std::string("physics: the ") + PhysicsBackendName(backend()) + " backend takes (v, w) commands, not goals");
}

std::unique_ptr<Physics> MakePhysics(PhysicsBackend backend, const Model& model, const PhysicsOptions& options) {
  if (backend == PhysicsBackend::kPoint) return std::make_unique<PointPhysics>(model, options);
  for (const UgvModel& u : model.ugvs())
    if (!u.urdf) throw SimError("physics: UGV \"" + u.def.name + "\" has no URDF; only the point backend can simulate it");
  if (backend == PhysicsBackend::kBullet) return std::make_unique<BulletPhysics>(model, options);
  return std::make_unique<KinematicPhysics>(model, options);
}

std::unique_ptr<Physics> MakePhysics(PhysicsBackend backend, const WorldDef& def, const PhysicsOptions& options) {
  return MakePhysics(backend, *Model::Compile(def), options);
}

namespace internal {

void Hasher::Add(std::uint64_t x) {
  for (int i = 0; i < 8; ++i) {
    h_ ^= (x >> (8 * i)) & 0xff;
    h_ *= 0x100000001b3ULL;
  }
}

void Hasher::Add(double x) { Add(std::bit_cast<std::uint64_t>(x == 0.0 ? 0.0 : x)); }

std::uint32_t NextGeneration() {
  // A process-wide counter (not random): ids of one world are rejected by another.
  static std::atomic<std::uint32_t> next{1};
  return next.fetch_add(1);
}

}  // namespace internal

}  // namespace mrsim::sim

#include <algorithm>
#include <cmath>
#include <map>



