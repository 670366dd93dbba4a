#include "sim/urdf_model.h"

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "sim/assets.h"
#include "sim/internal/file_reads.h"
#include "sim/input_file.h"
#include "sim/internal/xml_safety.h"
#include "sim/mesh.h"
#include "sim/parse.h"

namespace mrsim::sim {

namespace {

namespace fs = std::filesystem;
using tinyxml2::XMLElement;

constexpr double kMaxLength = 1e3;   // [m] any URDF dimension
constexpr double kMaxMass = 1e6;     // [kg]

// First pass over the DOM: every number, every required attribute, masses,
// inertias, axes, mesh files, and the tree structure, with line numbers.
class DomChecker {
 public:
  DomChecker(std::string file, fs::path base_dir, Assets* assets)
      : file_(std::move(file)), base_(std::move(base_dir)), assets_(assets) {}

  std::vector<Diagnostic> Check(const XMLElement* robot) {
    if (robot == nullptr || std::string(robot->Name()) != "robot") {
      Err(robot, "root element must be <robot>");
      return errs_;
    }
    if (!robot->Attribute("name")) Err(robot, "missing attribute name");
    for (const XMLElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string n = e->Name();
      if (n == "link") CheckLink(e);
      else if (n == "joint") CheckJoint(e);
      else if (n == "material") CheckMaterial(e);
      // Other top-level elements (gazebo, transmission) are not ours: ignored.
    }
    CheckTree(robot);
    return errs_;
  }

 private:
  std::string Label(const XMLElement* e) const {
    if (!e) return "<robot>";
    std::string s;
    const XMLElement* owner = nullptr;
    for (const XMLElement* a = e; a; a = a->Parent() ? a->Parent()->ToElement() : nullptr) {
      const std::string n = a->Name();
      if (n == "link" || n == "joint") {
        owner = a;
        break;
      }
    }
    if (owner) {
      const char* nm = owner->Attribute("name");
      s = "<" + std::string(owner->Name()) + " name=\"" + (nm ? nm : "") + "\">";
    }
    if (owner != e) {
      const XMLElement* p = e->Parent() ? e->Parent()->ToElement() : nullptr;
      if (p && p != owner) s += "<" + std::string(p->Name()) + ">";
      s += "<" + std::string(e->Name()) + ">";
    }
    return s;
  }
  void Err(const XMLElement* e, const std::string& msg) {
    errs_.push_back({file_, e ? e->GetLineNum() : 0, Label(e), msg});
  }

  // Numbers of attribute `attr` (n of them, or any count if n < 0).
  std::optional<std::vector<double>> Numbers(const XMLElement* e, const char* attr, int n, bool required) {
    const char* t = e->Attribute(attr);
    if (!t) {
      if (required) Err(e, std::string("missing attribute ") + attr);
      return std::nullopt;
    }
    auto v = ParseFiniteList(t);
    if (!v || (n >= 0 && static_cast<int>(v->size()) != n)) {
      Err(e, std::string(attr) + ": expected " + (n >= 0 ? std::to_string(n) + " finite number" + (n > 1 ? "s" : "")
                                                         : std::string("finite numbers")) +
                 ", got \"" + Excerpt(t) + "\"");
      return std::nullopt;
    }
    for (double x : *v) {
      if (std::abs(x) > 1e9) {
        Err(e, std::string(attr) + ": value out of range (|x| <= 1e9), got \"" + Excerpt(t) + "\"");
        return std::nullopt;
      }
    }
    return v;
  }
  std::optional<double> Number(const XMLElement* e, const char* attr, bool required) {
    auto v = Numbers(e, attr, 1, required);
    if (!v) return std::nullopt;
    return (*v)[0];
  }

  void CheckOrigin(const XMLElement* parent) {
    int count = 0;
    for (const XMLElement* o = parent->FirstChildElement("origin"); o; o = o->NextSiblingElement("origin")) {
      if (++count > 1) Err(o, "more than one <origin>");
      Numbers(o, "xyz", 3, false);
      Numbers(o, "rpy", 3, false);
    }
  }

