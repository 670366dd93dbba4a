#include "sim/camera.h"

#include <cmath>
#include <numbers>

#include "sim/error.h"

namespace mrsim::sim {

namespace {

// Keeps the part of a convex polygon where a.p + b >= 0 (Sutherland–Hodgman, one edge).
std::vector<Eigen::Vector2d> ClipHalfPlane(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& a, double b) {
  std::vector<Eigen::Vector2d> out;
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % n];
    const double dp = a.dot(p) + b, dq = a.dot(q) + b;
    if (dp >= 0) out.push_back(p);
    if ((dp >= 0) != (dq >= 0)) out.push_back(p + (q - p) * (dp / (dp - dq)));
  }
  return out;
}

}  // namespace

double PolygonArea(std::span<const Eigen::Vector2d> polygon) {
  double a = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& p = polygon[i];
    const Eigen::Vector2d& q = polygon[(i + 1) % polygon.size()];
    a += p.x() * q.y() - p.y() * q.x();
  }
  return 0.5 * a;
}

CameraSensor::CameraSensor(const CameraDef& def) : def_(def) {
  if (!(std::isfinite(def.fov_x_rad) && def.fov_x_rad > 0 && def.fov_x_rad <= 3.0))
    throw SimError("camera: fov must be in (0, 3] rad");
  if (def.width_px < 1 || def.height_px < 1) throw SimError("camera: resolution must be at least 1 x 1");
  if (!(std::isfinite(def.range_m) && def.range_m > 0)) throw SimError("camera: range must be > 0");
  if (!(std::isfinite(def.position_sigma_m) && def.position_sigma_m >= 0)) throw SimError("camera: position sigma must be >= 0");
  for (double p : {def.miss_probability, def.false_alarm_probability})
    if (!(p >= 0 && p <= 1)) throw SimError("camera: probabilities must be in [0, 1]");
  if (def.look_at_m && !def.look_at_m->allFinite()) throw SimError("camera: look_at is not finite");
  tan_x_ = std::tan(0.5 * def.fov_x_rad);
  tan_y_ = tan_x_ * static_cast<double>(def.height_px) / static_cast<double>(def.width_px);
}

double CameraSensor::fov_y_rad() const { return 2.0 * std::atan(tan_y_); }

bool CameraSensor::InView(const Eigen::Isometry3d& X_WC, const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d p = X_WC.inverse() * p_W;
  if (!(p.x() > 0)) return false;
  if (std::abs(p.y()) > p.x() * tan_x_ || std::abs(p.z()) > p.x() * tan_y_) return false;
  return p.squaredNorm() <= def_.range_m * def_.range_m;
}

bool CameraSensor::Sees(const Eigen::Isometry3d& X_WC, const Eigen::Vector3d& p_W, const Geometry& geometry) const {
  if (!X_WC.matrix().allFinite() || !p_W.allFinite()) throw SimError("camera: non-finite pose or point");
  return InView(X_WC, p_W) && geometry.LineOfSight(X_WC.translation(), p_W);
}

std::vector<Eigen::Vector2d> CameraSensor::GroundFootprint(const Eigen::Isometry3d& X_WC, double ground_z_m) const {
  if (!X_WC.matrix().allFinite() || !std::isfinite(ground_z_m)) throw SimError("camera: non-finite pose");
  const Eigen::Vector3d c = X_WC.translation();
  const double h = c.z() - ground_z_m;
  const double R = def_.range_m;
  if (!(h > 0) || h >= R) return {};
  const double rho = std::sqrt(R * R - h * h);  // radius of the range disk on the plane
  // Range disk as a counter-clockwise 64-gon around the point below the camera.
  std::vector<Eigen::Vector2d> poly;
  constexpr int kSides = 64;
  for (int k = 0; k < kSides; ++k) {
    const double a = 2 * std::numbers::pi * k / kSides;
    poly.emplace_back(c.x() + rho * std::cos(a), c.y() + rho * std::sin(a));
  }
  // Each frustum plane n . (p - c) >= 0 restricted to z = ground_z:
  // (n_x, n_y) . (x, y) + n_x (-c_x) + n_y (-c_y) + n_z (-h) >= 0.
  const Eigen::Matrix3d R_WC = X_WC.linear();
  const Eigen::Vector3d nC[5] = {{1, 0, 0},          {tan_x_, -1, 0}, {tan_x_, 1, 0},
                                 {tan_y_, 0, -1}, {tan_y_, 0, 1}};  // x > 0, |y| <= x t_x, |z| <= x t_y
  for (const auto& n_c : nC) {
    const Eigen::Vector3d n = R_WC * n_c;
    poly = ClipHalfPlane(poly, n.head<2>(), -n.head<2>().dot(c.head<2>()) - n.z() * h);
    if (poly.size() < 3) return {};
  }
  return poly;
}

