#pragma once
/// @file
/// Structural checks of a glTF 2.0 file (.gltf text or .glb binary) before
/// assimp reads it. assimp trusts the JSON's sizes: an accessor without a
/// valid componentType or a buffer whose byteLength is damaged can make its
/// importer allocate gigabytes or read past a chunk. These checks follow the
/// glTF 2.0 specification's rules for buffers, buffer views, accessors,
/// meshes, nodes and scenes, and refuse the file with the first broken rule
/// (docs/worlds.md, "glTF structure").

#include <string>

namespace mrsim::sim::internal {

/// Limits of a glTF file's declared contents.
struct GltfLimits {
  long long max_buffer_bytes = 64LL << 20;  ///< Every buffer's byteLength.
  long long max_elements = 8'000'000;       ///< Sum of all accessors' counts.
  int max_json_depth = 64;                  ///< Nesting of JSON arrays and objects.
};

/// Checks `bytes`, the whole content of the file at `path` (a .gltf or .glb).
/// `path`'s folder resolves relative buffer URIs for their size check (the
/// caller confines the files themselves). Returns an empty string when the
/// file is consistent, else what is wrong, naming the element, e.g.
/// `accessors[0]: componentType missing (expected 5120, 5121, 5122, 5123, 5125 or 5126)`.
std::string CheckGltf(const std::string& path, const std::string& bytes, const GltfLimits& limits);

}  // namespace mrsim::sim::internal
