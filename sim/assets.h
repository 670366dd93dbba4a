#pragma once
/// @file
/// The model files a world refers to — URDF robot models and triangle meshes —
/// each read from disk once. The world loader fills an Assets while it
/// validates a file; sim::Model (sim/model.h) keeps it, and every consumer
/// (FCL geometry, the physics backends, the UAVs, the renderer) takes its
/// URDFs and meshes from there instead of reading the files again.
///
/// Loading is not thread-safe; a filled Assets is read-only and may be shared
/// by any number of threads (the Find* lookups are const).

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <tuple>

#include "sim/error.h"
#include "sim/mesh.h"
#include "sim/urdf_model.h"
#include "sim/world_def.h"

namespace mrsim::sim {

class Assets {
 public:
  /// The validated URDF at `path` (sim/urdf_model.h LoadUrdf), read on the
  /// first request; its meshes come from this Assets too. Throws FileError.
  std::shared_ptr<const UrdfModel> LoadUrdf(const std::string& path);
  /// The mesh at `path` scaled per axis (sim/mesh.h LoadMesh); the file is
  /// read on the first request for `path`, whatever the scale. Throws FileError.
  /// `limits.allowed_roots` is checked on every request (the files a mesh
  /// refers to, such as glTF buffers, on its first).
  std::shared_ptr<const TriangleMesh> LoadMesh(const std::string& path, const Eigen::Vector3d& scale,
                                               const Diagnostic& referenced_from, const MeshLimits& limits = {});
  /// Loads every URDF and mesh that `def` refers to (obstacles, UGVs, UAVs).
  void LoadWorld(const WorldDef& def);
  /// Loads the meshes of the obstacles of `def`.
  void LoadObstacles(const WorldDef& def);

  /// A URDF already loaded, or null.
  std::shared_ptr<const UrdfModel> FindUrdf(const std::string& path) const;
  /// A mesh already loaded at this scale, or null.
  std::shared_ptr<const TriangleMesh> FindMesh(const std::string& path, const Eigen::Vector3d& scale) const;
  /// As FindUrdf / FindMesh, but throws SimError naming `who` when missing.
  const UrdfModel& Urdf(const std::string& path, const std::string& who) const;
  std::shared_ptr<const TriangleMesh> Mesh(const std::string& path, const Eigen::Vector3d& scale,
                                           const std::string& who) const;

 private:
  using MeshKey = std::tuple<std::string, double, double, double>;
  std::map<std::string, std::shared_ptr<const UrdfModel>> urdfs_;
  std::map<std::string, std::shared_ptr<const TriangleMesh>> raw_meshes_;
  std::map<MeshKey, std::shared_ptr<const TriangleMesh>> meshes_;
};

/// How many times each model file (URDF, mesh) has been read by this
/// process, by path. For tests of the read-once rule.
std::map<std::string, int> ModelFileReads();
/// Sets every count of ModelFileReads to zero.
void ResetModelFileReads();

}  // namespace mrsim::sim
