#include "sim/geometry.h"

#include "sim/assets.h"
#include "sim/model.h"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "sim/mesh.h"

namespace mrsim::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kProbeRadius = 1e-6;  // [m] sphere standing in for a point

std::string Fmt(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

void RequireFinite(const char* fn, const char* what, const Eigen::Vector3d& v) {
  if (!v.allFinite()) throw SimError(std::string(fn) + ": " + what + " is not finite " + Fmt(v));
}

void RequireFinite(const char* fn, const char* what, const Eigen::Isometry3d& X) {
  if (!X.matrix().allFinite()) throw SimError(std::string(fn) + ": pose " + what + " is not finite");
}

void RequireShape(const char* fn, const RobotShape& s) {
  if (!(std::isfinite(s.radius_m) && s.radius_m > 0 && std::isfinite(s.height_m) && s.height_m > 0))
    throw SimError(std::string(fn) + ": robot shape needs a finite radius and height > 0");
}

// Ray-crossing parity of a closed triangle mesh (Möller–Trumbore), in the
// mesh frame. The ray direction is irrational-ish so that it rarely grazes an
// edge of an axis-aligned mesh.
bool InsideMesh(const TriangleMesh& m, const Eigen::Vector3d& p) {
  if (!m.bounds.contains(p)) return false;
  const Eigen::Vector3d d = Eigen::Vector3d(0.5773502691896258, 0.5812381937190965, 0.5734623443633283).normalized();
  int crossings = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d& v0 = m.vertices[t[0]];
    const Eigen::Vector3d e1 = m.vertices[t[1]] - v0, e2 = m.vertices[t[2]] - v0;
    const Eigen::Vector3d h = d.cross(e2);
    const double a = e1.dot(h);
    if (std::abs(a) < 1e-15) continue;
    const double f = 1.0 / a;
    const Eigen::Vector3d s = p - v0;
    const double u = f * s.dot(h);
    if (u < 0 || u > 1) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = f * d.dot(q);
    if (v < 0 || u + v > 1) continue;
    if (f * e2.dot(q) > 0) ++crossings;
  }
  return crossings % 2 == 1;
}

// Segment a + t d, t in [0, 1], against an AABB (slab test).
bool SegmentHitsAabb(const Eigen::Vector3d& a, const Eigen::Vector3d& d, const fcl::AABBd& box, double inflate) {
  double t0 = 0, t1 = 1;
  for (int i = 0; i < 3; ++i) {
    const double lo = box.min_[i] - inflate, hi = box.max_[i] + inflate;
    if (std::abs(d[i]) < 1e-300) {
      if (a[i] < lo || a[i] > hi) return false;
      continue;
    }
    const double inv = 1.0 / d[i];
    double ta = (lo - a[i]) * inv, tb = (hi - a[i]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

// Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision
// Detection, 5.1.5).
Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Squared distance between segments p1-q1 and p2-q2 (Ericson 5.1.9).
double SegmentSegmentDist2(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                           const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 1e-300 && e <= 1e-300) return r.squaredNorm();
  if (a <= 1e-300) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-300) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p1 + d1 * s - (p2 + d2 * t)).squaredNorm();
}

// True if segment p-q comes within r of triangle (a, b, c): they intersect,
// or the closest pair involves a segment end point or a triangle edge.
bool SegmentNearTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b, const Eigen::Vector3d& c, double r) {
  const double r2 = r * r;
  // Bounding boxes apart by more than r: no contact.
  for (int i = 0; i < 3; ++i) {
    const double tlo = std::min({a[i], b[i], c[i]}), thi = std::max({a[i], b[i], c[i]});
    if (std::min(p[i], q[i]) > thi + r || std::max(p[i], q[i]) < tlo - r) return false;
  }
  // Möller–Trumbore with the segment parameter in [0, 1].
  const Eigen::Vector3d d = q - p, e1 = b - a, e2 = c - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) > 1e-300) {
    const double f = 1.0 / det;
    const Eigen::Vector3d s = p - a;
    const double u = f * s.dot(h);
    if (u >= 0 && u <= 1) {
      const Eigen::Vector3d k = s.cross(e1);
      const double v = f * d.dot(k);
      const double t = f * e2.dot(k);
      if (v >= 0 && u + v <= 1 && t >= 0 && t <= 1) return true;
    }
  }
  if ((ClosestOnTriangle(p, a, b, c) - p).squaredNorm() <= r2) return true;
  if ((ClosestOnTriangle(q, a, b, c) - q).squaredNorm() <= r2) return true;
  return SegmentSegmentDist2(p, q, a, b) <= r2 || SegmentSegmentDist2(p, q, b, c) <= r2 ||
         SegmentSegmentDist2(p, q, c, a) <= r2;
}

