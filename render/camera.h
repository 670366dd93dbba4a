#pragma once
/// @file
/// Cameras: orthographic top-down maps, perspective look-at / chase views and
/// a camera attached to a body (the UAV gimbal). A Camera is a value; its
/// projection depends on the image size only through the aspect ratio.
///
/// Frames: the world W has z up. The GL eye frame E of a camera looks along
/// -z_E with x_E to the right of the image and y_E up. Pixel coordinates
/// (u, v) run right and down from the top-left image corner; pixel (i, j)
/// covers [i, i+1) x [j, j+1).

#include <Eigen/Geometry>

namespace mrsim::render {

enum class ProjectionKind { kOrthographic, kPerspective };

struct Camera {
  ProjectionKind projection = ProjectionKind::kPerspective;
  /// Pose of the eye frame E in the world.
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
  /// Perspective: vertical field of view [rad].
  double fov_y_rad = 0.8;
  /// Orthographic: half width and half height [m] that the view must show;
  /// the longer image side gets the extra room so that pixels stay square.
  Eigen::Vector2d half_extent_m = Eigen::Vector2d::Ones();
  double near_m = 0.01;  ///< Near clip distance.
  double far_m = 100;    ///< Far clip distance.
};

/// An orthographic camera looking straight down (-z) over `rect_m` (x, y),
/// image +x right and +y up, showing the rectangle grown by `margin` (a
/// fraction of its larger side on each border). Objects from z = -1 m up to
/// `top_z_m` are inside the depth range. Throws RenderError on an empty or
/// non-finite rectangle.
Camera TopDownCamera(const Eigen::AlignedBox2d& rect_m, double margin = 0.0, double top_z_m = 100);

/// A perspective camera at `eye_m` looking at `target_m` with `up` as the
/// image-up hint. Throws RenderError if eye == target or up is parallel to
/// the view direction.
Camera LookAtCamera(const Eigen::Vector3d& eye_m, const Eigen::Vector3d& target_m, double fov_y_rad = 0.8,
                    const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

/// A perspective camera following a body: `distance_m` behind the body's
/// heading (its x axis projected on the ground), `height_m` above it,
/// looking at a point `look_ahead_m` in front of the body.
Camera ChaseCamera(const Eigen::Isometry3d& X_WB, double distance_m, double height_m, double look_ahead_m = 0,
                   double fov_y_rad = 0.8);

/// A perspective camera fixed to a body: X_BC places the camera frame C in
/// the body frame B. C uses the body convention: the camera looks along +x_C,
/// +z_C is image up, +y_C is image left (a gimbal pitched down by angle a is
/// X_BC = Ry(a)).
Camera BodyCamera(const Eigen::Isometry3d& X_WB, const Eigen::Isometry3d& X_BC, double fov_y_rad = 1.0,
                  double near_m = 0.01, double far_m = 100);

/// The perspective view of a whole scene box from direction azimuth_rad
/// (from +x towards +y; the default looks from the south-south-west) at
/// `elevation_rad` above the horizon, at the distance where all eight box
/// corners fit in an image of the given aspect (width / height) with a 5 %
/// border.
Camera OverviewCamera(const Eigen::AlignedBox3d& box_m, double aspect = 4.0 / 3.0, double elevation_rad = 0.65,
                      double azimuth_rad = -1.95, double fov_y_rad = 0.7);

/// The GL view matrix (world to eye).
Eigen::Matrix4d ViewMatrix(const Camera& camera);
/// The GL projection matrix (eye to clip) for a width x height image.
Eigen::Matrix4d ProjectionMatrix(const Camera& camera, int width, int height);

/// Pixel coordinates (u right, v down) of the world point p, and its clip w
/// (> 0 in front of a perspective camera). Returns false if p is behind the
/// camera.
bool ProjectToPixel(const Camera& camera, int width, int height, const Eigen::Vector3d& p_W, Eigen::Vector2d* uv);

/// Orthographic: metres per pixel of a width x height image; perspective:
/// metres per pixel at distance 1 m.
double MetresPerPixel(const Camera& camera, int width, int height);

}  // namespace mrsim::render
