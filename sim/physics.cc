#include "sim/physics.h"

#include <atomic>
#include <bit>

#include "sim/bullet_physics.h"
#include "sim/error.h"
#include "sim/kinematic_physics.h"

namespace mrsim::sim {

const char* PhysicsBackendName(PhysicsBackend b) { return b == PhysicsBackend::kBullet ? "bullet" : "kinematic"; }

PhysicsBackend ParsePhysicsBackend(std::string_view name) {
  if (name == "bullet") return PhysicsBackend::kBullet;
  if (name == "kinematic") return PhysicsBackend::kKinematic;
  throw SimError("physics: expected bullet or kinematic, got \"" + std::string(name) + "\"");
}

std::unique_ptr<Physics> MakePhysics(PhysicsBackend backend, const WorldDef& def, const PhysicsOptions& options) {
  if (backend == PhysicsBackend::kBullet) return std::make_unique<BulletPhysics>(def, options);
  return std::make_unique<KinematicPhysics>(def, options);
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

#include "sim/internal/ugv_models.h"

namespace mrsim::sim::internal {

std::vector<UgvModel> LoadUgvModels(const WorldDef& def) {
  std::vector<const UgvDef*> order;
  for (const auto& u : def.ugvs) order.push_back(&u);
  std::sort(order.begin(), order.end(), [](const UgvDef* a, const UgvDef* b) { return a->name < b->name; });
  std::map<std::string, std::pair<UrdfModel, DiffDriveModel>> cache;
  std::vector<UgvModel> out;
  for (size_t i = 0; i < order.size(); ++i) {
    const UgvDef& u = *order[i];
    if (i > 0 && order[i - 1]->name == u.name) throw SimError("physics: duplicate UGV name \"" + u.name + "\"");
    if (!u.pose.xyz_m.allFinite() || !u.pose.rpy_rad.allFinite())
      throw SimError("physics: UGV \"" + u.name + "\" has a non-finite pose");
    if (!(std::isfinite(u.v_max_mps) && u.v_max_mps > 0 && std::isfinite(u.w_max_radps) && u.w_max_radps > 0))
      throw SimError("physics: UGV \"" + u.name + "\" needs finite v_max, w_max > 0");
    auto it = cache.find(u.urdf_path);
    if (it == cache.end()) {
      UrdfModel m = LoadUrdf(u.urdf_path);
      DiffDriveModel dd = ExtractDiffDrive(m);
      it = cache.emplace(u.urdf_path, std::make_pair(std::move(m), dd)).first;
    }
    out.push_back({u, it->second.first, it->second.second});
  }
  return out;
}

}  // namespace mrsim::sim::internal
