#include "render/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>

#include "render/error.h"
#include "sim/world_file.h"

namespace mrsim::render {
namespace {

RendererOptions Plain(int msaa) {
  RendererOptions o;
  o.msaa_samples = msaa;
  o.grid = false;
  o.arena_outline = false;
  o.scale_bar = false;
  o.robot_labels = false;
  o.robot_headings = false;
  o.robot_types = false;
  o.mission = false;
  return o;
}

sim::ObstacleDef Box(const Eigen::Vector3d& size, const Eigen::Vector3d& center, double yaw, const Eigen::Vector4d& rgba) {
  sim::ObstacleDef b;
  b.name = "box";
  b.box_size_m = size;
  b.X_WS.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.X_WS.translation() = center;
  b.rgba = rgba;
  return b;
}

bool IsRed(const std::uint8_t* p) { return p[0] > 100 && p[1] < 60 && p[2] < 60; }
bool IsBlue(const std::uint8_t* p) { return p[2] > 100 && p[0] < 60 && p[1] < 60; }

class BoxFootprint : public ::testing::TestWithParam<int> {};

// The top view of one yawed box covers its analytic footprint: pixels whose
// centres fall inside the rotated rectangle, within 1 % of their number.
TEST_P(BoxFootprint, MatchesTheAnalyticRectangle) {
  sim::WorldDef def;
  const double yaw = 0.5236, a = 0.62, b = 0.31;
  const Eigen::Vector2d c(0.21, -0.13);
  def.obstacles.push_back(Box({a, b, 0.2}, {c.x(), c.y(), 0.1}, yaw, {1, 0, 0, 1}));
  Renderer r(def, Plain(GetParam()));
  const int w = 400, h = 400;
  const Image im = r.Render(TopDownCamera(Eigen::AlignedBox2d(Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1))), {}, w, h);
  ASSERT_EQ(im.width, w);
  ASSERT_EQ(im.height, h);
  // Coverage of a pixel: its red-minus-green between the ground's (in a
  // corner, 0) and the box's (at its centre, 1). Without anti-aliasing a
  // pixel is in or out (GL samples the pixel centre); with it, fractional.
  auto redness = [&](int i, int j) { return static_cast<double>(im.pixel(i, j)[0]) - im.pixel(i, j)[1]; };
  const int centre_i = static_cast<int>((c.x() + 1) / 2 * w), centre_j = static_cast<int>((1 - c.y()) / 2 * h);
  const double ground = redness(2, 2), box = redness(centre_i, centre_j);
  ASSERT_GT(box - ground, 150);
  long analytic = 0, mismatched = 0;
  double covered = 0;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const Eigen::Vector2d p(-1 + (i + 0.5) * 2.0 / w, 1 - (j + 0.5) * 2.0 / h);
      const Eigen::Vector2d q = Eigen::Rotation2Dd(-yaw) * (p - c);
      const bool inside = std::abs(q.x()) <= a / 2 && std::abs(q.y()) <= b / 2;
      const double coverage = std::clamp((redness(i, j) - ground) / (box - ground), 0.0, 1.0);
      analytic += inside;
      covered += coverage;
      mismatched += inside != (coverage > 0.5);
    }
  const double area_px = a * b / (2.0 / w * 2.0 / h);
  EXPECT_NEAR(static_cast<double>(analytic), area_px, 0.01 * area_px);  // the pixel-centre reference itself
  EXPECT_NEAR(covered, area_px, 0.01 * area_px);
  if (GetParam() <= 1) {
    EXPECT_LT(static_cast<double>(mismatched), 0.01 * static_cast<double>(analytic));
  }
}

INSTANTIATE_TEST_SUITE_P(Msaa, BoxFootprint, ::testing::Values(0, 4));

Eigen::Vector2d Centroid(const Image& im, bool (*pred)(const std::uint8_t*), long* count) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  *count = 0;
  for (int j = 0; j < im.height; ++j)
    for (int i = 0; i < im.width; ++i)
      if (pred(im.pixel(i, j))) {
        sum += Eigen::Vector2d(i + 0.5, j + 0.5);
        ++*count;
      }
  return *count ? Eigen::Vector2d(sum / static_cast<double>(*count)) : sum;
}

