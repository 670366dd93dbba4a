// The pybind11 module mrsim._mrsim (docs/python.md): worlds (load, check,
// Model, World, step, states as numpy arrays, state_hash, reset), planners
// (`mrsim plan` and `mrsim cbba` JSON, threat and visibility maps), offscreen
// frames into numpy, and the engagement mission one decision at a time. The
// Python package mrsim (python/mrsim) wraps it; its envs are pure Python.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/cbba_instance.h"
#include "experiments/engagement_mission.h"
#include "experiments/plan_problem.h"
#include "experiments/visibility_maps.h"
#include "planners/error.h"
#include "python/engagement_stepper.h"
#include "render/renderer.h"
#include "render/world_scene.h"
#include "sim/error.h"
#include "sim/model.h"
#include "sim/world.h"
#include "sim/world_file.h"

namespace py = pybind11;

namespace mrsim::python {
namespace {

using nlohmann::json;
using ModelPtr = std::shared_ptr<const sim::Model>;

sim::PhysicsBackend ParsePhysics(const std::string& name) {
  if (name == "bullet") return sim::PhysicsBackend::kBullet;
  if (name == "kinematic") return sim::PhysicsBackend::kKinematic;
  throw experiments::InputError("physics: expected \"bullet\" or \"kinematic\", got \"" + name.substr(0, 40) + "\"");
}

// A World owned by Python, or a read-only view of the one inside an
// engagement episode (kept alive by `keep`).
struct PyWorld {
  std::shared_ptr<sim::World> owned;
  const sim::World* view = nullptr;
  std::shared_ptr<const void> keep;

