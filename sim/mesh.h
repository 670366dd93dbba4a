#pragma once
/// @file
/// Triangle meshes read with assimp. Mesh files are untrusted input (assimp
/// has a long record of heap overflows on malformed OBJ / glTF): only OBJ,
/// STL and glTF 2 are accepted, the file size and element counts are capped,
/// assimp validates the data structure and flags invalid data, and every
/// vertex and index is checked before the mesh leaves this module.

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "sim/error.h"

namespace mrsim::sim {

/// An indexed triangle mesh in its file's frame, scaled [m].
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;  ///< Indices into vertices, all valid.
  Eigen::AlignedBox3d bounds;                 ///< Axis-aligned bounds of the vertices.
};

/// Limits applied to every mesh file.
struct MeshLimits {
  long long max_file_bytes = 64LL << 20;  ///< The mesh and every file it references (glTF buffers, OBJ materials).
  long long max_vertices = 2'000'000;
  long long max_triangles = 2'000'000;
  /// Folders the mesh and every file it references must lie in (after
  /// resolving `..` and symbolic links). Empty: the mesh file's own folder
  /// and ModelsDir().
  std::vector<std::string> allowed_roots;
};

/// The models folder (URDFs, meshes): $MRSIM_MODELS_DIR when set, else the
/// folder given to SetModelsDir, else the repository's models/ folder.
std::string ModelsDir();
/// Where this program's models are (an installed mrsim: P/share/mrsim/models);
/// world files may use robot models and meshes from there. Empty: unset.
void SetModelsDir(const std::string& dir);

/// True if `path` lies inside one of `roots` after resolving `.`, `..` and
/// symbolic links (a root counts as inside itself).
bool IsInsideRoots(const std::string& path, const std::vector<std::string>& roots);

/// Loads `path` (.obj, .stl, .gltf, .glb), applies `scale` per axis.
/// `referenced_from` (file and line of the element naming the mesh) is where
/// problems are reported. Every file assimp opens (the mesh, glTF buffers,
/// OBJ material libraries) goes through a file system that refuses paths
/// outside `limits.allowed_roots` and files beyond max_file_bytes. Throws
/// FileError when the file is missing, outside the allowed folders, too
/// large, of another format, unreadable, incomplete, refers to a file outside
/// the allowed folders, holds non-finite or out-of-range data, or has no
/// triangles.
TriangleMesh LoadMesh(const std::string& path, const Eigen::Vector3d& scale,
                      const Diagnostic& referenced_from, const MeshLimits& limits = {});

/// Reads `path` unscaled: the checks of LoadMesh that do not depend on the
/// scale. Each call reads the file (sim/assets.h reads each file once).
TriangleMesh ReadMesh(const std::string& path, const Diagnostic& referenced_from, const MeshLimits& limits = {});

/// `raw` (from ReadMesh of `path`) scaled per axis, with LoadMesh's checks
/// of the scaled vertices; `path` and `referenced_from` name it in errors.
TriangleMesh ScaleMesh(const TriangleMesh& raw, const Eigen::Vector3d& scale, const std::string& path,
                       const Diagnostic& referenced_from);

/// True if the extension of `path` is one LoadMesh accepts (case-insensitive).
bool IsSupportedMeshFile(const std::string& path);

/// Writes `mesh` as a Wavefront OBJ text (vertices with 17 significant digits).
std::string ToObj(const TriangleMesh& mesh);

}  // namespace mrsim::sim
