#include "sim/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "render/camera.h"
#include "sim/c2.h"
#include "sim/world_file.h"

namespace mrsim::sim {
namespace {

const std::string kSrc = MRSIM_SOURCE_DIR;

// A camera at p looking along `dir`, image up `up` (body convention: +x_C optical axis).
Eigen::Isometry3d CameraAt(const Eigen::Vector3d& p, const Eigen::Vector3d& dir, const Eigen::Vector3d& up) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d x = dir.normalized();
  const Eigen::Vector3d y = up.cross(x).normalized();
  X.linear().col(0) = x;
  X.linear().col(1) = y;
  X.linear().col(2) = x.cross(y);
  X.translation() = p;
  return X;
}

CameraDef Def(double fov_x, int w, int h, double range) {
  CameraDef d;
  d.fov_x_rad = fov_x;
  d.width_px = w;
  d.height_px = h;
  d.range_m = range;
  return d;
}

TEST(Camera, NadirFootprintIsTheAnalyticRectangle) {
  const CameraSensor cam(Def(1.2, 640, 480, 100));
  const double h = 1.5;
  const Eigen::Isometry3d X = CameraAt({0.3, -0.2, h}, {0, 0, -1}, {1, 0, 0});  // image up = +x
  const auto fp = cam.GroundFootprint(X);
  const double tx = std::tan(0.6), ty = tx * 480.0 / 640.0;
  // Image left (+y_C) is world +y: half-width h tan(fov_x/2) along y, h tan(fov_y/2) along x.
  EXPECT_NEAR(PolygonArea(fp), 4 * h * h * tx * ty, 1e-9);
  for (const auto& p : fp) {
    EXPECT_NEAR(std::abs(p.y() + 0.2), h * tx, 1e-9);
    EXPECT_NEAR(std::abs(p.x() - 0.3), h * ty, 1e-9);
  }
  EXPECT_NEAR(cam.fov_y_rad(), 2 * std::atan(ty), 1e-15);
}

TEST(Camera, RangeClipsTheFootprintToADisk) {
  // Range 1.2 m at height 1 m: disk radius sqrt(1.44 - 1) = 0.663 m, inside the
  // 1.5 x 1.1 m half-size rectangle of a wide camera: the footprint is the disk
  // (a regular 64-gon inscribed in it).
  const CameraSensor cam(Def(2.4, 640, 480, 1.2));
  const auto fp = cam.GroundFootprint(CameraAt({0, 0, 1}, {0, 0, -1}, {1, 0, 0}));
  const double rho = std::sqrt(1.44 - 1.0);
  EXPECT_NEAR(PolygonArea(fp), 0.5 * 64 * rho * rho * std::sin(2 * std::numbers::pi / 64), 1e-9);
}

TEST(Camera, ObliqueFootprintMatchesRayGroundIntersections) {
  // Camera pitched 30 deg below the horizon, looking along +x: the near and far
  // edges of the footprint lie where the bottom and top image rays meet z = 0.
  const double fov_x = 0.8, pitch = 30 * std::numbers::pi / 180, h = 1.0;
  const CameraSensor cam(Def(fov_x, 400, 400, 100));
  const Eigen::Vector3d dir(std::cos(pitch), 0, -std::sin(pitch));
  const auto fp = cam.GroundFootprint(CameraAt({0, 0, h}, dir, {0, 0, 1}));
  double xmin = 1e9, xmax = -1e9;
  for (const auto& p : fp) {
    xmin = std::min(xmin, p.x());
    xmax = std::max(xmax, p.x());
  }
  EXPECT_NEAR(xmin, h / std::tan(pitch + 0.4), 1e-9);
  EXPECT_NEAR(xmax, h / std::tan(pitch - 0.4), 1e-9);
}

TEST(Camera, FrustumAndRangeDecideWhatIsInView) {
  const CameraSensor cam(Def(1.0, 100, 100, 2.0));
  const Eigen::Isometry3d X = CameraAt({0, 0, 1}, {0, 0, -1}, {1, 0, 0});
  const double edge = std::tan(0.5);  // at 1 m below the camera
  EXPECT_TRUE(cam.InView(X, {0, 0, 0}));
  EXPECT_TRUE(cam.InView(X, {0, 0.99 * edge, 0}));
  EXPECT_FALSE(cam.InView(X, {0, 1.01 * edge, 0}));
  EXPECT_FALSE(cam.InView(X, {0, 0, 1.5}));    // behind
  EXPECT_FALSE(cam.InView(X, {0, 0, -1.01}));  // beyond range (2.01 m)
  EXPECT_TRUE(cam.InView(X, {0, 0, -0.99}));
}

std::string OcclusionWorld(bool building) {
  std::string w =
      "<?xml version=\"1.0\"?>\n<sdf version=\"1.9\" xmlns:mrsim=\"https://mrsim.dev/sdf/1\">\n<world name=\"w\">\n"
      "<mrsim:arena><mrsim:min>-2 -2</mrsim:min><mrsim:max>2 2</mrsim:max></mrsim:arena>\n";
  if (building)
    w += "<model name=\"b\"><static>true</static><pose>0 0 0.25 0 0 0</pose><link name=\"l\"><collision name=\"c\">"
         "<geometry><box><size>0.2 0.2 0.5</size></box></geometry></collision></link></model>\n";
  w += "<mrsim:threat name=\"t1\"><mrsim:type>1</mrsim:type><mrsim:position>0.2 0 0.02</mrsim:position></mrsim:threat>\n"
       "</world>\n</sdf>\n";
  return w;
}

TEST(Camera, RenderedFramesShowExactlyWhatTheSensorHasInView) {
  // render::BodyCamera at the sensor's frame with its vertical fov: a point
  // projects inside the W x H image iff the sensor's frustum contains it.
  const CameraSensor cam(Def(1.1, 640, 360, 1e3));
  const Eigen::Isometry3d X = CameraAt({0.2, -0.1, 1.3}, {0.3, 0.2, -1}, {1, 0, 0});
  const render::Camera view = render::BodyCamera(X, Eigen::Isometry3d::Identity(), cam.fov_y_rad(), 0.01, 1e3);
  planners::Rng rng(3);
  int inside = 0;
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector3d p(rng.Uniform(-3, 3), rng.Uniform(-3, 3), rng.Uniform(-0.5, 1.0));
    Eigen::Vector2d uv(-1, -1);
    const bool front = render::ProjectToPixel(view, 640, 360, p, &uv);
    const bool in_image = front && uv.x() >= 0 && uv.x() <= 640 && uv.y() >= 0 && uv.y() <= 360;
    if (front && std::abs(std::min({uv.x(), 640 - uv.x(), uv.y(), 360 - uv.y()})) < 1e-6) continue;  // border
    EXPECT_EQ(in_image, cam.InView(X, p)) << p.transpose();
    inside += in_image;
  }
  EXPECT_GT(inside, 500);
}

