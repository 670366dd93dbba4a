#include "render/camera.h"

#include <cmath>

#include "render/error.h"

namespace mrsim::render {

namespace {

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

void CheckFinite(const Eigen::Isometry3d& X, const char* where) {
  if (!X.matrix().allFinite()) throw RenderError(std::string(where) + ": non-finite pose");
}

// Ortho half extents after growing the requested ones to the image aspect.
Eigen::Vector2d FittedHalfExtent(const Camera& c, int width, int height) {
  const double aspect = static_cast<double>(width) / height;
  Eigen::Vector2d h = c.half_extent_m;
  if (h.x() / h.y() < aspect) h.x() = h.y() * aspect;
  else h.y() = h.x() / aspect;
  return h;
}

}  // namespace

Camera TopDownCamera(const Eigen::AlignedBox2d& rect_m, double margin, double top_z_m) {
  if (rect_m.isEmpty() || !rect_m.min().allFinite() || !rect_m.max().allFinite() || !(rect_m.volume() > 0))
    throw RenderError("TopDownCamera: the rectangle must be finite with positive width and height");
  if (!(margin >= 0 && margin < 10)) throw RenderError("TopDownCamera: margin must be in [0, 10)");
  if (!std::isfinite(top_z_m)) throw RenderError("TopDownCamera: top_z_m must be finite");
  Camera c;
  c.projection = ProjectionKind::kOrthographic;
  const Eigen::Vector2d center = rect_m.center();
  const double grow = margin * rect_m.sizes().maxCoeff();
  c.half_extent_m = rect_m.sizes() / 2 + Eigen::Vector2d::Constant(grow);
  c.X_WE = Eigen::Isometry3d::Identity();
  c.X_WE.translation() = Eigen::Vector3d(center.x(), center.y(), top_z_m + 1);
  c.near_m = 0.5;
  c.far_m = top_z_m + 3;  // down to z = -1 m (and a bit)
  return c;
}

Camera LookAtCamera(const Eigen::Vector3d& eye_m, const Eigen::Vector3d& target_m, double fov_y_rad,
                    const Eigen::Vector3d& up) {
  if (!Finite(eye_m) || !Finite(target_m) || !Finite(up))
    throw RenderError("LookAtCamera: non-finite eye, target or up");
  if (!(fov_y_rad > 1e-3 && fov_y_rad < 3.1)) throw RenderError("LookAtCamera: fov_y_rad must be in (0.001, 3.1)");
  const Eigen::Vector3d f = target_m - eye_m;
  if (f.norm() < 1e-9) throw RenderError("LookAtCamera: eye and target coincide");
  const Eigen::Vector3d back = -f.normalized();
  Eigen::Vector3d right = up.cross(back);
  if (right.norm() < 1e-9 * up.norm() || up.norm() == 0)
    throw RenderError("LookAtCamera: up is parallel to the view direction");
  right.normalize();
  const Eigen::Vector3d true_up = back.cross(right);
  Camera c;
  c.projection = ProjectionKind::kPerspective;
  c.fov_y_rad = fov_y_rad;
  c.X_WE = Eigen::Isometry3d::Identity();
  c.X_WE.linear().col(0) = right;
  c.X_WE.linear().col(1) = true_up;
  c.X_WE.linear().col(2) = back;
  c.X_WE.translation() = eye_m;
  const double d = f.norm();
  c.near_m = std::max(1e-3, d * 0.01);
  c.far_m = std::max(100.0, d * 20);
  return c;
}

Camera ChaseCamera(const Eigen::Isometry3d& X_WB, double distance_m, double height_m, double look_ahead_m,
                   double fov_y_rad) {
  CheckFinite(X_WB, "ChaseCamera");
  Eigen::Vector3d heading = X_WB.linear().col(0);
  heading.z() = 0;
  if (heading.norm() < 1e-9) heading = Eigen::Vector3d::UnitX();
  heading.normalize();
  const Eigen::Vector3d p = X_WB.translation();
  return LookAtCamera(p - distance_m * heading + Eigen::Vector3d(0, 0, height_m), p + look_ahead_m * heading,
                      fov_y_rad);
}

Camera BodyCamera(const Eigen::Isometry3d& X_WB, const Eigen::Isometry3d& X_BC, double fov_y_rad, double near_m,
                  double far_m) {
  CheckFinite(X_WB, "BodyCamera");
  CheckFinite(X_BC, "BodyCamera");
  if (!(fov_y_rad > 1e-3 && fov_y_rad < 3.1)) throw RenderError("BodyCamera: fov_y_rad must be in (0.001, 3.1)");
  if (!(near_m > 0 && far_m > near_m)) throw RenderError("BodyCamera: need 0 < near_m < far_m");
  // E from C: x_E = -y_C (right), y_E = z_C (up), z_E = -x_C (back).
  Eigen::Matrix3d R_CE;
  R_CE.col(0) = -Eigen::Vector3d::UnitY();
  R_CE.col(1) = Eigen::Vector3d::UnitZ();
  R_CE.col(2) = -Eigen::Vector3d::UnitX();
  Camera c;
  c.projection = ProjectionKind::kPerspective;
  c.fov_y_rad = fov_y_rad;
  c.X_WE = X_WB * X_BC;
  c.X_WE.linear() = c.X_WE.linear() * R_CE;
  c.near_m = near_m;
  c.far_m = far_m;
  return c;
}

Camera OverviewCamera(const Eigen::AlignedBox3d& box_m, double aspect, double elevation_rad, double azimuth_rad,
                      double fov_y_rad) {
  if (box_m.isEmpty() || !box_m.min().allFinite() || !box_m.max().allFinite())
    throw RenderError("OverviewCamera: empty or non-finite box");
  if (!(aspect > 1e-3 && aspect < 1e3)) throw RenderError("OverviewCamera: aspect must be in (0.001, 1000)");
  const Eigen::Vector3d center = box_m.center();
  const double radius = std::max(0.5 * box_m.sizes().norm(), 1e-3);
  const Eigen::Vector3d dir(std::cos(elevation_rad) * std::cos(azimuth_rad),
                            std::cos(elevation_rad) * std::sin(azimuth_rad), std::sin(elevation_rad));
  auto at = [&](double distance) {
    Camera c = LookAtCamera(center + distance * dir, center, fov_y_rad);
    c.near_m = std::max(1e-3, 0.02 * distance);
    c.far_m = distance + 20 * radius;
    return c;
  };
  // Every corner inside 95 % of the view (bisection on the distance; the
  // bounding sphere's distance always fits).
  auto fits = [&](double distance) {
    const Camera c = at(distance);
    const Eigen::Matrix4d vp = ProjectionMatrix(c, 1000, std::max(1, static_cast<int>(1000 / aspect))) * ViewMatrix(c);
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d p = box_m.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
      const Eigen::Vector4d q = vp * p.homogeneous();
      if (!(q.w() > 0) || std::abs(q.x() / q.w()) > 0.95 || std::abs(q.y() / q.w()) > 0.95) return false;
    }
    return true;
  };
  double hi = radius / std::sin(std::min(fov_y_rad, 2 * std::atan(aspect * std::tan(fov_y_rad / 2))) / 2) / 0.9;
  double lo = 1e-3;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? hi : lo) = mid;
  }
  return at(hi);
}