  const sim::World& get() const { return owned ? *owned : *view; }
  sim::World& mut(const char* what) {
    if (!owned) throw sim::SimError(std::string("World.") + what + ": this World belongs to an engagement episode (read-only)");
    return *owned;
  }
};

// An (n, cols) array whose row i is filled by fill(i, row).
template <class Fill>
py::array_t<double> Rows(int n, int cols, Fill fill) {
  py::array_t<double> out({n, cols});
  double* p = out.mutable_data();
  for (int i = 0; i < n; ++i) fill(i, p + static_cast<std::ptrdiff_t>(i) * cols);
  return out;
}

// (n, 6): x, y, theta [m, rad], v [m/s], w [rad/s], alive (1/0); canonical (name) order.
py::array_t<double> UgvStates(const sim::World& w) {
  return Rows(w.ugv_count(), 6, [&](int i, double* row) {
    const sim::RobotId id = w.ugv(i);
    const sim::UgvState s = w.state(id);
    const double v[6] = {s.pose.x, s.pose.y, s.pose.theta, s.v_mps, s.w_radps, w.status(id).S ? 1.0 : 0.0};
    std::copy(v, v + 6, row);
  });
}

// (m, 10): x, y, z [m], quaternion w, x, y, z, linear velocity x, y, z [m/s].
py::array_t<double> UavStates(const sim::World& w) {
  return Rows(w.uav_count(), 10, [&](int i, double* row) {
    const sim::UavState s = w.state(w.uav(i));
    const Eigen::Vector3d p = s.X_WB.translation();
    const Eigen::Quaterniond q(s.X_WB.rotation());
    const double v[10] = {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z(), s.v_WB.x(), s.v_WB.y(), s.v_WB.z()};
    std::copy(v, v + 10, row);
  });
}

// (t, 5): x, y, z [m], type, alive (1/0); world-file order.
py::array_t<double> ThreatStates(const sim::World& w) {
  return Rows(w.threat_count(), 5, [&](int j, double* row) {
    const sim::ThreatId id = w.threat(j);
    const sim::ThreatDef& d = w.def(id);
    const double v[5] = {d.position_m.x(), d.position_m.y(), d.position_m.z(), static_cast<double>(d.type),
                         w.status(id).S ? 1.0 : 0.0};
    std::copy(v, v + 5, row);
  });
}

// The C2's threat map p(row, col) (rows along y), or None without a C2.
py::object ThreatMapArray(const sim::World& w) {
  if (!w.c2()) return py::none();
  const Eigen::ArrayXXd& p = w.c2()->threat_map().p();
  py::array_t<double> out({static_cast<py::ssize_t>(p.rows()), static_cast<py::ssize_t>(p.cols())});
  auto a = out.mutable_unchecked<2>();
  for (Eigen::Index r = 0; r < p.rows(); ++r)
    for (Eigen::Index c = 0; c < p.cols(); ++c) a(r, c) = p(r, c);
  return out;
}

// (T, steps) ... : applies commands[k] (n x 2: v, w) for `substeps` physics
// steps each, as the Python RendezvousEnv does, all in C++ (the benchmark's
// C++ side and the check that both loops agree). Returns the state hash.
std::uint64_t RunCommands(sim::World& w, py::array_t<double, py::array::c_style | py::array::forcecast> commands,
                          int substeps) {
  if (commands.ndim() != 3 || commands.shape(1) != w.ugv_count() || commands.shape(2) != 2)
    throw experiments::InputError("run_commands: expected an array (steps, " + std::to_string(w.ugv_count()) + ", 2)");
  if (substeps < 1) throw experiments::InputError("run_commands: substeps must be >= 1");
  auto c = commands.unchecked<3>();
  py::gil_scoped_release release;
  for (py::ssize_t k = 0; k < c.shape(0); ++k) {
    for (int i = 0; i < w.ugv_count(); ++i) w.SetCommand(w.ugv(i), c(k, i, 0), c(k, i, 1));
    for (int s = 0; s < substeps; ++s) w.Step();
    for (int i = 0; i < w.ugv_count(); ++i) (void)w.state(w.ugv(i));  // the observation the env reads
  }
  return w.state_hash();
}

// The per-step work of the Python RendezvousEnv (python/mrsim/envs/rendezvous.py),
// in one call: check and clip the actions, stop arrived robots, hold the
// commands for `substeps` physics steps, then the observation, the reward and
// the arrival flags. The rules are documented with the env (docs/python.md).
class RendezvousCore {
 public:
  RendezvousCore(PyWorld& world, std::vector<int> index, const Eigen::MatrixX2d& standoff, const Eigen::Vector2d& target,
                 const Eigen::MatrixX2d& limits, double arrival_radius_m, double time_limit_s, int substeps, bool single)
      : world_(world.owned), index_(std::move(index)), standoff_(standoff), target_(target), limits_(limits),
        radius_(arrival_radius_m), time_limit_(time_limit_s), substeps_(substeps), single_(single) {
    const int k = static_cast<int>(index_.size());
    if (!world_) throw experiments::InputError("RendezvousCore: needs a World of its own");
    if (k < 1 || standoff_.rows() != k || limits_.rows() != k || substeps_ < 1 || !(time_limit_ > 0))
      throw experiments::InputError("RendezvousCore: inconsistent robots, stand-off points or limits");
    for (int i : index_)
      if (i < 0 || i >= world_->ugv_count()) throw experiments::InputError("RendezvousCore: bad robot index");
    commands_.assign(world_->ugv_count(), Eigen::Vector2d::Zero());
    distance_.assign(k, 0.0);
    arrived_.assign(k, 0);
  }
  // After the World's reset: zero commands, distances and arrivals of the start.
  py::array_t<double> Reset() {
    std::fill(commands_.begin(), commands_.end(), Eigen::Vector2d::Zero());
    std::fill(arrived_.begin(), arrived_.end(), 0);
    double unused = 0;
    return Measure(&unused);
  }
  // (observation, reward, every robot arrived, time [s], arrived flags, distances [m]).
  py::tuple Step(py::array_t<double, py::array::c_style | py::array::forcecast> action) {
    const py::ssize_t k = static_cast<py::ssize_t>(index_.size());
    const bool shape_ok = single_ ? (action.ndim() == 1 && action.shape(0) == 2)
                                  : (action.ndim() == 2 && action.shape(0) == k && action.shape(1) == 2);
    if (!shape_ok)
      throw experiments::InputError(std::string("action: expected shape ") + (single_ ? "(2,)" : "(" + std::to_string(k) + ", 2)") +
                                    " (v [m/s], w [rad/s] per robot)");
    const double* a = action.data();
    for (py::ssize_t i = 0; i < 2 * k; ++i)
      if (!std::isfinite(a[i])) throw experiments::InputError("action: every v and w must be finite");
    double reward = 0;
    {
      py::gil_scoped_release release;
      for (py::ssize_t i = 0; i < k; ++i) {
        Eigen::Vector2d c(std::clamp(a[2 * i], -limits_(i, 0), limits_(i, 0)), std::clamp(a[2 * i + 1], -limits_(i, 1), limits_(i, 1)));
        if (arrived_[i]) c.setZero();  // arrived robots stop
        commands_[index_[i]] = c;
      }
      for (int i = 0; i < world_->ugv_count(); ++i) world_->SetCommand(world_->ugv(i), commands_[i](0), commands_[i](1));
      for (int s = 0; s < substeps_; ++s) world_->Step();
    }
    py::array_t<double> obs = Measure(&reward);
    bool all = true;
    for (std::uint8_t x : arrived_) all = all && x;
    return py::make_tuple(obs, reward, all, world_->time_s(), arrived(), distance());
  }
  py::array_t<bool> arrived() const {
    py::array_t<bool> out(static_cast<py::ssize_t>(arrived_.size()));
    std::copy(arrived_.begin(), arrived_.end(), out.mutable_data());
    return out;
  }
  py::array_t<double> distance() const {
    py::array_t<double> out(static_cast<py::ssize_t>(distance_.size()));
    std::copy(distance_.begin(), distance_.end(), out.mutable_data());
    return out;
  }

