#include "sim/internal/gltf_check.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace mrsim::sim::internal {

namespace {

using nlohmann::json;

struct Broken : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void Bad(const std::string& where, const std::string& what) { throw Broken(where + ": " + what); }

// Depth of nested arrays and objects, outside strings; stops counting once
// beyond `limit` (nlohmann's parser is iterative, but its value tree is not a
// place for a million levels).
bool DepthWithin(const std::string& text, size_t begin, size_t end, int limit) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (size_t i = begin; i < end; ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') {
      if (++depth > limit) return false;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return true;
}

// An integer-valued JSON number (glTF writes integers; some writers add ".0").
std::optional<long long> AsInteger(const json& v) {
  if (v.is_number_integer()) return v.get<long long>();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::abs(d) < 9e15) return static_cast<long long>(d);
  }
  return std::nullopt;
}

// Field `key` of object `obj` as an integer in [lo, hi]; `fallback` when
// absent (nullopt: required).
long long Int(const json& obj, const std::string& where, const char* key, long long lo, long long hi,
              std::optional<long long> fallback = std::nullopt) {
  const auto it = obj.find(key);
  if (it == obj.end()) {
    if (fallback) return *fallback;
    Bad(where, std::string(key) + " missing (expected an integer)");
  }
  const auto v = AsInteger(*it);
  if (!v) Bad(where, std::string(key) + " is not an integer");
  if (*v < lo || *v > hi)
    Bad(where, std::string(key) + " = " + std::to_string(*v) + " out of range (expected " + std::to_string(lo) +
                   " to " + std::to_string(hi) + ")");
  return *v;
}

// Array field `key` of the root (absent: empty); every element an object.
const json& Objects(const json& root, const char* key) {
  static const json kEmpty = json::array();
  const auto it = root.find(key);
  if (it == root.end()) return kEmpty;
  if (!it->is_array()) Bad(key, "is not an array");
  for (size_t i = 0; i < it->size(); ++i)
    if (!(*it)[i].is_object()) Bad(std::string(key) + "[" + std::to_string(i) + "]", "is not an object");
  return *it;
}

std::string At(const char* array, size_t i) { return std::string(array) + "[" + std::to_string(i) + "]"; }

int ComponentBytes(long long component_type) {
  switch (component_type) {
    case 5120:  // BYTE
    case 5121:  // UNSIGNED_BYTE
      return 1;
    case 5122:  // SHORT
    case 5123:  // UNSIGNED_SHORT
      return 2;
    case 5125:  // UNSIGNED_INT
    case 5126:  // FLOAT
      return 4;
    default:
      return 0;
  }
}