Eigen::Matrix4d ViewMatrix(const Camera& camera) { return camera.X_WE.inverse(Eigen::Isometry).matrix(); }

Eigen::Matrix4d ProjectionMatrix(const Camera& camera, int width, int height) {
  if (width < 1 || height < 1) throw RenderError("ProjectionMatrix: image size must be positive");
  const double n = camera.near_m, f = camera.far_m;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  if (camera.projection == ProjectionKind::kOrthographic) {
    const Eigen::Vector2d h = FittedHalfExtent(camera, width, height);
    P(0, 0) = 1 / h.x();
    P(1, 1) = 1 / h.y();
    P(2, 2) = -2 / (f - n);
    P(2, 3) = -(f + n) / (f - n);
    P(3, 3) = 1;
  } else {
    const double aspect = static_cast<double>(width) / height;
    const double t = 1 / std::tan(camera.fov_y_rad / 2);
    P(0, 0) = t / aspect;
    P(1, 1) = t;
    P(2, 2) = -(f + n) / (f - n);
    P(2, 3) = -2 * f * n / (f - n);
    P(3, 2) = -1;
  }
  return P;
}

bool ProjectToPixel(const Camera& camera, int width, int height, const Eigen::Vector3d& p_W, Eigen::Vector2d* uv) {
  const Eigen::Vector4d clip = ProjectionMatrix(camera, width, height) * ViewMatrix(camera) * p_W.homogeneous();
  if (!(clip.w() > 0)) return false;
  const double x = clip.x() / clip.w(), y = clip.y() / clip.w();
  *uv = Eigen::Vector2d((x + 1) / 2 * width, (1 - y) / 2 * height);
  return true;
}

double MetresPerPixel(const Camera& camera, int width, int height) {
  if (camera.projection == ProjectionKind::kOrthographic)
    return 2 * FittedHalfExtent(camera, width, height).y() / height;
  return 2 * std::tan(camera.fov_y_rad / 2) / height;
}

}  // namespace mrsim::render
