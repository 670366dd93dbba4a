#pragma once
/// @file
/// Reading untrusted input files with a size limit. A file larger than the
/// limit, a device that never ends (/dev/zero) or a directory is a FileError
/// with a clear message, never std::bad_alloc or a hang on a huge read.

#include <cstddef>
#include <string>
#include <string_view>

namespace mrsim::sim {

/// Largest world file read by the loader [bytes] (worlds/README.md).
inline constexpr std::size_t kMaxWorldFileBytes = std::size_t{64} << 20;
/// Largest URDF file [bytes].
inline constexpr std::size_t kMaxUrdfFileBytes = std::size_t{16} << 20;
/// Largest JSON input file (plan problem, CBBA instance, checkpoint) [bytes].
inline constexpr std::size_t kMaxJsonFileBytes = std::size_t{16} << 20;

/// Reads the whole of `path` when it holds at most `max_bytes` bytes.
/// `kind` names the file in messages ("world file", "URDF file").
/// Works for regular files, pipes and devices: it stops after max_bytes + 1
/// bytes. Throws FileError (`PATH: kind ...: message`) when the path does not
/// exist, is a directory, cannot be read or holds more than max_bytes.
std::string ReadInputFile(const std::string& path, std::size_t max_bytes, std::string_view kind);

/// "16 MiB" for 16 << 20, "1000 bytes" otherwise: a size for messages.
std::string SizeText(std::size_t bytes);

}  // namespace mrsim::sim
