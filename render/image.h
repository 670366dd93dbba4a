#pragma once
/// @file
/// RGB images (8 bits per channel, rows top-down) and PNG output.

#include <cstdint>
#include <string>
#include <vector>

namespace mrsim::render {

/// An 8-bit RGB image; row 0 is the top row, pixel (x, y) starts at
/// rgb[3 * (y * width + x)].
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  Image() = default;
  /// A width x height image filled with black. Throws RenderError unless
  /// 1 <= width, height <= 16384.
  Image(int width, int height);

  std::uint8_t* pixel(int x, int y) { return rgb.data() + 3 * (static_cast<size_t>(y) * width + x); }
  const std::uint8_t* pixel(int x, int y) const {
    return rgb.data() + 3 * (static_cast<size_t>(y) * width + x);
  }
  friend bool operator==(const Image&, const Image&) = default;
};

/// The PNG file (8-bit RGB, non-interlaced) of `image`. Throws RenderError
/// on an empty or inconsistent image.
std::string EncodePng(const Image& image);

/// Writes EncodePng(image) to `path` atomically (temporary file in the same
/// directory, then rename): a failed write leaves no partial file. Throws
/// RenderError naming the path.
void WritePng(const Image& image, const std::string& path);

}  // namespace mrsim::render
