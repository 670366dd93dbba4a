#include "sim/world_file.h"

#include "sim/assets.h"

#include <tinyxml2.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include "sim/input_file.h"
#include "sim/internal/xml_safety.h"
#include "sim/mesh.h"
#include "sim/parse.h"
#include "sim/urdf_model.h"
#include "sim/world_validate.h"

namespace mrsim::sim {

namespace {

namespace fs = std::filesystem;
using tinyxml2::XMLElement;

constexpr double kMaxCoord = 1e5;  // [m] any position
constexpr double kMaxSize = 1e4;   // [m] any obstacle dimension

/// Accepted range of a number, with the wording used in messages.
struct Range {
  double lo, hi;
  bool lo_open;
  const char* words;  // "positive number" or "number in [0, 1]": the noun comes first
};

// "3 positive numbers", "9 numbers in [0, 1]".
std::string Plural(const char* words, int n) {
  std::string w = words;
  if (n == 1) return "a " + w;
  const auto pos = w.find("number");
  w.insert(pos + 6, "s");
  return std::to_string(n) + " " + w;
}
constexpr Range kCoord{-kMaxCoord, kMaxCoord, false, "finite number"};
constexpr Range kPositiveSize{0, kMaxSize, true, "positive number"};
constexpr Range kAngle{-1e3, 1e3, false, "finite number"};
constexpr Range kUnit{0, 1, false, "number in [0, 1]"};
constexpr Range kPositiveTime{0, 1e9, true, "positive number"};
constexpr Range kNonNegTime{0, 1e9, false, "number >= 0"};
constexpr Range kSpeed{0, 1e4, true, "positive number"};
constexpr Range kStep{0, 0.1, true, "number in (0, 0.1]"};
constexpr Range kFriction{0, 10, false, "number in [0, 10]"};
constexpr Range kAccel{-1e3, 1e3, false, "finite number"};

bool InRange(double v, const Range& r) { return (r.lo_open ? v > r.lo : v >= r.lo) && v <= r.hi; }

std::string Quote(const char* t) { return "\"" + Excerpt(t ? t : "") + "\""; }

class Parser {
 public:
  Parser(std::string file, Assets* assets)
      : file_(std::move(file)), dir_(fs::path(file_).parent_path()), assets_(assets ? assets : &own_assets_) {}

  std::vector<Diagnostic>& errors() { return errs_; }

  void Parse(const XMLElement* root, WorldDef* def) {
    def->source_file = file_;
    if (!root || std::string(root->Name()) != "sdf") {
      Err(root, "root element must be <sdf>");
      return;
    }
    for (const tinyxml2::XMLAttribute* a = root->FirstAttribute(); a; a = a->Next()) {
      const std::string n = a->Name();
      if (n == "version") {
        if (std::string(a->Value()) != "1.9") Err(root, "version: expected \"1.9\", got " + Quote(a->Value()));
      } else if (n.rfind("xmlns:", 0) == 0) {
        if (n == "xmlns:mrsim") mrsim_ns_ = true;
      } else {
        Err(root, "unknown attribute " + n);
      }
    }
    if (!root->Attribute("version")) Err(root, "missing attribute version");
    int worlds = 0;
    for (const XMLElement* c = root->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if (Is(c, "world")) {
        if (++worlds == 1) ParseWorldElement(c, def);
        else Err(c, "only one <world> per file");
      } else {
        Unknown(c, "<world>");
      }
    }
    if (worlds == 0) Err(root, "missing <world>");
    CrossCheck(*def);
  }

 private:
  // ---------------------------------------------------------------- helpers
  static bool Is(const XMLElement* e, const char* n) { return std::string(e->Name()) == n; }

  std::string Label(const XMLElement* e) const {
    if (!e) return "";
    std::string s = "<" + std::string(e->Name()) + ">";
    const XMLElement* p = e->Parent() ? e->Parent()->ToElement() : nullptr;
    if (p) s = "<" + std::string(p->Name()) + ">" + s;
    return s;
  }
  void Err(const XMLElement* e, const std::string& msg) {
    constexpr size_t kMaxErrors = 1000;  // A file of a million bad elements: a bounded report.
    if (errs_.size() > kMaxErrors) return;
    if (errs_.size() == kMaxErrors) {
      errs_.push_back({file_, e ? e->GetLineNum() : 0, "", "more than 1000 problems; the rest are not reported"});
      return;
    }
    errs_.push_back({file_, e ? e->GetLineNum() : 0, Label(e), msg});
  }
  void Unknown(const XMLElement* e, const std::string& allowed) {
    Err(e, "unknown element <" + std::string(e->Name()) + "> here (allowed: " + allowed + ")");
  }
  void CheckNs(const XMLElement* e) {
    if (std::string(e->Name()).rfind("mrsim:", 0) == 0 && !mrsim_ns_ && !ns_reported_) {
      ns_reported_ = true;
      Err(e, "mrsim: elements need xmlns:mrsim=\"" + std::string(kMrsimNamespace) + "\" on <sdf>");
    }
  }

  // Attributes: every one must be in `allowed`; every one in `required` present.
  void Attrs(const XMLElement* e, std::initializer_list<const char*> allowed, std::initializer_list<const char*> required) {
    for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
      bool ok = false;
      for (const char* n : allowed) ok = ok || std::string(n) == a->Name();
      if (!ok) Err(e, "unknown attribute " + std::string(a->Name()));
    }
    for (const char* n : required)
      if (!e->Attribute(n)) Err(e, std::string("missing attribute ") + n);
      else if (!*e->Attribute(n)) Err(e, std::string("attribute ") + n + " must not be empty");
  }

  // Text of a leaf element; reports child elements.
  std::optional<std::string> Text(const XMLElement* e) {
    CheckNs(e);
    if (e->FirstChildElement()) {
      Err(e->FirstChildElement(), "unexpected element inside <" + std::string(e->Name()) + ">");
      return std::nullopt;
    }
    const char* t = e->GetText();
    return std::string(t ? t : "");
  }

