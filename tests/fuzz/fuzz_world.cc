// Fuzz target: the world-file loader (XML limits, every element, included
// URDFs and meshes, the semantic checks of sim/world_validate.h). Bad input
// must end in sim::FileError / SimError; anything else is a bug.
#include <cstdint>
#include <string>

#include "sim/error.h"
#include "sim/world_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    // As if the file were in worlds/: the seeds' ../models URIs resolve.
    mrsim::sim::ParseWorld(text, MRSIM_SOURCE_DIR "/worlds/fuzz_input.world");
  } catch (const mrsim::sim::SimError&) {
  }
  return 0;
}
