#pragma once
/// @file
/// Plain creation parameters of a world (docs/architecture.md): filled by the
/// world-file loader, by generators or by code, then compiled into a physics
/// world and an FCL geometry. A Def holds values only; nothing here is
/// validated until a loader or a consumer (Geometry, MakePhysics) reads it.
/// SI units throughout; poses are of the object frame in the world (X_WO).

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "sim/error.h"

namespace mrsim::sim {

/// SDF-style pose: translation [m] and fixed-axis roll, pitch, yaw [rad]
/// (R = Rz(yaw) Ry(pitch) Rx(roll)).
struct PoseDef {
  Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();
};

/// The rigid transform of a PoseDef.
Eigen::Isometry3d ToIsometry(const PoseDef& pose);

/// Where a Def came from, for error messages of later stages (empty if made
/// by code).
struct SourceLocation {
  std::string file;
  int line = 0;
};

enum class ShapeKind { kBox, kCylinder, kSphere, kMesh };

/// Name of a shape kind as written in world files ("box", ...).
const char* ShapeKindName(ShapeKind kind);

/// One static collision shape. A world-file `<model>` with several
/// `<collision>`s gives several ObstacleDefs sharing `name`.
struct ObstacleDef {
  std::string name;  ///< Model name; line-of-sight queries can ignore it.
  ShapeKind shape = ShapeKind::kBox;
  /// Pose of the shape frame in the world. Box and sphere: centred;
  /// cylinder: centred, axis along the shape's z.
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Constant(1.0);  ///< kBox: full edge lengths.
  double radius_m = 0.5;                                        ///< kCylinder, kSphere.
  double length_m = 1.0;                                        ///< kCylinder: along z.
  std::string mesh_path;  ///< kMesh: file path (resolved by the loader).
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();  ///< kMesh: per-axis scale.
  Eigen::Vector4d rgba = Eigen::Vector4d(0.6, 0.6, 0.6, 1.0);  ///< Display colour.
  SourceLocation source;
};

/// A differential-drive ground robot (UGV) loaded from a URDF.
struct UgvDef {
  std::string name;
  int type = 1;            ///< Robot type k_i (engagement tables), 1..3.
  std::string urdf_path;   ///< Resolved path of the URDF.
  PoseDef pose;            ///< Initial base pose; z is the height of the base frame.
  double v_max_mps = 0.13;             ///< Table 4.1 v_max.
  double w_max_radps = 2.356194490192345;  ///< Table 4.1 w_max = 135 deg/s.
  SourceLocation source;
};

/// A UAV's gimbal camera (`<mrsim:camera>`, thesis Sect. 2.3; sim/camera.h).
struct CameraDef {
  double fov_x_rad = 1.2;      ///< Horizontal field of view; the vertical one follows from the resolution.
  int width_px = 640;          ///< Image width (rendered frames; vertical fov).
  int height_px = 480;         ///< Image height.
  double range_m = 3.0;        ///< Detection range from the camera centre.
  double position_sigma_m = 0;        ///< Std. dev. of the reported x, y of a detection.
  double miss_probability = 0;        ///< P(a visible threat is not reported) per pass.
  double false_alarm_probability = 0; ///< P(one spurious detection in the footprint) per pass.
  /// Gimbal target: the camera points at this world point [m]; unset: straight down.
  std::optional<Eigen::Vector3d> look_at_m;
};

/// A UAV flying at constant altitude and speed through waypoints (2.1).
struct UavDef {
  std::string name;
  int type = 1;
  std::string urdf_path;
  PoseDef pose;                           ///< Initial pose.
  double altitude_m = 1.0;                ///< Flight altitude above ground.
  double speed_mps = 0.2;                 ///< Constant ground speed v.
  std::vector<Eigen::Vector2d> waypoints_m;  ///< Waypoints (x, y), visited in order.
  bool loop = true;                       ///< Restart at the first waypoint after the last.
  CameraDef camera;
  SourceLocation source;
};

/// A stationary threat.
struct ThreatDef {
  std::string name;
  int type = 1;  ///< Threat type k_j, 1..3.
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  SourceLocation source;
};

/// A rendezvous target: a point the UGVs should reach, optionally moving at
/// constant velocity (Sect. 4.3.2: target moving west at 4.3 cm/s).
struct RendezvousDef {
  std::string name;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();    ///< At mission time 0.
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
  SourceLocation source;
};

/// Terminal conditions of one robot for a rendezvous (cost (4.31)).
struct ArrivalDef {
  std::string robot;   ///< UgvDef::name.
  std::string target;  ///< RendezvousDef::name.
  std::optional<double> time_s;       ///< Desired arrival time t_d.
  std::optional<double> heading_rad;  ///< Desired arrival heading gamma_d.
  SourceLocation source;
};

/// Per-type engagement parameters (Table 2.3 and attack ranges, docs/decisions.md).
struct EngagementTypeDef {
  double attack_range_m = 0.3;
  double cooldown_s = 5.0;  ///< t_ac of (2.9).
};

/// Engagement model (2.6)–(2.9); defaults are docs/decisions.md (Tables 2.1–2.3).
struct EngagementDef {
  /// Table 2.1: ugv_kill[k_i - 1][k_j - 1] = P(UGV of type k_i destroys threat of type k_j).
  std::array<std::array<double, 3>, 3> ugv_kill = {{{0.8, 0, 0}, {0.8, 0.8, 0}, {0.8, 0.8, 0.8}}};
  /// Table 2.2: threat_kill[k_j - 1][k_i - 1] = P(threat of type k_j destroys UGV of type k_i).
  std::array<std::array<double, 3>, 3> threat_kill = {{{0.5, 0, 0}, {0.5, 0.5, 0}, {0, 0.5, 0.5}}};
  /// UGV types 1..3: type 3 has the longest range (Sect. 5.5); Table 2.3 cooldowns.
  std::array<EngagementTypeDef, 3> ugv_types = {{{0.2, 5.0}, {0.3, 3.0}, {0.4, 8.0}}};
  std::array<EngagementTypeDef, 3> threat_types = {{{0.2, 5.0}, {0.3, 3.0}, {0.4, 8.0}}};
};

/// Mission data (`mrsim:mission`).
struct MissionDef {
  std::optional<Eigen::Vector2d> start_m;  ///< Common start x_start.
  std::optional<Eigen::Vector2d> goal_m;   ///< Goal x_goal.
  std::optional<double> duration_s;        ///< Mission time T_m.
  std::vector<RendezvousDef> rendezvous;
  std::vector<ArrivalDef> arrivals;
  EngagementDef engagement;
  /// CBBA scoring matrix M (3.6), rows robot type, columns threat type
  /// (`<mrsim:scoring_matrix>`, 9 numbers row by row); absent: the mission's default.
  std::optional<std::array<std::array<double, 3>, 3>> scoring_matrix;
};

/// Everything a world is built from.
struct WorldDef {
  std::string name = "world";
  std::string source_file;  ///< The world file, if loaded from one.
  /// Arena rectangle (x, y) [m]: where robots, planners and grids operate.
  Eigen::Vector2d arena_min_m = Eigen::Vector2d(-1, -1);
  Eigen::Vector2d arena_max_m = Eigen::Vector2d(1, 1);
  Eigen::Vector3d gravity_mps2 = Eigen::Vector3d(0, 0, -9.81);
  double dt_s = 0.005;          ///< Physics step.
  double ground_friction = 0.8; ///< Coulomb friction coefficient of the ground.
  std::vector<ObstacleDef> obstacles;
  std::vector<UgvDef> ugvs;
  std::vector<UavDef> uavs;
  std::vector<ThreatDef> threats;
  MissionDef mission;
  /// What the loader found suspicious but not wrong (e.g. a t_d with little
  /// margin, sim/world_validate.h); `FILE:LINE: element: warning: ...`.
  std::vector<Diagnostic> warnings;
};

}  // namespace mrsim::sim