  std::optional<std::vector<double>> Numbers(const XMLElement* e, int n, const Range& r) {
    Attrs(e, {}, {});
    auto t = Text(e);
    if (!t) return std::nullopt;
    auto v = ParseFiniteList(*t);
    bool ok = v && static_cast<int>(v->size()) == n;
    if (ok)
      for (double x : *v) ok = ok && InRange(x, r);
    if (!ok) {
      std::string want = Plural(r.words, n);
      if (std::string(r.words) == "finite number") {
        std::ostringstream os;
        os << r.hi;
        want += " with |x| <= " + os.str();
      }
      Err(e, "expected " + want + ", got \"" + Excerpt(Trim(*t)) + "\"");
      return std::nullopt;
    }
    return v;
  }
  std::optional<double> Number(const XMLElement* e, const Range& r) {
    auto v = Numbers(e, 1, r);
    if (!v) return std::nullopt;
    return (*v)[0];
  }
  std::optional<int> Int(const XMLElement* e, int lo, int hi) {
    Attrs(e, {}, {});
    auto t = Text(e);
    if (!t) return std::nullopt;
    auto v = ParseInteger(*t);
    if (!v || *v < lo || *v > hi) {
      Err(e, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got \"" +
                 Excerpt(Trim(*t)) + "\"");
      return std::nullopt;
    }
    return static_cast<int>(*v);
  }
  std::optional<bool> Bool(const XMLElement* e) {
    Attrs(e, {}, {});
    auto t = Text(e);
    if (!t) return std::nullopt;
    const std::string s(Trim(*t));
    if (s == "true" || s == "1") return true;
    if (s == "false" || s == "0") return false;
    Err(e, "expected true or false, got \"" + s + "\"");
    return std::nullopt;
  }
  std::optional<Eigen::Vector2d> Vec2(const XMLElement* e, const Range& r) {
    auto v = Numbers(e, 2, r);
    if (!v) return std::nullopt;
    return Eigen::Vector2d((*v)[0], (*v)[1]);
  }
  std::optional<Eigen::Vector3d> Vec3(const XMLElement* e, const Range& r) {
    auto v = Numbers(e, 3, r);
    if (!v) return std::nullopt;
    return Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
  }
  std::optional<double> Angle(const XMLElement* e) {
    Attrs(e, {"degrees"}, {});
    const bool deg = DegreesAttr(e);
    auto t = Text(e);
    if (!t) return std::nullopt;
    auto v = ParseFinite(*t);
    if (!v || std::abs(*v) > 1e3 * (deg ? 180 : 1)) {
      Err(e, "expected an angle (" + std::string(deg ? "degrees" : "radians") + "), got \"" + Excerpt(Trim(*t)) + "\"");
      return std::nullopt;
    }
    return deg ? *v * std::numbers::pi / 180 : *v;
  }
  bool DegreesAttr(const XMLElement* e) {
    const char* d = e->Attribute("degrees");
    if (!d) return false;
    if (std::string(d) == "true" || std::string(d) == "1") return true;
    if (std::string(d) != "false" && std::string(d) != "0") Err(e, "degrees: expected true or false, got " + Quote(d));
    return false;
  }

  std::optional<PoseDef> Pose(const XMLElement* e) {
    Attrs(e, {"degrees", "relative_to", "rotation_format"}, {});
    if (const char* r = e->Attribute("relative_to"); r && *r) {
      Err(e, "relative_to is not supported (poses are relative to the parent)");
      return std::nullopt;
    }
    if (const char* f = e->Attribute("rotation_format"); f && std::string(f) != "euler_rpy") {
      Err(e, "rotation_format: only euler_rpy is supported, got " + Quote(f));
      return std::nullopt;
    }
    const bool deg = DegreesAttr(e);
    auto t = Text(e);
    if (!t) return std::nullopt;
    auto v = ParseFiniteList(*t);
    bool ok = v && v->size() == 6;
    if (ok)
      for (int i = 0; i < 6; ++i) ok = ok && std::abs((*v)[i]) <= (i < 3 ? kMaxCoord : 1e3 * (deg ? 180 : 1));
    if (!ok) {
      Err(e, "expected 6 finite numbers \"x y z roll pitch yaw\" (m, " + std::string(deg ? "deg" : "rad") + "), got \"" +
                 Excerpt(Trim(*t)) + "\"");
      return std::nullopt;
    }
    PoseDef p;
    const double k = deg ? std::numbers::pi / 180 : 1.0;
    p.xyz_m = Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
    p.rpy_rad = Eigen::Vector3d((*v)[3], (*v)[4], (*v)[5]) * k;
    return p;
  }

  // Counts children by name to report duplicates of single-valued elements.
  struct Seen {
    Parser* p;
    std::set<std::string> names;
    bool Once(const XMLElement* c) {
      if (!names.insert(c->Name()).second) {
        p->Err(c, "duplicate <" + std::string(c->Name()) + ">");
        return false;
      }
      return true;
    }
    bool Has(const char* n) const { return names.count(n) > 0; }
    void Require(const XMLElement* parent, const char* n) {
      if (!Has(n)) p->Err(parent, "missing <" + std::string(n) + ">");
    }
  };

  std::string Resolve(const XMLElement* e, std::string uri, bool* ok) {
    *ok = false;
    uri = std::string(Trim(uri));
    if (uri.rfind("file://", 0) == 0) uri = uri.substr(7);
    if (uri.empty()) {
      Err(e, "empty URI");
      return {};
    }
    if (uri.find("://") != std::string::npos) {
      Err(e, "only relative paths, absolute paths and file:// URIs are supported, got \"" + Excerpt(uri) + "\"");
      return {};
    }
    *ok = true;
    const fs::path p(uri);
    return (p.is_absolute() ? p : dir_ / p).lexically_normal().string();
  }

  // ---------------------------------------------------------------- elements
  void ParseWorldElement(const XMLElement* w, WorldDef* def) {
    Attrs(w, {"name"}, {"name"});
    if (const char* n = w->Attribute("name")) def->name = n;
    Seen seen{this, {}};
    for (const XMLElement* c = w->FirstChildElement(); c; c = c->NextSiblingElement()) {
      CheckNs(c);
      if (Is(c, "gravity")) {
        if (seen.Once(c))
          if (auto g = Vec3(c, kAccel)) def->gravity_mps2 = *g;
      } else if (Is(c, "physics")) {
        if (seen.Once(c)) ParsePhysics(c, def);
      } else if (Is(c, "model")) {
        ParseModel(c, def);
      } else if (Is(c, "include")) {
        ParseInclude(c, def);
      } else if (Is(c, "mrsim:arena")) {
        if (seen.Once(c)) ParseArena(c, def);
      } else if (Is(c, "mrsim:threat")) {
        ParseThreat(c, def);
      } else if (Is(c, "mrsim:mission")) {
        if (seen.Once(c)) ParseMission(c, &def->mission);
      } else {
        Unknown(c, "<gravity>, <physics>, <model>, <include>, <mrsim:arena>, <mrsim:threat>, <mrsim:mission>");
      }
    }
  }

  void ParsePhysics(const XMLElement* e, WorldDef* def) {
    Attrs(e, {"name", "type", "default"}, {});
    Seen seen{this, {}};
    for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if (Is(c, "max_step_size")) {
        if (seen.Once(c))
          if (auto v = Number(c, kStep)) def->dt_s = *v;
      } else if (Is(c, "real_time_factor")) {
        if (seen.Once(c)) Number(c, kSpeed);  // Accepted for Gazebo; mrsim never reads a clock.
      } else {
        Unknown(c, "<max_step_size>, <real_time_factor>");
      }
    }
  }