  void CheckGeometry(const XMLElement* owner) {
    const XMLElement* g = owner->FirstChildElement("geometry");
    if (!g) {
      Err(owner, "missing <geometry>");
      return;
    }
    int shapes = 0;
    for (const XMLElement* s = g->FirstChildElement(); s; s = s->NextSiblingElement()) {
      ++shapes;
      const std::string n = s->Name();
      if (n == "box") {
        if (auto v = Numbers(s, "size", 3, true))
          if (*std::min_element(v->begin(), v->end()) <= 0 || *std::max_element(v->begin(), v->end()) > kMaxLength)
            Err(s, "size: expected 3 numbers in (0, 1000] m, got \"" + Excerpt(s->Attribute("size")) + "\"");
      } else if (n == "cylinder" || n == "sphere") {
        if (auto r = Number(s, "radius", true))
          if (*r <= 0 || *r > kMaxLength) Err(s, "radius: expected a number in (0, 1000] m");
        if (n == "cylinder")
          if (auto l = Number(s, "length", true))
            if (*l <= 0 || *l > kMaxLength) Err(s, "length: expected a number in (0, 1000] m");
      } else if (n == "mesh") {
        CheckMesh(s);
      } else {
        Err(s, "unknown geometry <" + n + "> (expected box, cylinder, sphere or mesh)");
      }
    }
    if (shapes != 1) Err(g, "expected exactly one of <box>, <cylinder>, <sphere>, <mesh>");
  }

  void CheckMesh(const XMLElement* s) {
    Eigen::Vector3d scale = Eigen::Vector3d::Ones();
    if (auto v = Numbers(s, "scale", 3, false)) {
      scale = Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
      if ((scale.array() <= 0).any()) {
        Err(s, "scale: expected 3 positive numbers");
        return;
      }
    }
    const char* f = s->Attribute("filename");
    if (!f) {
      Err(s, "missing attribute filename");
      return;
    }
    std::string path;
    if (!ResolveUri(f, &path)) {
      Err(s, "filename: only relative paths, absolute paths and file:// URIs are supported, got \"" +
                 Excerpt(f) + "\"");
      return;
    }
    try {
      // Meshes of a URDF come from its folder tree or the models folder.
      MeshLimits limits;
      limits.allowed_roots = {base_.empty() ? std::string(".") : base_.string(), ModelsDir()};
      const Diagnostic where{file_, s->GetLineNum(), Label(s), ""};
      if (assets_) assets_->LoadMesh(path, scale, where, limits);
      else LoadMesh(path, scale, where, limits);
    } catch (const FileError& e) {
      for (const auto& d : e.diagnostics()) errs_.push_back(d);
    }
  }

  bool ResolveUri(std::string uri, std::string* out) const {
    if (uri.rfind("file://", 0) == 0) uri = uri.substr(7);
    if (uri.find("://") != std::string::npos || uri.empty()) return false;
    const fs::path p(uri);
    *out = (p.is_absolute() ? p : base_ / p).lexically_normal().string();
    return true;
  }

