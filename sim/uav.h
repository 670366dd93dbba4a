#pragma once
/// @file
/// UAVs in Bullet (thesis Sect. 2.2.2): each UAV of a WorldDef is one
/// rigid body (models/quadrotor.urdf, all links merged at zero gimbal angles)
/// driven by four rotor thrusts f_i along the body z and their reaction
/// torques s_i k_m f_i, applied as a force and a torque before every physics
/// step. A cascaded controller tracks the desired trajectory of (2.1) set by
/// SetReference (the patrol of planners/team/policy.h) at the physics rate:
///
/// - position loop: a_c = a_d + K_p (p_d - p) + K_d (v_d - v) (+ K_i on the
///   altitude error); the force F = m (a_c + g e_z), tilted at most
///   max_tilt_rad; collective thrust T = F . z_B;
/// - attitude loop (geometric control on SO(3), Lee, Leok & McClamroch 2010):
///   R_d from z_d = F / |F| and the desired heading psi_d of (2.1);
///   e_R = vee(R_d^T R - R^T R_d) / 2, e_w = w - R^T R_d w_d,
///   tau = -K_R e_R - K_w e_w + w x J w, with K_R = J w_n^2, K_w = 2 zeta w_n J;
/// - mixer: [T, tau] = A f for the X layout, f clamped to [0, f_max]; first-
///   order rotor lag (motor_time_constant_s).
///
/// The gimbal (joints gimbal_roll about base x, gimbal_tilt about the roll
/// link's y) is positioned kinematically each step so that the camera looks
/// straight down (or at CameraDef::look_at_m), within the joint limits.
///
/// Decision: UavSim owns its own btDiscreteDynamicsWorld (ground, static
/// obstacles, UAVs), stepped with the same fixed dt as the UGVs' Physics. The
/// UAVs fly above the UGVs and never touch them; keeping them out of the
/// e-puck world leaves that world's bodies, and its state_hash replays,
/// exactly as they were. Bodies are created in canonical (name) order.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "planners/limit_cycle.h"
#include "sim/world_def.h"

namespace mrsim::sim {

class Model;
struct UrdfModel;

struct UavControlOptions {
  double kp_xy_per_s2 = 4.0, kd_xy_per_s = 4.0;  ///< Horizontal position loop (critically damped).
  double kp_z_per_s2 = 9.0, kd_z_per_s = 6.0, ki_z_per_s3 = 2.0;  ///< Altitude loop.
  double max_accel_mps2 = 4.0;    ///< Bound on the feedback acceleration.
  double max_tilt_rad = 0.5;      ///< Bound on the commanded tilt.
  double attitude_wn_radps = 20, yaw_wn_radps = 6, attitude_zeta = 0.9;
  double thrust_to_weight = 2.0;  ///< 4 f_max / (m g).
  double moment_coefficient_m = 0.016;  ///< k_m: reaction torque per newton of thrust.
  double motor_time_constant_s = 0.02;
  double linear_drag_nspm = 0.0;  ///< Air drag -c v on the body (unknown to the controller).
};

/// Mass properties and layout of a quadrotor read from its URDF.
struct QuadrotorModel {
  double mass_kg = 0;
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Zero();  ///< About the CoM, base axes (diagonal).
  Eigen::Vector3d com_B = Eigen::Vector3d::Zero();            ///< CoM in the base frame.
  std::array<Eigen::Vector3d, 4> rotor_B;  ///< Rotor centres in the base frame.
  std::array<double, 4> spin{};            ///< Reaction-torque sign about +z per rotor.
  Eigen::Isometry3d X_BR = Eigen::Isometry3d::Identity();  ///< gimbal_roll joint frame in the base.
  Eigen::Isometry3d X_RT = Eigen::Isometry3d::Identity();  ///< gimbal_tilt joint frame in the roll link.
  Eigen::Isometry3d X_TC = Eigen::Isometry3d::Identity();  ///< camera_link in the tilt link.
  double roll_limit_rad[2] = {0, 0}, tilt_limit_rad[2] = {0, 0};
};

/// Reads the quadrotor structure of the URDF at `path` (see
/// models/quadrotor.urdf). Throws FileError naming the URDF.
QuadrotorModel LoadQuadrotorModel(const std::string& path);
/// The quadrotor structure of a loaded URDF. Throws FileError naming it.
QuadrotorModel ExtractQuadrotor(const UrdfModel& urdf);

/// The desired state of (2.1) at t = 0: the UAV's start position and
/// heading, its speed and altitude.
planners::UavTrajectoryState InitialReference(const UavDef& uav);

/// Measured state of a UAV.
struct UavState {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  ///< Base frame.
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();           ///< Base-origin velocity [m/s].
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();            ///< Body angular velocity [rad/s].
  std::array<double, 4> thrust_n{};                         ///< Rotor thrusts.
  double gimbal_roll_rad = 0, gimbal_tilt_rad = 0;
  double tilt_rad = 0;  ///< Angle between z_B and the world z.
};

/// The desired trajectory of (2.1) at one instant.
struct UavReference {
  planners::UavTrajectoryState s;
  double u_radps = 0;
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero(), v_mps = Eigen::Vector3d::Zero(), a_mps2 = Eigen::Vector3d::Zero();
};

class UavSim {
 public:
  /// Builds the UAVs of `def` (sorted by name), the ground and the static
  /// obstacles. dt_s = 0 takes def.dt_s. Throws FileError / SimError on bad
  /// input before any state exists.
  explicit UavSim(const Model& model, double dt_s = 0, const UavControlOptions& options = {});
  /// As above for a WorldDef, compiled on the spot (its files are read).
  explicit UavSim(const WorldDef& def, double dt_s = 0, const UavControlOptions& options = {});
  ~UavSim();
  UavSim(const UavSim&) = delete;
  UavSim& operator=(const UavSim&) = delete;

  int uav_count() const;
  const std::string& uav_name(int i) const;
  const UavDef& uav_def(int i) const;
  const QuadrotorModel& model(int i) const;
  /// Sets UAV i's desired trajectory (2.1) — state and heading rate u — held
  /// until the next call (planners/team/policy.h UavPatrol generates it).
  /// Throws SimError on a bad index or non-finite values.
  void SetReference(int i, const planners::UavTrajectoryState& desired, double u_radps);
  /// Advances every UAV by dt_s(): control towards the reference, gimbal, Bullet.
  void Step();
  UavState state(int i) const;
  const UavReference& reference(int i) const;
  /// Camera frame C in the world (looks along +x_C, +z_C image up).
  Eigen::Isometry3d camera_pose(int i) const;
  double time_s() const;
  double dt_s() const;
  /// Hash of every UAV body's pose, velocities, the rotor states and the time.
  std::uint64_t state_hash() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mrsim::sim