TEST(Camera, ABuildingHidesTheThreatThatIsSeenWithoutIt) {
  const CameraSensor cam(Def(1.2, 640, 480, 3.0));
  // From the west at 1 m height, looking at the threat east of the building.
  const Eigen::Vector3d eye(-0.8, 0, 1.0), threat(0.2, 0, 0.02);
  const Eigen::Isometry3d X = CameraAt(eye, threat - eye, {0, 0, 1});
  // The segment passes x = -0.1 (west wall) at z = 1 - 0.98 * 0.7 / 1.0 = 0.314 < 0.5: blocked.
  const WorldDef with = ParseWorld(OcclusionWorld(true), "with.world");
  const WorldDef without = ParseWorld(OcclusionWorld(false), "without.world");
  const Geometry g_with(with), g_without(without);
  planners::Rng rng(1);
  std::vector<Detection> a, b;
  cam.Detect(X, with.threats, {}, g_with, rng, &a);
  cam.Detect(X, without.threats, {}, g_without, rng, &b);
  EXPECT_TRUE(a.empty());
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].truth, 0);
  EXPECT_EQ(b[0].p_m, threat);  // no noise configured
  // Straight above the threat the building is not in the way.
  const Eigen::Isometry3d above = CameraAt({0.2, 0, 1.0}, {0, 0, -1}, {1, 0, 0});
  EXPECT_TRUE(cam.Sees(above, threat, g_with));
}

