#pragma once
/// @file
/// Virtual motion camouflage (VMC) path parametrisation and the thesis's
/// trajectory costs (docs/decisions.md; thesis (4.15)–(4.20), (4.25)–(4.31)).
///
/// The aggressor path is x_a(t) = x_r + lambda(t) (x_p(t) - x_r) with a fixed
/// reference point x_r and a virtual prey moving uniformly in time on the
/// straight line from start to goal; lambda is discretised on N+1 LGL nodes and
/// the node times are t(tau_k) = t0 + (tau_k + 1)(tf - t0)/2.

#include <Eigen/Dense>
#include <optional>
#include <vector>

#include "planners/clearance.h"
#include "planners/lgl.h"

namespace mrsim::planners {

/// Prey line and reference point of one VMC problem (metres, seconds).
struct VmcGeometry {
  Eigen::Vector2d start{0, 0};      ///< x_p(t0): where the robot starts
  Eigen::Vector2d goal{0, 0};       ///< x_p(tf): terminal point
  Eigen::Vector2d reference{0, 0};  ///< x_r, fixed
  double t0_s = 0.0;                ///< initial time
};

/// Default reference point: on the perpendicular bisector of the prey line,
/// on its right-hand side, `distance_factor` prey lengths from the midpoint.
/// The thesis's x_r = (10, -9.5) m for start (-0.8, -0.8), goal (0.9, 0.9)
/// corresponds to a factor of about 5.75.
Eigen::Vector2d DefaultReferencePoint(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                      double distance_factor = 5.75);

/// Decision (reference point for a terminal heading; the thesis only shows
/// its choice for the minimum-time problem): at the goal, (4.19) gives
/// x_a'(N) = lambda'(N) (goal - x_r) + x_p', so the arrival direction
/// gamma_d is reachable at the prey's speed only if goal - x_r is parallel to
/// u_d - x_p' with u_d = |x_p'| (cos gamma_d, sin gamma_d). This returns the
/// point of that line on the prey line's perpendicular bisector (Sect. 4.1.2),
/// or DefaultReferencePoint when the two lines are (nearly) parallel or the
/// point would lie closer than half a prey length to the prey line.
/// arrival_speed_ratio k (mrsim extension; 1 gives the above): arrive at k
/// times the prey's speed, u_d = k |x_p'| (cos gamma_d, sin gamma_d). Since
/// x_a(t) lies on the ray from x_r through x_p(t), the direction of x_a from
/// x_r, and so how far along the robot is at time t, is fixed by x_r; k < 1
/// moves x_r so that the robot is further along early and slower at the end.
/// min_distance_factor: the least distance of x_r from the prey line, in
/// prey lengths (0.5 above).
Eigen::Vector2d HeadingReferencePoint(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                      double gamma_d_rad, double arrival_speed_ratio = 1.0,
                                      double min_distance_factor = 0.5);

/// Node-wise path quantities of one VMC candidate (N+1 entries each).
struct VmcPath {
  Eigen::VectorXd t;        ///< node arrival times t_est(k) [s]
  Eigen::VectorXd x, y;     ///< x_a(k) (4.16) [m]
  Eigen::VectorXd vx, vy;   ///< x_a'(k) (4.19) [m/s]
  Eigen::VectorXd ax, ay;   ///< x_a''(k) (4.20) [m/s^2]
  Eigen::VectorXd v;        ///< speed (4.25) [m/s]
  Eigen::VectorXd theta;    ///< heading atan2(y', x') (4.26) [rad]
  Eigen::VectorXd w;        ///< turn rate (4.27) [rad/s]
  /// Positions at kDenseSamples points uniform in tau (so uniform in time
  /// from t(0) to t(N)), from the exact lambda interpolant and (4.16); empty
  /// unless a cost needs them (the separation risk, CostWeights::RiskModel).
  Eigen::VectorXd dense_x, dense_y;
  void Resize(int n_nodes);
};

/// Number of uniform-in-time samples of a path for the separation risk.
inline constexpr int kDenseSamples = 64;
/// kDenseSamples x (N+1) map from node values of lambda to its values at the
/// uniform points tau_m = -1 + 2 m / (kDenseSamples - 1).
Eigen::MatrixXd DenseInterpolation(const Lgl& lgl);
/// Fills out->dense_x, dense_y from lambda at the dense points, (4.16).
void EvaluateDensePositions(const VmcGeometry& g, const double* lambda_dense, VmcPath* out);

/// Evaluates (4.15)–(4.20) and (4.25)–(4.27) at every node for the PCP vector
/// lambda (N+1 values) and final time tf > t0. Allocates only if `out` has the
/// wrong size. Where x_a' = 0 the turn rate is defined as 0.
void EvaluateVmcPath(const Lgl& lgl, const VmcGeometry& g, const Eigen::VectorXd& lambda, double tf_s,
                     VmcPath* out);

/// Same, from precomputed lambda' and lambda'' in tau (D lambda, D^2 lambda).
/// With headings = false, theta is left unset (the optimiser's hot path needs
/// no heading; the cost takes the start heading from x_a'(0) itself).
void EvaluateVmcPathFromDerivatives(const Lgl& lgl, const VmcGeometry& g, const double* lambda,
                                    const double* dlambda_dtau, const double* d2lambda_dtau2, double tf_s,
                                    VmcPath* out, bool headings = true);

/// Decision (speed/turn repair): the path's shape x_a(tau) does not depend on
/// t_f, while v and w scale with 1/(t_f - t0). So for any lambda the least
/// final time meeting |v| <= v_max and |w| <= w_max at every node is known in
/// closed form; when the requested t_f is shorter, the path is slowed down to
/// it in place (times stretched, rates scaled). Returns the factor applied
/// (>= 1; 1 when nothing changed).
double RepairFinalTime(VmcPath* path, double t0_s, double v_max_mps, double w_max_radps);

/// Weights and scales of the costs. C0..C3, I_T, I_A are the thesis's
/// (Table 4.1). Scales: a speed excess of 1 cm/s costs C1 (the thesis's
/// cm/s), the risk distance is in cm (docs/decisions.md). Decision: the obstacle term
/// 1/d is taken in 1/m; in the thesis's 1/cm a node 6 cm inside the 16 cm safe
/// radius costs only 3.75 and the optimum cuts through buildings, against the
/// thesis's result that no trajectory collides.
struct CostWeights {
  /// Teammate risk of (4.30). kKernel: (4.29) as printed, over all node
  /// pairs. kSeparation (mrsim decision for physical robots): teammates are
  /// moving obstacles, C0 sum_m max(0, 1/d_m - 1/separation_m) with d_m the
  /// distance to the teammate at the same time t_m, over kDenseSamples
  /// points of the path; see docs/decisions.md, "VMCPSO in practice".
  enum class RiskModel { kKernel, kSeparation };
  RiskModel risk_model = RiskModel::kKernel;
  double separation_m = 0.10;  ///< centre distance below which kSeparation penalises
  /// Also apply the obstacle term (and the feasibility check) at the path's
  /// dense samples, not only at the nodes (mrsim decision): with N = 24 the
  /// middle nodes lie ~15 cm apart, and a path feasible at its nodes can cut
  /// a building's corner between them. Off: (4.28) as printed.
  bool dense_obstacles = false;
  double C0 = 100.0;  ///< collision risk with teammates (4.30)
  double C1 = 100.0;  ///< speed limit penalty
  double C2 = 100.0;  ///< turn-rate limit penalty (rad/s)
  double C3 = 100.0;  ///< obstacle penalty
  double I_T = 1.0;   ///< terminal time weight (4.31)
  double I_A = 10.0;  ///< terminal angle weight (4.31), per radian
  double I_S = 10.0;  ///< start heading weight (mrsim extension), per radian
  double speed_length_scale_m = 0.01;    ///< length unit of the C1 term (cm)
  double obstacle_length_scale_m = 1.0;  ///< length unit of the C3 term (m)
  double risk_length_m = 0.01;   ///< l in (4.29)
  double risk_time_s = 1.0;      ///< tau in (4.29)
  /// Node pairs that both lie within this distance of the path's own end
  /// point are left out of (4.29): robots meeting at a common rendezvous point
  /// must be there together, and the risk of the unavoidable final nodes would
  /// push their arrival times apart. 0 keeps (4.29) as printed.
  double risk_ignore_radius_m = 0.0;
  int angle_nodes = 5;           ///< gamma_err summed over k = N-angle_nodes .. N-1
  /// Weight of the arrival tangent error |wrap(gamma_d - theta(N))| (per
  /// radian). Decision: (4.31)'s chords from the last nodes to the goal do
  /// not see the tangent at the goal itself, which the optimum then bends by
  /// tens of degrees in the last few centimetres when lambda'(t_f) is pinned
  /// (see HarmonicBasis); the default 0 gives (4.31) exactly.
  double I_F = 0.0;
};

/// A teammate's reconstructed node positions and arrival times (Dec-VMCPSO).
struct TeammatePath {
  Eigen::VectorXd t, x, y;
  /// The teammate's position every dense_dt_s from dense_t0_s (optional;
  /// before the first sample it is at its start, after the last at rest at
  /// its goal). Used by the separation risk; empty: interpolate the nodes.
  double dense_t0_s = 0, dense_dt_s = 0;
  Eigen::VectorXd dense_x, dense_y;
  /// Position at time t [s] (clamped to the path's time span).
  Eigen::Vector2d At(double t_s) const;
  /// An upper bound of the speed of At(t) [m/s]: |At(a) - At(b)| <= bound |a - b|
  /// (infinite when two nodes at different places share a time).
  double SpeedBound() const;