 private:
  // The observation; adds the progress and the new arrivals to *reward.
  py::array_t<double> Measure(double* reward) {
    const int k = static_cast<int>(index_.size());
    py::array_t<double> obs = single_ ? py::array_t<double>(9) : py::array_t<double>({k, 9});
    double* o = obs.mutable_data();
    const double tt = std::min(1.0, world_->time_s() / time_limit_);
    for (int i = 0; i < k; ++i) {
      const sim::UgvState s = world_->state(world_->ugv(index_[i]));
      const Eigen::Vector2d p(s.pose.x, s.pose.y), d = standoff_.row(i).transpose() - p;
      const double row[9] = {p.x(), p.y(), std::cos(s.pose.theta), std::sin(s.pose.theta), s.v_mps, s.w_radps, d.x(), d.y(), tt};
      std::copy(row, row + 9, o + 9 * i);
      const double dist = d.norm();
      *reward += distance_[i] - dist;
      distance_[i] = dist;
      if (!arrived_[i] && (target_ - p).norm() <= radius_) {
        arrived_[i] = 1;
        *reward += 1.0;
      }
    }
    return obs;
  }

  std::shared_ptr<sim::World> world_;
  std::vector<int> index_;
  Eigen::MatrixX2d standoff_;
  Eigen::Vector2d target_;
  Eigen::MatrixX2d limits_;
  double radius_, time_limit_;
  int substeps_;
  bool single_;
  std::vector<Eigen::Vector2d> commands_;
  std::vector<double> distance_;
  std::vector<std::uint8_t> arrived_;
};

py::dict ModelInfo(const sim::Model& m) {
  const sim::WorldDef& d = m.def();
  py::dict out;
  out["name"] = d.name;
  out["source_file"] = d.source_file;
  out["arena_min"] = std::vector<double>{d.arena_min_m.x(), d.arena_min_m.y()};
  out["arena_max"] = std::vector<double>{d.arena_max_m.x(), d.arena_max_m.y()};
  out["dt_s"] = d.dt_s;
  py::list ugvs;
  for (const sim::UgvModel& u : m.ugvs()) {
    py::dict r;
    r["name"] = u.def.name;
    r["type"] = u.def.type;
    r["pose"] = std::vector<double>{u.def.pose.xyz_m.x(), u.def.pose.xyz_m.y(), u.def.pose.rpy_rad.z()};
    r["v_max_mps"] = u.def.v_max_mps;
    r["w_max_radps"] = u.def.w_max_radps;
    ugvs.append(r);
  }
  out["ugvs"] = ugvs;
  py::list uavs;
  for (const sim::UavDef& u : m.uavs()) uavs.append(u.name);
  out["uavs"] = uavs;
  py::list threats;
  for (const sim::ThreatDef& t : d.threats) {
    py::dict r;
    r["name"] = t.name;
    r["type"] = t.type;
    r["position"] = std::vector<double>{t.position_m.x(), t.position_m.y(), t.position_m.z()};
    threats.append(r);
  }
  out["threats"] = threats;
  py::list obstacles;  // box: full edge lengths; cylinder, sphere: radius (and length)
  for (const sim::ObstacleDef& o : d.obstacles) {
    py::dict r;
    r["name"] = o.name;
    r["shape"] = sim::ShapeKindName(o.shape);
    const Eigen::Vector3d c = o.X_WS.translation();
    r["center"] = std::vector<double>{c.x(), c.y(), c.z()};
    r["size"] = std::vector<double>{o.box_size_m.x(), o.box_size_m.y(), o.box_size_m.z()};
    r["radius"] = o.radius_m;
    obstacles.append(r);
  }
  out["obstacles"] = obstacles;
  py::dict mission;
  if (d.mission.goal_m) mission["goal"] = std::vector<double>{d.mission.goal_m->x(), d.mission.goal_m->y()};
  if (d.mission.duration_s) mission["duration_s"] = *d.mission.duration_s;
  py::list targets;
  for (const sim::RendezvousDef& r : d.mission.rendezvous) {
    py::dict t;
    t["name"] = r.name;
    t["position"] = std::vector<double>{r.position_m.x(), r.position_m.y()};
    t["velocity"] = std::vector<double>{r.velocity_mps.x(), r.velocity_mps.y()};
    targets.append(t);
  }
  mission["rendezvous"] = targets;
  py::list arrivals;
  for (const sim::ArrivalDef& a : d.mission.arrivals) {
    py::dict t;
    t["robot"] = a.robot;
    t["target"] = a.target;
    t["time_s"] = a.time_s ? py::object(py::float_(*a.time_s)) : py::object(py::none());
    t["heading_rad"] = a.heading_rad ? py::object(py::float_(*a.heading_rad)) : py::object(py::none());
    arrivals.append(t);
  }
  mission["arrivals"] = arrivals;
  mission["engagement_world"] = experiments::IsEngagementWorld(d);
  out["mission"] = mission;
  return out;
}

// `mrsim plan`'s result for a problem in that format (JSON text), as the
// command prints it.
std::string PlanJson(const std::string& text, const std::string& source, std::uint64_t seed) {
  const experiments::PlanProblem pp = experiments::ParsePlanProblem(text, source);
  py::gil_scoped_release release;
  return experiments::SolvePlanProblem(pp, seed, source).dump();
}

// `mrsim cbba`'s output for an instance in that format (JSON text).
std::string CbbaJson(const std::string& text, const std::string& source) {
  const experiments::CbbaInstance in = experiments::ParseCbbaInstance(text, source);
  py::gil_scoped_release release;
  return experiments::SolveCbbaInstance(in).dump();
}

// The visibility maps (2.12)–(2.15) of the model's threats, all alive, by
// `method` ("outline" or "sweep", experiments/visibility_maps.h):
// {"common": (ny, nx) uint8, "maps": (T, ny, nx) uint8, "origin", "cell_m"}.
py::dict VisibilityMaps(const ModelPtr& model, double cell_m, const std::string& method) {
  if (!(cell_m > 0) || !std::isfinite(cell_m)) throw experiments::InputError("visibility_maps: cell_m must be > 0");
  experiments::VisibilityGridOptions go;
  go.cell_m = cell_m;
  const auto m = experiments::VisibilityMethodFromName(method);
  if (!m)
    throw experiments::InputError("visibility_maps: method must be \"outline\" or \"sweep\", got \"" +
                                  method.substr(0, 40) + "\"");
  go.method = *m;
  const sim::Geometry geometry(*model);
  const experiments::ThreatVisibility v =
      experiments::ComputeThreatVisibility(geometry, model->def(), experiments::WorldThreats(model->def()), go);
  const int nx = v.layout.nx, ny = v.layout.ny;
  py::array_t<std::uint8_t> common({ny, nx});
  std::copy(v.common.begin(), v.common.end(), common.mutable_data());
  py::array_t<std::uint8_t> maps({static_cast<int>(v.maps.size()), ny, nx});
  std::uint8_t* p = maps.mutable_data();
  for (const planners::VisibilityMap& m : v.maps) p = std::copy(m.visible.begin(), m.visible.end(), p);
  py::dict out;
  out["common"] = common;
  out["maps"] = maps;
  out["origin"] = std::vector<double>{v.layout.origin_m.x(), v.layout.origin_m.y()};
  out["cell_m"] = v.layout.cell_m;
  return out;
}

// A renderer of one model with a reused frame buffer.
class PyRenderer {
 public:
  PyRenderer(ModelPtr model, const std::string& view, int msaa) : model_(std::move(model)) {
    if (view != "top" && view != "perspective")
      throw experiments::InputError("Renderer: view must be \"top\" or \"perspective\", got \"" + view.substr(0, 40) + "\"");
    perspective_ = view == "perspective";
    render::RendererOptions o;
    o.msaa_samples = msaa;
    renderer_ = std::make_unique<render::Renderer>(*model_, o);
  }
  py::array_t<std::uint8_t> Render(const PyWorld& world, int width, int height, bool threat_map) {
    if (&world.get().model() != model_.get()) throw experiments::InputError("Renderer.render: the World is of another model");
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
      throw experiments::InputError("Renderer.render: width and height must be 1..16384");
    {
      py::gil_scoped_release release;
      render::WorldSceneOptions so;
      so.threat_map = threat_map;
      const render::SceneState scene = render::SceneFromWorld(world.get(), so);
      const render::Camera cam = perspective_ ? renderer_->PerspectiveView(static_cast<double>(width) / height)
                                              : renderer_->TopView();
      if (frame_.width != width || frame_.height != height) frame_ = render::Image(width, height);
      renderer_->RenderInto(cam, scene, &frame_);
    }
    py::array_t<std::uint8_t> out({height, width, 3});
    std::copy(frame_.rgb.begin(), frame_.rgb.end(), out.mutable_data());
    return out;
  }