// A marker at (+x, +y) lands in the upper-right of the top view, one at
// (+x, -y) in the lower-right (so x and y are not swapped either).
TEST(Renderer, TopViewOrientation) {
  sim::WorldDef def;
  Renderer r(def, Plain(0));
  SceneState s;
  Marker m;
  m.size_px = 16;
  m.p_m = Eigen::Vector3d(0.5, 0.5, 0);
  m.color = Rgba{1, 0, 0, 1};
  s.markers.push_back(m);
  m.p_m = Eigen::Vector3d(0.5, -0.5, 0);
  m.color = Rgba{0, 0, 1, 1};
  s.markers.push_back(m);
  const int w = 300, h = 200;
  const Image im = r.Render(r.TopView(0), s, w, h);
  long n = 0;
  const Eigen::Vector2d red = Centroid(im, IsRed, &n);
  ASSERT_GT(n, 50);
  const Eigen::Vector2d blue = Centroid(im, IsBlue, &n);
  ASSERT_GT(n, 50);
  // Arena [-1, 1]^2 onto 300 x 200: 100 px per metre, centred.
  EXPECT_NEAR(red.x(), 200, 1.0);
  EXPECT_NEAR(red.y(), 50, 1.0);
  EXPECT_NEAR(blue.x(), 200, 1.0);
  EXPECT_NEAR(blue.y(), 150, 1.0);
}

// Robots are drawn at SceneState poses in their type colour.
// Each robot is drawn where its pose says, in its own colour (RobotColor of
// its index among the UGVs sorted by name), whatever its type.
TEST(Renderer, RobotsMoveAndAreColouredByThemselves) {
  sim::WorldDef def;
  for (const char* name : {"u2", "u1"}) {  // listed out of name order
    sim::UgvDef u;
    u.name = name;
    u.type = 2;
    u.urdf_path = MRSIM_SOURCE_DIR "/models/epuck.urdf";
    u.pose.xyz_m = Eigen::Vector3d(name[1] == '1' ? 0.5 : -0.5, 0, 0);
    def.ugvs.push_back(u);
  }
  Renderer r(def, Plain(0));
  SceneState s;
  RobotPose p;
  p.name = "u2";
  p.X_WB.translation() = Eigen::Vector3d(-0.5, 0.5, 0);
  s.robots.push_back(p);
  const Image im = r.Render(r.TopView(0), s, 200, 200);
  // u1 (index 0) red at its WorldDef pose (0.5, 0), u2 (index 1) green at (-0.5, 0.5).
  long n_green = 0, n_red = 0;
  const Eigen::Vector2d green = Centroid(
      im, [](const std::uint8_t* q) { return q[1] > 90 && q[0] < 80 && q[2] < 80; }, &n_green);
  const Eigen::Vector2d red = Centroid(
      im, [](const std::uint8_t* q) { return q[0] > 120 && q[1] < 80 && q[2] < 80; }, &n_red);
  // Body disc of radius 0.035 m at 100 px/m: about pi * 3.5^2 = 38 px.
  ASSERT_GT(n_green, 20);
  ASSERT_GT(n_red, 20);
  EXPECT_NEAR(green.x(), 50, 1.5);
  EXPECT_NEAR(green.y(), 50, 1.5);
  EXPECT_NEAR(red.x(), 150, 1.5);
  EXPECT_NEAR(red.y(), 100, 1.5);
  s.robots[0].name = "nobody";
  EXPECT_THROW(r.Render(r.TopView(0), s, 64, 64), RenderError);
}