  /// What SeparationRisk needs to know of the whole path, computed once by
  /// ComputeBounds() (call it again after changing the samples); absent, it
  /// is computed on every call.
  struct Bounds {
    Eigen::Vector2d lo, hi;  ///< Box around every position At() can return.
    double speed_mps = 0;    ///< SpeedBound()
  };
  std::optional<Bounds> bounds;
  void ComputeBounds();
  Bounds ComputedBounds() const;
  /// No dense samples and every node at one point: At() is that point at
  /// every time.
  bool StandsStill() const;
};

/// What the cost asks of a path.
struct CostSpec {
  std::optional<double> arrival_time_s;       ///< t_d; absent = minimum time (4.28)
  std::optional<double> arrival_heading_rad;  ///< gamma_d; absent = no angle term
  std::optional<double> start_heading_rad;    ///< robot's initial heading, optional
  double v_max_mps = 0.13;
  double w_max_radps = 2.356194490192345;  ///< 135 deg/s
  const ClearanceField* obstacles = nullptr;  ///< borrowed; may be null
  std::vector<TeammatePath> teammates;        ///< robots planned earlier
  CostWeights weights;
};

/// The cost split into its terms; total() is J.
struct CostTerms {
  double time = 0;           ///< (tf - t0) (4.28) or I_T |t_err| (4.31)
  double angle = 0;          ///< I_A sum |gamma_err| (4.31) + I_F |gamma_d - theta(N)|
  double start_heading = 0;  ///< I_S |wrap(theta(0) - start heading)|
  double risk = 0;           ///< C0 sum_j c_j^risk (4.29)–(4.30)
  double speed = 0;          ///< C1 sum max(0, |v| - v_max) / speed_length_scale
  double turn = 0;           ///< C2 sum max(0, |w| - w_max)
  double obstacle = 0;       ///< C3 obstacle_length_scale sum max(0, 1/d - 1/R)
  double total() const { return time + angle + start_heading + risk + speed + turn + obstacle; }
  double penalty() const { return speed + turn + obstacle; }  ///< phi(g)
};

/// Evaluates every cost term of `path`. No allocation.
CostTerms EvaluateCost(const VmcPath& path, const CostSpec& spec);
/// Same, with (cos gamma_d, sin gamma_d) precomputed by the caller (hot path).
CostTerms EvaluateCost(const VmcPath& path, const CostSpec& spec, const Eigen::Vector2d& arrival_unit);

/// (4.29): sum_k sum_k' exp(-(|x_a(k) - x_j(k')| / l + |t(k) - t_j(k')| / tau)).
/// Pairs whose exponent exceeds 50 are skipped (each contributes < 2e-22), and
/// pairs with both points within ignore_radius_m of the path's end point.
double CollisionRisk(const VmcPath& path, const TeammatePath& mate, double risk_length_m, double risk_time_s,
                     double ignore_radius_m = 0.0);

/// Separation risk (CostWeights::kSeparation): sum over the path's dense
/// samples (its nodes when it has none) of max(0, 1/d - 1/separation_m), d the
/// distance to the teammate at the same time (floored at 1 mm).
double SeparationRisk(const VmcPath& path, const TeammatePath& mate, double separation_m);
/// What the separation risk needs of the path itself: the box around the
/// samples it sums over and the longest step between dense samples.
struct PathSpan {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1.0), hi = Eigen::Vector2d::Constant(-1.0);  ///< empty: lo > hi
  double max_dense_step_m = 0;  ///< < 0: not computed (SeparationRisk then computes it if it needs it)
};
/// with_step = false leaves max_dense_step_m at -1.
PathSpan SpanOf(const VmcPath& path, bool with_step = true);
/// Same, with the path's span computed once for several teammates.
double SeparationRisk(const VmcPath& path, const PathSpan& span, const TeammatePath& mate, double separation_m);