TEST(Camera, SameSeedSameDetections) {
  CameraDef d = Def(1.2, 640, 480, 3.0);
  d.position_sigma_m = 0.05;
  d.miss_probability = 0.3;
  d.false_alarm_probability = 0.5;
  const CameraSensor cam(d);
  WorldDef w;
  w.arena_min_m = {-2, -2};
  w.arena_max_m = {2, 2};
  for (int i = 0; i < 20; ++i) {
    ThreatDef t;
    t.name = std::to_string(i);
    t.type = 1 + i % 3;
    t.position_m = Eigen::Vector3d(-0.5 + 0.05 * i, 0.1 * (i % 5) - 0.2, 0);
    w.threats.push_back(t);
  }
  const Geometry g(w);
  const Eigen::Isometry3d X = CameraAt({0, 0, 1.2}, {0, 0, -1}, {1, 0, 0});
  auto run = [&](std::uint64_t seed) {
    planners::Rng rng(seed);
    std::vector<Detection> out;
    for (int pass = 0; pass < 50; ++pass) cam.Detect(X, w.threats, {}, g, rng, &out);
    return out;
  };
  const auto a = run(7), b = run(7), c = run(8);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].p_m, b[i].p_m);
    EXPECT_EQ(a[i].truth, b[i].truth);
  }
  bool differ = a.size() != c.size();
  for (size_t i = 0; !differ && i < a.size(); ++i) differ = a[i].p_m != c[i].p_m;
  EXPECT_TRUE(differ);
  // The miss rate and the noise are what the def says (50 passes x 20 threats).
  int hits = 0, false_alarms = 0;
  double sq = 0;
  for (const auto& det : a) {
    if (det.truth < 0) {
      ++false_alarms;
      continue;
    }
    ++hits;
    sq += (det.p_m - w.threats[det.truth].position_m).head<2>().squaredNorm();
  }
  EXPECT_NEAR(hits / 1000.0, 0.7, 0.05);
  EXPECT_NEAR(false_alarms / 50.0, 0.5, 0.2);
  EXPECT_NEAR(std::sqrt(sq / (2 * hits)), 0.05, 0.005);
}

TEST(Camera, WorldFileCameraElementAndErrors) {
  const std::string head =
      "<?xml version=\"1.0\"?>\n<sdf version=\"1.9\" xmlns:mrsim=\"https://mrsim.dev/sdf/1\">\n<world name=\"w\">\n"
      "<include><uri>../models/quadrotor.urdf</uri><name>u</name><pose>0 0 1 0 0 0</pose>\n"
      "<mrsim:uav><mrsim:waypoint>0.5 0.5</mrsim:waypoint>\n";
  const std::string tail = "</mrsim:uav></include>\n</world>\n</sdf>\n";
  const WorldDef def = ParseWorld(head +
                                      "<mrsim:camera><mrsim:fov>0.9</mrsim:fov><mrsim:resolution>320 240</mrsim:resolution>"
                                      "<mrsim:range>2.5</mrsim:range><mrsim:position_sigma>0.02</mrsim:position_sigma>"
                                      "<mrsim:miss_probability>0.1</mrsim:miss_probability></mrsim:camera>\n" +
                                      tail,
                                  kSrc + "/worlds/x.world");
  const CameraDef& c = def.uavs.at(0).camera;
  EXPECT_EQ(c.fov_x_rad, 0.9);
  EXPECT_EQ(c.width_px, 320);
  EXPECT_EQ(c.height_px, 240);
  EXPECT_EQ(c.range_m, 2.5);
  EXPECT_EQ(c.position_sigma_m, 0.02);
  EXPECT_EQ(c.miss_probability, 0.1);
  // Written back by WorldToSdf and read again: the same camera.
  const std::string dir = ::testing::TempDir();
  const WorldDef again = ParseWorld(WorldToSdf(def, dir), dir + "/again.world");
  const CameraDef& c2 = again.uavs.at(0).camera;
  EXPECT_EQ(c2.fov_x_rad, c.fov_x_rad);
  EXPECT_EQ(c2.width_px, c.width_px);
  EXPECT_EQ(c2.height_px, c.height_px);
  EXPECT_EQ(c2.range_m, c.range_m);
  EXPECT_EQ(c2.position_sigma_m, c.position_sigma_m);
  EXPECT_EQ(c2.miss_probability, c.miss_probability);
  EXPECT_FALSE(c2.look_at_m.has_value());
  try {
    ParseWorld(head + "<mrsim:camera>\n<mrsim:miss_probability>1.5</mrsim:miss_probability></mrsim:camera>\n" + tail,
               kSrc + "/worlds/x.world");
    FAIL() << "accepted a probability of 1.5";
  } catch (const FileError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].line, 7);
    EXPECT_NE(e.diagnostics()[0].element.find("miss_probability"), std::string::npos);
  }
}