// Depth works: from a camera on a body, the nearer of two boxes on the line
// of sight hides the farther one; +y of the body is the image's left.
TEST(Renderer, BodyCameraSeesTheNearestBox) {
  sim::WorldDef def;
  def.obstacles.push_back(Box({0.3, 0.3, 0.3}, {1.0, 0, 0.5}, 0, {1, 0, 0, 1}));
  def.obstacles.push_back(Box({1.0, 2.0, 2.0}, {3.0, 0, 0.5}, 0, {0, 0, 1, 1}));
  Renderer r(def, Plain(0));
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Eigen::Vector3d(0, 0, 0.5);
  const Image im = r.Render(BodyCamera(X_WB, Eigen::Isometry3d::Identity(), 1.2), {}, 160, 120);
  // Focal length 60 / tan(0.6) = 87.6 px: the red box's front face (0.15 m
  // half width at 0.85 m) spans +-15 px, the blue one (1 m at 2.5 m) +-35 px.
  EXPECT_TRUE(IsRed(im.pixel(80, 60)));
  EXPECT_TRUE(IsRed(im.pixel(80 + 12, 60)));
  EXPECT_TRUE(IsBlue(im.pixel(80 + 25, 60)));
  EXPECT_TRUE(IsBlue(im.pixel(80 - 25, 60)));
  EXPECT_FALSE(IsBlue(im.pixel(80 + 40, 60)));
  // Looking back (yaw 180 deg) shows neither box in the centre.
  X_WB.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Image back = r.Render(BodyCamera(X_WB, Eigen::Isometry3d::Identity(), 1.2), {}, 160, 120);
  EXPECT_FALSE(IsRed(back.pixel(80, 60)));
  EXPECT_FALSE(IsBlue(back.pixel(80, 60)));
}

TEST(Renderer, SmallBoxOnTheLeftOfTheBodyIsOnTheImageLeft) {
  sim::WorldDef def;
  def.obstacles.push_back(Box({0.3, 0.3, 0.3}, {2.0, 0.8, 0.5}, 0, {1, 0, 0, 1}));
  Renderer r(def, Plain(0));
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Eigen::Vector3d(0, 0, 0.5);
  const Image im = r.Render(BodyCamera(X_WB, Eigen::Isometry3d::Identity(), 1.2), {}, 160, 120);
  long n = 0;
  const Eigen::Vector2d red = Centroid(im, IsRed, &n);
  ASSERT_GT(n, 10);
  EXPECT_LT(red.x(), 80 - 20);
  EXPECT_NEAR(red.y(), 60, 3);
}

SceneState Busy(const sim::WorldDef& def) {
  SceneState s;
  s.time_s = 12.5;
  for (size_t i = 0; i < def.ugvs.size(); ++i) {
    RobotPose p;
    p.name = def.ugvs[i].name;
    p.X_WB = sim::ToIsometry(def.ugvs[i].pose);
    p.X_WB.translation() += Eigen::Vector3d(0.3 * static_cast<double>(i), 0.4, 0);
    s.robots.push_back(p);
  }
  Polyline path;
  for (int k = 0; k <= 40; ++k) path.points_m.emplace_back(-1.2 + 0.06 * k, -1.2 + 0.05 * k + 0.2 * std::sin(k * 0.3), 0.01);
  path.color = Rgba{0.1f, 0.3f, 0.9f, 1};
  path.width_px = 3;
  s.polylines.push_back(path);
  path.dashed = true;
  for (auto& p : path.points_m) p.y() += 0.3;
  s.polylines.push_back(path);
  ScalarGrid g;
  g.min_m = Eigen::Vector2d(-1.5, -1.5);
  g.max_m = Eigen::Vector2d(1.5, 1.5);
  g.nx = 30;
  g.ny = 20;
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) g.values.push_back(std::exp(-0.01 * ((ix - 15) * (ix - 15) + (iy - 8) * (iy - 8))));
  g.title = "threat";
  s.grids.push_back(g);
  Circle c;
  c.center_m = Eigen::Vector3d(0.4, 0.4, 0);
  c.radius_m = 0.3;
  c.fill = Rgba{1, 0, 0, 0.2f};
  s.circles.push_back(c);
  Marker m;
  m.p_m = Eigen::Vector3d(1, -1, 0);
  m.heading_rad = 2.0;
  m.label = "target";
  s.markers.push_back(m);
  Label l;
  l.p_m = Eigen::Vector3d(0, 0, 0.5);
  l.text = "hello, world!";
  s.labels.push_back(l);
  return s;
}