  void CheckLink(const XMLElement* link) {
    const char* name = link->Attribute("name");
    if (!name || !*name) {
      Err(link, "missing attribute name");
    } else if (!links_.emplace(name, link).second) {
      Err(link, "duplicate link name \"" + std::string(name) + "\"");
    }
    int inertials = 0;
    for (const XMLElement* in = link->FirstChildElement("inertial"); in; in = in->NextSiblingElement("inertial")) {
      if (++inertials > 1) Err(in, "more than one <inertial>");
      CheckOrigin(in);
      const XMLElement* m = in->FirstChildElement("mass");
      if (!m) {
        Err(in, "missing <mass>");
      } else if (auto v = Number(m, "value", true)) {
        if (!(*v > 0) || *v > kMaxMass) Err(m, "value: expected a mass in (0, 1e6] kg, got \"" + Excerpt(m->Attribute("value")) + "\"");
      }
      const XMLElement* I = in->FirstChildElement("inertia");
      if (!I) {
        Err(in, "missing <inertia>");
        continue;
      }
      const char* keys[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
      double v[6];
      bool ok = true;
      for (int k = 0; k < 6; ++k) {
        auto x = Number(I, keys[k], true);
        ok = ok && x.has_value();
        v[k] = x.value_or(0);
      }
      if (!ok) continue;
      Eigen::Matrix3d M;
      M << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
      const Eigen::Vector3d l = es.eigenvalues();  // ascending
      if (!(l(0) > 0)) {
        Err(I, "inertia matrix is not positive definite (principal moments " + Fmt(l) + ")");
      } else if (l(0) + l(1) < l(2) * (1 - 1e-9)) {
        Err(I, "principal moments " + Fmt(l) + " violate the triangle inequality");
      }
    }
    for (const XMLElement* c = link->FirstChildElement("collision"); c; c = c->NextSiblingElement("collision")) {
      CheckOrigin(c);
      CheckGeometry(c);
    }
    for (const XMLElement* c = link->FirstChildElement("visual"); c; c = c->NextSiblingElement("visual")) {
      CheckOrigin(c);
      CheckGeometry(c);
      if (const XMLElement* m = c->FirstChildElement("material")) CheckMaterial(m);
    }
  }

  void CheckMaterial(const XMLElement* m) {
    if (const XMLElement* c = m->FirstChildElement("color")) {
      if (auto v = Numbers(c, "rgba", 4, true))
        for (double x : *v)
          if (x < 0 || x > 1) {
            Err(c, "rgba: expected 4 numbers in [0, 1]");
            break;
          }
    }
  }

  void CheckJoint(const XMLElement* j) {
    const char* name = j->Attribute("name");
    if (!name || !*name) Err(j, "missing attribute name");
    else if (!joint_names_.insert(name).second) Err(j, "duplicate joint name \"" + std::string(name) + "\"");
    const char* type = j->Attribute("type");
    static const std::set<std::string> kTypes = {"fixed", "continuous", "revolute", "prismatic", "floating", "planar"};
    if (!type) {
      Err(j, "missing attribute type");
    } else if (!kTypes.count(type)) {
      Err(j, "type: expected fixed, continuous, revolute, prismatic, floating or planar, got \"" + Excerpt(type) + "\"");
    }
    const std::string t = type ? type : "";
    CheckOrigin(j);
    const XMLElement* parent = j->FirstChildElement("parent");
    const XMLElement* child = j->FirstChildElement("child");
    if (!parent || !parent->Attribute("link")) Err(parent ? parent : j, "missing <parent link=\"...\">");
    if (!child || !child->Attribute("link")) Err(child ? child : j, "missing <child link=\"...\">");
    if (parent && child && parent->Attribute("link") && child->Attribute("link"))
      joints_.push_back({j, parent->Attribute("link"), child->Attribute("link")});
    if (const XMLElement* a = j->FirstChildElement("axis")) {
      if (auto v = Numbers(a, "xyz", 3, true)) {
        const double n = std::sqrt((*v)[0] * (*v)[0] + (*v)[1] * (*v)[1] + (*v)[2] * (*v)[2]);
        if (!(n > 1e-9) && t != "fixed" && t != "floating")
          Err(a, "xyz: joint axis must be non-zero, got \"" + Excerpt(a->Attribute("xyz")) + "\"");
      }
    }
    const XMLElement* lim = j->FirstChildElement("limit");
    if (!lim && (t == "revolute" || t == "prismatic")) Err(j, "missing <limit> (required for " + t + " joints)");
    if (lim) {
      const bool need = t == "revolute" || t == "prismatic";
      auto effort = Number(lim, "effort", need);
      auto vel = Number(lim, "velocity", need);
      auto lo = Number(lim, "lower", false);
      auto hi = Number(lim, "upper", false);
      if (effort && *effort < 0) Err(lim, "effort: expected a number >= 0");
      if (vel && *vel < 0) Err(lim, "velocity: expected a number >= 0");
      if (lo && hi && *lo > *hi) Err(lim, "lower must not exceed upper");
    }
    if (const XMLElement* d = j->FirstChildElement("dynamics")) {
      auto damping = Number(d, "damping", false);
      auto friction = Number(d, "friction", false);
      if ((damping && *damping < 0) || (friction && *friction < 0)) Err(d, "damping and friction must be >= 0");
    }
    for (const char* other : {"calibration", "mimic", "safety_controller"}) {
      if (const XMLElement* e = j->FirstChildElement(other)) {
        for (const tinyxml2::XMLAttribute* at = e->FirstAttribute(); at; at = at->Next()) {
          if (std::string(at->Name()) == "joint") continue;
          Number(e, at->Name(), false);
        }
      }
    }
  }

  void CheckTree(const XMLElement* robot) {
    if (links_.empty()) {
      Err(robot, "no <link>");
      return;
    }
    std::map<std::string, std::string> parent_of;
    std::map<std::string, std::vector<std::string>> children;
    for (const auto& j : joints_) {
      if (!links_.count(j.parent)) Err(j.e, "parent link \"" + j.parent + "\" is not defined");
      if (!links_.count(j.child)) Err(j.e, "child link \"" + j.child + "\" is not defined");
      if (j.parent == j.child) Err(j.e, "joint connects link \"" + j.child + "\" to itself");
      if (!parent_of.emplace(j.child, j.parent).second)
        Err(j.e, "link \"" + j.child + "\" is the child of more than one joint");
      children[j.parent].push_back(j.child);
    }
    std::vector<std::string> roots;
    for (const auto& [n, e] : links_)
      if (!parent_of.count(n)) roots.push_back(n);
    if (roots.size() != 1) {
      Err(robot, "expected exactly one root link, found " + std::to_string(roots.size()) +
                     (roots.size() > 1 ? " (" + roots[0] + ", " + roots[1] + ", ...)" : std::string(" (cycle?)")));
      return;
    }
    std::set<std::string> seen;
    std::vector<std::string> stack = {roots[0]};
    while (!stack.empty()) {
      const std::string n = stack.back();
      stack.pop_back();
      if (!seen.insert(n).second) continue;
      for (const auto& c : children[n]) stack.push_back(c);
    }
    for (const auto& [n, e] : links_)
      if (!seen.count(n)) Err(e, "link \"" + n + "\" is not connected to the root \"" + roots[0] + "\"");
    // Bodies that move need mass: the root and every child of a moving joint.
    for (const auto& [n, e] : links_) {
      const auto it = parent_of.find(n);
      bool moving = it == parent_of.end();
      for (const auto& j : joints_)
        if (j.child == n) {
          const char* t = j.e->Attribute("type");
          moving = t && std::string(t) != "fixed";
        }
      if (moving && !e->FirstChildElement("inertial"))
        Err(e, "link \"" + n + "\" needs an <inertial> (it is the root or the child of a moving joint)");
    }
  }

  static std::string Fmt(const Eigen::Vector3d& v) {
    std::ostringstream os;
    os.precision(6);
    os << v(0) << ", " << v(1) << ", " << v(2);
    return os.str();
  }

  struct JointRef {
    const XMLElement* e;
    std::string parent, child;
  };
  std::string file_;
  fs::path base_;
  Assets* assets_;
  std::vector<Diagnostic> errs_;
  std::map<std::string, const XMLElement*> links_;
  std::set<std::string> joint_names_;
  std::vector<JointRef> joints_;
};

Eigen::Isometry3d ToIso(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  X.linear() = q.normalized().toRotationMatrix();
  return X;
}

std::string ResolvePath(std::string uri, const fs::path& base) {
  if (uri.rfind("file://", 0) == 0) uri = uri.substr(7);
  const fs::path p(uri);
  return (p.is_absolute() ? p : base / p).lexically_normal().string();
}

// A collision or visual geometry of urdfdom at `origin`, mesh paths resolved against `base`.
UrdfShape ToShape(const urdf::Geometry& g, const urdf::Pose& origin, const fs::path& base) {
  UrdfShape s;
  s.X_LS = ToIso(origin);
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      s.kind = ShapeKind::kBox;
      s.box_size_m = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& b = static_cast<const urdf::Cylinder&>(g);
      s.kind = ShapeKind::kCylinder;
      s.radius_m = b.radius;
      s.length_m = b.length;
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& b = static_cast<const urdf::Sphere&>(g);
      s.kind = ShapeKind::kSphere;
      s.radius_m = b.radius;
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& b = static_cast<const urdf::Mesh&>(g);
      s.kind = ShapeKind::kMesh;
      s.mesh_path = ResolvePath(b.filename, base);
      s.mesh_scale = Eigen::Vector3d(b.scale.x, b.scale.y, b.scale.z);
      break;
    }
  }
  return s;
}


}  // namespace