TEST(ThreatMapC2, UniformAtStartSumsToOneAndPeaksAtDetectedThreats) {
  WorldDef w;
  w.arena_min_m = {-1, -1};
  w.arena_max_m = {1, 1};
  C2Options o;
  o.rows = 20;
  o.cols = 25;
  C2Vehicle c2(w, o);
  const auto& map = c2.threat_map();
  EXPECT_NEAR((map.p() - 1.0 / 500).abs().maxCoeff(), 0, 1e-18);
  // Observe the left half; one type-2 threat there.
  planners::CellMask obs = c2.EmptyMask();
  for (int r = 0; r < map.rows(); ++r)
    for (int c = 0; c < map.cols(); ++c) obs(r, c) = map.CellCenter(r, c).x() < 0;
  const std::vector<Detection> det = {{{-0.5, 0.32, 0}, 2, 0}};
  const Eigen::ArrayXXd before = map.p();
  c2.Update(1.0, det, obs);
  EXPECT_NEAR(map.p().sum(), 1.0, 1e-12);
  Eigen::Index r, c;
  map.p().maxCoeff(&r, &c);
  EXPECT_EQ(Eigen::Vector2i(r, c), map.CellOf({-0.5, 0.32}));
  // (2.10) by hand for one observed cell, relative to one unobserved cell (2.11
  // scales both by the same factor).
  const double sigma = o.sigma_scale * w.mission.engagement.threat_types[1].attack_range_m;
  const Eigen::Vector2d x0 = map.CellCenter(3, 4);  // observed; (3, 20) is not
  const double p0 = std::exp(-(x0 - Eigen::Vector2d(-0.5, 0.32)).squaredNorm() / (2 * sigma * sigma));
  EXPECT_NEAR(map.p()(3, 4) / map.p()(3, 20), p0 / o.map.prior_level, 1e-9 * p0 / o.map.prior_level);
  EXPECT_NEAR(before(3, 20), 1.0 / 500, 1e-18);
  // A second update without detections, the other half in view, keeps the
  // known threat on the map (its level is remembered) and the never-seen
  // cells on the left at the prior's share.
  const Eigen::Vector2i pk = map.CellOf({-0.5, 0.32});
  const double ratio = map.p()(pk.x(), pk.y()) / map.p()(10, 2);
  c2.Update(2.0, {}, !obs);
  EXPECT_NEAR(map.p()(pk.x(), pk.y()) / map.p()(10, 2), ratio, 1e-9 * ratio);
  EXPECT_NEAR(map.p().sum(), 1.0, 1e-12);
  map.p().maxCoeff(&r, &c);
  EXPECT_EQ(Eigen::Vector2i(r, c), map.CellOf({-0.5, 0.32}));
  ASSERT_EQ(c2.known_threats().size(), 1u);
  EXPECT_EQ(c2.known_threats()[0].type, 2);
  // A second, nearby detection of the same type is associated, not a new threat.
  c2.Update(3.0, std::vector<Detection>{{{-0.45, 0.32, 0}, 2, 0}}, obs);
  ASSERT_EQ(c2.known_threats().size(), 1u);
  EXPECT_NEAR(c2.known_threats()[0].p_m.x(), -0.475, 1e-12);
  // Everything observed and every threat destroyed: nothing to prefer, uniform again.
  c2.SetAlive(0, false);
  c2.Update(4.0, {}, planners::CellMask::Constant(map.rows(), map.cols(), true));
  EXPECT_NEAR((map.p() - 1.0 / 500).abs().maxCoeff(), 0, 1e-15);
}

