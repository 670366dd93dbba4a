#pragma once
/// @file
/// Reading untrusted input files with a size limit. A file larger than the
/// limit, a device (/dev/zero), a pipe or a directory is a FileError with a
/// clear message, never std::bad_alloc or a hang.

#include <cstddef>
#include <string>
#include <string_view>

namespace mrsim::sim {

/// Largest world file read by the loader [bytes] (docs/worlds.md).
inline constexpr std::size_t kMaxWorldFileBytes = std::size_t{64} << 20;
/// Largest URDF file [bytes].
inline constexpr std::size_t kMaxUrdfFileBytes = std::size_t{16} << 20;
/// Largest JSON input file (plan problem, CBBA instance, checkpoint) [bytes].
inline constexpr std::size_t kMaxJsonFileBytes = std::size_t{16} << 20;

/// Reads the whole of `path` when it is a regular file of at most
/// `max_bytes` bytes; `kind` names the file in messages ("world file", "URDF
/// file"). Reading stops after max_bytes + 1 bytes even if the file grows.
/// Throws FileError (`PATH: kind ...: message`) when the path does not exist,
/// is a directory, a device, a pipe or a socket (/dev/zero never ends,
/// /dev/stdin may never answer), cannot be read or holds more than max_bytes.
std::string ReadInputFile(const std::string& path, std::size_t max_bytes, std::string_view kind);

/// "16 MiB" for 16 << 20, "1000 bytes" otherwise: a size for messages.
std::string SizeText(std::size_t bytes);

}  // namespace mrsim::sim