  void ParseArena(const XMLElement* e, WorldDef* def) {
    Attrs(e, {}, {});
    Seen seen{this, {}};
    std::optional<Eigen::Vector2d> lo, hi;
    for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      CheckNs(c);
      if (Is(c, "mrsim:min")) {
        if (seen.Once(c)) lo = Vec2(c, kCoord);
      } else if (Is(c, "mrsim:max")) {
        if (seen.Once(c)) hi = Vec2(c, kCoord);
      } else if (Is(c, "mrsim:ground_friction")) {
        if (seen.Once(c))
          if (auto v = Number(c, kFriction)) def->ground_friction = *v;
      } else {
        Unknown(c, "<mrsim:min>, <mrsim:max>, <mrsim:ground_friction>");
      }
    }
    seen.Require(e, "mrsim:min");
    seen.Require(e, "mrsim:max");
    if (lo && hi) {
      if (!((hi->array() > lo->array()).all())) {
        Err(e, "<mrsim:max> must exceed <mrsim:min> in x and y");
      } else {
        def->arena_min_m = *lo;
        def->arena_max_m = *hi;
        arena_line_ = e->GetLineNum();
      }
    }
  }

  void ParseModel(const XMLElement* m, WorldDef* def) {
    Attrs(m, {"name", "canonical_link", "placement_frame"}, {"name"});
    const std::string name = m->Attribute("name") ? m->Attribute("name") : "";
    NewName(m, name);
    Seen seen{this, {}};
    PoseDef pose;
    std::optional<bool> is_static;
    std::vector<const XMLElement*> links;
    for (const XMLElement* c = m->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if (Is(c, "static")) {
        if (seen.Once(c)) is_static = Bool(c);
      } else if (Is(c, "pose")) {
        if (seen.Once(c))
          if (auto p = Pose(c)) pose = *p;
      } else if (Is(c, "link")) {
        links.push_back(c);
      } else {
        CheckNs(c);
        Unknown(c, "<static>, <pose>, <link>");
      }
    }
    if (!seen.Has("static")) Err(m, "missing <static>true</static> (only static models; robots come in by <include>)");
    else if (is_static && !*is_static) Err(m, "only static models are supported (robots come in by <include>)");
    if (links.empty()) Err(m, "missing <link>");
    const Eigen::Isometry3d X_WM = ToIsometry(pose);
    std::set<std::string> link_names;
    for (const XMLElement* l : links) {
      Attrs(l, {"name"}, {"name"});
      if (const char* n = l->Attribute("name"); n && !link_names.insert(n).second)
        Err(l, "duplicate link name \"" + std::string(n) + "\"");
      Seen ls{this, {}};
      PoseDef lp;
      std::vector<const XMLElement*> cols, vis;
      for (const XMLElement* c = l->FirstChildElement(); c; c = c->NextSiblingElement()) {
        if (Is(c, "pose")) {
          if (ls.Once(c))
            if (auto p = Pose(c)) lp = *p;
        } else if (Is(c, "collision")) {
          cols.push_back(c);
        } else if (Is(c, "visual")) {
          vis.push_back(c);
        } else {
          CheckNs(c);
          Unknown(c, "<pose>, <collision>, <visual>");
        }
      }
      const Eigen::Isometry3d X_WL = X_WM * ToIsometry(lp);
      std::optional<Eigen::Vector4d> color;
      std::set<std::string> shape_names;
      for (const XMLElement* v : vis) {
        ObstacleDef ignored;
        ParseShapeOwner(v, X_WL, &ignored, &color, &shape_names, /*visual=*/true);
      }
      for (const XMLElement* c : cols) {
        ObstacleDef o;
        o.name = name;
        o.source = {file_, c->GetLineNum()};
        if (ParseShapeOwner(c, X_WL, &o, nullptr, &shape_names, /*visual=*/false)) {
          if (color) o.rgba = *color;
          def->obstacles.push_back(std::move(o));
        }
      }
    }
  }

  // <collision> or <visual>: pose, geometry (+ material for visuals). Returns
  // true when it describes an obstacle (not a ground plane) without error.
  bool ParseShapeOwner(const XMLElement* e, const Eigen::Isometry3d& X_WL, ObstacleDef* o,
                       std::optional<Eigen::Vector4d>* color, std::set<std::string>* names, bool visual) {
    Attrs(e, {"name"}, {"name"});
    if (const char* n = e->Attribute("name"); n && !names->insert(std::string(visual ? "v:" : "c:") + n).second)
      Err(e, "duplicate " + std::string(e->Name()) + " name \"" + n + "\"");
    const size_t errors_before = errs_.size();
    Seen seen{this, {}};
    PoseDef p;
    bool obstacle = false;
    for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if (Is(c, "pose")) {
        if (seen.Once(c))
          if (auto q = Pose(c)) p = *q;
      } else if (Is(c, "geometry")) {
        if (seen.Once(c)) obstacle = ParseGeometry(c, o);
      } else if (visual && Is(c, "material")) {
        if (seen.Once(c)) ParseMaterial(c, color);
      } else {
        CheckNs(c);
        Unknown(c, visual ? "<pose>, <geometry>, <material>" : "<pose>, <geometry>");
      }
    }
    seen.Require(e, "geometry");
    o->X_WS = X_WL * ToIsometry(p);
    return obstacle && errs_.size() == errors_before;
  }

  void ParseMaterial(const XMLElement* e, std::optional<Eigen::Vector4d>* color) {
    Attrs(e, {}, {});
    Seen seen{this, {}};
    for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if (Is(c, "ambient") || Is(c, "diffuse") || Is(c, "specular") || Is(c, "emissive")) {
        if (!seen.Once(c)) continue;
        if (auto v = Numbers(c, 4, kUnit))
          if (Is(c, "diffuse")) *color = Eigen::Vector4d((*v)[0], (*v)[1], (*v)[2], (*v)[3]);
      } else {
        CheckNs(c);
        Unknown(c, "<ambient>, <diffuse>, <specular>, <emissive>");
      }
    }
  }

  // Returns true for an obstacle shape, false for a plane or an error.
  bool ParseGeometry(const XMLElement* g, ObstacleDef* o) {
    Attrs(g, {}, {});
    int shapes = 0;
    bool obstacle = false;
    for (const XMLElement* s = g->FirstChildElement(); s; s = s->NextSiblingElement()) {
      if (++shapes > 1) {
        Err(s, "<geometry> holds exactly one shape");
        return false;
      }
      Attrs(s, {}, {});
      Seen seen{this, {}};
      if (Is(s, "box")) {
        o->shape = ShapeKind::kBox;
        for (const XMLElement* c = s->FirstChildElement(); c; c = c->NextSiblingElement()) {
          if (Is(c, "size")) {
            if (seen.Once(c))
              if (auto v = Vec3(c, kPositiveSize)) o->box_size_m = *v;
          } else {
            CheckNs(c);
            Unknown(c, "<size>");
          }
        }
        seen.Require(s, "size");
        obstacle = true;
      } else if (Is(s, "cylinder") || Is(s, "sphere")) {
        const bool cyl = Is(s, "cylinder");
        o->shape = cyl ? ShapeKind::kCylinder : ShapeKind::kSphere;
        for (const XMLElement* c = s->FirstChildElement(); c; c = c->NextSiblingElement()) {
          if (Is(c, "radius")) {
            if (seen.Once(c))
              if (auto v = Number(c, kPositiveSize)) o->radius_m = *v;
          } else if (cyl && Is(c, "length")) {
            if (seen.Once(c))
              if (auto v = Number(c, kPositiveSize)) o->length_m = *v;
          } else {
            CheckNs(c);
            Unknown(c, cyl ? "<radius>, <length>" : "<radius>");
          }
        }
        seen.Require(s, "radius");
        if (cyl) seen.Require(s, "length");
        obstacle = true;
      } else if (Is(s, "mesh")) {
        o->shape = ShapeKind::kMesh;
        const XMLElement* uri_e = nullptr;
        for (const XMLElement* c = s->FirstChildElement(); c; c = c->NextSiblingElement()) {
          if (Is(c, "uri")) {
            if (seen.Once(c)) uri_e = c;
          } else if (Is(c, "scale")) {
            if (seen.Once(c))
              if (auto v = Vec3(c, kPositiveSize)) o->mesh_scale = *v;
          } else {
            CheckNs(c);
            Unknown(c, "<uri>, <scale>");
          }
        }
        seen.Require(s, "uri");
        if (uri_e) {
          Attrs(uri_e, {}, {});
          auto t = Text(uri_e);
          bool ok = false;
          if (t) o->mesh_path = Resolve(uri_e, *t, &ok);
          if (ok) {
            obstacle = CheckMesh(uri_e, o->mesh_path, o->mesh_scale);
          }
        }
      } else if (Is(s, "plane")) {
        for (const XMLElement* c = s->FirstChildElement(); c; c = c->NextSiblingElement()) {
          if (Is(c, "normal")) {
            if (seen.Once(c))
              if (auto v = Vec3(c, kCoord); v && (*v - Eigen::Vector3d::UnitZ()).norm() > 1e-12)
                Err(c, "only the ground plane (normal 0 0 1) is supported");
          } else if (Is(c, "size")) {
            if (seen.Once(c)) Vec2(c, kPositiveSize);
          } else {
            CheckNs(c);
            Unknown(c, "<normal>, <size>");
          }
        }
        seen.Require(s, "normal");
        obstacle = false;  // The ground is always at z = 0.
      } else {
        CheckNs(s);
        Unknown(s, "<box>, <cylinder>, <sphere>, <mesh>, <plane>");
        return false;
      }
    }
    if (shapes == 0) Err(g, "empty <geometry> (expected <box>, <cylinder>, <sphere>, <mesh> or <plane>)");
    return obstacle;
  }

  bool CheckMesh(const XMLElement* e, const std::string& path, const Eigen::Vector3d& scale) {
    try {  // Assets reads each file once; every scale is checked (and kept for the validator).
      // Meshes of a world come from its folder tree or the models folder.
      MeshLimits limits;
      limits.allowed_roots = {dir_.empty() ? std::string(".") : dir_.string(), ModelsDir()};
      assets_->LoadMesh(path, scale, Diagnostic{file_, e->GetLineNum(), Label(e), ""}, limits);
      return true;
    } catch (const FileError& err) {
      for (const auto& d : err.diagnostics()) errs_.push_back(d);
      return false;
    }
  }

  void NewName(const XMLElement* e, const std::string& name) {
    if (name.empty()) return;
    if (!names_.insert(name).second) Err(e, "duplicate name \"" + name + "\"");
  }

  const UrdfModel* Urdf(const XMLElement* e, const std::string& path) {
    auto it = urdf_.find(path);
    if (it == urdf_.end()) {
      std::optional<UrdfModel> m;
      try {
        m = *assets_->LoadUrdf(path);
      } catch (const FileError& err) {
        for (auto d : err.diagnostics()) {
          if (d.line == 0) {  // About the whole URDF: report it at the <uri>.
            d.message = "robot model \"" + d.file + "\": " + d.message;
            d.file = file_;
            d.line = e->GetLineNum();
            d.element = Label(e);
          } else {
            d.message += " (included from " + file_ + ":" + std::to_string(e->GetLineNum()) + ")";
          }
          errs_.push_back(d);
        }
      }
      it = urdf_.emplace(path, std::move(m)).first;
    } else if (!it->second) {
      Err(e, "robot model \"" + path + "\" is invalid (see above)");
    }
    return it->second ? &*it->second : nullptr;
  }

  void ParseInclude(const XMLElement* inc, WorldDef* def) {
    Attrs(inc, {}, {});
    Seen seen{this, {}};
    const XMLElement* uri_e = nullptr;
    const XMLElement* ugv_e = nullptr;
    const XMLElement* uav_e = nullptr;
    std::string name;
    PoseDef pose;
    for (const XMLElement* c = inc->FirstChildElement(); c; c = c->NextSiblingElement()) {
      CheckNs(c);
      if (Is(c, "uri")) {
        if (seen.Once(c)) uri_e = c;
      } else if (Is(c, "name")) {
        if (seen.Once(c)) {
          Attrs(c, {}, {});
          if (auto t = Text(c)) {
            name = std::string(Trim(*t));
            if (name.empty()) Err(c, "empty name");
            NewName(c, name);
          }
        }
      } else if (Is(c, "pose")) {
        if (seen.Once(c))
          if (auto p = Pose(c)) pose = *p;
      } else if (Is(c, "mrsim:ugv")) {
        if (seen.Once(c)) ugv_e = c;
      } else if (Is(c, "mrsim:uav")) {
        if (seen.Once(c)) uav_e = c;
      } else {
        Unknown(c, "<uri>, <name>, <pose>, <mrsim:ugv>, <mrsim:uav>");
      }
    }
    seen.Require(inc, "uri");
    seen.Require(inc, "name");
    if (!ugv_e && !uav_e) Err(inc, "missing <mrsim:ugv> or <mrsim:uav> (what kind of robot this is)");
    if (ugv_e && uav_e) Err(uav_e, "an <include> is either <mrsim:ugv> or <mrsim:uav>");
    std::string path;
    const UrdfModel* model = nullptr;
    if (uri_e) {
      Attrs(uri_e, {}, {});
      bool ok = false;
      if (auto t = Text(uri_e)) path = Resolve(uri_e, *t, &ok);
      // Robot models, like meshes, come from the world's folder tree or the
      // models folder only (nothing else on the machine is opened).
      if (ok && !IsInsideRoots(path, {dir_.empty() ? std::string(".") : dir_.string(), ModelsDir()})) {
        Err(uri_e, "robot model \"" + Excerpt(path) + "\": outside the allowed folders (the world's folder tree, the "
                   "models folder)");
        ok = false;
      }
      if (ok) model = Urdf(uri_e, path);
    }
    if (ugv_e && !uav_e) {
      UgvDef u;
      u.name = name;
      u.urdf_path = path;
      u.pose = pose;
      u.source = {file_, inc->GetLineNum()};
      Attrs(ugv_e, {}, {});
      Seen s{this, {}};
      for (const XMLElement* c = ugv_e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        CheckNs(c);
        if (Is(c, "mrsim:type")) {
          if (s.Once(c))
            if (auto v = Int(c, 1, 3)) u.type = *v;
        } else if (Is(c, "mrsim:v_max")) {
          if (s.Once(c))
            if (auto v = Number(c, kSpeed)) u.v_max_mps = *v;
        } else if (Is(c, "mrsim:w_max")) {
          if (s.Once(c))
            if (auto v = Number(c, kSpeed)) u.w_max_radps = *v;
        } else {
          Unknown(c, "<mrsim:type>, <mrsim:v_max>, <mrsim:w_max>");
        }
      }
      if (model) {
        try {
          ExtractDiffDrive(*model);
        } catch (const FileError& err) {
          for (auto d : err.diagnostics()) {
            if (d.line == 0) {
              d.message = "robot model \"" + d.file + "\": " + d.message;
              d.file = file_;
              d.line = inc->GetLineNum();
              d.element = "<include>";
            } else {
              d.message += " (included as a UGV from " + file_ + ":" + std::to_string(inc->GetLineNum()) + ")";
            }
            errs_.push_back(d);
          }
        }
      }
      if (std::abs(pose.rpy_rad.x()) > 1e-9 || std::abs(pose.rpy_rad.y()) > 1e-9)
        Err(inc, "a UGV starts upright: roll and pitch of <pose> must be 0");
      def->ugvs.push_back(std::move(u));
    } else if (uav_e && !ugv_e) {
      UavDef u;
      u.name = name;
      u.urdf_path = path;
      u.pose = pose;
      u.source = {file_, inc->GetLineNum()};
      Attrs(uav_e, {}, {});
      Seen s{this, {}};
      for (const XMLElement* c = uav_e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        CheckNs(c);
        if (Is(c, "mrsim:type")) {
          if (s.Once(c))
            if (auto v = Int(c, 1, 3)) u.type = *v;
        } else if (Is(c, "mrsim:altitude")) {
          if (s.Once(c))
            if (auto v = Number(c, kPositiveSize)) u.altitude_m = *v;
        } else if (Is(c, "mrsim:speed")) {
          if (s.Once(c))
            if (auto v = Number(c, kSpeed)) u.speed_mps = *v;
        } else if (Is(c, "mrsim:loop")) {
          if (s.Once(c))
            if (auto v = Bool(c)) u.loop = *v;
        } else if (Is(c, "mrsim:waypoint")) {
          if (auto v = Vec2(c, kCoord)) u.waypoints_m.push_back(*v);
        } else if (Is(c, "mrsim:camera")) {
          if (s.Once(c)) ParseCamera(c, &u.camera);
        } else {
          Unknown(c, "<mrsim:type>, <mrsim:altitude>, <mrsim:speed>, <mrsim:loop>, <mrsim:waypoint>, <mrsim:camera>");
        }
      }
      if (!s.Has("mrsim:waypoint") && u.waypoints_m.empty()) Err(uav_e, "missing <mrsim:waypoint> (at least one)");
      def->uavs.push_back(std::move(u));
    }
  }

  // <mrsim:camera> of a UAV (sim/camera.h, docs/worlds.md).
  void ParseCamera(const XMLElement* e, CameraDef* cam) {
    static constexpr Range kFov{0, 3.0, true, "number in (0, 3] (radians)"};
    static constexpr Range kSigma{0, kMaxSize, false, "number >= 0"};
    Attrs(e, {}, {});
    Seen s{this, {}};
    for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      CheckNs(c);
      if (Is(c, "mrsim:fov")) {
        if (s.Once(c))
          if (auto v = Number(c, kFov)) cam->fov_x_rad = *v;
      } else if (Is(c, "mrsim:resolution")) {
        if (s.Once(c))
          if (auto v = Numbers(c, 2, Range{1, 8192, false, "number in [1, 8192]"})) {
            if ((*v)[0] != std::floor((*v)[0]) || (*v)[1] != std::floor((*v)[1])) {
              Err(c, "expected 2 integers in [1, 8192] (width height)");
            } else {
              cam->width_px = static_cast<int>((*v)[0]);
              cam->height_px = static_cast<int>((*v)[1]);
            }
          }
      } else if (Is(c, "mrsim:range")) {
        if (s.Once(c))
          if (auto v = Number(c, kPositiveSize)) cam->range_m = *v;
      } else if (Is(c, "mrsim:position_sigma")) {
        if (s.Once(c))
          if (auto v = Number(c, kSigma)) cam->position_sigma_m = *v;
      } else if (Is(c, "mrsim:miss_probability")) {
        if (s.Once(c))
          if (auto v = Number(c, kUnit)) cam->miss_probability = *v;
      } else if (Is(c, "mrsim:false_alarm_probability")) {
        if (s.Once(c))
          if (auto v = Number(c, kUnit)) cam->false_alarm_probability = *v;
      } else if (Is(c, "mrsim:look_at")) {
        if (s.Once(c))
          if (auto v = Vec3(c, kCoord)) cam->look_at_m = *v;
      } else {
        Unknown(c, "<mrsim:fov>, <mrsim:resolution>, <mrsim:range>, <mrsim:position_sigma>, "
                   "<mrsim:miss_probability>, <mrsim:false_alarm_probability>, <mrsim:look_at>");
      }
    }
  }

  void ParseThreat(const XMLElement* e, WorldDef* def) {
    Attrs(e, {"name"}, {"name"});
    ThreatDef t;
    t.name = e->Attribute("name") ? e->Attribute("name") : "";
    t.source = {file_, e->GetLineNum()};
    NewName(e, t.name);
    Seen s{this, {}};
    for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      CheckNs(c);
      if (Is(c, "mrsim:type")) {
        if (s.Once(c))
          if (auto v = Int(c, 1, 3)) t.type = *v;
      } else if (Is(c, "mrsim:position")) {
        if (s.Once(c))
          if (auto v = Vec3(c, kCoord)) t.position_m = *v;
      } else {
        Unknown(c, "<mrsim:type>, <mrsim:position>");
      }
    }
    s.Require(e, "mrsim:type");
    s.Require(e, "mrsim:position");
    def->threats.push_back(std::move(t));
  }

  void ParseMission(const XMLElement* e, MissionDef* m) {
    Attrs(e, {}, {});
    Seen s{this, {}};
    std::set<std::string> rv_names;
    for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      CheckNs(c);
      if (Is(c, "mrsim:start")) {
        if (s.Once(c)) m->start_m = Vec2(c, kCoord);
      } else if (Is(c, "mrsim:goal")) {
        if (s.Once(c)) m->goal_m = Vec2(c, kCoord);
      } else if (Is(c, "mrsim:duration")) {
        if (s.Once(c)) m->duration_s = Number(c, kPositiveTime);
      } else if (Is(c, "mrsim:rendezvous")) {
        Attrs(c, {"name"}, {"name"});
        RendezvousDef r;
        r.name = c->Attribute("name") ? c->Attribute("name") : "";
        r.source = {file_, c->GetLineNum()};
        if (!r.name.empty() && !rv_names.insert(r.name).second) Err(c, "duplicate rendezvous name \"" + r.name + "\"");
        Seen rs{this, {}};
        for (const XMLElement* k = c->FirstChildElement(); k; k = k->NextSiblingElement()) {
          CheckNs(k);
          if (Is(k, "mrsim:position")) {
            if (rs.Once(k))
              if (auto v = Vec2(k, kCoord)) r.position_m = *v;
          } else if (Is(k, "mrsim:velocity")) {
            if (rs.Once(k))
              if (auto v = Vec2(k, {-1e4, 1e4, false, "finite number"})) r.velocity_mps = *v;
          } else {
            Unknown(k, "<mrsim:position>, <mrsim:velocity>");
          }
        }
        rs.Require(c, "mrsim:position");
        m->rendezvous.push_back(r);
      } else if (Is(c, "mrsim:arrival")) {
        Attrs(c, {"robot", "target"}, {"robot", "target"});
        ArrivalDef a;
        a.robot = c->Attribute("robot") ? c->Attribute("robot") : "";
        a.target = c->Attribute("target") ? c->Attribute("target") : "";
        a.source = {file_, c->GetLineNum()};
        Seen as{this, {}};
        for (const XMLElement* k = c->FirstChildElement(); k; k = k->NextSiblingElement()) {
          CheckNs(k);
          if (Is(k, "mrsim:time")) {
            if (as.Once(k)) a.time_s = Number(k, kPositiveTime);
          } else if (Is(k, "mrsim:heading")) {
            if (as.Once(k)) a.heading_rad = Angle(k);
          } else {
            Unknown(k, "<mrsim:time>, <mrsim:heading>");
          }
        }
        m->arrivals.push_back(a);
      } else if (Is(c, "mrsim:engagement")) {
        if (s.Once(c)) ParseEngagement(c, &m->engagement);
      } else if (Is(c, "mrsim:scoring_matrix")) {
        if (s.Once(c))
          if (auto v = Numbers(c, 9, {0, 1e9, false, "number in [0, 1e9]"})) {
            std::array<std::array<double, 3>, 3> t{};
            for (int i = 0; i < 9; ++i) t[i / 3][i % 3] = (*v)[i];
            m->scoring_matrix = t;
          }
      } else {
        Unknown(c, "<mrsim:start>, <mrsim:goal>, <mrsim:duration>, <mrsim:rendezvous>, <mrsim:arrival>, "
                   "<mrsim:engagement>, <mrsim:scoring_matrix>");
      }
    }
  }

  void ParseEngagement(const XMLElement* e, EngagementDef* g) {
    Attrs(e, {}, {});
    Seen s{this, {}};
    std::set<std::string> typed;
    for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      CheckNs(c);
      if (Is(c, "mrsim:ugv_kill") || Is(c, "mrsim:threat_kill")) {
        if (!s.Once(c)) continue;
        if (auto v = Numbers(c, 9, kUnit)) {
          auto& table = Is(c, "mrsim:ugv_kill") ? g->ugv_kill : g->threat_kill;
          for (int i = 0; i < 9; ++i) table[i / 3][i % 3] = (*v)[i];
        }
      } else if (Is(c, "mrsim:ugv_type") || Is(c, "mrsim:threat_type")) {
        Attrs(c, {"index"}, {"index"});
        if (!c->Attribute("index")) continue;
        const std::int64_t idx = ParseInteger(c->Attribute("index")).value_or(0);
        if (idx < 1 || idx > 3) {
          Err(c, "index: expected 1, 2 or 3, got " + Quote(c->Attribute("index")));
          continue;
        }
        if (!typed.insert(std::string(c->Name()) + std::to_string(idx)).second) Err(c, "duplicate index " + std::to_string(idx));
        auto& t = (Is(c, "mrsim:ugv_type") ? g->ugv_types : g->threat_types)[idx - 1];
        Seen ts{this, {}};
        for (const XMLElement* k = c->FirstChildElement(); k; k = k->NextSiblingElement()) {
          CheckNs(k);
          if (Is(k, "mrsim:attack_range")) {
            if (ts.Once(k))
              if (auto v = Number(k, kPositiveSize)) t.attack_range_m = *v;
          } else if (Is(k, "mrsim:cooldown")) {
            if (ts.Once(k))
              if (auto v = Number(k, kNonNegTime)) t.cooldown_s = *v;
          } else {
            Unknown(k, "<mrsim:attack_range>, <mrsim:cooldown>");
          }
        }
      } else {
        Unknown(c, "<mrsim:ugv_kill>, <mrsim:threat_kill>, <mrsim:ugv_type>, <mrsim:threat_type>");
      }
    }
  }

  // Checks across elements, once everything is read.
  void CrossCheck(const WorldDef& def) {
    std::set<std::string> ugvs, rvs;
    for (const auto& u : def.ugvs) ugvs.insert(u.name);
    for (const auto& r : def.mission.rendezvous) rvs.insert(r.name);
    for (const auto& a : def.mission.arrivals) {
      if (!ugvs.count(a.robot)) errs_.push_back({file_, a.source.line, "<mrsim:arrival>", "robot \"" + a.robot + "\" is not a UGV of this world"});
      if (!rvs.count(a.target)) errs_.push_back({file_, a.source.line, "<mrsim:arrival>", "target \"" + a.target + "\" is not a <mrsim:rendezvous>"});
    }
    // Positions against the arena and the obstacles: sim/world_validate.h.
  }

  std::string file_;
  fs::path dir_;
  std::vector<Diagnostic> errs_;
  bool mrsim_ns_ = false, ns_reported_ = false;
  int arena_line_ = 0;
  std::set<std::string> names_;
  std::map<std::string, std::optional<UrdfModel>> urdf_;
  Assets own_assets_;  // when the caller keeps none
  Assets* assets_;

 public:
  const Assets* assets() const { return assets_; }
};