struct Obstacle {
  ObstacleDef def;
  fcl::AABBd tight;  // exact world bounds (FCL's are a bounding sphere's when rotated)
  std::shared_ptr<fcl::CollisionGeometryd> geom;
  std::unique_ptr<fcl::CollisionObjectd> obj;
  std::shared_ptr<const TriangleMesh> mesh;  // kMesh: for the inside test
  int index = 0;
};

// `mesh`: the obstacle's loaded mesh (kMesh only).
std::shared_ptr<fcl::CollisionGeometryd> MakeShape(const ObstacleDef& o, const TriangleMesh* mesh) {
  auto positive = [&](double v) { return std::isfinite(v) && v > 0 && v <= 1e6; };
  const std::string who = "obstacle \"" + o.name + "\"" +
                          (o.source.file.empty() ? "" : " (" + o.source.file + ":" + std::to_string(o.source.line) + ")");
  if (!o.X_WS.matrix().allFinite()) throw SimError(who + ": pose is not finite");
  if (!o.X_WS.linear().isUnitary(1e-9)) throw SimError(who + ": pose rotation is not orthonormal");
  switch (o.shape) {
    case ShapeKind::kBox:
      if (!positive(o.box_size_m.x()) || !positive(o.box_size_m.y()) || !positive(o.box_size_m.z()))
        throw SimError(who + ": box size must be 3 positive finite numbers");
      return std::make_shared<fcl::Boxd>(o.box_size_m);
    case ShapeKind::kCylinder:
      if (!positive(o.radius_m) || !positive(o.length_m)) throw SimError(who + ": cylinder needs radius, length > 0");
      return std::make_shared<fcl::Cylinderd>(o.radius_m, o.length_m);
    case ShapeKind::kSphere:
      if (!positive(o.radius_m)) throw SimError(who + ": sphere needs radius > 0");
      return std::make_shared<fcl::Sphered>(o.radius_m);
    case ShapeKind::kMesh: {
      if (mesh == nullptr) throw SimError(who + ": mesh not loaded");
      auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Triangle> tris;
      tris.reserve(mesh->triangles.size());
      for (const auto& t : mesh->triangles) tris.emplace_back(t[0], t[1], t[2]);
      bvh->beginModel(static_cast<int>(tris.size()), static_cast<int>(mesh->vertices.size()));
      bvh->addSubModel(mesh->vertices, tris);
      bvh->endModel();
      bvh->computeLocalAABB();
      return bvh;
    }
  }
  throw SimError(who + ": unknown shape");
}

}  // namespace

namespace {

// Exact world bounds of a validated shape.
Eigen::AlignedBox3d TightBounds(const ObstacleDef& o, const TriangleMesh* mesh) {
  const Eigen::Matrix3d R = o.X_WS.linear();
  const Eigen::Vector3d c = o.X_WS.translation();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  switch (o.shape) {
    case ShapeKind::kBox: half = R.cwiseAbs() * (0.5 * o.box_size_m); break;
    case ShapeKind::kSphere: half.setConstant(o.radius_m); break;
    case ShapeKind::kCylinder:
      // Disc of radius r around axis a: extent r sqrt(1 - a_i^2), plus the half length along a.
      for (int i = 0; i < 3; ++i) {
        const double a = R(i, 2);
        half(i) = o.radius_m * std::sqrt(std::max(0.0, 1 - a * a)) + 0.5 * o.length_m * std::abs(a);
      }
      break;
    case ShapeKind::kMesh: {
      Eigen::AlignedBox3d b;
      b.setEmpty();
      for (const auto& v : mesh->vertices) b.extend(o.X_WS * v);
      return b;
    }
  }
  return Eigen::AlignedBox3d(c - half, c + half);
}

}  // namespace