 private:
  ModelPtr model_;
  bool perspective_ = false;
  std::unique_ptr<render::Renderer> renderer_;
  render::Image frame_;
};

py::dict FeaturesDict(const planners::team::RobotFeatures& f) {
  py::dict d;
  d["W"] = f.W;
  d["elapsed_s"] = f.elapsed_s;
  d["A"] = f.A;
  d["first_target_type"] = f.first_target_type;
  d["closest_threat_type"] = f.closest_threat_type;
  d["robot_type"] = f.robot_type;
  d["goal_distance_m"] = f.goal_distance_m;
  d["first_target_distance_m"] = f.first_target_distance_m;
  d["closest_threat_distance_m"] = f.closest_threat_distance_m;
  d["first_target_alive"] = f.first_target_alive;
  d["alive"] = f.alive;
  d["V"] = f.V;
  d["enemies_in_range"] = f.enemies_in_range;
  d["own_range_m"] = f.own_range_m;
  d["closest_threat_range_m"] = f.closest_threat_range_m;
  d["threatened_by_unbeatable"] = f.threatened_by_unbeatable;
  return d;
}

py::dict ResultDict(const experiments::EngagementResult& r) {
  py::dict d;
  d["survival_rate"] = r.survival_rate;
  d["destruction_rate"] = r.destruction_rate;
  d["end_time_s"] = r.end_time_s;
  d["physics_steps"] = r.physics_steps;
  d["planning_steps"] = r.planning_steps;
  d["wall_time_s"] = r.wall_time_s;
  py::list decisions;
  for (const planners::team::OptionDecision& o : r.decisions)
    decisions.append(py::make_tuple(o.t_s, o.robot, static_cast<int>(o.option)));
  d["decisions"] = decisions;
  py::list events;
  for (const sim::EngagementEvent& e : r.events)
    events.append(py::make_tuple(e.t_s, e.attacker_side == sim::Side::kRobot ? "robot" : "threat", e.attacker,
                                 e.target, e.killed));
  d["events"] = events;
  py::list robots;
  for (const experiments::EngagementRobotResult& x : r.robots) {
    py::dict rr;
    rr["name"] = x.name;
    rr["type"] = x.type;
    rr["alive"] = x.alive;
    rr["kills"] = x.kills;
    rr["option_seconds"] = std::vector<double>(x.option_seconds.begin(), x.option_seconds.end());
    robots.append(rr);
  }
  d["robots"] = robots;
  return d;
}

experiments::EngagementSettings Settings(std::uint64_t seed, const std::string& physics, std::optional<double> mission_time_s,
                                         int jobs) {
  experiments::EngagementSettings s;
  s.seed = seed;
  s.physics = ParsePhysics(physics);
  s.mission_time_s = mission_time_s;
  if (jobs < 1) throw experiments::InputError("jobs must be >= 1");
  s.jobs = jobs;
  return s;
}

// The exception types: Error (RuntimeError) for runtime failures,
// InputError (Error and ValueError) for bad input; a rejected file's
// problems are also in the exception's `diagnostics` (file, line, element,
// message).
PyObject* g_error = nullptr;
PyObject* g_input_error = nullptr;

void Translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const sim::FileError& e) {
    py::list diags;
    for (const sim::Diagnostic& d : e.diagnostics()) diags.append(py::make_tuple(d.file, d.line, d.element, d.message));
    py::object exc = py::reinterpret_borrow<py::object>(g_input_error)(py::str(e.what()));
    exc.attr("diagnostics") = diags;
    PyErr_SetObject(g_input_error, exc.ptr());
  } catch (const Error& e) {
    PyErr_SetString(e.kind() == Error::Kind::kBadInput ? g_input_error : g_error, e.what());
  }
}

}  // namespace
}  // namespace mrsim::python