int ComponentCount(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

long long ComponentType(const json& obj, const std::string& where) {
  const auto it = obj.find("componentType");
  const auto v = it == obj.end() ? std::nullopt : AsInteger(*it);
  if (!v || ComponentBytes(*v) == 0)
    Bad(where, std::string("componentType ") + (it == obj.end() ? "missing" : "invalid") +
                   " (expected 5120, 5121, 5122, 5123, 5125 or 5126)");
  return *v;
}

// Bytes a base64 data URI's payload decodes to (an upper bound's exact value
// for well-formed payloads); nullopt when the URI is not base64 data.
std::optional<long long> DataUriBytes(const std::string& uri) {
  if (uri.rfind("data:", 0) != 0) return std::nullopt;
  const auto comma = uri.find(',');
  if (comma == std::string::npos || uri.rfind(";base64", comma) == std::string::npos) return std::nullopt;
  long long n = static_cast<long long>(uri.size() - comma - 1);
  long long pad = 0;
  for (size_t i = uri.size(); i > comma + 1 && uri[i - 1] == '='; --i) ++pad;
  return (n / 4) * 3 - pad + (n % 4 == 0 ? 0 : (n % 4) - 1);
}

struct View {
  long long length;
  long long stride;  // 0: tightly packed
};

std::vector<long long> CheckBuffers(const json& root, const std::string& path, long long glb_bin_bytes,
                                    const GltfLimits& limits) {
  const json& buffers = Objects(root, "buffers");
  std::vector<long long> sizes;
  for (size_t i = 0; i < buffers.size(); ++i) {
    const std::string where = At("buffers", i);
    const json& b = buffers[i];
    const long long n = Int(b, where, "byteLength", 1, limits.max_buffer_bytes);
    const auto uri = b.find("uri");
    if (uri == b.end()) {
      if (i != 0 || glb_bin_bytes < 0) Bad(where, "no uri (only a .glb file's first buffer may omit it)");
      if (n > glb_bin_bytes)
        Bad(where, "byteLength " + std::to_string(n) + " exceeds the BIN chunk's " + std::to_string(glb_bin_bytes) +
                       " bytes");
    } else {
      if (!uri->is_string()) Bad(where, "uri is not a string");
      const std::string u = uri->get<std::string>();
      if (const auto data = DataUriBytes(u)) {
        if (n > *data) Bad(where, "byteLength " + std::to_string(n) + " exceeds its data URI's " + std::to_string(*data) + " bytes");
      } else if (u.find(':') == std::string::npos && u.find('%') == std::string::npos) {
        // A plain relative file name: its size must cover byteLength. (Where
        // the file may be is the importer's file system's business.)
        std::error_code ec;
        const auto file = std::filesystem::path(path).parent_path() / u;
        if (std::filesystem::is_regular_file(file, ec)) {
          const auto size = static_cast<long long>(std::filesystem::file_size(file, ec));
          if (!ec && n > size)
            Bad(where, "byteLength " + std::to_string(n) + " exceeds the file's " + std::to_string(size) + " bytes");
        }
      }
    }
    sizes.push_back(n);
  }
  return sizes;
}

std::vector<View> CheckBufferViews(const json& root, const std::vector<long long>& buffers) {
  const json& views = Objects(root, "bufferViews");
  std::vector<View> out;
  for (size_t i = 0; i < views.size(); ++i) {
    const std::string where = At("bufferViews", i);
    const json& v = views[i];
    const long long buffer = Int(v, where, "buffer", 0, static_cast<long long>(buffers.size()) - 1);
    const long long offset = Int(v, where, "byteOffset", 0, buffers[buffer], 0);
    const long long length = Int(v, where, "byteLength", 1, buffers[buffer]);
    if (offset + length > buffers[buffer])
      Bad(where, "byteOffset + byteLength = " + std::to_string(offset + length) + " exceeds buffers[" +
                     std::to_string(buffer) + "].byteLength " + std::to_string(buffers[buffer]));
    const long long stride = Int(v, where, "byteStride", 4, 252, 0);
    if (stride % 4 != 0) Bad(where, "byteStride must be a multiple of 4");
    out.push_back({length, stride});
  }
  return out;
}

// Checks that `count` elements of `element_bytes` starting at `offset` fit in
// the view.
void FitsView(const std::string& where, const View& view, long long offset, long long count, long long element_bytes) {
  const long long stride = view.stride > 0 ? view.stride : element_bytes;
  if (view.stride > 0 && view.stride < element_bytes)
    Bad(where, "the bufferView's byteStride is smaller than one element (" + std::to_string(element_bytes) + " bytes)");
  const long long end = offset + stride * (count - 1) + element_bytes;
  if (end > view.length)
    Bad(where, std::to_string(count) + " elements of " + std::to_string(element_bytes) + " bytes from byteOffset " +
                   std::to_string(offset) + " need " + std::to_string(end) + " bytes; the bufferView has " +
                   std::to_string(view.length));
}

size_t CheckAccessors(const json& root, const std::vector<View>& views, const GltfLimits& limits) {
  const json& accessors = Objects(root, "accessors");
  long long total = 0;
  const long long last_view = static_cast<long long>(views.size()) - 1;
  for (size_t i = 0; i < accessors.size(); ++i) {
    const std::string where = At("accessors", i);
    const json& a = accessors[i];
    const long long component = ComponentType(a, where);
    const auto type = a.find("type");
    const int components = type != a.end() && type->is_string() ? ComponentCount(type->get<std::string>()) : 0;
    if (components == 0) Bad(where, "type missing or invalid (expected SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4)");
    const long long count = Int(a, where, "count", 1, limits.max_elements);
    total += count;
    if (total > limits.max_elements)
      Bad(where, "the accessors' counts add up to more than " + std::to_string(limits.max_elements));
    const long long element = ComponentBytes(component) * components;
    if (a.contains("bufferView")) {
      const long long view = Int(a, where, "bufferView", 0, last_view);
      const long long offset = Int(a, where, "byteOffset", 0, views[view].length, 0);
      if (offset % ComponentBytes(component) != 0) Bad(where, "byteOffset is not a multiple of the component size");
      FitsView(where, views[view], offset, count, element);
    } else if (a.contains("byteOffset")) {
      Bad(where, "byteOffset without a bufferView");
    }
    if (const auto sparse = a.find("sparse"); sparse != a.end()) {
      const std::string sw = where + ".sparse";
      if (!sparse->is_object()) Bad(sw, "is not an object");
      const long long n = Int(*sparse, sw, "count", 1, count);
      for (const char* part : {"indices", "values"}) {
        const std::string pw = sw + "." + part;
        const auto p = sparse->find(part);
        if (p == sparse->end() || !p->is_object()) Bad(pw, "missing or not an object");
        const long long view = Int(*p, pw, "bufferView", 0, last_view);
        const long long offset = Int(*p, pw, "byteOffset", 0, views[view].length, 0);
        long long bytes = element;
        if (std::strcmp(part, "indices") == 0) {
          const long long ct = ComponentType(*p, pw);
          if (ct != 5121 && ct != 5123 && ct != 5125) Bad(pw, "componentType must be 5121, 5123 or 5125");
          bytes = ComponentBytes(ct);
        }
        FitsView(pw, {views[view].length, 0}, offset, n, bytes);
      }
    }
  }
  return accessors.size();
}

void CheckMeshesNodesScenes(const json& root, size_t accessors) {
  const long long last_accessor = static_cast<long long>(accessors) - 1;
  const json& meshes = Objects(root, "meshes");
  for (size_t i = 0; i < meshes.size(); ++i) {
    const std::string where = At("meshes", i);
    const auto prims = meshes[i].find("primitives");
    if (prims == meshes[i].end() || !prims->is_array() || prims->empty())
      Bad(where, "primitives missing or empty (expected an array of objects)");
    for (size_t k = 0; k < prims->size(); ++k) {
      const std::string pw = where + ".primitives[" + std::to_string(k) + "]";
      const json& p = (*prims)[k];
      if (!p.is_object()) Bad(pw, "is not an object");
      const auto attrs = p.find("attributes");
      if (attrs == p.end() || !attrs->is_object()) Bad(pw, "attributes missing (expected an object)");
      for (const auto& [name, value] : attrs->items()) {
        const auto v = AsInteger(value);
        if (!v || *v < 0 || *v > last_accessor) Bad(pw + ".attributes." + name, "is not an accessor index");
      }
      if (p.contains("indices")) Int(p, pw, "indices", 0, last_accessor);
      Int(p, pw, "mode", 0, 6, 4);
      if (const auto targets = p.find("targets"); targets != p.end()) {
        if (!targets->is_array()) Bad(pw, "targets is not an array");
        for (const auto& t : *targets) {
          if (!t.is_object()) Bad(pw, "a morph target is not an object");
          for (const auto& [name, value] : t.items()) {
            const auto v = AsInteger(value);
            if (!v || *v < 0 || *v > last_accessor) Bad(pw + ".targets." + name, "is not an accessor index");
          }
        }
      }
    }
  }
  // Nodes form a forest: each child index valid, no node with two parents, no
  // cycle (assimp follows children recursively).
  const json& nodes = Objects(root, "nodes");
  const long long last_node = static_cast<long long>(nodes.size()) - 1;
  std::vector<int> parents(nodes.size(), -1);
  for (size_t i = 0; i < nodes.size(); ++i) {
    const std::string where = At("nodes", i);
    const json& n = nodes[i];
    if (n.contains("mesh")) Int(n, where, "mesh", 0, static_cast<long long>(meshes.size()) - 1);
    const auto children = n.find("children");
    if (children == n.end()) continue;
    if (!children->is_array()) Bad(where, "children is not an array");
    for (const auto& c : *children) {
      const auto v = AsInteger(c);
      if (!v || *v < 0 || *v > last_node) Bad(where, "children holds an invalid node index");
      if (*v == static_cast<long long>(i) || parents[*v] != -1)
        Bad(where, "nodes[" + std::to_string(*v) + "] has more than one parent or is its own child");
      parents[*v] = static_cast<int>(i);
    }
  }
  for (size_t i = 0; i < nodes.size(); ++i) {  // Walking up from any node must end.
    size_t steps = 0;
    for (int p = parents[i]; p != -1; p = parents[p])
      if (++steps > nodes.size()) Bad(At("nodes", i), "is part of a cycle of children");
  }
  const json& scenes = Objects(root, "scenes");
  for (size_t i = 0; i < scenes.size(); ++i) {
    const auto sn = scenes[i].find("nodes");
    if (sn == scenes[i].end()) continue;
    if (!sn->is_array()) Bad(At("scenes", i), "nodes is not an array");
    for (const auto& c : *sn) {
      const auto v = AsInteger(c);
      if (!v || *v < 0 || *v > last_node) Bad(At("scenes", i), "nodes holds an invalid node index");
    }
  }
  if (root.contains("scene")) Int(root, "scene", "scene", 0, static_cast<long long>(scenes.size()) - 1);
}

std::uint32_t Le32(const std::string& b, size_t at) {
  std::uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<size_t>(k)]);
  return v;
}

}  // namespace