Eigen::AlignedBox3d ObstacleBounds(const ObstacleDef& o, const TriangleMesh* mesh) {
  std::unique_ptr<TriangleMesh> loaded;
  if (o.shape == ShapeKind::kMesh && mesh == nullptr) {
    loaded = std::make_unique<TriangleMesh>(
        LoadMesh(o.mesh_path, o.mesh_scale, Diagnostic{o.source.file, o.source.line, "<mesh><uri>", ""}));
    mesh = loaded.get();
  }
  MakeShape(o, mesh);
  return TightBounds(o, mesh);
}

namespace {
Assets ObstacleAssets(const WorldDef& def) {
  Assets a;
  a.LoadObstacles(def);
  return a;
}
}  // namespace

struct Geometry::Impl {
  Options options;
  std::vector<Obstacle> obstacles;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  // Scratch query objects (hence one Geometry per thread).
  std::shared_ptr<fcl::Capsuled> capsule = std::make_shared<fcl::Capsuled>(1e-4, 1.0);
  fcl::CollisionObjectd capsule_obj{capsule};
  std::shared_ptr<fcl::Sphered> probe = std::make_shared<fcl::Sphered>(kProbeRadius);
  fcl::CollisionObjectd probe_obj{probe};
  std::shared_ptr<fcl::Cylinderd> robot = std::make_shared<fcl::Cylinderd>(0.035, 0.05);
  fcl::CollisionObjectd robot_obj{robot};

  /// Shapes and places the robot cylinder for a query.
  void PlaceRobot(const Eigen::Isometry3d& X_WR, const RobotShape& shape);
};

Geometry::Geometry(const WorldDef& def) : Geometry(def, Options{}) {}

Geometry::Geometry(const WorldDef& def, Options options) : Geometry(def, ObstacleAssets(def), options) {}

Geometry::Geometry(const Model& model) : Geometry(model, Options{}) {}

Geometry::Geometry(const Model& model, Options options) : Geometry(model.def(), model.assets(), options) {}

Geometry::Geometry(const WorldDef& def, const Assets& assets, Options options) : impl_(std::make_unique<Impl>()) {
  if (!(std::isfinite(options.los_radius_m) && options.los_radius_m > 0))
    throw SimError("Geometry: los_radius_m must be > 0");
  impl_->options = options;
  impl_->capsule->radius = options.los_radius_m;
  impl_->obstacles.reserve(def.obstacles.size());
  for (size_t i = 0; i < def.obstacles.size(); ++i) {
    Obstacle o;
    o.def = def.obstacles[i];
    o.index = static_cast<int>(i);
    if (o.def.shape == ShapeKind::kMesh) o.mesh = assets.Mesh(o.def.mesh_path, o.def.mesh_scale, "geometry");
    o.geom = MakeShape(o.def, o.mesh.get());
    o.obj = std::make_unique<fcl::CollisionObjectd>(o.geom, o.def.X_WS);
    o.obj->computeAABB();
    const Eigen::AlignedBox3d tb = TightBounds(o.def, o.mesh.get());
    o.tight = fcl::AABBd(tb.min(), tb.max());
    impl_->obstacles.push_back(std::move(o));
  }
  std::vector<fcl::CollisionObjectd*> objs;
  for (auto& o : impl_->obstacles) {
    o.obj->setUserData(&o);
    objs.push_back(o.obj.get());
  }
  impl_->manager.registerObjects(objs);
  impl_->manager.setup();
}

Geometry::~Geometry() = default;
Geometry::Geometry(Geometry&&) noexcept = default;
Geometry& Geometry::operator=(Geometry&&) noexcept = default;

int Geometry::obstacle_count() const { return static_cast<int>(impl_->obstacles.size()); }

const std::string& Geometry::obstacle_name(int i) const {
  if (i < 0 || i >= obstacle_count()) throw SimError("Geometry::obstacle_name: index " + std::to_string(i) + " out of range");
  return impl_->obstacles[i].def.name;
}

Eigen::AlignedBox3d Geometry::bounds() const {
  Eigen::AlignedBox3d b;
  b.setEmpty();
  for (const auto& o : impl_->obstacles) b.extend(Eigen::AlignedBox3d(o.tight.min_, o.tight.max_));
  return b;
}

