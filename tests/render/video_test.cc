#include "render/video.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

#include "render/error.h"
#include "render/recorder.h"
#include "test_util.h"

namespace mrsim::render {
namespace {

namespace fs = std::filesystem;

// key=value lines of ffprobe's default writer.
std::map<std::string, std::string> Probe(const std::string& path) {
  int status = 0;
  const std::string out = testing::RunCommand(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=codec_name,width,height,pix_fmt,nb_read_frames,r_frame_rate -of default=noprint_wrappers=1 " +
          path,
      &status);
  std::map<std::string, std::string> kv;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return kv;
}

std::string TempDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

sim::WorldDef Tiny() {
  sim::WorldDef def;
  sim::ObstacleDef box;
  box.name = "box";
  box.box_size_m = Eigen::Vector3d(0.4, 0.4, 0.3);
  box.X_WS.translation() = Eigen::Vector3d(0.3, 0.2, 0.15);
  box.rgba = Eigen::Vector4d(0.9, 0.2, 0.1, 1);
  def.obstacles.push_back(box);
  return def;
}

// A 641 x 481 video of N rendered frames decodes to N frames of the padded
// even size, H.264 yuv420p; its first frame matches the rendered one.
TEST(Video, OddSizedRecordingDecodesToEveryFrame) {
  if (FindFfmpeg().empty() || !testing::HaveProgram("ffprobe")) GTEST_SKIP() << "ffmpeg not installed";
  const std::string dir = TempDir("mrsim_video_test");
  const std::string path = dir + "/odd.mp4";
  RecorderOptions o;
  o.width = 641;
  o.height = 481;
  o.video.fps = 25;
  o.renderer.msaa_samples = 0;
  constexpr int kFrames = 17;
  Image first;
  {
    EpisodeRecorder rec(Tiny(), path, o);
    for (int i = 0; i < kFrames; ++i) {
      SceneState s;
      s.time_s = i / 25.0;
      Marker m;
      m.p_m = Eigen::Vector3d(-0.8 + 0.1 * i, -0.5, 0);
      m.color = Rgba{0, 0, 1, 1};
      m.size_px = 30;
      s.markers.push_back(m);
      if (i == 0) first = rec.renderer().Render(rec.camera(), s, o.width, o.height);
      rec.AddFrame(s);
    }
    EXPECT_EQ(rec.frame_count(), kFrames);
    rec.Close();
  }
  const auto kv = Probe(path);
  EXPECT_EQ(kv.at("nb_read_frames"), std::to_string(kFrames));
  EXPECT_EQ(kv.at("width"), "642");
  EXPECT_EQ(kv.at("height"), "482");
  EXPECT_EQ(kv.at("pix_fmt"), "yuv420p");
  EXPECT_EQ(kv.at("codec_name"), "h264");
  EXPECT_EQ(kv.at("r_frame_rate"), "25/1");

  int status = 0;
  const std::string raw = testing::RunCommand(
      "ffmpeg -v error -i " + path + " -frames:v 1 -vf format=rgb24,crop=641:481:0:0 -f rawvideo -pix_fmt rgb24 - 2>/dev/null",
      &status);
  ASSERT_EQ(status, 0);
  ASSERT_EQ(raw.size(), first.rgb.size());
  double err = 0;
  for (size_t i = 0; i < raw.size(); ++i) err += std::abs(static_cast<unsigned char>(raw[i]) - first.rgb[i]);
  EXPECT_LT(err / static_cast<double>(raw.size()), 4.0) << "mean absolute error per channel";
  // Nothing but the video is left in the directory.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(Video, MissingFfmpegIsAClearError) {
  const std::string dir = TempDir("mrsim_video_missing");
  VideoOptions o;
  o.ffmpeg = "/nonexistent/bin/ffmpeg";
  try {
    VideoWriter w(dir + "/x.mp4", 64, 48, o);
    FAIL() << "expected RenderError";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("ffmpeg not found"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/nonexistent/bin/ffmpeg"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

// ffmpeg rejecting its arguments: the error carries ffmpeg's message and no
// file (final or temporary) is left behind.
TEST(Video, FailedEncodingLeavesNoFile) {
  if (FindFfmpeg().empty()) GTEST_SKIP() << "ffmpeg not installed";
  const std::string dir = TempDir("mrsim_video_fail");
  VideoOptions o;
  o.preset = "nosuchpreset";
  Image frame(64, 48);
  bool threw = false;
  try {
    VideoWriter w(dir + "/x.mp4", 64, 48, o);
    for (int i = 0; i < 200; ++i) w.AddFrame(frame);
    w.Close();
  } catch (const RenderError& e) {
    threw = true;
    EXPECT_NE(std::string(e.what()).find("ffmpeg"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(threw);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Video, AbandonedRecordingLeavesNoFile) {
  if (FindFfmpeg().empty()) GTEST_SKIP() << "ffmpeg not installed";
  const std::string dir = TempDir("mrsim_video_abandon");
  {
    VideoWriter w(dir + "/x.mp4", 32, 32);
    w.AddFrame(Image(32, 32));
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Video, RejectsWrongFrameSizeAndBadOptions) {
  if (FindFfmpeg().empty()) GTEST_SKIP() << "ffmpeg not installed";
  const std::string dir = TempDir("mrsim_video_bad");
  VideoOptions bad;
  bad.fps = 0;
  EXPECT_THROW(VideoWriter(dir + "/x.mp4", 32, 32, bad), RenderError);
  VideoWriter w(dir + "/y.mp4", 32, 32);
  EXPECT_THROW(w.AddFrame(Image(33, 32)), RenderError);
}

}  // namespace
}  // namespace mrsim::render