std::string CheckGltf(const std::string& path, const std::string& bytes, const GltfLimits& limits) {
  try {
    size_t json_begin = 0, json_end = bytes.size();
    long long bin_bytes = -1;  // -1: not a .glb
    if (bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0) {
      if (bytes.size() < 20) Bad("GLB header", "shorter than 20 bytes");
      if (Le32(bytes, 4) != 2) Bad("GLB header", "version " + std::to_string(Le32(bytes, 4)) + " (expected 2)");
      const std::uint64_t total = Le32(bytes, 8);
      if (total > bytes.size())
        Bad("GLB header", "length " + std::to_string(total) + " exceeds the file's " + std::to_string(bytes.size()) + " bytes");
      const std::uint64_t json_len = Le32(bytes, 12);
      if (Le32(bytes, 16) != 0x4E4F534Au) Bad("GLB chunk 0", "is not the JSON chunk");
      if (20 + json_len > total) Bad("GLB chunk 0", "length " + std::to_string(json_len) + " runs past the end of the file");
      json_begin = 20;
      json_end = 20 + json_len;
      const std::uint64_t bin_at = (json_end + 3) / 4 * 4;  // Chunks start 4-byte aligned.
      if (bin_at + 8 <= total) {
        const std::uint64_t bin_len = Le32(bytes, bin_at);
        if (Le32(bytes, bin_at + 4) == 0x004E4942u) {
          if (bin_at + 8 + bin_len > total)
            Bad("GLB chunk 1", "length " + std::to_string(bin_len) + " runs past the end of the file");
          bin_bytes = static_cast<long long>(bin_len);
        }
      }
      if (bin_bytes < 0) bin_bytes = 0;
    }
    if (!DepthWithin(bytes, json_begin, json_end, limits.max_json_depth))
      Bad("JSON", "nested deeper than " + std::to_string(limits.max_json_depth) + " levels");
    const json root = json::parse(bytes.begin() + static_cast<std::ptrdiff_t>(json_begin),
                                  bytes.begin() + static_cast<std::ptrdiff_t>(json_end), nullptr, false);
    if (root.is_discarded()) Bad("JSON", "not valid JSON");
    if (!root.is_object()) Bad("JSON", "the top level is not an object");
    const auto buffers = CheckBuffers(root, path, bin_bytes, limits);
    const auto views = CheckBufferViews(root, buffers);
    const size_t accessors = CheckAccessors(root, views, limits);
    CheckMeshesNodesScenes(root, accessors);
  } catch (const Broken& e) {
    return e.what();
  } catch (const json::exception& e) {
    return std::string("JSON: ") + e.what();
  }
  return {};
}

}  // namespace mrsim::sim::internal