std::string ReadText(const std::string& path, std::vector<Diagnostic>* errs) {
  try {
    return ReadInputFile(path, kMaxWorldFileBytes, "world file");
  } catch (const FileError& e) {
    *errs = e.diagnostics();
    return {};
  }
}

}  // namespace

WorldDef ParseWorld(const std::string& xml, const std::string& file, Assets* assets) {
  if (xml.size() > kMaxWorldFileBytes)
    throw FileError({{file, 0, "", "world file larger than " + SizeText(kMaxWorldFileBytes)}});
  tinyxml2::XMLDocument doc;
  internal::ParseXmlSafely(&doc, xml, file);
  Parser p(file, assets);
  WorldDef def;
  p.Parse(doc.RootElement(), &def);
  if (!p.errors().empty()) throw FileError(std::move(p.errors()));
  // Missions that cannot succeed: positions, overlaps, moving targets, t_d.
  std::vector<Diagnostic> errs;
  ValidateWorld(def, &errs, &def.warnings, {}, p.assets());
  if (!errs.empty()) throw FileError(std::move(errs));
  return def;
}

WorldDef LoadWorldFile(const std::string& path, Assets* assets) {
  std::vector<Diagnostic> errs;
  const std::string text = ReadText(path, &errs);
  if (!errs.empty()) throw FileError(std::move(errs));
  return ParseWorld(text, path, assets);
}