namespace {

struct LosData {
  Eigen::Vector3d a, d;
  double inflate;
  bool fcl_meshes = false;
  std::span<const std::string> ignore;
  fcl::CollisionRequestd request;
  bool blocked = false;
};

bool LosCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto* q = static_cast<LosData*>(data);
  fcl::CollisionObjectd* other = o1->getUserData() ? o1 : o2;
  fcl::CollisionObjectd* query = other == o1 ? o2 : o1;
  const auto* ob = static_cast<const Obstacle*>(other->getUserData());
  for (const auto& n : q->ignore)
    if (n == ob->def.name) return false;
  // The manager tested the capsule's AABB; test the segment itself first.
  if (!SegmentHitsAabb(q->a, q->d, ob->tight, q->inflate)) return false;
  if (ob->mesh && !q->fcl_meshes) {
    // Exact segment–triangle distances in the mesh frame (X_WS is rigid).
    const Eigen::Isometry3d X_SW = ob->def.X_WS.inverse();
    const Eigen::Vector3d p = X_SW * q->a, e = X_SW * (q->a + q->d);
    const TriangleMesh& m = *ob->mesh;
    for (const auto& t : m.triangles) {
      if (SegmentNearTriangle(p, e, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]], q->inflate)) {
        q->blocked = true;
        return true;
      }
    }
    return false;
  }
  if (ob->def.shape == ShapeKind::kBox) {
    // In the box's frame the answer is plain for most segments: one that
    // misses the box grown by the radius in every direction cannot come
    // within the radius of it, and one through the box (shrunk by 1 nm
    // against round-off) is blocked. Only a segment grazing an edge or a
    // corner within the radius is left to FCL's capsule test.
    const Eigen::Matrix3d Rt = ob->def.X_WS.linear().transpose();
    const Eigen::Vector3d p = Rt * (q->a - ob->def.X_WS.translation()), e = Rt * q->d;
    const Eigen::Vector3d h = 0.5 * ob->def.box_size_m;
    const fcl::AABBd box(-h, h);
    if (!SegmentHitsAabb(p, e, box, q->inflate)) return false;
    if (SegmentHitsAabb(p, e, box, -1e-9)) {
      q->blocked = true;
      return true;
    }
  }
  fcl::CollisionResultd result;
  fcl::collide(query, other, q->request, result);
  if (result.isCollision()) {
    q->blocked = true;
    return true;  // Stop: one blocker is enough.
  }
  return false;
}

}  // namespace

bool Geometry::LineOfSight(const Eigen::Vector3d& a, const Eigen::Vector3d& b, std::span<const std::string> ignore) const {
  RequireFinite("Geometry::LineOfSight", "point a", a);
  RequireFinite("Geometry::LineOfSight", "point b", b);
  if (impl_->obstacles.empty()) return true;
  const Eigen::Vector3d d = b - a;
  const double len = d.norm();
  if (!(len < 1e9)) throw SimError("Geometry::LineOfSight: segment too long");
  LosData q;
  q.a = a;
  q.d = d;
  q.inflate = impl_->options.los_radius_m;
  q.fcl_meshes = impl_->options.los_fcl_meshes;
  q.ignore = ignore;
  // libccd: FCL's own GJK (GST_INDEP) missed a capsule 2 cm deep in a box in
  // the random test (tests/sim/geometry_test.cc).
  q.request.gjk_solver_type = fcl::GST_LIBCCD;
  Impl& m = *impl_;
  m.capsule->lz = std::max(len, 1e-12);
  m.capsule->computeLocalAABB();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = 0.5 * (a + b);
  if (len > 0) X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d / len).toRotationMatrix();
  m.capsule_obj.setTransform(X);
  m.capsule_obj.computeAABB();
  try {
    m.manager.collide(&m.capsule_obj, &q, LosCallback);
  } catch (const std::logic_error& e) {
    throw SimError(std::string("Geometry::LineOfSight: FCL failed: ") + e.what());
  }
  return !q.blocked;
}

