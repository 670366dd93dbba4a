#include "render/recorder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "render/error.h"
#include "test_util.h"

namespace mrsim::render {
namespace {

namespace fs = std::filesystem;

TEST(Recorder, ParsesViews) {
  EXPECT_EQ(ParseViewSpec("top").kind, ViewKind::kTop);
  EXPECT_EQ(ParseViewSpec("perspective").kind, ViewKind::kPerspective);
  const ViewSpec c = ParseViewSpec("chase:ugv2");
  EXPECT_EQ(c.kind, ViewKind::kChase);
  EXPECT_EQ(c.robot, "ugv2");
  EXPECT_EQ(ParseViewSpec("split").kind, ViewKind::kSplit);
  EXPECT_TRUE(ParseViewSpec("split").robot.empty());
  EXPECT_EQ(ParseViewSpec("split:a").robot, "a");
  for (const char* bad : {"", "chase", "chase:", "top:x", "Top", "side", "split:"}) {
    try {
      ParseViewSpec(bad);
      ADD_FAILURE() << bad;
    } catch (const RenderError& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput) << bad;
      EXPECT_NE(std::string(e.what()).find("chase:ROBOT"), std::string::npos) << e.what();
    }
  }
  for (const char* v : {"top", "perspective", "chase:x", "split", "split:y"}) EXPECT_EQ(ViewSpecName(ParseViewSpec(v)), v);
}

// The chase camera's position is a first-order lag of the robot's: a jump
// of 1 m seen after dt leaves 1 - exp(-dt / tau) of it done; the heading
// likewise (for a small turn, nearly the same fraction of the angle).
TEST(Recorder, ChaseFilterIsAFirstOrderLag) {
  ChaseOptions o;
  o.tau_position_s = 0.5;
  o.tau_heading_s = 1.0;
  ChaseFilter f(o);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  f.Update(X, 0.0, 0.035);
  EXPECT_EQ(f.position(), Eigen::Vector3d::Zero());
  X.translation() = Eigen::Vector3d(1, 0, 0);
  X.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  f.Update(X, 0.2, 0.035);
  EXPECT_NEAR(f.position().x(), 1 - std::exp(-0.2 / 0.5), 1e-12);
  // Mixing unit vectors: the angle of (1 - a) e0 + a e1.
  const double a = 1 - std::exp(-0.2 / 1.0);
  EXPECT_NEAR(f.heading_rad(), std::atan2(a * std::sin(0.1), 1 - a + a * std::cos(0.1)), 1e-12);
  // Held still for many time constants, it settles on the robot.
  for (int k = 1; k <= 100; ++k) f.Update(X, 0.2 + 0.1 * k, 0.035);
  EXPECT_NEAR(f.position().x(), 1, 1e-6);
  EXPECT_NEAR(f.heading_rad(), 0.1, 1e-4);  // e^-10 of the step left
  // The camera is behind and above the smoothed pose, looking at it.
  const Camera c = f.Update(X, 20.0, 0.035);
  const Eigen::Vector3d eye = c.X_WE.translation();
  EXPECT_LT((eye - X.translation()).dot(Eigen::Vector3d(std::cos(0.1), std::sin(0.1), 0)), -0.3);
  EXPECT_GT(eye.z(), 0.25);
}

sim::WorldDef Arena() {
  sim::WorldDef def;
  def.arena_min_m = Eigen::Vector2d(-1, -1);
  def.arena_max_m = Eigen::Vector2d(1, 1);
  sim::UgvDef u;
  u.name = "r1";
  u.urdf_path = MRSIM_SOURCE_DIR "/models/epuck.urdf";
  def.ugvs.push_back(u);
  return def;
}

// Frame k shows simulated time k * speed / fps: captures every 5 ms over
// 3 s at 10 frames/s and speed 2 give frames at 0, 0.2, ..., 3.0 (16), and
// the held final frame adds round(1.5 * 10) = 15.
TEST(Recorder, ClockFilmsEveryFrameTimeOnceAndHoldsTheEnd) {
  if (FindFfmpeg().empty()) GTEST_SKIP() << "ffmpeg not installed";
  const std::string path = ::testing::TempDir() + "/mrsim_recorder_clock.mp4";
  RecorderOptions o;
  o.width = 64;
  o.height = 48;
  o.video.fps = 10;
  o.speed = 2;
  o.hold_s = 1.5;
  EpisodeRecorder rec(Arena(), path, o);
  int due = 0;
  for (int k = 0; k <= 600; ++k) {
    const double t = 0.005 * k;
    if (rec.Due(t)) {
      ++due;
      SceneState s;
      s.time_s = t;
      rec.Capture(t, s);
    }
  }
  EXPECT_EQ(due, 16);
  EXPECT_EQ(rec.frame_count(), 16);
  EXPECT_EQ(rec.hold_frames(), 15);
  rec.Finish(SceneState{});
  EXPECT_EQ(rec.frame_count(), 31);
  // Called less often than the frame rate, a capture fills the frames it missed.
  EpisodeRecorder sparse(Arena(), path, o);
  sparse.Capture(0, {});
  sparse.Capture(1.0, {});
  EXPECT_EQ(sparse.frame_count(), 6);  // 0, 0.2, ..., 1.0
  sparse.Close();
  fs::remove(path);
}

TEST(Recorder, RejectsBadOptionsAndUnknownChaseRobots) {
  RecorderOptions o;
  o.video.fps = 0;
  EXPECT_THROW(CheckRecorderOptions(o), RenderError);
  o = RecorderOptions{};
  o.speed = -1;
  EXPECT_THROW(CheckRecorderOptions(o), RenderError);
  o = RecorderOptions{};
  o.width = 8;
  EXPECT_THROW(CheckRecorderOptions(o), RenderError);
  o = RecorderOptions{};
  o.hold_s = 11;
  EXPECT_THROW(CheckRecorderOptions(o), RenderError);
  Renderer r(Arena());
  EXPECT_THROW(FrameComposer(r, ParseViewSpec("chase:nobody"), 320, 240), RenderError);
  EXPECT_NO_THROW(FrameComposer(r, ParseViewSpec("chase:r1"), 320, 240));
}

// Split: the left half is the top view of a half-width frame and the right
// half the perspective view of one, a dark seam between them; a top view
// 1.78 times as wide as high keeps the arena left of the side panel.
TEST(Recorder, SplitFrameHoldsBothViewsAndTheTopViewLeavesThePanelFree) {
  RendererOptions ro;
  ro.robot_labels = false;
  Renderer r(Arena(), ro);
  FrameComposer split(r, ParseViewSpec("split"), 320, 180);
  SceneState s;
  s.hud.clock = false;
  const Image frame = split.Compose(s);
  FrameComposer top(r, ParseViewSpec("top"), 160, 180), persp(r, ParseViewSpec("perspective"), 160, 180);
  const Image left = top.Compose(s), right = persp.Compose(s);
  long diff_left = 0, diff_right = 0;
  for (int y = 0; y < 180; ++y)
    for (int x = 0; x < 158; ++x)
      for (int c = 0; c < 3; ++c) {
        diff_left += std::abs(frame.pixel(x, y)[c] - left.pixel(x, y)[c]);
        diff_right += std::abs(frame.pixel(x + 162, y)[c] - right.pixel(x + 2, y)[c]);
      }
  EXPECT_EQ(diff_left, 0);
  EXPECT_EQ(diff_right, 0);
  EXPECT_EQ(frame.pixel(160, 90)[0], 40);
  float panel = -1;
  r.TopView(1280, 720, &panel);
  EXPECT_GT(panel, 600);
  EXPECT_LT(panel, 780);
  r.TopView(720, 720, &panel);
  EXPECT_EQ(panel, -1);
}

}  // namespace
}  // namespace mrsim::render