void CameraSensor::Detect(const Eigen::Isometry3d& X_WC, std::span<const ThreatDef> threats, std::span<const bool> alive,
                          const Geometry& geometry, planners::Rng& rng, std::vector<Detection>* out) const {
  if (!alive.empty() && alive.size() != threats.size()) throw SimError("camera: alive flags do not match the threats");
  for (size_t j = 0; j < threats.size(); ++j) {
    if (!alive.empty() && !alive[j]) continue;
    if (!Sees(X_WC, threats[j].position_m, geometry)) continue;
    if (def_.miss_probability > 0 && rng.Bernoulli(def_.miss_probability)) continue;
    Detection d;
    d.p_m = threats[j].position_m;
    if (def_.position_sigma_m > 0) {
      d.p_m.x() += def_.position_sigma_m * rng.Normal();
      d.p_m.y() += def_.position_sigma_m * rng.Normal();
    }
    d.type = threats[j].type;
    d.truth = static_cast<int>(j);
    out->push_back(d);
  }
  if (def_.false_alarm_probability > 0 && rng.Bernoulli(def_.false_alarm_probability)) {
    const std::vector<Eigen::Vector2d> fp = GroundFootprint(X_WC);
    if (fp.size() >= 3) {
      Eigen::AlignedBox2d box;
      for (const auto& p : fp) box.extend(p);
      for (int attempt = 0; attempt < 64; ++attempt) {
        const Eigen::Vector2d p(rng.Uniform(box.min().x(), box.max().x()), rng.Uniform(box.min().y(), box.max().y()));
        bool inside = true;  // convex, counter-clockwise
        for (size_t i = 0; i < fp.size() && inside; ++i) {
          const Eigen::Vector2d e = fp[(i + 1) % fp.size()] - fp[i];
          inside = e.x() * (p.y() - fp[i].y()) - e.y() * (p.x() - fp[i].x()) >= 0;
        }
        if (!inside) continue;
        Detection d;
        d.p_m = Eigen::Vector3d(p.x(), p.y(), 0);
        d.type = 1 + static_cast<int>(rng.UniformInt(3));
        d.truth = -1;
        out->push_back(d);
        break;
      }
    }
  }
}

void CameraSensor::MarkObserved(const Eigen::Isometry3d& X_WC, const planners::ThreatMap& map, const Geometry& geometry,
                                planners::CellMask* observed, double ground_z_m) const {
  if (observed->rows() != map.rows() || observed->cols() != map.cols()) throw SimError("camera: observed mask size");
  const std::vector<Eigen::Vector2d> fp = GroundFootprint(X_WC, ground_z_m);
  if (fp.size() < 3) return;
  Eigen::AlignedBox2d box;
  for (const auto& p : fp) box.extend(p);
  const Eigen::Vector2i lo = map.CellOf(box.min()), hi = map.CellOf(box.max());
  for (int r = lo.x(); r <= hi.x(); ++r)
    for (int c = lo.y(); c <= hi.y(); ++c) {
      if ((*observed)(r, c)) continue;
      const Eigen::Vector2d xc = map.CellCenter(r, c);
      const Eigen::Vector3d p(xc.x(), xc.y(), ground_z_m);
      if (InView(X_WC, p) && geometry.LineOfSight(X_WC.translation(), p)) (*observed)(r, c) = true;
    }
}

}  // namespace mrsim::sim