// Same scene, same pixels: twice with one renderer, once with a fresh one.
TEST(Renderer, RenderingTwiceGivesIdenticalPixels) {
  const std::string file = MRSIM_SOURCE_DIR "/worlds/urban_mesh.world";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " not in the tree";
  const sim::WorldDef def = sim::LoadWorldFile(file);
  const SceneState s = Busy(def);
  for (int msaa : {0, 4}) {
    RendererOptions o;
    o.msaa_samples = msaa;
    Renderer r(def, o);
    for (bool top : {true, false}) {
      const Camera cam = top ? r.TopView() : r.PerspectiveView(320.0 / 240.0);
      const Image a = r.Render(cam, s, 320, 240);
      const Image b = r.Render(cam, s, 320, 240);
      Renderer fresh(def, o);
      const Image c = fresh.Render(cam, s, 320, 240);
      EXPECT_TRUE(a == b) << (top ? "top" : "perspective") << " msaa " << msaa;
      EXPECT_TRUE(a == c) << (top ? "top" : "perspective") << " msaa " << msaa;
      // And something was drawn: many distinct colours.
      long differing = 0;
      for (size_t i = 3; i < a.rgb.size(); i += 3) differing += a.rgb[i] != a.rgb[i - 3];
      EXPECT_GT(differing, 1000);
    }
  }
}

// A destroyed threat is crossed out: dark arms on the diagonals reach past
// the pylon's base (radius 0.03 m = 6 px at 200 px per metre) where the live
// threat leaves the ground showing.
TEST(Renderer, DestroyedThreatIsCrossedOutBeyondItsPylon) {
  sim::WorldDef def;
  sim::ThreatDef t;
  t.name = "t";
  t.position_m = Eigen::Vector3d(0.5, 0.5, 0);
  def.threats.push_back(t);
  Renderer r(def, Plain(0));
  SceneState alive, destroyed;
  destroyed.destroyed.push_back("t");
  const Image a = r.Render(r.TopView(0), alive, 600, 400), d = r.Render(r.TopView(0), destroyed, 600, 400);
  // Arena [-1, 1]^2 onto 600 x 400: 200 px per metre, the threat at (400, 100).
  auto dark = [](const std::uint8_t* p) { return p[0] < 80 && p[1] < 80 && p[2] < 80; };
  int crossed = 0;
  for (const auto& [dx, dy] : {std::pair{6, 6}, {-6, 6}, {6, -6}, {-6, -6}}) {
    EXPECT_FALSE(dark(a.pixel(400 + dx, 100 + dy))) << dx << ", " << dy;
    crossed += dark(d.pixel(400 + dx, 100 + dy));
  }
  EXPECT_EQ(crossed, 4);
}

TEST(Renderer, RejectsMalformedOverlays) {
  sim::WorldDef def;
  Renderer r(def, Plain(0));
  SceneState s;
  ScalarGrid g;
  g.nx = 3;
  g.ny = 2;
  g.values = {1, 2, 3};
  s.grids.push_back(g);
  EXPECT_THROW(r.Render(r.TopView(), s, 32, 32), RenderError);
  s.grids.clear();
  Polyline l;
  l.points_m = {{0, 0, 0}, {std::nan(""), 0, 0}};
  s.polylines.push_back(l);
  EXPECT_THROW(r.Render(r.TopView(), s, 32, 32), RenderError);
  s.polylines.clear();
  s.destroyed.push_back("ghost");
  EXPECT_THROW(r.Render(r.TopView(), s, 32, 32), RenderError);
  EXPECT_THROW(r.Render(r.TopView(), {}, 0, 32), RenderError);
}

// A grid cell shows its colour-map colour where nothing covers it.
TEST(Renderer, ScalarGridCellsShowTheirColours) {
  sim::WorldDef def;
  RendererOptions o = Plain(0);
  o.ground = false;
  o.background = Rgba{0, 0, 0, 1};
  Renderer r(def, o);
  SceneState s;
  ScalarGrid g;
  g.min_m = Eigen::Vector2d(-1, -1);
  g.max_m = Eigen::Vector2d(1, 1);
  g.nx = 2;
  g.ny = 2;
  g.values = {0, 1, 2, 3};  // (ix, iy): (0,0)=0 lower-left ... (1,1)=3 upper-right
  g.colormap = ColorMapKind::kGray;
  g.alpha = 1;
  g.color_bar = false;
  s.grids.push_back(g);
  const Image im = r.Render(r.TopView(0), s, 100, 100);
  EXPECT_NEAR(im.pixel(25, 75)[0], 0, 1);    // lower-left: 0
  EXPECT_NEAR(im.pixel(75, 75)[0], 85, 1);   // lower-right: 1/3
  EXPECT_NEAR(im.pixel(25, 25)[0], 170, 1);  // upper-left: 2/3
  EXPECT_NEAR(im.pixel(75, 25)[0], 255, 1);  // upper-right: 1
}

