// `mrsim world render` end to end (experiments/cli_render.cc).
#include "experiments/cli.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_util.h"

namespace mrsim::experiments {
namespace {

namespace fs = std::filesystem;

std::string Mrsim(const std::string& args, int* status) {
  return render::testing::RunCommand(std::string(MRSIM_BINARY_DIR) + "/mrsim " + args + " 2>&1", status);
}

// Width and height from the PNG's IHDR chunk.
std::pair<unsigned, unsigned> PngSize(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[24] = {};
  in.read(reinterpret_cast<char*>(h), 24);
  auto u32 = [&](int at) { return (unsigned{h[at]} << 24) | (unsigned{h[at + 1]} << 16) | (unsigned{h[at + 2]} << 8) | h[at + 3]; };
  return {u32(16), u32(20)};
}

TEST(CliRender, WritesPngsOfTheRequestedSizeInBothViews) {
  const std::string world = MRSIM_SOURCE_DIR "/worlds/urban13.world";
  const std::string out = ::testing::TempDir() + "/mrsim_cli_render";
  fs::create_directories(out);
  int status = 0;
  std::string msg = Mrsim("world render " + world + " -o " + out + "/top.png --size 321x200", &status);
  ASSERT_EQ(status, 0) << msg;
  EXPECT_EQ(PngSize(out + "/top.png"), std::make_pair(321u, 200u));
  msg = Mrsim("world render " + world + " -o " + out + "/p.png --view perspective --size 160x120", &status);
  ASSERT_EQ(status, 0) << msg;
  EXPECT_EQ(PngSize(out + "/p.png"), std::make_pair(160u, 120u));
}

TEST(CliRender, BadArgumentsExitTwoWithAMessage) {
  const std::string world = MRSIM_SOURCE_DIR "/worlds/urban13.world";
  int status = 0;
  std::string msg = Mrsim("world render " + world + " -o /tmp/x.png --size 12x", &status);
  EXPECT_EQ(status, 2);
  EXPECT_NE(msg.find("--size"), std::string::npos) << msg;
  msg = Mrsim("world render " + world + " -o /tmp/x.png --view sideways", &status);
  EXPECT_EQ(status, 2);
  EXPECT_NE(msg.find("--view"), std::string::npos) << msg;
  msg = Mrsim("world render " + world, &status);
  EXPECT_EQ(status, 2);
  msg = Mrsim("world render /nonexistent.world -o /tmp/x.png", &status);
  EXPECT_EQ(status, 2);
  EXPECT_NE(msg.find("/nonexistent.world"), std::string::npos) << msg;
}

}  // namespace
}  // namespace mrsim::experiments
