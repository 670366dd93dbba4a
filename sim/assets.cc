#include "sim/assets.h"

#include <filesystem>
#include <mutex>

#include "sim/internal/file_reads.h"

namespace mrsim::sim {
namespace {

std::mutex& ReadsMutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, int>& Reads() {
  static std::map<std::string, int> r;
  return r;
}

}  // namespace

namespace internal {
void CountModelFileRead(const std::string& path) {
  const std::lock_guard<std::mutex> lock(ReadsMutex());
  ++Reads()[path];
}
}  // namespace internal

std::map<std::string, int> ModelFileReads() {
  const std::lock_guard<std::mutex> lock(ReadsMutex());
  return Reads();
}

void ResetModelFileReads() {
  const std::lock_guard<std::mutex> lock(ReadsMutex());
  Reads().clear();
}

std::shared_ptr<const UrdfModel> Assets::LoadUrdf(const std::string& path) {
  if (auto it = urdfs_.find(path); it != urdfs_.end()) return it->second;
  auto m = std::make_shared<const UrdfModel>(sim::LoadUrdf(path, this));
  urdfs_.emplace(path, m);
  return m;
}

std::shared_ptr<const TriangleMesh> Assets::LoadMesh(const std::string& path, const Eigen::Vector3d& scale,
                                                     const Diagnostic& where, const MeshLimits& limits) {
  auto raw = raw_meshes_.find(path);
  if (raw != raw_meshes_.end()) {
    // Read before: the request's folders still apply to the file itself.
    std::vector<std::string> roots = limits.allowed_roots;
    if (roots.empty()) roots = {std::filesystem::path(path).parent_path().string(), ModelsDir()};
    if (!IsInsideRoots(path, roots)) return std::make_shared<const TriangleMesh>(sim::LoadMesh(path, scale, where, limits));
  }
  const MeshKey key{path, scale.x(), scale.y(), scale.z()};
  if (auto it = meshes_.find(key); it != meshes_.end()) return it->second;
  // Bad format or scale: LoadMesh throws its own message before any read.
  if (!IsSupportedMeshFile(path) || !scale.allFinite() || (scale.array() <= 0).any())
    return std::make_shared<const TriangleMesh>(sim::LoadMesh(path, scale, where, limits));
  if (raw == raw_meshes_.end())
    raw = raw_meshes_.emplace(path, std::make_shared<const TriangleMesh>(ReadMesh(path, where, limits))).first;
  auto m = std::make_shared<const TriangleMesh>(ScaleMesh(*raw->second, scale, path, where));
  meshes_.emplace(key, m);
  return m;
}

void Assets::LoadObstacles(const WorldDef& def) {
  for (const ObstacleDef& o : def.obstacles)
    if (o.shape == ShapeKind::kMesh)
      LoadMesh(o.mesh_path, o.mesh_scale, Diagnostic{o.source.file, o.source.line, "<mesh><uri>", ""});
}

void Assets::LoadWorld(const WorldDef& def) {
  LoadObstacles(def);
  for (const UgvDef& u : def.ugvs)
    if (!u.urdf_path.empty()) LoadUrdf(u.urdf_path);  // empty: a point robot (sim/model.h)
  for (const UavDef& u : def.uavs) LoadUrdf(u.urdf_path);
}

std::shared_ptr<const UrdfModel> Assets::FindUrdf(const std::string& path) const {
  const auto it = urdfs_.find(path);
  return it == urdfs_.end() ? nullptr : it->second;
}

std::shared_ptr<const TriangleMesh> Assets::FindMesh(const std::string& path, const Eigen::Vector3d& scale) const {
  const auto it = meshes_.find(MeshKey{path, scale.x(), scale.y(), scale.z()});
  return it == meshes_.end() ? nullptr : it->second;
}

const UrdfModel& Assets::Urdf(const std::string& path, const std::string& who) const {
  const auto m = FindUrdf(path);
  if (!m) throw SimError(who + ": robot model \"" + path + "\" was not loaded with the world");
  return *m;
}

std::shared_ptr<const TriangleMesh> Assets::Mesh(const std::string& path, const Eigen::Vector3d& scale,
                                                 const std::string& who) const {
  auto m = FindMesh(path, scale);
  if (!m) throw SimError(who + ": mesh \"" + path + "\" was not loaded with the world");
  return m;
}

}  // namespace mrsim::sim
