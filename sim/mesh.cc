#include "sim/mesh.h"

#include <mutex>
#include <assimp/DefaultIOSystem.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>

#include "sim/internal/file_reads.h"
#include "sim/internal/gltf_check.h"
#include "sim/parse.h"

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

namespace fs = std::filesystem;

fs::path Canonical(const std::string& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p.empty() ? std::string(".") : p, ec), ec);
  return ec ? fs::path() : c;
}

// assimp's file system for untrusted meshes: the default one, restricted to
// the allowed folders and to regular files of bounded size. The first refused
// path is kept for the error message.
class RootedIOSystem : public Assimp::DefaultIOSystem {
 public:
  RootedIOSystem(std::vector<std::string> roots, long long max_bytes) : roots_(std::move(roots)), max_bytes_(max_bytes) {}
  bool Exists(const char* file) const override { return Allowed(file) && DefaultIOSystem::Exists(file); }
  Assimp::IOStream* Open(const char* file, const char* mode = "rb") override {
    if (std::string(mode ? mode : "").find_first_of("wa+") != std::string::npos) return Refuse(file, "opened for writing");
    if (!Allowed(file)) return Refuse(file, "outside the allowed folders (the world's folder tree, the models folder)");
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) return Refuse(file, "not a regular file");
    const auto size = fs::file_size(file, ec);
    if (ec || static_cast<long long>(size) > max_bytes_) return Refuse(file, "larger than " + std::to_string(max_bytes_) + " bytes");
    return DefaultIOSystem::Open(file, mode);
  }
  const std::string& refused() const { return refused_; }

 private:
  bool Allowed(const char* file) const { return file && IsInsideRoots(file, roots_); }
  Assimp::IOStream* Refuse(const char* file, const std::string& why) {
    if (refused_.empty()) {  // Appended: GCC 12 warns falsely (-Wrestrict) on "\"" + temporary.
      std::string r(1, '"');
      r.append(Excerpt(file ? file : "", 200)).append("\" is ").append(why);
      refused_ = std::move(r);
    }
    return nullptr;
  }
  std::vector<std::string> roots_;
  long long max_bytes_;
  std::string refused_;
};

// assimp's glTF importer trusts the file's declared sizes; a damaged
// accessor or buffer length can make it allocate gigabytes. glTF and GLB
// files (by extension or by the GLB magic) are checked first.
void CheckGltfStructure(const std::string& path, const std::string& ext, const Diagnostic& where,
                        const MeshLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  const bool glb_magic = in.gcount() == 4 && std::string(magic, 4) == "glTF";
  if (ext != ".gltf" && ext != ".glb" && !glb_magic) return;
  in.seekg(0);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  internal::GltfLimits gl;
  gl.max_buffer_bytes = limits.max_file_bytes;
  gl.max_elements = 4 * std::max(limits.max_vertices, limits.max_triangles * 3);
  const std::string why = internal::CheckGltf(path, bytes, gl);
  if (!why.empty()) Fail(where, path, "invalid glTF: " + Excerpt(why, 300));
}

}  // namespace

namespace {
std::mutex& ModelsDirMutex() {
  static std::mutex m;
  return m;
}
std::string& ModelsDirOverride() {
  static std::string dir;
  return dir;
}
}  // namespace

void SetModelsDir(const std::string& dir) {
  const std::lock_guard<std::mutex> lock(ModelsDirMutex());
  ModelsDirOverride() = dir;
}

std::string ModelsDir() {
  const char* env = std::getenv("MRSIM_MODELS_DIR");
  if (env && *env) return env;
  {
    const std::lock_guard<std::mutex> lock(ModelsDirMutex());
    if (!ModelsDirOverride().empty()) return ModelsDirOverride();
  }
  return MRSIM_MODELS_DIR;
}

bool IsInsideRoots(const std::string& path, const std::vector<std::string>& roots) {
  const fs::path p = Canonical(path);
  if (p.empty()) return false;
  for (const auto& r : roots) {
    const fs::path root = Canonical(r);
    if (root.empty()) continue;
    auto pi = p.begin();
    bool inside = true;
    for (auto ri = root.begin(); ri != root.end(); ++ri, ++pi) {
      if (ri->empty()) continue;  // A trailing separator.
      if (pi == p.end() || *pi != *ri) {
        inside = false;
        break;
      }
    }
    if (inside) return true;
  }
  return false;
}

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

  std::vector<std::string> roots = limits.allowed_roots;
  if (roots.empty()) roots = {fs::path(path).parent_path().string(), ModelsDir()};
  if (!IsInsideRoots(path, roots))
    Fail(where, path, "outside the allowed folders (the world's folder tree, the models folder)");

  internal::CountModelFileRead(path);
  CheckGltfStructure(path, Lower(fs::path(path).extension().string()), where, limits);
  Assimp::Importer importer;
  auto* io = new RootedIOSystem(roots, limits.max_file_bytes);
  importer.SetIOHandler(io);  // The importer owns and deletes it.
  // Drop point and line primitives after triangulation; keep only triangles.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType |
                         aiProcess_PreTransformVertices | aiProcess_ValidateDataStructure |
                         aiProcess_FindInvalidData;
  const aiScene* scene = importer.ReadFile(path, flags);
  if (!io->refused().empty()) Fail(where, path, "refers to " + io->refused());
  if (scene == nullptr) {
    std::string why = importer.GetErrorString();
    why = Excerpt(why, 200);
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