namespace {

struct SdfData {
  Eigen::Vector3d p;
  fcl::DistanceRequestd dreq;
  fcl::CollisionRequestd creq;
  double best = kInf;
};

// Signed distance from the probe (a point) to one obstacle.
double SignedDistanceTo(fcl::CollisionObjectd* probe, const Obstacle& ob, SdfData* q) {
  fcl::DistanceResultd dres;
  const double dist = fcl::distance(probe, ob.obj.get(), q->dreq, dres);
  if (dist >= DBL_MAX || !std::isfinite(dist)) throw SimError("Geometry: FCL returned no distance for obstacle \"" + ob.def.name + "\"");
  if (ob.mesh) {
    // Distance to the surface, sign from the parity test in the mesh frame.
    const Eigen::Vector3d p_S = ob.def.X_WS.inverse() * q->p;
    const double d = std::max(dist, 0.0) + kProbeRadius;
    return InsideMesh(*ob.mesh, p_S) ? -d : d;
  }
  if (dist > 0) return dist + kProbeRadius;
  fcl::CollisionResultd cres;
  fcl::collide(probe, ob.obj.get(), q->creq, cres);
  if (cres.numContacts() == 0) return kProbeRadius;  // Touching within FCL's tolerance.
  return -(cres.getContact(0).penetration_depth - kProbeRadius);
}

bool SdfCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data, double& dist) {
  auto* q = static_cast<SdfData*>(data);
  fcl::CollisionObjectd* other = o1->getUserData() ? o1 : o2;
  fcl::CollisionObjectd* probe = other == o1 ? o2 : o1;
  const auto* ob = static_cast<const Obstacle*>(other->getUserData());
  const double d = SignedDistanceTo(probe, *ob, q);
  q->best = std::min(q->best, d);
  dist = std::max(q->best, 0.0);
  return false;
}

}  // namespace

double Geometry::SignedDistance(const Eigen::Vector3d& p) const {
  RequireFinite("Geometry::SignedDistance", "point", p);
  if (impl_->obstacles.empty()) return kInf;
  Impl& m = *impl_;
  SdfData q;
  q.p = p;
  q.dreq.gjk_solver_type = fcl::GST_LIBCCD;
  q.creq.enable_contact = true;
  q.creq.num_max_contacts = 1;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  m.probe_obj.setTransform(X);
  m.probe_obj.computeAABB();
  try {
    m.manager.distance(&m.probe_obj, &q, SdfCallback);
  } catch (const std::logic_error& e) {
    throw SimError(std::string("Geometry::SignedDistance: FCL failed: ") + e.what());
  }
  if (!std::isfinite(q.best)) throw SimError("Geometry::SignedDistance: no distance from FCL");
  return q.best;
}

double Geometry::Clearance(const Eigen::Vector3d& p) const { return std::max(0.0, SignedDistance(p)); }

namespace {

Eigen::Isometry3d CylinderPose(const Eigen::Isometry3d& X_WR, const RobotShape& s) {
  Eigen::Isometry3d X = X_WR;
  X.translation() += X_WR.linear().col(2) * (0.5 * s.height_m);
  return X;
}

struct AnyData {
  fcl::CollisionRequestd req;
  bool hit = false;
};

bool AnyCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto* q = static_cast<AnyData*>(data);
  fcl::CollisionResultd res;
  fcl::collide(o1, o2, q->req, res);
  q->hit = res.isCollision();
  return q->hit;
}

struct MinData {
  fcl::DistanceRequestd req;
  double best = kInf;
};

bool MinCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data, double& dist) {
  auto* q = static_cast<MinData*>(data);
  fcl::DistanceResultd res;
  double d = fcl::distance(o1, o2, q->req, res);
  if (d >= DBL_MAX || !std::isfinite(d)) throw SimError("Geometry: FCL returned no distance (unsupported shape pair)");
  d = std::max(d, 0.0);
  q->best = std::min(q->best, d);
  dist = q->best;
  return q->best <= 0;
}

}  // namespace

void Geometry::Impl::PlaceRobot(const Eigen::Isometry3d& X_WR, const RobotShape& shape) {
  robot->radius = shape.radius_m;
  robot->lz = shape.height_m;
  robot->computeLocalAABB();
  robot_obj.setTransform(CylinderPose(X_WR, shape));
  robot_obj.computeAABB();
}

