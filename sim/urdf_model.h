#pragma once
/// @file
/// URDF robot models: read with tinyxml2 first (depth limit, line numbers,
/// every number parsed whole and finite), checked (mass > 0, inertia positive
/// definite and physically consistent, non-zero joint axes, mesh files that
/// load), then parsed by urdfdom for the kinematic tree. urdfdom alone accepts
/// mass="nan", negative inertia and zero axes and crashes on deep nesting
/// (docs/dependencies.md), hence the first two stages.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "sim/error.h"
#include "sim/world_def.h"

namespace mrsim::sim {

/// Mass properties of a link: mass [kg], rotational inertia about the centre
/// of mass [kg m^2] expressed in the inertial frame I, pose X_LI of I in the link.
struct UrdfInertial {
  double mass_kg = 0;
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Zero();
  Eigen::Isometry3d X_LI = Eigen::Isometry3d::Identity();
};

/// A collision shape of a link, pose X_LS in the link frame (cylinders along z).
struct UrdfShape {
  ShapeKind kind = ShapeKind::kBox;
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();
  double radius_m = 0, length_m = 0;
  std::string mesh_path;
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();
  Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();
};

/// A visual shape of a link: its geometry and pose X_LV (in `shape`), and the
/// colour of its material (URDF `<material>`, named materials resolved).
struct UrdfVisual {
  UrdfShape shape;
  std::optional<Eigen::Vector4d> rgba;  ///< Unset: the visual names no material.
};

struct UrdfLink {
  std::string name;
  std::optional<UrdfInertial> inertial;
  std::vector<UrdfShape> collisions;
  std::vector<UrdfVisual> visuals;  ///< In file order.
  int line = 0;
};

enum class UrdfJointKind { kFixed, kContinuous, kRevolute, kPrismatic, kFloating, kPlanar };

struct UrdfJoint {
  std::string name;
  UrdfJointKind kind = UrdfJointKind::kFixed;
  std::string parent, child;
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  ///< Joint frame in the parent link.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();         ///< Unit axis in the joint frame.
  double effort_limit = 0;    ///< [N m] or [N]; 0 if not given.
  double velocity_limit = 0;  ///< [rad/s] or [m/s]; 0 if not given.
  double lower_limit = 0, upper_limit = 0;  ///< Revolute / prismatic range [rad] or [m]; 0 if not given.
  double damping = 0;
  int line = 0;
};

/// A validated URDF model. Links and joints are sorted by name (canonical
/// order); the child link of a joint is the joint's child frame (URDF rule).
struct UrdfModel {
  std::string name;
  std::string file;
  std::string root_link;
  std::vector<UrdfLink> links;
  std::vector<UrdfJoint> joints;

  /// Index of the link called `name`, or -1.
  int FindLink(const std::string& name) const;
  /// Index of the joint whose child is `link`, or -1 (root).
  int ParentJoint(const std::string& link) const;
};

class Assets;

/// Loads and validates the URDF at `path`. Throws FileError with one
/// Diagnostic (FILE:LINE: element: message) per problem found. Its mesh
/// files are read through `assets` when given (sim/assets.h), else directly.
UrdfModel LoadUrdf(const std::string& path, Assets* assets = nullptr);

/// As LoadUrdf for text in memory; `file` names it in messages and its
/// directory resolves relative mesh paths.
UrdfModel ParseUrdf(const std::string& xml, const std::string& file, Assets* assets = nullptr);

/// A differential-drive base extracted from a URDF: two continuous wheel
/// joints on the root link with cylinder wheels, axes parallel.
struct DiffDriveModel {
  int left_joint = -1, right_joint = -1;  ///< Indices in UrdfModel::joints.
  double wheel_radius_m = 0;
  double axle_length_m = 0;  ///< Distance between the wheel contact planes' centres.
  double body_radius_m = 0;  ///< Radius of the footprint (max over collision shapes of the root).
  double body_height_m = 0;  ///< Top of the highest root collision shape above the base frame.
  double total_mass_kg = 0;
  double wheel_max_torque_nm = 0;       ///< From the wheel joints' effort limits.
  double wheel_max_speed_radps = 0;     ///< From the wheel joints' velocity limits.
  /// +1 if the joint axis is +y in the base frame (positive joint rate drives
  /// the robot forward), -1 if it is -y.
  double left_axis_sign = 1, right_axis_sign = 1;
};

/// Finds the differential-drive structure of `model`; throws FileError
/// naming the URDF when it has none (e.g. not two continuous wheel joints).
DiffDriveModel ExtractDiffDrive(const UrdfModel& model);

}  // namespace mrsim::sim
