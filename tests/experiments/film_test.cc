// The video options of the filming commands (experiments/film.h): bad values
// exit 2 before any planning, and a video made with --size 1280x720 --fps 30
// decodes to that size and rate with one frame per 1/30 s of the episode plus
// the held final frame.
#include "experiments/film.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "cli_runner.h"

namespace mrsim::experiments {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::Mrsim;

bool HaveFfprobe() { return std::system("command -v ffprobe > /dev/null 2>&1 && command -v ffmpeg > /dev/null 2>&1") == 0; }

// key=value lines of ffprobe for the first video stream (frames counted by decoding).
std::map<std::string, std::string> Probe(const fs::path& path) {
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                          "stream=width,height,r_frame_rate,nb_read_frames -of default=noprint_wrappers=1 " +
                          path.string();
  std::map<std::string, std::string> kv;
  FILE* p = popen(cmd.c_str(), "r");
  char line[256];
  while (p && std::fgets(line, sizeof line, p)) {
    std::string s(line);
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    const auto eq = s.find('=');
    if (eq != std::string::npos) kv[s.substr(0, eq)] = s.substr(eq + 1);
  }
  if (p) pclose(p);
  return kv;
}

fs::path Scratch(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / (name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(FilmCli, VideoOf1280x720At30FpsHasOneFramePerThirtiethOfASecondAndTheHeldEnd) {
  if (!HaveFfprobe()) GTEST_SKIP() << "ffmpeg not installed";
  const fs::path dir = Scratch("mrsim_film");
  const fs::path world = dir / "tiny.world";
  std::ofstream(world) << test::TinyRendezvousWorld();
  struct Case {
    std::string flags;
    double fps, speed, hold_s;
  };
  for (const Case& c : {Case{"--size 1280x720 --fps 30", 30, 1, 1.5},
                        Case{"--size 640x360 --fps 24 --speed 2 --hold 1 --view split", 24, 2, 1}}) {
    const fs::path out = dir / ("out" + std::to_string(static_cast<int>(c.fps)));
    const CliRun r = Mrsim("run " + world.string() + " --physics kinematic --out " + out.string() + " --video " +
                           (out / "v.mp4").string() + " " + c.flags);
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));
    const double T = summary["sim_time_s"].get<double>();
    ASSERT_GT(T, 3.0);
    // Frame k shows time k * speed / fps for k * speed / fps <= T, then the
    // final frame for round(hold * fps) more.
    const long expected = static_cast<long>(std::floor(T * c.fps / c.speed + 1e-9)) + 1 + std::lround(c.hold_s * c.fps);
    const auto kv = Probe(out / "v.mp4");
    const bool big = c.fps == 30;
    EXPECT_EQ(kv.at("width"), big ? "1280" : "640");
    EXPECT_EQ(kv.at("height"), big ? "720" : "360");
    EXPECT_EQ(kv.at("r_frame_rate"), big ? "30/1" : "24/1");
    EXPECT_EQ(kv.at("nb_read_frames"), std::to_string(expected)) << c.flags << ", T = " << T;
    EXPECT_EQ(summary["video"]["frames"].get<long>(), expected);
    EXPECT_EQ(summary["video"]["view"], big ? "top" : "split");
  }
  fs::remove_all(dir);
}

// Every bad value exits 2 naming its flag and what was expected, before any
// planning: nothing is written to --out.
TEST(FilmCli, BadVideoOptionsExitTwoNamingTheFlagBeforeAnyPlanning) {
  const fs::path dir = Scratch("mrsim_film_bad");
  const std::string world = MRSIM_SOURCE_DIR "/worlds/rendezvous.world";
  struct Case {
    std::string args, flag, expected;
  };
  const Case cases[] = {
      {"--size 1280", "--size", "WxH"},
      {"--size 8x8", "--size", "16..8192"},
      {"--size 1280x720x3", "--size", "WxH"},
      {"--fps 0", "--fps", "(0, 240]"},
      {"--fps abc", "--fps", "(0, 240]"},
      {"--speed -2", "--speed", "(0, 1000]"},
      {"--hold 11", "--hold", "[0, 10]"},
      {"--view side", "--view", "chase:ROBOT"},
      {"--view chase", "--view", "chase:ROBOT"},
      {"--view chase:nobody", "--view", "no robot \"nobody\""},
      {"--video " + (dir / "v.avi").string(), "--video", ".mp4"},
      {"--video " + dir.string() + "/file/v.mp4", "--video", "folder"},
  };
  std::ofstream(dir / "file") << "a file where a folder should be";
  for (const Case& c : cases) {
    const fs::path out = dir / "out";
    const CliRun r = Mrsim("run " + world + " --out " + out.string() + " " + c.args);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out / "summary.json")) << c.args;
  }
  // The other filming commands share the parser.
  const CliRun s = Mrsim("exp surveillance " MRSIM_SOURCE_DIR "/worlds/surveillance.world --out " + (dir / "s").string() +
                         " --speed 0");
  EXPECT_EQ(s.code, 2);
  EXPECT_NE(s.err.find("--speed"), std::string::npos) << s.err;
  const CliRun m = Mrsim("exp moving-target --out " + (dir / "m").string() + " --view chase:nobody");
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.err.find("nobody"), std::string::npos) << m.err;
  const CliRun w = Mrsim("world render " + world + " -o " + (dir / "x.png").string() + " --size 3x3");
  EXPECT_EQ(w.code, 2);
  EXPECT_NE(w.err.find("--size"), std::string::npos) << w.err;
  fs::remove_all(dir);
}

TEST(FilmCli, HelpListsTheVideoOptions) {
  for (const char* cmd : {"run --help", "exp surveillance --help", "exp moving-target --help"}) {
    const CliRun r = Mrsim(cmd);
    EXPECT_EQ(r.code, 0) << cmd;
    for (const char* flag : {"--view", "--size", "--fps", "--speed", "--hold", "chase:ROBOT", "split"})
      EXPECT_NE(r.out.find(flag), std::string::npos) << cmd << " lacks " << flag;
  }
}

}  // namespace
}  // namespace mrsim::experiments