bool Geometry::RobotCollides(const Eigen::Isometry3d& X_WR, const RobotShape& shape) const {
  RequireFinite("Geometry::RobotCollides", "X_WR", X_WR);
  RequireShape("Geometry::RobotCollides", shape);
  if (impl_->obstacles.empty()) return false;
  Impl& m = *impl_;
  m.PlaceRobot(X_WR, shape);
  AnyData q;
  q.req.gjk_solver_type = fcl::GST_LIBCCD;
  try {
    m.manager.collide(&m.robot_obj, &q, AnyCallback);
  } catch (const std::logic_error& e) {
    throw SimError(std::string("Geometry::RobotCollides: FCL failed: ") + e.what());
  }
  return q.hit;
}

double Geometry::RobotClearance(const Eigen::Isometry3d& X_WR, const RobotShape& shape) const {
  RequireFinite("Geometry::RobotClearance", "X_WR", X_WR);
  RequireShape("Geometry::RobotClearance", shape);
  if (impl_->obstacles.empty()) return kInf;
  Impl& m = *impl_;
  m.PlaceRobot(X_WR, shape);
  MinData q;
  q.req.gjk_solver_type = fcl::GST_LIBCCD;
  try {
    m.manager.distance(&m.robot_obj, &q, MinCallback);
  } catch (const std::logic_error& e) {
    throw SimError(std::string("Geometry::RobotClearance: FCL failed: ") + e.what());
  }
  return q.best;
}

bool Geometry::RobotsCollide(const Eigen::Isometry3d& X_WA, const RobotShape& a, const Eigen::Isometry3d& X_WB,
                             const RobotShape& b) {
  RequireFinite("Geometry::RobotsCollide", "X_WA", X_WA);
  RequireFinite("Geometry::RobotsCollide", "X_WB", X_WB);
  RequireShape("Geometry::RobotsCollide", a);
  RequireShape("Geometry::RobotsCollide", b);
  fcl::CollisionObjectd oa(std::make_shared<fcl::Cylinderd>(a.radius_m, a.height_m), CylinderPose(X_WA, a));
  fcl::CollisionObjectd ob(std::make_shared<fcl::Cylinderd>(b.radius_m, b.height_m), CylinderPose(X_WB, b));
  oa.computeAABB();
  ob.computeAABB();
  fcl::CollisionRequestd req;
  req.gjk_solver_type = fcl::GST_LIBCCD;
  fcl::CollisionResultd res;
  try {
    fcl::collide(&oa, &ob, req, res);
  } catch (const std::logic_error& e) {
    throw SimError(std::string("Geometry::RobotsCollide: FCL failed: ") + e.what());
  }
  return res.isCollision();
}

planners::SdfGrid Geometry::SampleSdf2d(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell_m, double z_m,
                                        double safe_distance_m) const {
  if (!lo.allFinite() || !hi.allFinite() || !std::isfinite(z_m) || !(hi.array() > lo.array()).all())
    throw SimError("Geometry::SampleSdf2d: bounds must be finite with hi > lo");
  if (!(std::isfinite(cell_m) && cell_m > 0) || (hi - lo).maxCoeff() / cell_m > 1e4)
    throw SimError("Geometry::SampleSdf2d: cell size must be > 0 and give at most 1e4 cells per axis");
  // Beyond 1e3 m (no obstacles) the grid stores a large finite value.
  return planners::SdfGrid::Sample(
      [&](double x, double y) { return std::min(SignedDistance(Eigen::Vector3d(x, y, z_m)), 1e3); }, lo, hi, cell_m,
      safe_distance_m);
}

namespace {

// The segment where triangle (p0, p1, p2) crosses the plane z = z_m, if it
// does: a vertex with z >= z_m counts as above, so a triangle touching the
// plane at a vertex or lying in it gives nothing twice.
void SliceTriangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, double z_m,
                   std::vector<planners::PlanarOutline::Segment>* out) {
  const Eigen::Vector3d* p[3] = {&p0, &p1, &p2};
  const bool above[3] = {p0.z() >= z_m, p1.z() >= z_m, p2.z() >= z_m};
  const int n_above = above[0] + above[1] + above[2];
  if (n_above == 0 || n_above == 3) return;
  // The lone vertex k is on one side, the other two on the other.
  const int k = above[0] != above[1] ? (above[0] != above[2] ? 0 : 1) : 2;
  auto cut = [&](int i) -> Eigen::Vector2d {
    const Eigen::Vector3d& a = *p[k];
    const Eigen::Vector3d& b = *p[i];
    const double t = (z_m - a.z()) / (b.z() - a.z());
    return (a + t * (b - a)).head<2>();
  };
  out->push_back({cut((k + 1) % 3), cut((k + 2) % 3)});
}

}  // namespace

