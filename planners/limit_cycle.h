#pragma once
/// @file
/// The UAV trajectory generator (2.1) with its heading rate u from limit-cycle
/// navigation ([29]; the limit cycle of Kim & Kim's real-time navigation):
///
///   x'_d = v cos psi_d,  y'_d = v sin psi_d,  psi'_d = u,  v' = 0,  h' = 0      (2.1)
///
/// Around the current waypoint w, with q = (p_d - w) / r (r = cycle radius),
/// the second-order system
///
///   q1' =  s q2 + q1 (1 - |q|^2),   q2' = -s q1 + q2 (1 - |q|^2)
///
/// has the circle |q| = 1 as its stable limit cycle (s = +1 clockwise,
/// -1 counter-clockwise); far from w it points almost straight at w, near w
/// it turns tangent to the circle. The heading rate of (2.1) steers the
/// desired heading onto the field's direction psi_LC:
///
///   u = sat(k_psi * wrap(psi_LC(p_d) - psi_d), u_max).
///
/// The waypoint counts as reached, and the next one becomes current, when
/// |p_d - w| <= switch_factor * r. s is chosen so that the cycle turns the way
/// the path turns at w (left turn from the previous leg to the next: s = -1).
/// After the last waypoint: back to the first if looping, else the UAV keeps
/// circling the last one on its limit cycle.

#include <Eigen/Core>
#include <vector>

namespace mrsim::planners {

/// The state of (2.1): desired position [m], heading [rad], speed [m/s], altitude [m].
struct UavTrajectoryState {
  double x_m = 0, y_m = 0, psi_rad = 0, v_mps = 0, h_m = 1;
};

struct LimitCycleOptions {
  double radius_m = 0.12;            ///< r: radius of the limit cycle around a waypoint.
  double switch_factor = 1.5;        ///< Waypoint reached at switch_factor * r (> 1).
  double heading_gain_per_s = 4.0;   ///< k_psi.
  double max_turn_rate_radps = 3.0;  ///< u_max.
};

class LimitCycleNavigator {
 public:
  /// Throws PlannerError on no waypoints, non-finite input or bad options.
  LimitCycleNavigator(std::vector<Eigen::Vector2d> waypoints_m, bool loop, const LimitCycleOptions& options = {});

  /// Unit direction of the limit-cycle field at p around the current
  /// waypoint; (0, 0) at the waypoint itself.
  Eigen::Vector2d FieldDirection(const Eigen::Vector2d& p_m) const;
  /// The heading rate u of (2.1) at state s [rad/s].
  double HeadingRate(const UavTrajectoryState& s) const;
  /// Advances (2.1) by dt_s (exact arc for the constant u of the step) and
  /// switches to the next waypoint if the current one is reached. Returns
  /// true if a waypoint was reached in this step.
  bool Step(UavTrajectoryState* s, double dt_s);

  int current() const { return current_; }
  int reached_count() const { return reached_; }
  /// +1 (clockwise) or -1 for waypoint i.
  double direction(int i) const { return dir_[i]; }
  const std::vector<Eigen::Vector2d>& waypoints() const { return wp_; }
  const LimitCycleOptions& options() const { return opt_; }
  /// Sets the leg the first waypoint is approached from (its cycle direction).
  void SetStart(const Eigen::Vector2d& p_m);

 private:
  std::vector<Eigen::Vector2d> wp_;
  std::vector<double> dir_;
  bool loop_;
  LimitCycleOptions opt_;
  int current_ = 0;
  int reached_ = 0;
  bool done_ = false;  // non-looping route finished: circle the last waypoint
};

}  // namespace mrsim::planners
