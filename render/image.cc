#include "render/image.h"

#include <zlib.h>

#include <cstdlib>
#include <cstring>

#include "render/error.h"
#include "sim/error.h"
#include "sim/world_file.h"

namespace mrsim::render {

namespace {

constexpr int kMaxSide = 16384;

void PutU32(std::string& s, std::uint32_t v) {
  s.push_back(static_cast<char>(v >> 24));
  s.push_back(static_cast<char>(v >> 16));
  s.push_back(static_cast<char>(v >> 8));
  s.push_back(static_cast<char>(v));
}

void PutChunk(std::string& png, const char type[4], const std::string& data) {
  PutU32(png, static_cast<std::uint32_t>(data.size()));
  const size_t start = png.size();
  png.append(type, 4);
  png += data;
  const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(png.data() + start), static_cast<uInt>(png.size() - start));
  PutU32(png, static_cast<std::uint32_t>(crc));
}

}  // namespace

Image::Image(int w, int h) : width(w), height(h) {
  if (w < 1 || h < 1 || w > kMaxSide || h > kMaxSide)
    throw RenderError("Image: size " + std::to_string(w) + "x" + std::to_string(h) + " is outside 1..16384");
  rgb.assign(static_cast<size_t>(w) * h * 3, 0);
}

std::string EncodePng(const Image& image) {
  if (image.width < 1 || image.height < 1 || image.width > kMaxSide || image.height > kMaxSide ||
      image.rgb.size() != static_cast<size_t>(image.width) * image.height * 3)
    throw RenderError("EncodePng: inconsistent image " + std::to_string(image.width) + "x" +
                      std::to_string(image.height) + " with " + std::to_string(image.rgb.size()) + " bytes");
  const size_t row = static_cast<size_t>(image.width) * 3;
  // Filtered scanlines: per row the cheaper (sum of |byte|) of None, Sub, Up.
  std::vector<std::uint8_t> raw((row + 1) * image.height);
  std::vector<std::uint8_t> cand[3];
  for (auto& c : cand) c.resize(row);
  for (int y = 0; y < image.height; ++y) {
    const std::uint8_t* cur = image.rgb.data() + y * row;
    const std::uint8_t* prev = y > 0 ? cur - row : nullptr;
    long cost[3] = {0, 0, 0};
    for (size_t i = 0; i < row; ++i) {
      cand[0][i] = cur[i];
      cand[1][i] = static_cast<std::uint8_t>(cur[i] - (i >= 3 ? cur[i - 3] : 0));
      cand[2][i] = static_cast<std::uint8_t>(cur[i] - (prev ? prev[i] : 0));
      for (int f = 0; f < 3; ++f) cost[f] += std::abs(static_cast<int>(static_cast<std::int8_t>(cand[f][i])));
    }
    int best = 0;
    for (int f = 1; f < 3; ++f)
      if (cost[f] < cost[best]) best = f;
    std::uint8_t* out = raw.data() + y * (row + 1);
    out[0] = static_cast<std::uint8_t>(best);  // PNG filter types 0, 1, 2
    std::memcpy(out + 1, cand[best].data(), row);
  }
  uLongf zsize = compressBound(static_cast<uLong>(raw.size()));
  std::string z(zsize, '\0');
  if (compress2(reinterpret_cast<Bytef*>(z.data()), &zsize, raw.data(), static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw RenderError("EncodePng: zlib compress2 failed");
  z.resize(zsize);

  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  PutU32(ihdr, static_cast<std::uint32_t>(image.width));
  PutU32(ihdr, static_cast<std::uint32_t>(image.height));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bit, RGB, deflate, adaptive filters, no interlace
  PutChunk(png, "IHDR", ihdr);
  PutChunk(png, "IDAT", z);
  PutChunk(png, "IEND", "");
  return png;
}

void WritePng(const Image& image, const std::string& path) {
  const std::string png = EncodePng(image);
  try {
    sim::WriteFileAtomic(path, png);
  } catch (const sim::SimError& e) {
    throw RenderError(std::string("WritePng: ") + e.what());
  }
}

}  // namespace mrsim::render
