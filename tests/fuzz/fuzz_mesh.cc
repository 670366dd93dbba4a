// Fuzz target: mesh loading with assimp (OBJ, STL, glTF, GLB). The first
// byte picks the format, the rest is the file, written to a per-process
// temporary file (assimp reads files, and glTF buffers resolve beside it).
// Bad input must end in SimError.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "sim/error.h"
#include "sim/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* kExt[] = {".obj", ".stl", ".gltf", ".glb"};
  static const std::string dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("mrsim_fuzz_mesh_" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  const std::string path = dir + "/input" + kExt[data[0] % 4];
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
  } else {
    return 0;
  }
  try {
    mrsim::sim::LoadMesh(path, Eigen::Vector3d::Ones(), mrsim::sim::Diagnostic{"fuzz.world", 1, "<mesh><uri>", ""});
  } catch (const mrsim::sim::SimError&) {
  }
  std::remove(path.c_str());
  return 0;
}