std::vector<Diagnostic> CheckFile(const std::string& path, std::vector<Diagnostic>* warnings) {
  std::vector<Diagnostic> errs;
  const std::string text = ReadText(path, &errs);
  if (!errs.empty()) return errs;
  tinyxml2::XMLDocument doc;
  try {
    internal::ParseXmlSafely(&doc, text, path);
  } catch (const FileError& e) {
    return e.diagnostics();
  }
  try {
    if (doc.RootElement() && std::string(doc.RootElement()->Name()) == "robot") {
      ParseUrdf(text, path);
    } else {
      WorldDef def = ParseWorld(text, path);
      if (warnings) warnings->insert(warnings->end(), def.warnings.begin(), def.warnings.end());
    }
  } catch (const FileError& e) {
    return e.diagnostics();
  } catch (const std::exception& e) {
    return {{path, 0, "", std::string("error: ") + e.what()}};
  }
  return {};
}

namespace {

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string Nums(std::initializer_list<double> v) {
  std::string s;
  for (double x : v) {
    if (!s.empty()) s.push_back(' ');
    s.append(Num(x));
  }
  return s;
}
std::string Esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}
std::string PoseText(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d R = X.linear();
  // R = Rz(yaw) Ry(pitch) Rx(roll)
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const Eigen::Vector3d t = X.translation();
  return Nums({t.x(), t.y(), t.z(), roll, pitch, yaw});
}
std::string RelPath(const std::string& path, const std::string& out_dir) {
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec);
  const fs::path base = fs::absolute(out_dir.empty() ? "." : out_dir, ec);
  fs::path rel = abs.lexically_normal().lexically_relative(base.lexically_normal());
  return rel.empty() ? path : rel.string();
}

}  // namespace