TEST(ThreatMapC2, AFalseAlarmSeenAgainWithoutDetectionsIsDismissed) {
  WorldDef w;
  w.arena_min_m = {-1, -1};
  w.arena_max_m = {1, 1};
  C2Options o;
  o.rows = o.cols = 20;
  C2Vehicle c2(w, o);
  const planners::CellMask all = planners::CellMask::Constant(20, 20, true);
  c2.Update(1.0, std::vector<Detection>{{{0.33, 0.33, 0}, 1, -1}}, all);
  const Eigen::Vector2i cell = c2.threat_map().CellOf({0.33, 0.33});
  EXPECT_GT(c2.threat_map().p()(cell.x(), cell.y()), 0.01);
  c2.Update(2.0, {}, all);
  c2.Update(3.0, {}, all);
  EXPECT_FALSE(c2.known_threats()[0].dismissed);  // two misses: kept
  c2.Update(4.0, {}, all);
  EXPECT_TRUE(c2.known_threats()[0].dismissed);   // the third: dismissed, the map forgets it
  EXPECT_NEAR((c2.threat_map().p() - 1.0 / 400).abs().maxCoeff(), 0, 1e-15);
  // A detection in between resets the count.
  C2Vehicle c3(w, o);
  c3.Update(1.0, std::vector<Detection>{{{0.33, 0.33, 0}, 1, 0}}, all);
  c3.Update(2.0, {}, all);
  c3.Update(3.0, {}, all);
  c3.Update(4.0, std::vector<Detection>{{{0.34, 0.33, 0}, 1, 0}}, all);
  c3.Update(5.0, {}, all);
  c3.Update(6.0, {}, all);
  EXPECT_FALSE(c3.known_threats()[0].dismissed);
  EXPECT_EQ(c3.known_threats()[0].detections, 2);
}

TEST(ThreatMap, LiteralFormulaSumsToOneAndPeaksAtTheThreat) {
  planners::ThreatMapOptions lit;
  lit.literal = true;
  planners::ThreatMap map({0, 0}, {2, 1}, 10, 20, lit);
  EXPECT_NEAR(map.p().sum(), 1.0, 1e-12);
  planners::CellMask obs = planners::CellMask::Constant(10, 20, false);
  obs.block(0, 0, 10, 10).setConstant(true);  // x < 1
  const std::vector<planners::ThreatEstimate> threats = {{{0.55, 0.45}, 0.1}};
  map.Update(obs, threats);
  EXPECT_NEAR(map.p().sum(), 1.0, 1e-12);
  Eigen::Index r, c;
  map.p().maxCoeff(&r, &c);
  EXPECT_EQ(Eigen::Vector2i(r, c), Eigen::Vector2i(4, 5));
  // (2.10)-(2.11) by hand: observed cell (4, 5) holds exp(-|x_c - x_j|^2 / 2 sigma^2)
  // = 1 (its centre is the threat), an unobserved cell 1/200, before normalising.
  EXPECT_NEAR(map.p()(4, 5) / map.p()(4, 15), 200.0, 1e-9);
}

TEST(ThreatMapC2, ObservedCellsStopAtBuildings) {
  const WorldDef w = ParseWorld(OcclusionWorld(true), "with.world");
  C2Vehicle c2(w);
  const CameraSensor cam(Def(1.2, 640, 480, 5.0));
  planners::CellMask obs = c2.EmptyMask();
  const Geometry g(w);
  // From the west, low: the cells just east of the building are hidden.
  const Eigen::Vector3d eye(-1.0, 0, 0.6);
  cam.MarkObserved(CameraAt(eye, Eigen::Vector3d(0.5, 0, 0) - eye, {0, 0, 1}), c2.threat_map(), g, &obs);
  const auto& map = c2.threat_map();
  EXPECT_TRUE(obs(map.CellOf({-0.3, 0}).x(), map.CellOf({-0.3, 0}).y()));
  EXPECT_FALSE(obs(map.CellOf({0.2, 0}).x(), map.CellOf({0.2, 0}).y()));
  EXPECT_TRUE(obs(map.CellOf({0.2, 0.5}).x(), map.CellOf({0.2, 0.5}).y()));
}

}  // namespace
}  // namespace mrsim::sim