int UrdfModel::FindLink(const std::string& n) const {
  for (size_t i = 0; i < links.size(); ++i)
    if (links[i].name == n) return static_cast<int>(i);
  return -1;
}

int UrdfModel::ParentJoint(const std::string& link) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].child == link) return static_cast<int>(i);
  return -1;
}

UrdfModel ParseUrdf(const std::string& xml, const std::string& file, Assets* assets) {
  if (xml.size() > kMaxUrdfFileBytes) throw FileError({{file, 0, "", "URDF larger than " + SizeText(kMaxUrdfFileBytes)}});
  tinyxml2::XMLDocument doc;
  internal::ParseXmlSafely(&doc, xml, file);
  const fs::path base = fs::path(file).parent_path();
  DomChecker checker(file, base, assets);
  std::vector<Diagnostic> errs = checker.Check(doc.RootElement());
  if (!errs.empty()) throw FileError(std::move(errs));

  // The DOM passed every check above (depth <= 100 as well), so urdfdom sees
  // only well-formed, finite input. Its own messages go to console_bridge:
  // silenced, the failure is reported here.
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  urdf::ModelInterfaceSharedPtr m;
  try {
    m = urdf::parseURDF(xml);
  } catch (const std::exception&) {
    m = nullptr;
  }
  if (!m) throw FileError({{file, doc.RootElement()->GetLineNum(), "<robot>", "urdfdom rejected the model"}});

  UrdfModel out;
  out.name = m->getName();
  out.file = file;
  out.root_link = m->getRoot() ? m->getRoot()->name : "";
  std::map<std::string, int> link_line, joint_line;
  for (const XMLElement* e = doc.RootElement()->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const char* n = e->Attribute("name");
    if (!n) continue;
    if (std::string(e->Name()) == "link") link_line[n] = e->GetLineNum();
    if (std::string(e->Name()) == "joint") joint_line[n] = e->GetLineNum();
  }
  for (const auto& [name, l] : m->links_) {  // std::map: sorted by name
    UrdfLink link;
    link.name = name;
    link.line = link_line[name];
    if (l->inertial) {
      UrdfInertial in;
      in.mass_kg = l->inertial->mass;
      const auto& i = *l->inertial;
      in.inertia_kgm2 << i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz;
      in.X_LI = ToIso(i.origin);
      link.inertial = in;
    }
    for (const auto& c : l->collision_array) {
      if (!c || !c->geometry) continue;
      link.collisions.push_back(ToShape(*c->geometry, c->origin, base));
    }
    for (const auto& v : l->visual_array) {
      if (!v || !v->geometry) continue;
      UrdfVisual vis;
      vis.shape = ToShape(*v->geometry, v->origin, base);
      if (v->material) {
        const auto& c = v->material->color;
        vis.rgba = Eigen::Vector4d(c.r, c.g, c.b, c.a);
      }
      link.visuals.push_back(vis);
    }
    out.links.push_back(std::move(link));
  }
  for (const auto& [name, j] : m->joints_) {
    UrdfJoint joint;
    joint.name = name;
    joint.line = joint_line[name];
    switch (j->type) {
      case urdf::Joint::CONTINUOUS: joint.kind = UrdfJointKind::kContinuous; break;
      case urdf::Joint::REVOLUTE: joint.kind = UrdfJointKind::kRevolute; break;
      case urdf::Joint::PRISMATIC: joint.kind = UrdfJointKind::kPrismatic; break;
      case urdf::Joint::FLOATING: joint.kind = UrdfJointKind::kFloating; break;
      case urdf::Joint::PLANAR: joint.kind = UrdfJointKind::kPlanar; break;
      default: joint.kind = UrdfJointKind::kFixed; break;
    }
    joint.parent = j->parent_link_name;
    joint.child = j->child_link_name;
    joint.X_PJ = ToIso(j->parent_to_joint_origin_transform);
    const Eigen::Vector3d a(j->axis.x, j->axis.y, j->axis.z);
    joint.axis = a.norm() > 0 ? Eigen::Vector3d(a.normalized()) : Eigen::Vector3d::UnitX();
    if (j->limits) {
      joint.effort_limit = j->limits->effort;
      joint.velocity_limit = j->limits->velocity;
      joint.lower_limit = j->limits->lower;
      joint.upper_limit = j->limits->upper;
    }
    if (j->dynamics) joint.damping = j->dynamics->damping;
    out.joints.push_back(joint);
  }
  return out;
}

