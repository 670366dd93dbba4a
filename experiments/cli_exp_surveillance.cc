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
#include <tuple>

#include <nlohmann/json.hpp>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/film.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "experiments/visibility_maps.h"
#include "planners/team/policy.h"
#include "render/image.h"
#include "render/recorder.h"
#include "render/renderer.h"
#include "render/world_scene.h"
#include "sim/episode.h"
#include "sim/model.h"
#include "sim/world.h"

namespace mrsim::experiments {
namespace {

using nlohmann::json;

struct Options {
  std::string world;
  std::string out = "out/surveillance";
  std::string video;
  FilmSettings film;
  std::uint64_t seed = 1;
  double duration_s = 120;
  int rows = 40, cols = 40;
  double map_png_every_s = 20;  // threat-map and camera-view stills
};

const std::string kUsage = std::string(
    "usage: mrsim exp surveillance WORLD [--out DIR] [--video FILE.mp4] [--seed N] [--duration S] [--grid RxC]\n"
    "                                    [--view V] [--size WxH] [--fps F] [--speed S] [--hold S]\n"
    "The world's UAVs patrol their waypoints (limit-cycle navigation, Bullet quadrotors), their\n"
    "gimbal cameras detect threats by line of sight, and the C2 vehicle updates the threat map\n"
    "every second. Writes DIR/summary.json, DIR/threats.csv, DIR/detections.csv, DIR/uav_track.csv,\n"
    "DIR/threat_map_tXXX.png and .csv, DIR/camera_<uav>_tXXX.png every 20 s, and the visibility maps\n"
    "of the world's threats in DIR/visibility/ (docs/surveillance.md).\n"
    "  --out DIR      output folder (default out/surveillance)\n"
    "  --video FILE   also film the patrol (default: no video)\n"
    "  --seed N       random seed of the cameras' noise, misses and false alarms (default 1)\n"
    "  --duration S   simulated time [s] (default 120)\n"
    "  --grid RxC     threat-map cells N_ROW x N_COL (default 40x40)\n"
    "The threat-map PNGs use --view and --size too.\n") +
    kFilmUsage;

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
      o.duration_s = cur.PositiveNumber(1e6);
    } else if (a == "--grid") {
      std::tie(o.rows, o.cols) = cur.Pair(1000);
    } else if (ParseFilmFlag(cur, &o.film)) {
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

// Flight errors, tracks, detection statistics, video frames and the
// threat-map and camera stills of a patrol (the World makes the camera passes
// and C2 updates; this observer only reads them).
class SurveillanceOutputs final : public sim::EpisodeObserver {
 public:
  SurveillanceOutputs(const sim::Model& model, const Options& opt, const planners::team::UavPatrol& patrol, long steps)
      : opt_(opt), patrol_(patrol), steps_(steps), still_(model, StillOptions()),
        film_(model, opt.video, opt.film, StillOptions()) {
    const int nu = static_cast<int>(model.uavs().size());
    fe_.resize(nu);
    ts_.resize(model.def().threats.size());
    trails_.resize(nu);
    det_csv_ << "t,uav,truth,type,x,y\n";
    track_csv_ << "t,uav,x,y,z,x_d,y_d,z_d,psi_d,tilt,gimbal_roll,gimbal_tilt\n";
  }
  void ObserveStep(const sim::World& world) override {
    if (film_.Due(world.time_s())) film_.Capture(world.time_s(), Scene(world));
  }

  void Observe(const sim::World& world, const sim::EpisodeFrame& f) override {
    const long k = world.step_count();
    if (k == 0) {
      ObserveStep(world);
      return;
    }
    const double dt = world.dt_s();
    const long track_every = std::max(1L, std::lround(0.1 / dt));
    for (int i = 0; i < world.uav_count(); ++i) Fly(world, i, f.t_s, k % track_every == 0);
    if (world.passed_this_step()) Pass(world);
    if (k % std::max(1L, std::lround(opt_.map_png_every_s / dt)) == 0 || k == steps_) Stills(world);
  }
  /// Holds the last frame with the detection outcome and finishes the video.
  void Close(const sim::World& world) {
    if (!film_.recording()) return;
    render::SceneState s = Scene(world);
    int detected = 0;
    for (const ThreatStat& t : ts_) detected += t.first_detection_s >= 0;
    char line[128];
    std::snprintf(line, sizeof line, "%d of %zu threats detected", detected, ts_.size());
    s.hud.banner.push_back(line);
    std::snprintf(line, sizeof line, "%d of %d detections false", false_detections_, total_detections_);
    s.hud.banner.push_back(line);
    film_.Finish(s);
  }
  int frames() const { return film_.frame_count(); }

  std::vector<FlightError> fe_;
  std::vector<ThreatStat> ts_;
  std::ostringstream det_csv_, track_csv_;
  int false_detections_ = 0, total_detections_ = 0;
  std::vector<std::string> pngs_;

 private:
  static render::RendererOptions StillOptions() {
    render::RendererOptions o;
    o.threat_ranges = false;
    return o;
  }
  // Cross-track and altitude errors against the desired trajectory (2.1).
  void Fly(const sim::World& world, int i, double t, bool track) {
    const sim::UavState s = world.state(world.uav(i));
    const planners::UavTrajectoryState r = patrol_.DesiredAt(i, t);
    const Eigen::Vector3d p = s.X_WB.translation();
    FlightError& e = fe_[i];
    if (t > 3.0) {  // after the start transient
      const double ct = -std::sin(r.psi_rad) * (p.x() - r.x_m) + std::cos(r.psi_rad) * (p.y() - r.y_m);
      const double alt = p.z() - r.h_m;
      e.sum_ct2 += ct * ct;
      e.sum_alt2 += alt * alt;
      e.max_ct = std::max(e.max_ct, std::abs(ct));
      e.max_alt = std::max(e.max_alt, std::abs(alt));
      ++e.n;
    }
    e.max_tilt = std::max(e.max_tilt, s.tilt_rad);
    if (e.last.allFinite()) e.path_m += (p - e.last).norm();
    e.last = p;
    if (!track) return;
    char row[320];
    std::snprintf(row, sizeof row, "%.3f,%s,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", t,
                  world.name(world.uav(i)).c_str(), p.x(), p.y(), p.z(), r.x_m, r.y_m, r.h_m, r.psi_rad, s.tilt_rad,
                  s.gimbal_roll_rad, s.gimbal_tilt_rad);
    track_csv_ << row;
    trails_[i].emplace_back(p.x(), p.y(), 0.003);
  }
  // The statistics of the World's camera pass.
  void Pass(const sim::World& world) {
    const sim::CameraPass& pass = world.last_pass();
    const std::vector<sim::ThreatDef>& threats = world.model().def().threats;
    for (int i = 0; i < world.uav_count(); ++i) {
      const sim::UavId id = world.uav(i);
      const Eigen::Isometry3d X_WC = world.camera_pose(id);
      for (size_t j = 0; j < threats.size(); ++j)
        if (world.camera(id).InView(X_WC, threats[j].position_m)) {
          ++ts_[j].passes_in_view;
          if (world.geometry().LineOfSight(X_WC.translation(), threats[j].position_m)) ++ts_[j].passes_seen;
        }
      for (size_t d = 0; d < pass.detections.size(); ++d) {
        if (pass.detection_uav[d] != i) continue;
        const sim::Detection& dd = pass.detections[d];
        char row[200];
        std::snprintf(row, sizeof row, "%.3f,%s,%d,%d,%.5f,%.5f\n", pass.t_s, world.name(id).c_str(), dd.truth, dd.type,
                      dd.p_m.x(), dd.p_m.y());
        det_csv_ << row;
        ++total_detections_;
        uav_detections_.push_back(i);
        if (dd.truth < 0) {
          ++false_detections_;
        } else {
          ThreatStat& st = ts_[dd.truth];
          if (st.first_detection_s < 0) st.first_detection_s = pass.t_s;
          ++st.detections;
        }
      }
    }
  }
  render::SceneState Scene(const sim::World& world) const {
    render::WorldSceneOptions so;
    so.ugvs = false;
    so.threat_map = so.known_threats = so.footprints = true;
    render::SceneState s = render::SceneFromWorld(world, so);
    for (size_t i = 0; i < trails_.size(); ++i) {
      const render::Rgba c = render::UavColor(static_cast<int>(i));
      render::Polyline tr;
      tr.points_m = trails_[i];
      tr.color = {c.r, c.g, c.b, 0.6f};
      tr.width_px = 1.5f;
      s.polylines.push_back(tr);
      int seen = 0;
      for (int d : uav_detections_) seen += d == static_cast<int>(i);
      s.hud.status.push_back({world.name(world.uav(static_cast<int>(i))) + "  " + std::to_string(seen) + " detections", c});
    }
    using render::LegendSymbol;
    using render::MarkerShape;
    const render::Rgba grey{0.3f, 0.3f, 0.3f, 1};
    s.hud.legend = {{"camera footprint", grey, LegendSymbol::kLine, MarkerShape::kDisc, true},
                    {"UAV track", {0.55f, 0.55f, 0.55f, 1}, LegendSymbol::kLine, MarkerShape::kDisc, true},
                    {"UAV route", grey, LegendSymbol::kDashedLine, MarkerShape::kDisc, true},
                    {"threat of type 1", {0.95f, 0.55f, 0.1f, 1}, LegendSymbol::kMarker, MarkerShape::kTriangle, true},
                    {"threat of type 2", {0.6f, 0.25f, 0.75f, 1}, LegendSymbol::kMarker, MarkerShape::kTriangle, true},
                    {"threat of type 3", {0.55f, 0.08f, 0.12f, 1}, LegendSymbol::kMarker, MarkerShape::kTriangle, true},
                    {"known threat (C2)", {0.05f, 0.05f, 0.05f, 1}, LegendSymbol::kMarker, MarkerShape::kCross, true},
                    {"false alarm (C2)", {0.9f, 0.0f, 0.9f, 1}, LegendSymbol::kMarker, MarkerShape::kCross, true}};
    return s;
  }
  // The threat map (PNG and CSV) and each camera's own view.
  void Stills(const sim::World& world) {
    const double t = world.time_s();
    const std::string name = Stamp("threat_map", t, ".png");
    film_.Snapshot(Scene(world), opt_.out + "/" + name);
    pngs_.push_back(name);
    std::ostringstream grid_csv;  // the map itself, row 0 at the arena's min y
    const planners::ThreatMap& map = world.c2()->threat_map();
    for (int r = 0; r < map.rows(); ++r)
      for (int c = 0; c < map.cols(); ++c) grid_csv << map.p()(r, c) << (c + 1 < map.cols() ? "," : "\n");
    WriteFileAtomic(opt_.out + "/" + Stamp("threat_map", t, ".csv"), grid_csv.str());
    render::SceneState seen;  // what a camera sees: the world and the other robots, no overlays
    seen.time_s = t;
    for (int u = 0; u < world.uav_count(); ++u) seen.robots.push_back(render::ScenePose(world.name(world.uav(u)), world.state(world.uav(u))));
    for (int i = 0; i < world.uav_count(); ++i) {
      const sim::UavId id = world.uav(i);
      const sim::CameraSensor& cam = world.camera(id);
      const render::Camera view = render::BodyCamera(world.camera_pose(id), Eigen::Isometry3d::Identity(),
                                                     cam.fov_y_rad(), 0.02, cam.def().range_m);
      const std::string cname = Stamp(("camera_" + world.name(id)).c_str(), t, ".png");
      render::WritePng(still_.Render(view, seen, cam.def().width_px, cam.def().height_px), opt_.out + "/" + cname);
      pngs_.push_back(cname);
    }
  }

  const Options& opt_;
  const planners::team::UavPatrol& patrol_;
  long steps_;
  render::Renderer still_;
  Film film_;
  std::vector<std::vector<Eigen::Vector3d>> trails_;
  std::vector<int> uav_detections_;  // the UAV of every true or false detection so far
};

// summary.json, threats.csv, detections.csv and uav_track.csv; a brief summary on stdout.
void WriteSurveillanceSummary(const Options& opt, const sim::World& world, const planners::team::UavPatrol& patrol,
                              const SurveillanceOutputs& out, size_t visibility_pngs, double wall) {
  const sim::WorldDef& def = world.model().def();
  const sim::C2Vehicle& c2 = *world.c2();
  json summary;
  summary["world"] = opt.world;
  summary["seed"] = opt.seed;
  summary["duration_s"] = world.time_s();
  summary["dt_s"] = world.dt_s();
  summary["wall_time_s"] = wall;
  summary["grid"] = {{"rows", opt.rows}, {"cols", opt.cols}};
  summary["visibility_pngs"] = visibility_pngs;
  summary["uavs"] = json::array();
  for (int i = 0; i < world.uav_count(); ++i) {
    const FlightError& e = out.fe_[i];
    json u;
    u["name"] = world.name(world.uav(i));
    u["waypoints_reached"] = patrol.navigator(i).reached_count();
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
  for (size_t j = 0; j < def.threats.size(); ++j) {
    const ThreatStat& st = out.ts_[j];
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
  const int nt = static_cast<int>(def.threats.size());
  summary["detection"] = {{"true_threats", nt},
                          {"detected", detected},
                          {"missed", nt - detected},
                          {"missed_hidden_by_obstacles", hidden},
                          {"false_detections", out.false_detections_},
                          {"detections_total", out.total_detections_},
                          {"known_threats", known},
                          {"false_known_threats", false_known},
                          {"dismissed_false_alarms", dismissed_false},
                          {"dismissed_true_threats", dismissed_true},
                          {"mean_time_to_first_detection_s", detected ? json(sum_first / detected) : json(nullptr)}};
  summary["threats"] = threats;
  summary["threat_map"] = {{"updates", c2.threat_map().update_count()},
                           {"sum", c2.threat_map().p().sum()},
                           {"max", c2.threat_map().p().maxCoeff()}};
  summary["images"] = out.pngs_;
  if (!opt.video.empty()) summary["video"] = VideoSummary(opt.video, opt.film, out.frames());
  WriteFileAtomic(opt.out + "/threats.csv", th_csv.str());
  WriteFileAtomic(opt.out + "/detections.csv", out.det_csv_.str());
  WriteFileAtomic(opt.out + "/uav_track.csv", out.track_csv_.str());
  WriteFileAtomic(opt.out + "/summary.json", summary.dump(2) + "\n");
  json brief = summary;
  brief.erase("threats");
  brief.erase("images");
  std::cout << brief.dump(2) << "\n";
}


}  // namespace

int RunExpSurveillanceCommand(const Args& args) {
  const Options opt = ParseArgs(args);
  const auto wall0 = std::chrono::steady_clock::now();
  const std::shared_ptr<const sim::Model> model = LoadWorldModel(opt.world);
  const sim::WorldDef& def = model->def();
  if (def.uavs.empty()) throw InputError(opt.world + ": the world has no UAVs (<include> with <mrsim:uav>)");
  if (def.threats.empty()) throw InputError(opt.world + ": the world has no <mrsim:threat>");
  CheckFilmOutputs(opt.video, opt.out, opt.film, *model);

  sim::WorldOptions wo;
  wo.ugvs = false;  // the patrol alone
  wo.c2_options.rows = opt.rows;
  wo.c2_options.cols = opt.cols;
  sim::World world(model, wo, opt.seed);
  planners::team::UavPatrol patrol = MakeUavPatrol(*model, world.dt_s());
  const long steps = std::lround(opt.duration_s / world.dt_s());
  std::filesystem::create_directories(opt.out);
  SurveillanceOutputs out(*model, opt, patrol, steps);
  sim::EpisodeOptions eo;
  eo.control_dt_s = world.dt_s();  // the reference (2.1) advances every physics step
  eo.duration_s = static_cast<double>(steps) * world.dt_s();
  sim::EpisodeObserver* observers[] = {&out};
  sim::RunEpisode(world, patrol, eo, observers);
  out.Close(world);
  patrol.Act(world.Observe());  // the route up to the end time (waypoints reached)

  // Visibility maps (thesis Fig. 2.7): one per threat and the common map
  // (2.15) over the (all live) threats, on the sampled signed-distance grid
  // (planners/visibility), to DIR/visibility/.
  std::vector<VisibilityThreat> vis_threats;
  for (const sim::ThreatDef& t : def.threats) vis_threats.push_back({t, true});
  std::filesystem::create_directories(opt.out + "/visibility");
  const std::vector<std::string> vis_pngs = WriteVisibilityPngs(*model, vis_threats, opt.out + "/visibility");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  WriteSurveillanceSummary(opt, world, patrol, out, vis_pngs.size(), wall);
  return 0;
}

}  // namespace mrsim::experiments