/// Terminal heading error terms: sum over k = max(0, N-n) .. N-1 of
/// |wrap(gamma_d - atan2(y(N) - y(k), x(N) - x(k)))| [rad].
double TerminalAngleError(const VmcPath& path, double gamma_d_rad, int n);
/// Same, with the unit vector (cos gamma_d, sin gamma_d).
double TerminalAngleError(const VmcPath& path, const Eigen::Vector2d& arrival_unit, int n);

/// Constraint check at the nodes.
struct Violations {
  double max_speed_excess_mps = 0;   ///< max(0, max_k |v| - v_max)
  double max_turn_excess_radps = 0;  ///< max(0, max_k |w| - w_max)
  double min_margin_m = 0;           ///< min_k obstacle margin (>= 0 safe)
  int violating_nodes = 0;           ///< nodes breaking any constraint
  bool feasible() const { return violating_nodes == 0; }
};
Violations CheckConstraints(const VmcPath& path, const CostSpec& spec);

/// Wraps an angle to (-pi, pi].
double WrapAngle(double a);

/// atan2(y, x) in [-pi, pi] by argument reduction to |t| <= tan(pi/12) and a
/// Taylor series; max error below 1e-12 rad, about a fifth of libm's time.
/// Used in the optimiser's hot path (terminal angle terms).
double FastAtan2(double y, double x);

}  // namespace mrsim::planners