UrdfModel LoadUrdf(const std::string& path, Assets* assets) {
  std::string text = ReadInputFile(path, kMaxUrdfFileBytes, "URDF file");
  internal::CountModelFileRead(path);
  return ParseUrdf(text, path, assets);
}

DiffDriveModel ExtractDiffDrive(const UrdfModel& model) {
  auto fail = [&](int line, const std::string& msg) -> DiffDriveModel {
    throw FileError({{model.file, line, "<robot name=\"" + model.name + "\">", "not a differential-drive robot: " + msg}});
  };
  DiffDriveModel dd;
  std::vector<int> wheels;
  for (size_t i = 0; i < model.joints.size(); ++i) {
    const UrdfJoint& j = model.joints[i];
    if (j.parent == model.root_link && j.kind == UrdfJointKind::kContinuous) wheels.push_back(static_cast<int>(i));
  }
  if (wheels.size() != 2) return fail(0, "expected 2 continuous joints on the root link, found " + std::to_string(wheels.size()));
  double radius[2] = {0, 0};
  Eigen::Vector3d p[2], a[2];
  for (int k = 0; k < 2; ++k) {
    const UrdfJoint& j = model.joints[wheels[k]];
    const UrdfLink& w = model.links[model.FindLink(j.child)];
    p[k] = j.X_PJ.translation();
    a[k] = j.X_PJ.linear() * j.axis;
    const UrdfShape* cyl = nullptr;
    for (const auto& s : w.collisions)
      if (s.kind == ShapeKind::kCylinder) cyl = &s;
    if (!cyl) return fail(w.line, "wheel link \"" + w.name + "\" has no cylinder collision");
    const Eigen::Vector3d cyl_axis_J = cyl->X_LS.linear().col(2);
    if (cyl_axis_J.cross(j.axis).norm() > 1e-6) return fail(w.line, "wheel cylinder of \"" + w.name + "\" is not along its joint axis");
    radius[k] = cyl->radius_m;
    if (std::abs(std::abs(a[k].y()) - 1) > 1e-6) return fail(j.line, "wheel axis of joint \"" + j.name + "\" must be along the base y axis");
  }
  if (std::abs(radius[0] - radius[1]) > 1e-9) return fail(0, "the two wheels have different radii");
  const bool first_left = p[0].y() > p[1].y();
  dd.left_joint = wheels[first_left ? 0 : 1];
  dd.right_joint = wheels[first_left ? 1 : 0];
  dd.left_axis_sign = a[first_left ? 0 : 1].y() > 0 ? 1.0 : -1.0;
  dd.right_axis_sign = a[first_left ? 1 : 0].y() > 0 ? 1.0 : -1.0;
  dd.wheel_radius_m = radius[0];
  dd.axle_length_m = std::abs(p[0].y() - p[1].y());
  if (!(dd.axle_length_m > 1e-6)) return fail(0, "the wheels are not separated along y");
  for (const auto& l : model.links)
    if (l.inertial) dd.total_mass_kg += l.inertial->mass_kg;
  // Footprint of the base: the root link's shapes and those fixed to it.
  std::vector<std::pair<const UrdfLink*, Eigen::Isometry3d>> base = {{&model.links[model.FindLink(model.root_link)], Eigen::Isometry3d::Identity()}};
  for (size_t i = 0; i < base.size(); ++i)
    for (const auto& j : model.joints)
      if (j.parent == base[i].first->name && j.kind == UrdfJointKind::kFixed)
        base.push_back({&model.links[model.FindLink(j.child)], base[i].second * j.X_PJ});
  for (const auto& [link, X] : base) {
    for (const auto& s : link->collisions) {
      const Eigen::Isometry3d X_BS = X * s.X_LS;
      const Eigen::Vector3d c = X_BS.translation();
      double r = 0, top = c.z();
      if (s.kind == ShapeKind::kCylinder) r = s.radius_m, top += 0.5 * s.length_m;
      else if (s.kind == ShapeKind::kSphere) r = s.radius_m, top += s.radius_m;
      else if (s.kind == ShapeKind::kBox) r = 0.5 * s.box_size_m.head<2>().norm(), top += 0.5 * s.box_size_m.z();
      dd.body_radius_m = std::max(dd.body_radius_m, c.head<2>().norm() + r);
      dd.body_height_m = std::max(dd.body_height_m, top);
    }
  }
  const UrdfJoint& jl = model.joints[dd.left_joint];
  const UrdfJoint& jr = model.joints[dd.right_joint];
  dd.wheel_max_torque_nm = std::min(jl.effort_limit, jr.effort_limit);
  dd.wheel_max_speed_radps = std::min(jl.velocity_limit, jr.velocity_limit);
  if (!(dd.wheel_max_torque_nm > 0)) return fail(jl.line, "wheel joints need <limit effort=\"...\"> > 0 (motor torque)");
  if (!(dd.wheel_max_speed_radps > 0)) return fail(jl.line, "wheel joints need <limit velocity=\"...\"> > 0");
  return dd;
}

}  // namespace mrsim::sim