planners::PlanarOutline Geometry::Outline(double z_m) const {
  if (!std::isfinite(z_m)) throw SimError("Geometry::Outline: z_m is not finite");
  planners::PlanarOutline out;
  for (const Obstacle& ob : impl_->obstacles) {
    if (z_m < ob.tight.min_.z() || z_m > ob.tight.max_.z()) continue;
    const ObstacleDef& o = ob.def;
    const Eigen::Isometry3d& X = o.X_WS;
    switch (o.shape) {
      case ShapeKind::kBox: {
        const Eigen::Vector3d e = 0.5 * o.box_size_m;
        Eigen::Vector3d c[8];
        for (int n = 0; n < 8; ++n)
          c[n] = X * Eigen::Vector3d((n & 1) ? e.x() : -e.x(), (n & 2) ? e.y() : -e.y(), (n & 4) ? e.z() : -e.z());
        // Each face (corners with one coordinate bit fixed) as two triangles.
        static constexpr int kFaces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                                             {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
        for (const auto& f : kFaces) {
          SliceTriangle(c[f[0]], c[f[1]], c[f[2]], z_m, &out.segments);
          SliceTriangle(c[f[0]], c[f[2]], c[f[3]], z_m, &out.segments);
        }
        break;
      }
      case ShapeKind::kSphere: {
        const Eigen::Vector3d c = X.translation();
        const double dz = z_m - c.z(), r2 = o.radius_m * o.radius_m - dz * dz;
        if (r2 > 0) out.discs.push_back({c.head<2>(), std::sqrt(r2)});
        break;
      }
      case ShapeKind::kCylinder: {
        const Eigen::Vector3d axis = X.linear().col(2);
        const Eigen::Vector3d c = X.translation();
        if (std::abs(axis.z()) >= 1 - 1e-12) {  // upright: a disc over its height
          if (std::abs(z_m - c.z()) <= 0.5 * o.length_m) out.discs.push_back({c.head<2>(), o.radius_m});
          break;
        }
        // Tilted: a prism of n sides with vertices on the surface; a side's
        // sagitta r (1 - cos(pi / n)) is at most 1e-5 m (up to r = 34 m,
        // where n reaches its cap of 4096).
        const double r = o.radius_m;
        const int n = static_cast<int>(
            std::clamp(std::ceil(M_PI / std::acos(std::max(-1.0, 1 - std::min(1e-5 / r, 2.0)))), 16.0, 4096.0));
        std::vector<Eigen::Vector3d> bottom(n), top(n);
        for (int k = 0; k < n; ++k) {
          const double a = 2 * M_PI * k / n;
          bottom[k] = X * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), -0.5 * o.length_m);
          top[k] = X * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.5 * o.length_m);
        }
        const Eigen::Vector3d cb = X * Eigen::Vector3d(0, 0, -0.5 * o.length_m);
        const Eigen::Vector3d ct = X * Eigen::Vector3d(0, 0, 0.5 * o.length_m);
        for (int k = 0; k < n; ++k) {
          const int k1 = (k + 1) % n;
          SliceTriangle(bottom[k], bottom[k1], top[k1], z_m, &out.segments);
          SliceTriangle(bottom[k], top[k1], top[k], z_m, &out.segments);
          SliceTriangle(cb, bottom[k1], bottom[k], z_m, &out.segments);
          SliceTriangle(ct, top[k], top[k1], z_m, &out.segments);
        }
        break;
      }
      case ShapeKind::kMesh: {
        const TriangleMesh& m = *ob.mesh;
        for (const auto& t : m.triangles)
          SliceTriangle(X * m.vertices[t[0]], X * m.vertices[t[1]], X * m.vertices[t[2]], z_m, &out.segments);
        break;
      }
    }
  }
  return out;
}

}  // namespace mrsim::sim
