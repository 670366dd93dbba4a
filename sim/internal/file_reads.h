#pragma once
// Private to sim/: counts the reads of model files (URDFs, meshes) per path,
// for the test that each file is read once per Model (sim/assets.h).
#include <string>

namespace mrsim::sim::internal {

/// Records one read of `path` (thread-safe).
void CountModelFileRead(const std::string& path);

}  // namespace mrsim::sim::internal