std::string WorldToSdf(const WorldDef& def, const std::string& output_dir) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n";
  o << "<sdf version=\"1.9\" xmlns:mrsim=\"" << kMrsimNamespace << "\">\n";
  o << "  <world name=\"" << Esc(def.name) << "\">\n";
  o << "    <gravity>" << Nums({def.gravity_mps2.x(), def.gravity_mps2.y(), def.gravity_mps2.z()}) << "</gravity>\n";
  o << "    <physics name=\"default\" type=\"bullet\">\n      <max_step_size>" << Num(def.dt_s)
    << "</max_step_size>\n    </physics>\n";
  o << "    <mrsim:arena>\n      <mrsim:min>" << Nums({def.arena_min_m.x(), def.arena_min_m.y()}) << "</mrsim:min>\n"
    << "      <mrsim:max>" << Nums({def.arena_max_m.x(), def.arena_max_m.y()}) << "</mrsim:max>\n"
    << "      <mrsim:ground_friction>" << Num(def.ground_friction) << "</mrsim:ground_friction>\n    </mrsim:arena>\n";
  o << "    <model name=\"ground_plane\">\n      <static>true</static>\n      <link name=\"link\">\n"
       "        <collision name=\"collision\"><geometry><plane><normal>0 0 1</normal><size>"
    << Nums({def.arena_max_m.x() - def.arena_min_m.x() + 2, def.arena_max_m.y() - def.arena_min_m.y() + 2})
    << "</size></plane></geometry></collision>\n      </link>\n    </model>\n";
  // Obstacles sharing a model name are written as collisions of one model.
  for (size_t i = 0; i < def.obstacles.size();) {
    size_t j = i;
    while (j < def.obstacles.size() && def.obstacles[j].name == def.obstacles[i].name) ++j;
    o << "    <model name=\"" << Esc(def.obstacles[i].name) << "\">\n      <static>true</static>\n      <link name=\"link\">\n";
    for (size_t k = i; k < j; ++k) {
      const ObstacleDef& ob = def.obstacles[k];
      std::string geom;
      switch (ob.shape) {
        case ShapeKind::kBox: geom = "<box><size>" + Nums({ob.box_size_m.x(), ob.box_size_m.y(), ob.box_size_m.z()}) + "</size></box>"; break;
        case ShapeKind::kCylinder: geom = "<cylinder><radius>" + Num(ob.radius_m) + "</radius><length>" + Num(ob.length_m) + "</length></cylinder>"; break;
        case ShapeKind::kSphere: geom = "<sphere><radius>" + Num(ob.radius_m) + "</radius></sphere>"; break;
        case ShapeKind::kMesh:
          geom = "<mesh><uri>" + Esc(RelPath(ob.mesh_path, output_dir)) + "</uri><scale>" +
                 Nums({ob.mesh_scale.x(), ob.mesh_scale.y(), ob.mesh_scale.z()}) + "</scale></mesh>";
          break;
      }
      const std::string pose = PoseText(ob.X_WS);
      o << "        <collision name=\"c" << (k - i) << "\">\n          <pose>" << pose << "</pose>\n          <geometry>" << geom
        << "</geometry>\n        </collision>\n";
      o << "        <visual name=\"v" << (k - i) << "\">\n          <pose>" << pose << "</pose>\n          <geometry>" << geom
        << "</geometry>\n          <material><diffuse>" << Nums({ob.rgba(0), ob.rgba(1), ob.rgba(2), ob.rgba(3)})
        << "</diffuse></material>\n        </visual>\n";
    }
    o << "      </link>\n    </model>\n";
    i = j;
  }
  auto pose6 = [](const PoseDef& p) {
    return Nums({p.xyz_m.x(), p.xyz_m.y(), p.xyz_m.z(), p.rpy_rad.x(), p.rpy_rad.y(), p.rpy_rad.z()});
  };
  for (const UgvDef& u : def.ugvs) {
    o << "    <include>\n      <uri>" << Esc(RelPath(u.urdf_path, output_dir)) << "</uri>\n      <name>" << Esc(u.name)
      << "</name>\n      <pose>" << pose6(u.pose) << "</pose>\n      <mrsim:ugv>\n        <mrsim:type>" << u.type
      << "</mrsim:type>\n        <mrsim:v_max>" << Num(u.v_max_mps) << "</mrsim:v_max>\n        <mrsim:w_max>"
      << Num(u.w_max_radps) << "</mrsim:w_max>\n      </mrsim:ugv>\n    </include>\n";
  }
  for (const UavDef& u : def.uavs) {
    o << "    <include>\n      <uri>" << Esc(RelPath(u.urdf_path, output_dir)) << "</uri>\n      <name>" << Esc(u.name)
      << "</name>\n      <pose>" << pose6(u.pose) << "</pose>\n      <mrsim:uav>\n        <mrsim:type>" << u.type
      << "</mrsim:type>\n        <mrsim:altitude>" << Num(u.altitude_m) << "</mrsim:altitude>\n        <mrsim:speed>"
      << Num(u.speed_mps) << "</mrsim:speed>\n        <mrsim:loop>" << (u.loop ? "true" : "false") << "</mrsim:loop>\n";
    for (const auto& w : u.waypoints_m) o << "        <mrsim:waypoint>" << Nums({w.x(), w.y()}) << "</mrsim:waypoint>\n";
    {
      const CameraDef& c = u.camera;
      o << "        <mrsim:camera>\n          <mrsim:fov>" << Num(c.fov_x_rad) << "</mrsim:fov>\n          <mrsim:resolution>"
        << c.width_px << " " << c.height_px << "</mrsim:resolution>\n          <mrsim:range>" << Num(c.range_m)
        << "</mrsim:range>\n          <mrsim:position_sigma>" << Num(c.position_sigma_m)
        << "</mrsim:position_sigma>\n          <mrsim:miss_probability>" << Num(c.miss_probability)
        << "</mrsim:miss_probability>\n          <mrsim:false_alarm_probability>" << Num(c.false_alarm_probability)
        << "</mrsim:false_alarm_probability>\n";
      if (c.look_at_m) o << "          <mrsim:look_at>" << Nums({c.look_at_m->x(), c.look_at_m->y(), c.look_at_m->z()}) << "</mrsim:look_at>\n";
      o << "        </mrsim:camera>\n";
    }
    o << "      </mrsim:uav>\n    </include>\n";
  }
  for (const ThreatDef& t : def.threats) {
    o << "    <mrsim:threat name=\"" << Esc(t.name) << "\">\n      <mrsim:type>" << t.type
      << "</mrsim:type>\n      <mrsim:position>" << Nums({t.position_m.x(), t.position_m.y(), t.position_m.z()})
      << "</mrsim:position>\n    </mrsim:threat>\n";
  }
  const MissionDef& m = def.mission;
  o << "    <mrsim:mission>\n";
  if (m.start_m) o << "      <mrsim:start>" << Nums({m.start_m->x(), m.start_m->y()}) << "</mrsim:start>\n";
  if (m.goal_m) o << "      <mrsim:goal>" << Nums({m.goal_m->x(), m.goal_m->y()}) << "</mrsim:goal>\n";
  if (m.duration_s) o << "      <mrsim:duration>" << Num(*m.duration_s) << "</mrsim:duration>\n";
  for (const auto& r : m.rendezvous)
    o << "      <mrsim:rendezvous name=\"" << Esc(r.name) << "\">\n        <mrsim:position>"
      << Nums({r.position_m.x(), r.position_m.y()}) << "</mrsim:position>\n        <mrsim:velocity>"
      << Nums({r.velocity_mps.x(), r.velocity_mps.y()}) << "</mrsim:velocity>\n      </mrsim:rendezvous>\n";
  for (const auto& a : m.arrivals) {
    o << "      <mrsim:arrival robot=\"" << Esc(a.robot) << "\" target=\"" << Esc(a.target) << "\">\n";
    if (a.time_s) o << "        <mrsim:time>" << Num(*a.time_s) << "</mrsim:time>\n";
    if (a.heading_rad) o << "        <mrsim:heading>" << Num(*a.heading_rad) << "</mrsim:heading>\n";
    o << "      </mrsim:arrival>\n";
  }
  const EngagementDef& g = m.engagement;
  auto table = [](const std::array<std::array<double, 3>, 3>& t) {
    std::string s;
    for (const auto& row : t)
      for (double x : row) {
        if (!s.empty()) s.push_back(' ');
        s.append(Num(x));
      }
    return s;
  };
  if (m.scoring_matrix) o << "      <mrsim:scoring_matrix>" << table(*m.scoring_matrix) << "</mrsim:scoring_matrix>\n";
  o << "      <mrsim:engagement>\n        <mrsim:ugv_kill>" << table(g.ugv_kill) << "</mrsim:ugv_kill>\n"
    << "        <mrsim:threat_kill>" << table(g.threat_kill) << "</mrsim:threat_kill>\n";
  for (int side = 0; side < 2; ++side)
    for (int k = 0; k < 3; ++k) {
      const auto& t = (side == 0 ? g.ugv_types : g.threat_types)[k];
      const char* tag = side == 0 ? "mrsim:ugv_type" : "mrsim:threat_type";
      o << "        <" << tag << " index=\"" << (k + 1) << "\"><mrsim:attack_range>" << Num(t.attack_range_m)
        << "</mrsim:attack_range><mrsim:cooldown>" << Num(t.cooldown_s) << "</mrsim:cooldown></" << tag << ">\n";
    }
  o << "      </mrsim:engagement>\n    </mrsim:mission>\n";
  o << "  </world>\n</sdf>\n";
  return o.str();
}

void WriteFileAtomic(const std::string& path, const std::string& content) {
  const fs::path target(path);
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::string tmpl = (dir / ("." + target.filename().string() + ".XXXXXX")).string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  const int fd = ::mkstemp(buf.data());
  if (fd < 0) throw SimError(path + ": cannot create a temporary file in " + dir.string());
  const std::string tmp(buf.data());
  size_t off = 0;
  bool ok = true;
  while (off < content.size()) {
    const ssize_t n = ::write(fd, content.data() + off, content.size() - off);
    if (n <= 0) {
      ok = false;
      break;
    }
    off += static_cast<size_t>(n);
  }
  ok = ok && ::fchmod(fd, 0644) == 0 && ::fsync(fd) == 0;
  ok = (::close(fd) == 0) && ok;
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw SimError(path + ": cannot write file");
  }
}

}  // namespace mrsim::sim
