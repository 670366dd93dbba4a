#pragma once
/// @file
/// Differential-drive kinematics (docs/decisions.md): unicycle commands (v, w) to
/// wheel speeds and back, and wheel odometry.

#include "planners/tracking.h"

namespace mrsim::sim {

/// Wheel angular speeds [rad/s]; positive drives the robot forward.
struct WheelSpeeds {
  double left_radps = 0, right_radps = 0;
};

/// Inverse and forward kinematics of a wheel pair.
class DiffDrive {
 public:
  /// wheel_radius_m > 0, axle_length_m > 0 (distance between the wheels),
  /// wheel_max_radps > 0. Throws SimError otherwise.
  DiffDrive(double wheel_radius_m, double axle_length_m, double wheel_max_radps);

  /// Wheel speeds for (v, w): left = (v - w L/2)/r, right = (v + w L/2)/r.
  /// If a wheel would exceed the limit both are scaled by the same factor
  /// (curvature kept). Throws SimError on non-finite input.
  WheelSpeeds Inverse(double v_mps, double w_radps) const;

  /// (v, w) of wheel speeds: v = r (right + left)/2, w = r (right - left)/L.
  Eigen::Vector2d Forward(const WheelSpeeds& s) const;

  double wheel_radius() const { return r_; }
  double axle_length() const { return L_; }
  double wheel_max() const { return max_; }

 private:
  double r_, L_, max_;
};

/// Dead reckoning from wheel rotation increments.
class WheelOdometry {
 public:
  WheelOdometry(const DiffDrive& drive, const planners::Pose2& start) : drive_(drive), pose_(start) {}
  /// Integrates wheel angle increments [rad] over one step as a circular arc.
  void Update(double dphi_left_rad, double dphi_right_rad);
  const planners::Pose2& pose() const { return pose_; }

 private:
  DiffDrive drive_;
  planners::Pose2 pose_;
};

}  // namespace mrsim::sim