// Pixels of two images that differ by more than 30 in some channel.
long Differing(const Image& a, const Image& b) {
  long n = 0;
  for (size_t i = 0; i < a.rgb.size(); i += 3)
    n += std::abs(a.rgb[i] - b.rgb[i]) > 30 || std::abs(a.rgb[i + 1] - b.rgb[i + 1]) > 30 ||
         std::abs(a.rgb[i + 2] - b.rgb[i + 2]) > 30;
  return n;
}

// A 160 x 120 picture of robot `name` at p with these joint positions.
Image WithJoints(Renderer& r, const Camera& cam, const std::string& name, const Eigen::Vector3d& p,
                 std::vector<std::pair<std::string, double>> joints) {
  SceneState s;
  RobotPose pose;
  pose.name = name;
  pose.X_WB.translation() = p;
  pose.joints_rad = std::move(joints);
  s.robots.push_back(pose);
  return r.Render(cam, s, 160, 120);
}

// The wheels turn with their joint positions: seen from the left side, the
// marks on the left wheel move with its joint angle, a full turn looks like
// none, and the right wheel's joint does not move the left one.
TEST(Renderer, EpuckWheelsTurnWithTheirJoints) {
  sim::WorldDef def;
  sim::UgvDef u;
  u.name = "u";
  u.urdf_path = MRSIM_SOURCE_DIR "/models/epuck.urdf";
  def.ugvs.push_back(u);
  Renderer r(def, Plain(0));
  const Camera cam = LookAtCamera({0, 0.25, 0.03}, {0, 0, 0.02}, 0.35);
  auto shot = [&](double left, double right) {
    return WithJoints(r, cam, "u", Eigen::Vector3d::Zero(), {{"left_wheel_joint", left}, {"right_wheel_joint", right}});
  };
  const Image zero = shot(0, 0);
  EXPECT_GT(Differing(zero, shot(0.7, 0)), 40);
  EXPECT_LT(Differing(zero, shot(2 * M_PI, 0)), 5);
  EXPECT_LT(Differing(zero, shot(0, 0.7)), 5);
}

// The gimbal is drawn at its joint angles: a tilt moves the camera block
// hanging under the quadrotor.
TEST(Renderer, QuadrotorGimbalFollowsItsJoints) {
  sim::WorldDef def;
  sim::UavDef u;
  u.name = "q";
  u.urdf_path = MRSIM_SOURCE_DIR "/models/quadrotor.urdf";
  u.pose.xyz_m = Eigen::Vector3d(0, 0, 1);
  def.uavs.push_back(u);
  Renderer r(def, Plain(0));
  const Camera cam = LookAtCamera({0, 0.6, 0.95}, {0, 0, 0.95}, 0.5);
  auto shot = [&](double roll, double tilt) {
    return WithJoints(r, cam, "q", Eigen::Vector3d(0, 0, 1), {{"gimbal_roll", roll}, {"gimbal_tilt", tilt}});
  };
  const Image zero = shot(0, 0);
  EXPECT_GT(Differing(zero, shot(0, 0.7)), 30);
  EXPECT_GT(Differing(zero, shot(0.7, 0)), 10);
  EXPECT_EQ(Differing(zero, shot(0, 0)), 0);
}

