// `mrsim exp surveillance WORLD`: the UAVs of a world patrol their waypoints in
// Bullet (sim/uav.h), their gimbal cameras detect threats where nothing blocks
// the view (sim/camera.h), and the C2 vehicle fuses the detections every
// second into the threat map (2.10)–(2.11) and the known-threat list
// (sim/c2.h). Writes detection statistics, flight errors, threat-map PNGs,
// camera-view PNGs and, optionally, a video (thesis Sect. 2.2–2.3).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/visibility_maps.h"
#include "experiments/plan_problem.h"
#include "planners/rng.h"
#include "render/image.h"
#include "render/recorder.h"
#include "render/renderer.h"
#include "sim/c2.h"
#include "sim/camera.h"
#include "sim/geometry.h"
#include "sim/uav.h"
#include "sim/world_file.h"

namespace mrsim::experiments {
namespace {

using nlohmann::json;

struct Options {
  std::string world;
  std::string out = "out/surveillance";
  std::string video;
  std::uint64_t seed = 1;
  double duration_s = 120;
  int rows = 40, cols = 40;
  double map_png_every_s = 20;  // threat-map and camera-view stills
  double frame_every_s = 0.5;   // video frames (sim time)
};

const char* kUsage =
    "usage: mrsim exp surveillance WORLD [--out DIR] [--video FILE.mp4] [--seed N] [--duration S] [--grid RxC]\n"
    "The world's UAVs patrol their waypoints (limit-cycle navigation, Bullet quadrotors), their\n"
    "gimbal cameras detect threats by line of sight, and the C2 vehicle updates the threat map\n"
    "every second. Writes DIR/summary.json, DIR/threats.csv, DIR/detections.csv, DIR/uav_track.csv,\n"
    "DIR/threat_map_tXXX.png, DIR/camera_<uav>_tXXX.png (README \"Surveillance\").\n"
    "  --duration S   simulated time [s] (default 120)\n"
    "  --grid RxC     threat-map cells N_ROW x N_COL (default 40x40)\n";

double ParsePositive(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x) || x <= 0 || x > 1e6)
    throw InputError(flag + ": expected a positive number of seconds, got \"" + v + "\"");
  return x;
}

Options ParseArgs(const Args& args) {
  Options o;
  ArgCursor cur(args, kUsage);
  while (cur.Next()) {
    const std::string& a = cur.arg();
    if (a == "--out") {
      o.out = cur.Value();
    } else if (a == "--video") {
      o.video = cur.Value();
    } else if (a == "--seed") {
      o.seed = ParseSeed("--seed", cur.Value());
    } else if (a == "--duration") {
      o.duration_s = ParsePositive("--duration", cur.Value());
    } else if (a == "--grid") {
      const std::string& v = cur.Value();
      int r = 0, c = 0;
      char x = 0, extra = 0;
      if (std::sscanf(v.c_str(), "%d%c%d%c", &r, &x, &c, &extra) != 3 || x != 'x' || r < 1 || c < 1 || r > 1000 || c > 1000)
        throw InputError("--grid: expected ROWSxCOLS with 1..1000 each, got \"" + v + "\"");
      o.rows = r;
      o.cols = c;
    } else {
      cur.Positional(&o.world, "surveillance", "world file");
    }
  }
  cur.Require(o.world, "WORLD");
  return o;
}

struct FlightError {
  double sum_ct2 = 0, max_ct = 0, sum_alt2 = 0, max_alt = 0, max_tilt = 0, path_m = 0;
  long n = 0;
  Eigen::Vector3d last = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

struct ThreatStat {
  double first_detection_s = -1;
  int detections = 0;
  int passes_in_view = 0;  // frustum and range, ignoring obstacles
  int passes_seen = 0;     // ... and line of sight clear
};

std::string Stamp(const char* prefix, double t, const char* suffix) {
  char b[128];
  std::snprintf(b, sizeof b, "%s_t%03d%s", prefix, static_cast<int>(std::lround(t)), suffix);
  return b;
}

const render::Rgba kUavColors[] = {{0.1f, 0.55f, 0.15f, 1}, {0.1f, 0.25f, 0.85f, 1}, {0.8f, 0.4f, 0.05f, 1}};

}  // namespace

