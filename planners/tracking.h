#pragma once
/// @file
/// Path tracking (docs/decisions.md and §3.3): the desired path conditions of
/// Algorithm 6, an exact continuous-time reference from the PCP polynomial,
/// and the Kanayama et al. (1990) tracking controller.

#include <Eigen/Dense>

#include "planners/lgl.h"
#include "planners/vmc.h"
#include "planners/vmcpso.h"

namespace mrsim::planners {

/// Planar pose in the world frame [m, m, rad].
struct Pose2 {
  double x = 0, y = 0, theta = 0;
};

/// Desired path conditions (x_d, y_d, theta_d, v_d, w_d) [m, rad, m/s, rad/s].
struct DesiredState {
  double x = 0, y = 0, theta = 0, v = 0, w = 0;
};

/// Algorithm 6's "set desired path conditions", step by step, exactly as the
/// thesis writes it: node k, step p in segment k of n = floor((t(k+1) -
/// t(k)) / dt) steps, linear interpolation of the node positions, the
/// segment's direction as heading, (v*(k), 0) inside a segment and
/// (v*(k), w*(k)) on entering one. After the last node the reference stays
/// at the goal with zero speed.
class Algorithm6Reference {
 public:
  Algorithm6Reference(VmcPath path, double dt_s);
  /// Desired conditions for the next control step.
  DesiredState Next();
  int node() const { return k_; }
  int step_in_segment() const { return p_; }

 private:
  int Steps(int k) const;
  VmcPath path_;
  double dt_;
  int k_ = 0, p_ = 0;
};

/// Continuous-time reference: lambda, lambda', lambda'' interpolated
/// exactly (barycentric Lagrange on the LGL nodes, so the VMC polynomial is
/// reproduced between nodes), then (4.16)–(4.20), (2.3)–(2.5). Before t0 the
/// reference is the start, after t_f the goal at rest.
class PathReference {
 public:
  explicit PathReference(const PathInfo& info);
  DesiredState At(double t_s) const;
  double t0() const { return info_.geometry.t0_s; }
  double tf() const { return info_.tf_s; }
  const PathInfo& info() const { return info_; }

 private:
  double Interp(const Eigen::VectorXd& f, double tau) const;
  PathInfo info_;
  Lgl lgl_;
  Eigen::VectorXd bary_, dl_, ddl_;
};

/// Kanayama gains: K_x [1/s], K_y [1/m^2], K_theta [1/m], saturation limits.
/// Defaults give a critically damped lateral response (K_theta = 2 sqrt(K_y))
/// with natural frequency v_r sqrt(K_y) = 2 rad/s at 0.1 m/s.
struct KanayamaGains {
  double kx = 2.0;
  double ky = 400.0;
  double ktheta = 40.0;
  double v_max_mps = 0.13;
  double w_max_radps = 2.356194490192345;
};

/// Kanayama tracking law: robot-frame errors e_x, e_y, e_theta;
/// v = v_r cos e_theta + K_x e_x, w = w_r + v_r (K_y e_y + K_theta sin e_theta),
/// saturated at ±v_max, ±w_max. Returns (v, w).
Eigen::Vector2d KanayamaControl(const Pose2& pose, const DesiredState& ref, const KanayamaGains& gains);

/// Exact unicycle step (2.2) over dt with constant (v, w) (arc integration).
Pose2 IntegrateUnicycle(const Pose2& pose, double v, double w, double dt_s);

}  // namespace mrsim::planners