PYBIND11_MODULE(_mrsim, m) {
  using namespace mrsim;
  using namespace mrsim::python;
  m.doc() = "mrsim: worlds, physics, planners, rendering and the engagement mission (docs/python.md)";

  g_error = PyErr_NewException("mrsim.Error", PyExc_RuntimeError, nullptr);
  py::tuple bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
  g_input_error = PyErr_NewException("mrsim.InputError", bases.ptr(), nullptr);
  m.attr("Error") = py::handle(g_error);
  m.attr("InputError") = py::handle(g_input_error);
  py::register_exception_translator(&Translate);

  py::class_<sim::Model, std::shared_ptr<sim::Model>>(m, "Model", "A compiled world (immutable, shared).")
      .def_property_readonly("info", [](const sim::Model& model) { return ModelInfo(model); })
      .def_property_readonly("ugv_names", [](const sim::Model& model) {
        std::vector<std::string> out;
        for (const sim::UgvModel& u : model.ugvs()) out.push_back(u.def.name);
        return out;
      });

  m.def(
      "load_world",
      [](const std::string& path) { return std::const_pointer_cast<sim::Model>(sim::Model::Load(path)); },
      py::arg("path"), "Reads and compiles a world file; InputError names the file and line.");
  m.def(
      "generate_engagement_world",
      [](std::uint64_t seed) {
        return std::const_pointer_cast<sim::Model>(experiments::CompileEngagementScenario(seed, "generated"));
      },
      py::arg("seed"), "The engagement scenario of `mrsim world generate --mission engagement --seed N`.");
  m.def(
      "check_world",
      [](const std::string& path) {
        std::vector<sim::Diagnostic> warnings;
        const std::vector<sim::Diagnostic> errors = sim::CheckFile(path, &warnings);
        auto lines = [](const std::vector<sim::Diagnostic>& ds) {
          std::vector<std::string> out;
          for (const sim::Diagnostic& d : ds) out.push_back(d.ToString());
          return out;
        };
        return py::make_tuple(lines(errors), lines(warnings));
      },
      py::arg("path"), "`mrsim world check`: (errors, warnings), each a list of 'FILE:LINE: element: message'.");

  py::class_<PyWorld>(m, "World", "The mutable state of one run (sim/world.h).")
      .def(py::init([](const std::shared_ptr<sim::Model>& model, std::uint64_t seed, const std::string& physics,
                       bool uavs, bool c2, bool engagement) {
             sim::WorldOptions o;
             o.physics = ParsePhysics(physics);
             o.uavs = uavs;
             o.c2 = c2;
             o.engagement = engagement;
             PyWorld w;
             w.owned = std::make_shared<sim::World>(model, o, seed);
             return w;
           }),
           py::arg("model"), py::arg("seed") = 1, py::arg("physics") = "bullet", py::arg("uavs") = true,
           py::arg("c2") = true, py::arg("engagement") = false)
      .def(
          "step",
          [](PyWorld& w, int n) {
            if (n < 0) throw experiments::InputError("World.step: n must be >= 0");
            sim::World& world = w.mut("step");
            py::gil_scoped_release release;
            for (int k = 0; k < n; ++k) world.Step();
          },
          py::arg("n") = 1, "Advances n physics steps.")
      .def("reset", [](PyWorld& w, std::uint64_t seed) { w.mut("reset").Reset(seed); }, py::arg("seed"))
      .def(
          "set_commands",
          [](PyWorld& w, py::array_t<double, py::array::c_style | py::array::forcecast> c) {
            sim::World& world = w.mut("set_commands");
            if (c.ndim() != 2 || c.shape(0) != world.ugv_count() || c.shape(1) != 2)
              throw experiments::InputError("World.set_commands: expected an array (" + std::to_string(world.ugv_count()) +
                                            ", 2) of v [m/s], w [rad/s]");
            auto a = c.unchecked<2>();
            for (int i = 0; i < world.ugv_count(); ++i) world.SetCommand(world.ugv(i), a(i, 0), a(i, 1));
          },
          py::arg("commands"), "Holds (v, w) for every UGV (canonical order) until the next call.")
      .def("run_commands", [](PyWorld& w, py::array_t<double, py::array::c_style | py::array::forcecast> c,
                              int substeps) { return RunCommands(w.mut("run_commands"), c, substeps); },
           py::arg("commands"), py::arg("substeps"))
      .def("ugv_states", [](const PyWorld& w) { return UgvStates(w.get()); })
      .def("uav_states", [](const PyWorld& w) { return UavStates(w.get()); })
      .def("threat_states", [](const PyWorld& w) { return ThreatStates(w.get()); })
      .def("threat_map", [](const PyWorld& w) { return ThreatMapArray(w.get()); })
      .def_property_readonly("state_hash", [](const PyWorld& w) { return w.get().state_hash(); })
      .def_property_readonly("time_s", [](const PyWorld& w) { return w.get().time_s(); })
      .def_property_readonly("dt_s", [](const PyWorld& w) { return w.get().dt_s(); })
      .def_property_readonly("seed", [](const PyWorld& w) { return w.get().seed(); })
      .def_property_readonly("step_count", [](const PyWorld& w) { return w.get().step_count(); })
      .def_property_readonly("model", [](const PyWorld& w) { return std::const_pointer_cast<sim::Model>(w.get().model_ptr()); })
      .def_property_readonly("read_only", [](const PyWorld& w) { return !w.owned; });

  py::class_<RendezvousCore>(m, "RendezvousCore", "The per-step work of RendezvousEnv in C++.")
      .def(py::init<PyWorld&, std::vector<int>, const Eigen::MatrixX2d&, const Eigen::Vector2d&, const Eigen::MatrixX2d&,
                    double, double, int, bool>(),
           py::arg("world"), py::arg("index"), py::arg("standoff"), py::arg("target"), py::arg("limits"),
           py::arg("arrival_radius_m"), py::arg("time_limit_s"), py::arg("substeps"), py::arg("single"))
      .def("reset", &RendezvousCore::Reset)
      .def("step", &RendezvousCore::Step, py::arg("action"))
      .def("arrived", &RendezvousCore::arrived)
      .def("distance", &RendezvousCore::distance);

  m.def("plan_json", &PlanJson, py::arg("text"), py::arg("source"), py::arg("seed"));
  m.def("cbba_json", &CbbaJson, py::arg("text"), py::arg("source"));
  m.def(
      "visibility_maps",
      [](const std::shared_ptr<sim::Model>& model, double cell, const std::string& method) {
        return VisibilityMaps(model, cell, method);
      },
      py::arg("model"), py::arg("cell_m") = 0.01, py::arg("method") = "outline");

  py::class_<PyRenderer>(m, "Renderer", "Offscreen frames of a model's worlds (OSMesa).")
      .def(py::init([](const std::shared_ptr<sim::Model>& model, const std::string& view, int msaa) {
             return std::make_unique<PyRenderer>(model, view, msaa);
           }),
           py::arg("model"), py::arg("view") = "top", py::arg("msaa") = 0)
      .def("render", &PyRenderer::Render, py::arg("world"), py::arg("width") = 320, py::arg("height") = 240,
           py::arg("threat_map") = false, "An (height, width, 3) uint8 frame, rows top to bottom.");

  py::class_<EngagementStepper, std::shared_ptr<EngagementStepper>>(m, "EngagementStepper")
      .def(py::init([](const std::shared_ptr<sim::Model>& model, std::uint64_t seed, const std::string& physics,
                       std::optional<double> mission_time_s, int jobs) {
             experiments::EngagementSettings s = Settings(seed, physics, mission_time_s, jobs);
             py::gil_scoped_release release;
             return std::make_shared<EngagementStepper>(model, s);
           }),
           py::arg("model"), py::arg("seed") = 1, py::arg("physics") = "kinematic", py::arg("mission_time_s") = py::none(),
           py::arg("jobs") = 1)
      .def_property_readonly("pending", &EngagementStepper::pending)
      .def_property_readonly("done", &EngagementStepper::done)
      .def_property_readonly("closed", &EngagementStepper::closed)
      .def_property_readonly("t_s", &EngagementStepper::t_s)
      .def(
          "answer",
          [](EngagementStepper& s, int option) {
            const auto o = planners::team::OptionFromNumber(option);
            if (!o) throw experiments::InputError("answer: the option must be 1..5, got " + std::to_string(option));
            py::gil_scoped_release release;
            s.Answer(*o);
          },
          py::arg("option"))
      .def("close", [](EngagementStepper& s) {
        py::gil_scoped_release release;
        s.Close();
      })
      .def("take_rewards", &EngagementStepper::TakeRewards)
      .def("features", [](const EngagementStepper& s, int i) { return FeaturesDict(s.features(i)); })
      .def("scaled_features",
           [](const EngagementStepper& s) {
             const int n = s.episode().world().ugv_count();
             py::array_t<double> out({n, planners::marl::kFeatureCount});
             auto a = out.mutable_unchecked<2>();
             for (int i = 0; i < n; ++i) {
               const planners::marl::StateVector v = s.scaled_features(i);
               for (int k = 0; k < planners::marl::kFeatureCount; ++k) a(i, k) = v[k];
             }
             return out;
           })
      .def("reported_destroyed", &EngagementStepper::reported_destroyed)
      .def("option", [](const EngagementStepper& s, int i) { return static_cast<int>(s.episode().team().option(i)); })
      .def("world",
           [](const std::shared_ptr<EngagementStepper>& s) {
             PyWorld w;
             w.view = &s->episode().world();
             w.keep = s;
             return w;
           })
      .def_property_readonly("mission_time_s", [](const EngagementStepper& s) { return s.episode().mission_time_s(); })
      .def("result", [](const EngagementStepper& s) { return ResultDict(s.result()); });

  m.def(
      "run_engagement",
      [](const std::shared_ptr<sim::Model>& model, std::uint64_t seed, const std::string& physics, const std::string& policy,
         std::optional<double> mission_time_s, int jobs) {
        experiments::EngagementSettings s = Settings(seed, physics, mission_time_s, jobs);
        s.policy = policy;
        std::uint64_t hash = 0;
        std::optional<experiments::EngagementResult> r;
        {
          py::gil_scoped_release release;
          experiments::EngagementEpisode episode(model, s);
          r = episode.Run();
          hash = episode.world().state_hash();
        }
        py::dict d = ResultDict(*r);
        d["state_hash"] = hash;
        return d;
      },
      py::arg("model"), py::arg("seed") = 1, py::arg("physics") = "kinematic", py::arg("policy") = "rule",
      py::arg("mission_time_s") = py::none(), py::arg("jobs") = 1,
      "EngagementEpisode::Run() with a C++ behaviour policy (rule | fixed:N | random | weights.json).");
}