// In a perspective view a path behind a building is hidden by it and shows
// beside it; the top view (a map) draws it over everything.
TEST(Renderer, OverlaysAreDepthTestedInPerspectiveViews) {
  sim::WorldDef def;
  def.obstacles.push_back(Box({0.3, 0.3, 0.6}, {0, 0, 0.3}, 0, {0.2, 0.2, 1, 1}));
  Renderer r(def, Plain(0));
  SceneState s;
  Polyline l;
  l.points_m = {{0.6, -1, 0.002}, {0.6, 1, 0.002}};  // behind the box, seen from -x
  l.color = {1, 0, 0, 1};
  l.width_px = 4;
  s.polylines.push_back(l);
  const Image im = r.Render(LookAtCamera({-2, 0, 0.5}, {0, 0, 0.2}, 0.8), s, 200, 150);
  long red_in_box = 0, red_beside = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      if (!IsRed(im.pixel(x, y))) continue;
      (x > 90 && x < 110 ? red_in_box : red_beside) += 1;  // the box spans 87..113
    }
  EXPECT_EQ(red_in_box, 0);
  EXPECT_GT(red_beside, 50);
  const Image top = r.Render(r.TopView(0), s, 200, 200);
  long red_over_box = 0;
  for (int y = 90; y < 110; ++y)
    for (int x = 140; x < 160; ++x) red_over_box += IsRed(top.pixel(x, y));
  EXPECT_GT(red_over_box, 0);
}

// With the side panel, the colour bar lies in the panel: every pixel left of
// the panel is the same with and without it.
TEST(Renderer, ColourBarsStayOutsideTheArenaInThePanel) {
  sim::WorldDef def;
  Renderer r(def, Plain(0));
  float panel = -1;
  const Camera cam = r.TopView(640, 360, &panel);
  ASSERT_GT(panel, 300);
  SceneState s;
  s.hud.panel_left_px = panel;
  ScalarGrid g;
  g.min_m = Eigen::Vector2d(-1, -1);
  g.max_m = Eigen::Vector2d(1, 1);
  g.nx = g.ny = 4;
  g.values.assign(16, 0.0);
  for (int k = 0; k < 16; ++k) g.values[k] = k;
  g.title = "threat";
  s.grids.push_back(g);
  const Image with = r.Render(cam, s, 640, 360);
  s.grids[0].color_bar = false;
  const Image without = r.Render(cam, s, 640, 360);
  long left = 0, right = 0;
  for (int y = 0; y < 360; ++y)
    for (int x = 0; x < 640; ++x) {
      const bool differs = std::memcmp(with.pixel(x, y), without.pixel(x, y), 3) != 0;
      (x < static_cast<int>(panel) ? left : right) += differs;
    }
  EXPECT_EQ(left, 0);
  EXPECT_GT(right, 500);
}

// A grid on the ground shows in a perspective view, with and without
// multisampling, where no obstacle hides it, and is hidden behind one.
TEST(Renderer, ScalarGridsShowOnTheGroundInPerspectiveViews) {
  sim::WorldDef def;
  def.obstacles.push_back(Box({0.3, 0.3, 0.6}, {0, 0, 0.3}, 0, {0.2, 0.2, 1, 1}));
  for (int msaa : {0, 4}) {
    Renderer r(def, Plain(msaa));
    SceneState s;
    ScalarGrid g;
    g.min_m = Eigen::Vector2d(-3, -3);  // under the whole view
    g.max_m = Eigen::Vector2d(3, 3);
    g.nx = g.ny = 1;
    g.values = {1};
    g.lo = 0;
    g.hi = 1;
    g.colormap = ColorMapKind::kGray;  // white at 1
    g.alpha = 1;
    g.color_bar = false;
    s.grids.push_back(g);
    const Camera cam = LookAtCamera({-2, 0, 0.8}, {0, 0, 0}, 0.8);
    for (int frame = 0; frame < 3; ++frame) {  // the background is cached from the second frame on
      const Image im = r.Render(cam, s, 200, 150);
      long white = 0;
      for (int y = 110; y < 150; ++y)
        for (int x = 0; x < 200; ++x) white += im.pixel(x, y)[0] > 245 && im.pixel(x, y)[1] > 245;
      EXPECT_GT(white, 0.9 * 40 * 200) << "msaa " << msaa << " frame " << frame;
      EXPECT_TRUE(IsBlue(im.pixel(100, 75))) << "msaa " << msaa;  // the box in front of the grid
    }
  }
}

}  // namespace
}  // namespace mrsim::render
