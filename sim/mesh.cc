#include "sim/mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "sim/internal/file_reads.h"

namespace mrsim::sim {

namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

[[noreturn]] void Fail(const Diagnostic& where, const std::string& path, const std::string& msg) {
  Diagnostic d = where;
  d.message = "mesh \"" + path + "\": " + msg;
  throw FileError({d});
}

}  // namespace

bool IsSupportedMeshFile(const std::string& path) {
  const std::string ext = Lower(std::filesystem::path(path).extension().string());
  return ext == ".obj" || ext == ".stl" || ext == ".gltf" || ext == ".glb";
}

TriangleMesh ReadMesh(const std::string& path, const Diagnostic& where, const MeshLimits& limits) {
  if (!IsSupportedMeshFile(path)) Fail(where, path, "unsupported format (expected .obj, .stl, .gltf or .glb)");
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) Fail(where, path, "file not found");
  if (!std::filesystem::is_regular_file(status)) Fail(where, path, "not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) Fail(where, path, "cannot read file size");
  if (size == 0) Fail(where, path, "empty file");
  if (static_cast<long long>(size) > limits.max_file_bytes)
    Fail(where, path, "file larger than " + std::to_string(limits.max_file_bytes) + " bytes");

  internal::CountModelFileRead(path);
  Assimp::Importer importer;
  // Drop point and line primitives after triangulation; keep only triangles.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType |
                         aiProcess_PreTransformVertices | aiProcess_ValidateDataStructure |
                         aiProcess_FindInvalidData;
  const aiScene* scene = importer.ReadFile(path, flags);
  if (scene == nullptr) {
    std::string why = importer.GetErrorString();
    if (why.size() > 200) why.resize(200);
    Fail(where, path, "cannot be read (" + (why.empty() ? std::string("assimp error") : why) + ")");
  }
  if (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) Fail(where, path, "incomplete scene");
  if (scene->mNumMeshes == 0 || scene->mMeshes == nullptr) Fail(where, path, "contains no mesh");

  TriangleMesh out;
  long long nv = 0, nt = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (mesh == nullptr || mesh->mVertices == nullptr) Fail(where, path, "mesh without vertices");
    nv += mesh->mNumVertices;
    nt += mesh->mNumFaces;
  }
  if (nv > limits.max_vertices || nt > limits.max_triangles) Fail(where, path, "too many vertices or faces");
  out.vertices.reserve(static_cast<size_t>(nv));
  out.triangles.reserve(static_cast<size_t>(nt));
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
      const aiVector3D& v = mesh->mVertices[i];
      const Eigen::Vector3d p(v.x, v.y, v.z);
      if (!p.allFinite()) Fail(where, path, "vertex " + std::to_string(i) + " is not finite or beyond 1e6 m");
      out.vertices.push_back(p);
    }
    if (mesh->mNumFaces > 0 && mesh->mFaces == nullptr) Fail(where, path, "faces missing");
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3 || face.mIndices == nullptr) continue;  // Not a triangle.
      std::array<int, 3> t{};
      for (int k = 0; k < 3; ++k) {
        if (face.mIndices[k] >= mesh->mNumVertices) Fail(where, path, "face index out of range");
        t[k] = base + static_cast<int>(face.mIndices[k]);
      }
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // Degenerate.
      out.triangles.push_back(t);
    }
  }
  if (out.triangles.empty()) Fail(where, path, "contains no triangles");
  return out;
}

TriangleMesh ScaleMesh(const TriangleMesh& raw, const Eigen::Vector3d& scale, const std::string& path,
                       const Diagnostic& where) {
  if (!scale.allFinite() || (scale.array() <= 0).any()) Fail(where, path, "scale must be 3 positive numbers");
  TriangleMesh out;
  out.vertices.reserve(raw.vertices.size());
  for (size_t i = 0; i < raw.vertices.size(); ++i) {
    const Eigen::Vector3d p = raw.vertices[i].cwiseProduct(scale);
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > 1e6)
      Fail(where, path, "vertex " + std::to_string(i) + " is not finite or beyond 1e6 m");
    out.vertices.push_back(p);
  }
  out.triangles = raw.triangles;
  out.bounds.setEmpty();
  for (const auto& p : out.vertices) out.bounds.extend(p);
  if ((out.bounds.sizes().array() <= 0).all()) Fail(where, path, "all vertices coincide");
  return out;
}

TriangleMesh LoadMesh(const std::string& path, const Eigen::Vector3d& scale, const Diagnostic& where,
                      const MeshLimits& limits) {
  if (!IsSupportedMeshFile(path)) Fail(where, path, "unsupported format (expected .obj, .stl, .gltf or .glb)");
  if (!scale.allFinite() || (scale.array() <= 0).any()) Fail(where, path, "scale must be 3 positive numbers");
  return ScaleMesh(ReadMesh(path, where, limits), scale, path, where);
}

std::string ToObj(const TriangleMesh& mesh) {
  std::string s;
  char buf[128];
  for (const auto& v : mesh.vertices) {
    std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g\n", v.x(), v.y(), v.z());
    s += buf;
  }
  for (const auto& t : mesh.triangles) {
    std::snprintf(buf, sizeof buf, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
    s += buf;
  }
  return s;
}

}  // namespace mrsim::sim
