#include "render/image.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "render/error.h"
#include "test_util.h"

namespace mrsim::render {
namespace {

namespace fs = std::filesystem;

Image Pattern(int w, int h) {
  Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = im.pixel(x, y);
      p[0] = static_cast<std::uint8_t>(x * 255 / std::max(1, w - 1));
      p[1] = static_cast<std::uint8_t>(y * 255 / std::max(1, h - 1));
      p[2] = static_cast<std::uint8_t>((x * 7 + y * 13) & 0xff);
    }
  return im;
}

TEST(Image, PngHasSignatureAndExactSize) {
  const std::string png = EncodePng(Pattern(37, 5));
  ASSERT_GT(png.size(), 33u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  auto u32 = [&](size_t at) {
    return (static_cast<unsigned>(static_cast<unsigned char>(png[at])) << 24) |
           (static_cast<unsigned>(static_cast<unsigned char>(png[at + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(png[at + 2])) << 8) |
           static_cast<unsigned>(static_cast<unsigned char>(png[at + 3]));
  };
  EXPECT_EQ(u32(16), 37u);
  EXPECT_EQ(u32(20), 5u);
  EXPECT_EQ(png.substr(png.size() - 8, 4), "IEND");
}

// An independent decoder (ffmpeg's) reads back exactly the pixels written,
// top row first.
TEST(Image, FfmpegDecodesTheSamePixels) {
  if (!testing::HaveProgram("ffmpeg")) GTEST_SKIP() << "ffmpeg not installed";
  const Image im = Pattern(61, 17);
  const std::string path = ::testing::TempDir() + "/mrsim_image_test.png";
  WritePng(im, path);
  int status = 0;
  const std::string raw =
      testing::RunCommand("ffmpeg -v error -i " + path + " -f rawvideo -pix_fmt rgb24 - 2>/dev/null", &status);
  ASSERT_EQ(status, 0);
  ASSERT_EQ(raw.size(), im.rgb.size());
  EXPECT_EQ(0, std::memcmp(raw.data(), im.rgb.data(), raw.size()));
  fs::remove(path);
}

TEST(Image, WritePngToAMissingDirectoryFailsAndLeavesNothing) {
  const std::string dir = ::testing::TempDir() + "/mrsim_no_such_dir";
  fs::remove_all(dir);
  EXPECT_THROW(WritePng(Pattern(4, 4), dir + "/x.png"), RenderError);
  EXPECT_FALSE(fs::exists(dir));
}

TEST(Image, RejectsBadSizes) {
  EXPECT_THROW(Image(0, 3), RenderError);
  EXPECT_THROW(Image(3, 20000), RenderError);
  Image broken = Pattern(4, 4);
  broken.rgb.pop_back();
  EXPECT_THROW(EncodePng(broken), RenderError);
}

}  // namespace
}  // namespace mrsim::render