int RunExpSurveillanceCommand(const Args& args) {
  const Options opt = ParseArgs(args);
  const auto wall0 = std::chrono::steady_clock::now();
  const sim::WorldDef def = sim::LoadWorldFile(opt.world);
  if (def.uavs.empty()) throw InputError(opt.world + ": the world has no UAVs (<include> with <mrsim:uav>)");
  if (def.threats.empty()) throw InputError(opt.world + ": the world has no <mrsim:threat>");

  sim::UavSim uavs(def);
  const sim::Geometry geometry(def);
  sim::C2Options c2o;
  c2o.rows = opt.rows;
  c2o.cols = opt.cols;
  sim::C2Vehicle c2(def, c2o);
  const int nu = uavs.uav_count();
  const int nt = static_cast<int>(def.threats.size());
  std::vector<sim::CameraSensor> cameras;
  std::vector<planners::Rng> rngs;  // one stream per UAV: (seed, UAV index)
  for (int i = 0; i < nu; ++i) {
    cameras.emplace_back(uavs.uav_def(i).camera);
    rngs.push_back(planners::Rng::Derive(opt.seed, {static_cast<std::uint64_t>(i)}));
  }

  std::filesystem::create_directories(opt.out);
  std::unique_ptr<render::EpisodeRecorder> recorder;
  if (!opt.video.empty()) {
    const auto parent = std::filesystem::path(opt.video).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    render::RecorderOptions rec;
    rec.width = 720;
    rec.height = 720;
    rec.video.fps = 10;
    rec.renderer.threat_ranges = false;
    recorder = std::make_unique<render::EpisodeRecorder>(def, opt.video, rec);
  }
  render::RendererOptions still_opt;
  still_opt.threat_ranges = false;
  render::Renderer still(def, still_opt);

  std::vector<FlightError> fe(nu);
  std::vector<ThreatStat> ts(nt);
  std::vector<std::vector<Eigen::Vector3d>> trails(nu);
  std::ostringstream det_csv, track_csv;
  det_csv << "t,uav,truth,type,x,y\n";
  track_csv << "t,uav,x,y,z,x_d,y_d,z_d,psi_d,tilt,gimbal_roll,gimbal_tilt\n";
  int false_detections = 0, total_detections = 0;

  auto scene_at = [&](double t) {
    render::SceneState s;
    s.time_s = t;
    render::ScalarGrid g;
    const planners::ThreatMap& map = c2.threat_map();
    g.min_m = map.min_m();
    g.max_m = map.max_m();
    g.nx = map.cols();
    g.ny = map.rows();
    g.values.resize(static_cast<size_t>(g.nx) * g.ny);
    // log10 p over three decades below the maximum: never-observed cells (the
    // prior) show as a low level, observed cells far from every known threat
    // (p ~ 0) as black, known threats as bright peaks.
    const double top = std::log10(map.p().maxCoeff());
    for (int r = 0; r < g.ny; ++r)
      for (int c = 0; c < g.nx; ++c)
        g.values[static_cast<size_t>(r) * g.nx + c] = std::max(std::log10(std::max(map.p()(r, c), 1e-300)), top - 3);
    g.lo = top - 3;
    g.hi = top;
    g.colormap = render::ColorMapKind::kHeat;
    g.alpha = 0.65f;
    g.title = "log10 p";
    s.grids.push_back(std::move(g));
    for (int i = 0; i < nu; ++i) {
      s.robots.push_back({uavs.uav_name(i), uavs.state(i).X_WB, true});
      const render::Rgba c = kUavColors[i % 3];
      render::Polyline fp;  // the footprint now (the C2 pass uses the one of its own time)
      for (const auto& p : cameras[i].GroundFootprint(uavs.camera_pose(i))) fp.points_m.emplace_back(p.x(), p.y(), 0.004);
      fp.closed = true;
      fp.color = c;
      fp.width_px = 2.5f;
      if (fp.points_m.size() >= 3) s.polylines.push_back(fp);
      render::Polyline tr;
      tr.points_m = trails[i];
      tr.color = {c.r, c.g, c.b, 0.6f};
      tr.width_px = 1.5f;
      s.polylines.push_back(tr);
    }
    for (const sim::KnownThreat& k : c2.known_threats()) {
      if (k.dismissed) continue;
      render::Marker m;
      m.p_m = Eigen::Vector3d(k.p_m.x(), k.p_m.y(), 0.005);
      m.shape = render::MarkerShape::kCross;
      m.size_px = 12;
      m.color = k.truth >= 0 ? render::Rgba{0.05f, 0.05f, 0.05f, 1} : render::Rgba{0.9f, 0.0f, 0.9f, 1};
      s.markers.push_back(m);
    }
    return s;
  };

  const double dt = uavs.dt_s();
  const long steps = std::lround(opt.duration_s / dt);
  const long c2_every = std::max(1L, std::lround(c2o.period_s / dt));
  const long frame_every = std::max(1L, std::lround(opt.frame_every_s / dt));
  const long png_every = std::max(1L, std::lround(opt.map_png_every_s / dt));
  const long track_every = std::max(1L, std::lround(0.1 / dt));
  std::vector<sim::Detection> detections;
  planners::CellMask observed = c2.EmptyMask();
  std::vector<std::string> pngs;
  for (long k = 1; k <= steps; ++k) {
    uavs.Step();
    const double t = uavs.time_s();
    for (int i = 0; i < nu; ++i) {
      const sim::UavState s = uavs.state(i);
      const sim::UavReference& r = uavs.reference(i);
      const Eigen::Vector3d p = s.X_WB.translation();
      FlightError& e = fe[i];
      if (t > 3.0) {  // after the start transient
        const double ct = -std::sin(r.s.psi_rad) * (p.x() - r.s.x_m) + std::cos(r.s.psi_rad) * (p.y() - r.s.y_m);
        const double alt = p.z() - r.s.h_m;
        e.sum_ct2 += ct * ct;
        e.sum_alt2 += alt * alt;
        e.max_ct = std::max(e.max_ct, std::abs(ct));
        e.max_alt = std::max(e.max_alt, std::abs(alt));
        ++e.n;
      }
      e.max_tilt = std::max(e.max_tilt, s.tilt_rad);
      if (e.last.allFinite()) e.path_m += (p - e.last).norm();
      e.last = p;
      if (k % track_every == 0) {
        char row[320];
        std::snprintf(row, sizeof row, "%.3f,%s,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", t,
                      uavs.uav_name(i).c_str(), p.x(), p.y(), p.z(), r.s.x_m, r.s.y_m, r.s.h_m, r.s.psi_rad, s.tilt_rad,
                      s.gimbal_roll_rad, s.gimbal_tilt_rad);
        track_csv << row;
        trails[i].emplace_back(p.x(), p.y(), 0.003);
      }
    }
    if (k % c2_every == 0) {  // the cameras' pass and the C2 update (Sect. 2.2.1)
      detections.clear();
      observed.setConstant(false);
      for (int i = 0; i < nu; ++i) {
        const Eigen::Isometry3d X_WC = uavs.camera_pose(i);
        for (int j = 0; j < nt; ++j)
          if (cameras[i].InView(X_WC, def.threats[j].position_m)) {
            ++ts[j].passes_in_view;
            if (geometry.LineOfSight(X_WC.translation(), def.threats[j].position_m)) ++ts[j].passes_seen;
          }
        const size_t before = detections.size();
        cameras[i].Detect(X_WC, def.threats, {}, geometry, rngs[i], &detections);
        for (size_t d = before; d < detections.size(); ++d) {
          const sim::Detection& dd = detections[d];
          char row[200];
          std::snprintf(row, sizeof row, "%.3f,%s,%d,%d,%.5f,%.5f\n", t, uavs.uav_name(i).c_str(), dd.truth, dd.type,
                        dd.p_m.x(), dd.p_m.y());
          det_csv << row;
          ++total_detections;
          if (dd.truth < 0) {
            ++false_detections;
          } else {
            ThreatStat& st = ts[dd.truth];
            if (st.first_detection_s < 0) st.first_detection_s = t;
            ++st.detections;
          }
        }
        cameras[i].MarkObserved(X_WC, c2.threat_map(), geometry, &observed);
      }
      c2.Update(t, detections, observed);
    }
    if (recorder && k % frame_every == 0) recorder->AddFrame(scene_at(t));
    if (k % png_every == 0 || k == steps) {
      const std::string name = Stamp("threat_map", t, ".png");
      render::WritePng(still.Render(still.TopView(), scene_at(t), 800, 800), opt.out + "/" + name);
      pngs.push_back(name);
      std::ostringstream grid_csv;  // the map itself, row 0 at the arena's min y
      const planners::ThreatMap& map = c2.threat_map();
      for (int r = 0; r < map.rows(); ++r)
        for (int c = 0; c < map.cols(); ++c) grid_csv << map.p()(r, c) << (c + 1 < map.cols() ? "," : "\n");
      sim::WriteFileAtomic(opt.out + "/" + Stamp("threat_map", t, ".csv"), grid_csv.str());
      // Each camera's own view (render::BodyCamera at the gimbal's camera frame).
      for (int i = 0; i < nu; ++i) {
        const sim::CameraSensor& cam = cameras[i];
        const render::Camera view =
            render::BodyCamera(uavs.camera_pose(i), Eigen::Isometry3d::Identity(), cam.fov_y_rad(), 0.02, cam.def().range_m);
        const std::string cname = Stamp(("camera_" + uavs.uav_name(i)).c_str(), t, ".png");
        render::SceneState seen;  // what the camera sees: the world and the other robots, no overlays
        seen.time_s = t;
        for (int u = 0; u < nu; ++u) seen.robots.push_back({uavs.uav_name(u), uavs.state(u).X_WB, true});
        render::WritePng(still.Render(view, seen, cam.def().width_px, cam.def().height_px), opt.out + "/" + cname);
        pngs.push_back(cname);
      }
    }
  }
  if (recorder) recorder->Close();

  // --- Visibility maps (thesis Fig. 2.7): one per threat and the common map
  // (2.15) over the (all live) threats, on the sampled signed-distance grid
  // (planners/visibility), to DIR/visibility/.
  std::vector<VisibilityThreat> vis_threats;
  for (const sim::ThreatDef& t : def.threats) vis_threats.push_back({t, true});
  std::filesystem::create_directories(opt.out + "/visibility");
  const std::vector<std::string> vis_pngs = WriteVisibilityPngs(def, vis_threats, opt.out + "/visibility");

  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  json summary;
  summary["world"] = opt.world;
  summary["seed"] = opt.seed;
  summary["duration_s"] = uavs.time_s();
  summary["dt_s"] = dt;
  summary["wall_time_s"] = wall;
  summary["grid"] = {{"rows", opt.rows}, {"cols", opt.cols}};
  summary["visibility_pngs"] = vis_pngs.size();
  summary["uavs"] = json::array();
  for (int i = 0; i < nu; ++i) {
    const FlightError& e = fe[i];
    json u;
    u["name"] = uavs.uav_name(i);
    u["waypoints_reached"] = uavs.navigator(i).reached_count();
    u["cross_track_rms_m"] = std::sqrt(e.sum_ct2 / std::max(1L, e.n));
    u["cross_track_max_m"] = e.max_ct;
    u["altitude_rms_m"] = std::sqrt(e.sum_alt2 / std::max(1L, e.n));
    u["altitude_max_m"] = e.max_alt;
    u["max_tilt_rad"] = e.max_tilt;
    u["path_length_m"] = e.path_m;
    summary["uavs"].push_back(u);
  }
  std::ostringstream th_csv;
  th_csv << "name,type,x,y,detected,first_detection_s,detections,passes_in_view,passes_seen\n";
  int detected = 0, hidden = 0;
  double sum_first = 0;
  json threats = json::array();
  for (int j = 0; j < nt; ++j) {
    const ThreatStat& st = ts[j];
    const sim::ThreatDef& t = def.threats[j];
    const bool det = st.first_detection_s >= 0;
    detected += det;
    if (det) sum_first += st.first_detection_s;
    if (!det && st.passes_in_view > 0 && st.passes_seen == 0) ++hidden;
    char row[256];
    std::snprintf(row, sizeof row, "%s,%d,%.4f,%.4f,%d,%s,%d,%d,%d\n", t.name.c_str(), t.type, t.position_m.x(),
                  t.position_m.y(), det ? 1 : 0, det ? std::to_string(st.first_detection_s).c_str() : "", st.detections,
                  st.passes_in_view, st.passes_seen);
    th_csv << row;
    threats.push_back({{"name", t.name},
                       {"type", t.type},
                       {"detected", det},
                       {"first_detection_s", det ? json(st.first_detection_s) : json(nullptr)},
                       {"detections", st.detections},
                       {"passes_in_view", st.passes_in_view},
                       {"passes_seen", st.passes_seen}});
  }
  int false_known = 0, known = 0, dismissed_false = 0, dismissed_true = 0;
  for (const auto& k : c2.known_threats()) {
    if (k.dismissed) {
      (k.truth < 0 ? dismissed_false : dismissed_true) += 1;
      continue;
    }
    ++known;
    false_known += k.truth < 0;
  }
  summary["detection"] = {{"true_threats", nt},
                          {"detected", detected},
                          {"missed", nt - detected},
                          {"missed_hidden_by_obstacles", hidden},
                          {"false_detections", false_detections},
                          {"detections_total", total_detections},
                          {"known_threats", known},
                          {"false_known_threats", false_known},
                          {"dismissed_false_alarms", dismissed_false},
                          {"dismissed_true_threats", dismissed_true},
                          {"mean_time_to_first_detection_s", detected ? json(sum_first / detected) : json(nullptr)}};
  summary["threats"] = threats;
  summary["threat_map"] = {{"updates", c2.threat_map().update_count()},
                           {"sum", c2.threat_map().p().sum()},
                           {"max", c2.threat_map().p().maxCoeff()}};
  summary["images"] = pngs;
  if (recorder) summary["video"] = {{"file", opt.video}, {"frames", recorder->frame_count()}};
  sim::WriteFileAtomic(opt.out + "/threats.csv", th_csv.str());
  sim::WriteFileAtomic(opt.out + "/detections.csv", det_csv.str());
  sim::WriteFileAtomic(opt.out + "/uav_track.csv", track_csv.str());
  sim::WriteFileAtomic(opt.out + "/summary.json", summary.dump(2) + "\n");
  json brief = summary;
  brief.erase("threats");
  brief.erase("images");
  std::cout << brief.dump(2) << "\n";
  return 0;
}

}  // namespace mrsim::experiments
