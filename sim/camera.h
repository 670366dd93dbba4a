#pragma once
/// @file
/// A UAV's gimbal camera as a threat sensor (thesis Sect. 2.3). The camera
/// frame C follows render::BodyCamera: it looks along +x_C, +y_C is image
/// left, +z_C image up. A point p is in view when it lies in the frustum
///
///   x_C > 0,  |y_C| <= x_C tan(fov_x / 2),  |z_C| <= x_C tan(fov_y / 2),
///
/// with tan(fov_y / 2) = tan(fov_x / 2) height / width, and within range_m of
/// the camera centre. A threat is detected when it is in view and the segment
/// camera -> threat is clear of obstacles (FCL line of sight, sim/geometry.h);
/// then, with probability miss_probability, it is missed, else reported with
/// its true type at its true (x, y) plus N(0, position_sigma^2) noise. With
/// probability false_alarm_probability a pass also reports one spurious
/// detection uniformly in the ground footprint. Every draw comes from the Rng
/// passed in, in threat order.

#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "planners/rng.h"
#include "planners/threat_map.h"
#include "sim/geometry.h"
#include "sim/world_def.h"

namespace mrsim::sim {

/// One reported detection.
struct Detection {
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();  ///< Reported position (noisy x, y).
  int type = 1;                                   ///< Reported threat type.
  int truth = -1;  ///< Index of the true threat (statistics only); -1 for a false alarm.
};

class CameraSensor {
 public:
  /// Throws SimError on a bad CameraDef (fov in (0, 3], sizes >= 1, range > 0,
  /// probabilities in [0, 1], sigma >= 0, all finite).
  explicit CameraSensor(const CameraDef& def);

  const CameraDef& def() const { return def_; }
  double fov_x_rad() const { return def_.fov_x_rad; }
  /// Vertical field of view from fov_x and the aspect ratio.
  double fov_y_rad() const;

  /// True if p_W lies in the frustum and within range of the camera at X_WC.
  bool InView(const Eigen::Isometry3d& X_WC, const Eigen::Vector3d& p_W) const;
  /// True if in view and the camera -> p segment is clear.
  bool Sees(const Eigen::Isometry3d& X_WC, const Eigen::Vector3d& p_W, const Geometry& geometry) const;

  /// The footprint on the plane z = ground_z_m: the frustum's intersection
  /// with the plane, clipped to the range disk (a 64-gon), counter-clockwise.
  /// Empty if the camera sees none of the plane.
  std::vector<Eigen::Vector2d> GroundFootprint(const Eigen::Isometry3d& X_WC, double ground_z_m = 0) const;

  /// One detection pass over the threats whose alive flag is set (all if
  /// `alive` is empty). Appends to *out.
  void Detect(const Eigen::Isometry3d& X_WC, std::span<const ThreatDef> threats, std::span<const bool> alive,
              const Geometry& geometry, planners::Rng& rng, std::vector<Detection>* out) const;

  /// Sets (|=) the cells of `map`'s grid whose centres on the ground (at
  /// ground_z_m) the camera sees by line of sight: the observed cells x_c of (2.10).
  void MarkObserved(const Eigen::Isometry3d& X_WC, const planners::ThreatMap& map, const Geometry& geometry,
                    planners::CellMask* observed, double ground_z_m = 0.002) const;

 private:
  CameraDef def_;
  double tan_x_ = 0, tan_y_ = 0;
};

/// Area [m^2] of a simple polygon (positive if counter-clockwise).
double PolygonArea(std::span<const Eigen::Vector2d> polygon);

}  // namespace mrsim::sim
