// Fuzz target: URDF loading (tinyxml2 pre-check, urdfdom, the model checks,
// the differential-drive extraction). Bad input must end in SimError.
#include <cstdint>
#include <string>

#include "sim/error.h"
#include "sim/urdf_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const mrsim::sim::UrdfModel m = mrsim::sim::ParseUrdf(text, MRSIM_SOURCE_DIR "/models/fuzz_input.urdf");
    mrsim::sim::ExtractDiffDrive(m);
  } catch (const mrsim::sim::SimError&) {
  }
  return 0;
}
