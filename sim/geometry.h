#pragma once
/// @file
/// Geometric queries on the static obstacles with FCL: line of sight, signed
/// distance / clearance, robot–obstacle and robot–robot collision, and a
/// sampled 2-D signed-distance grid for the planners (their ClearanceField).
///
/// Every input pose and point is checked with std::isfinite before it reaches
/// FCL (a NaN aborts libfcl) and rejected with a SimError; FCL's
/// std::logic_error (GJK / EPA) is caught and rethrown as SimError; a
/// distance of DBL_MAX (unsupported pair) is an error, never an answer.
/// A Geometry keeps scratch query objects: use one instance per thread.

#include <Eigen/Geometry>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "planners/clearance.h"
#include "planners/outline_visibility.h"
#include "sim/error.h"
#include "sim/world_def.h"

namespace mrsim::sim {

struct TriangleMesh;
class Assets;
class Model;

/// Axis-aligned bounds of an obstacle in the world [m]; a mesh obstacle uses
/// `mesh` when given, else its file is read. Throws FileError for a bad
/// mesh, SimError for non-finite poses or sizes.
Eigen::AlignedBox3d ObstacleBounds(const ObstacleDef& obstacle, const TriangleMesh* mesh = nullptr);

/// Shape of a robot for collision queries: a vertical cylinder standing on
/// its base point (the e-puck body: radius 0.035 m, height 0.05 m).
struct RobotShape {
  double radius_m = 0.035;
  double height_m = 0.05;
};

class Geometry {
 public:
  struct Options {
    /// Radius of the capsule swept along a line-of-sight segment: the
    /// segment counts as blocked when an obstacle comes closer than this.
    double los_radius_m = 1e-4;
    /// Line of sight against mesh obstacles with FCL's capsule–BVH test
    /// instead of the exact segment–triangle distance test (same answers,
    /// slower; the reference path for tests).
    bool los_fcl_meshes = false;
  };

  /// Builds FCL objects for every obstacle of the model (meshes as OBBRSS
  /// BVH models, from the model's loaded meshes). Throws SimError on bad
  /// obstacles.
  explicit Geometry(const Model& model);
  Geometry(const Model& model, Options options);
  /// As above, with the meshes taken from `assets` (which must hold them).
  Geometry(const WorldDef& def, const Assets& assets, Options options);
  /// As above, reading the mesh files of `def` (for code-made worlds and tests).
  explicit Geometry(const WorldDef& def);
  Geometry(const WorldDef& def, Options options);
  ~Geometry();
  Geometry(Geometry&&) noexcept;
  Geometry& operator=(Geometry&&) noexcept;

  int obstacle_count() const;
  /// Model name of obstacle i (several shapes may share one).
  const std::string& obstacle_name(int i) const;
  /// Bounds of all obstacles (empty box if none).
  Eigen::AlignedBox3d bounds() const;

  /// True if the segment a–b [m, world] touches no obstacle (within
  /// los_radius_m). Obstacles whose model name is in `ignore` do not block.
  bool LineOfSight(const Eigen::Vector3d& p_WA, const Eigen::Vector3d& p_WB,
                   std::span<const std::string> ignore = {}) const;

  /// Signed distance [m] from p to the nearest obstacle surface: positive
  /// outside, negative inside (depth to the nearest face). +infinity without
  /// obstacles.
  double SignedDistance(const Eigen::Vector3d& p_W) const;

  /// max(0, SignedDistance(p)) [m].
  double Clearance(const Eigen::Vector3d& p_W) const;

  /// True if a robot of `shape` standing at base pose X_WR touches an obstacle.
  bool RobotCollides(const Eigen::Isometry3d& X_WR, const RobotShape& shape) const;

  /// Distance [m] from the robot's cylinder to the nearest obstacle, 0 if
  /// touching, +infinity without obstacles.
  double RobotClearance(const Eigen::Isometry3d& X_WR, const RobotShape& shape) const;

  /// True if two robots' cylinders touch (FCL cylinder–cylinder).
  static bool RobotsCollide(const Eigen::Isometry3d& X_WA, const RobotShape& a, const Eigen::Isometry3d& X_WB,
                            const RobotShape& b);

  /// Samples SignedDistance on the plane z = z_m over [lo, hi] with cells of
  /// cell_m into the planners' grid (safe distance `safe_distance_m`).
  planners::SdfGrid SampleSdf2d(const Eigen::Vector2d& lo_m, const Eigen::Vector2d& hi_m, double cell_m,
                                double z_m, double safe_distance_m) const;

  /// The obstacles' cross-section in the plane z = z_m, for exact planar
  /// visibility (planners/outline_visibility.h): every box face and mesh
  /// triangle the plane cuts gives a segment (a vertex on the plane counts as
  /// above it), a sphere or a cylinder whose axis is vertical gives a disc,
  /// and a tilted cylinder is cut as a prism whose sides deviate from the
  /// round surface by at most 1e-5 m (radii up to 34 m); in the plane the
  /// prism's cut can fall short of the cylinder's by more where the plane
  /// meets the round surface at a grazing angle. Obstacles the plane misses
  /// give nothing. Throws SimError if z_m is not finite.
  planners::PlanarOutline Outline(double z_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mrsim::sim
