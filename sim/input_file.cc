#include "sim/input_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <system_error>

#include "sim/error.h"

namespace mrsim::sim {

std::string SizeText(std::size_t bytes) {
  if (bytes >= (std::size_t{1} << 20) && bytes % (std::size_t{1} << 20) == 0)
    return std::to_string(bytes >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

std::string ReadInputFile(const std::string& path, std::size_t max_bytes, std::string_view kind) {
  namespace fs = std::filesystem;
  const std::string what(kind);
  auto fail = [&](const std::string& msg) -> std::string { throw FileError({{path, 0, "", what + " " + msg}}); };
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return fail("not found");
  if (fs::is_directory(st)) return fail("is a directory, expected a file");
  // Devices, pipes and sockets may never end (/dev/zero) or never answer
  // (/dev/stdin, a FIFO nobody writes): only regular files are read.
  if (!fs::is_regular_file(st)) return fail("is not a regular file (a device, pipe or socket)");
  const auto size = fs::file_size(path, ec);
  if (!ec && size > max_bytes) return fail("larger than " + SizeText(max_bytes) + " (" + std::to_string(size) + " bytes)");
  // Read in chunks and stop past the limit: the file may grow meanwhile.
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) return fail(std::string("cannot be opened: ") + std::strerror(errno));
  std::string out;
  char buf[1 << 16];
  while (true) {
    const std::size_t n = std::fread(buf, 1, sizeof buf, f.get());
    if (n > 0) {
      if (out.size() + n > max_bytes) return fail("larger than " + SizeText(max_bytes));
      out.append(buf, n);
    }
    if (n < sizeof buf) {
      if (std::ferror(f.get())) return fail("cannot be read");
      break;
    }
  }
  return out;
}

}  // namespace mrsim::sim
