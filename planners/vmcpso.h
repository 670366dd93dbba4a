#pragma once
/// @file
/// VMCPSO: virtual motion camouflage optimised by particle swarm (docs/decisions.md,
/// thesis Algorithm 5, (4.21)–(4.23)). The decision vector of a particle is
/// (c_1, ..., c_{N-1}, t_f) with interior PCP nodes lambda = 1 + B c (B the
/// harmonic basis, or the identity in node coordinates): the end nodes are fixed at
/// lambda_0 = lambda_N = 1 (the path starts at the start and ends at the goal)
/// and the final time is free.

#include <Eigen/Dense>
#include <optional>
#include <utility>
#include <vector>

#include "planners/lgl.h"
#include "planners/pso.h"
#include "planners/rng.h"
#include "planners/vmc.h"

namespace mrsim::planners {

/// Optimiser settings; defaults are the thesis's Table 4.1.
struct VmcpsoOptions {
  int nodes = 24;          ///< N (N+1 LGL nodes)
  int particles = 200;     ///< S
  int iterations = 150;    ///< iter_max
  int harmonics = 4;       ///< M in (4.22)
  /// A in (4.22). Decision: A is measured in prey lengths. The printed
  /// (4.22) with A = 1 spreads lambda over 1 ± M, which with the thesis's
  /// reference point 13.8 m away puts initial paths tens of metres outside a
  /// 2 m arena and the swarm never recovers; so the harmonic sum is scaled by
  /// kappa = L / (2 M d_r) (L = |goal - start|, d_r = distance from the prey
  /// line's midpoint to x_r): A = 1 lets initial paths stray up to L/2 from
  /// the prey line, whatever the reference point.
  double amplitude = 1.0;
  /// lambda is kept in 1 ± lambda_half_width; 0 means 2 M A kappa (paths up
  /// to A L away from the prey line).
  double lambda_half_width = 0.0;
  /// t_f is kept in [|goal - start| / v_max, tf_upper_factor * max(that, t_d - t0)].
  double tf_upper_factor = 4.0;
  bool record_particle_history = false;  ///< Fig. 4.4 (c) data
  /// Apply RepairFinalTime to every candidate (see vmc.h). Off gives the
  /// thesis's pure penalty formulation (4.21).
  bool repair_final_time = true;
  /// Search the interior PCP nodes in the harmonic coordinates of (4.22):
  /// lambda_k = 1 + sum_{m=1}^{N-1} c_m sin(m pi h_k) (see HarmonicBasis), a
  /// one-to-one change of variables of the same PCP vector (see
  /// HarmonicBasis). The swarm then perturbs path shapes mode by mode
  /// instead of node by node. Off: particles are the node values.
  bool harmonic_coordinates = true;
  /// Harmonic coordinates: modes m > M start at r A kappa (M/m)^tail_exponent
  /// and are bounded alike, so that the initial PCP vectors are (4.22)'s plus
  /// a decaying tail. A large exponent gives (4.22) exactly.
  double tail_exponent = 4.0;
  /// Independent swarms, each from its own stream derived from the caller's
  /// Rng; the lowest J wins (ties: the first). 1 is Algorithm 5 as printed;
  /// more trade planning time for robustness against a swarm converging to
  /// a poor local minimum.
  int restarts = 1;
  /// Threads the restarts run on. The result does not depend on it (each
  /// swarm has its own stream, the pick is by cost then index).
  int jobs = 1;
  /// Local refinement of each swarm's gBest (mrsim extension, see
  /// PolishDecision): at most this many quasi-Newton steps; 0 leaves gBest
  /// as the swarm found it (Algorithm 5 as printed).
  int polish_iterations = 0;
  /// Seed the first swarm with one particle whose path follows the grid
  /// shortest path around the obstacles (mrsim extension; see
  /// docs/planner_reliability.md). Off: the initial swarm is (4.22)'s alone.
  bool path_guess = false;
  /// Meet (4.31)'s terminal conditions by construction (mrsim extension;
  /// docs/planner_reliability.md, "Exact terminal conditions"). t_f is t_d:
  /// with the final-time repair the final time is max(t_f, t_min(path
  /// shape)), so for one robot t_d minimises |t_err| for every shape (with
  /// teammates it is a restriction, lifted by the full search below). When
  /// gamma_d is given, the last angle_nodes interior PCP nodes are the points
  /// where the rays from x_r through the prey's positions cross the approach
  /// line (the goal minus s (cos gamma_d, sin gamma_d), s > 0), so every
  /// gamma_err(k) of (4.31) is 0 (ApproachLineLambdas); the swarm searches the
  /// other nodes. Up to pinned_attempts such searches run until one reaches
  /// stop_cost; if none does, a full search of fallback_restarts swarms
  /// starts from their best paths and the better plan is kept. Applies only
  /// when t_d is given, the repair is on, the pinned nodes exist (no ray
  /// parallel to the approach line or crossing it ahead of the goal) and J
  /// can reach 0 (no start-heading or arrival-tangent term, no kernel risk);
  /// otherwise, and with the option off, the search is Algorithm 5's. The
  /// pair planner (PlanVmcpsoPair) never pins. PlanResult::decision then
  /// reproduces the plan as a warm start under the same options only.
  bool exact_terminal = false;
  /// Stop a swarm (and skip its polish) once gBest's J is at most this.
  /// Every term of J is >= 0, so a J at the level of rounding leaves nothing
  /// to gain. Negative: run all iterations (Algorithm 5).
  double stop_cost = -1.0;
  /// With exact_terminal: the swarms (each of `particles` x `iterations`,
  /// polished) of the full search that follows when the pinned search's J
  /// stays above stop_cost; 0 uses `restarts`.
  int fallback_restarts = 0;
  /// With exact_terminal: pinned searches (each of options.restarts swarms)
  /// tried one after the other, from streams derived from the caller's,
  /// until one reaches stop_cost, before the full search.
  int pinned_attempts = 1;
  /// With exact_terminal, once the full search has run: one more swarm of
  /// `particles` for this many iterations (polished like the others) in a box
  /// of local_width times the full search's box width around the best plan,
  /// seeded with it, and the better plan kept (docs/planner_reliability.md,
  /// "The local swarm"). 0: none.
  int local_iterations = 0;
  double local_width = 0.3;  ///< in (0, 1]
  /// After each swarm's polish, where obstacles are given and the plan has
  /// interior nodes within 2 mm of a safe radius: SlidePolishDecision, which
  /// polishes along those radii (docs/planner_reliability.md, "Sliding along
  /// the safe radii"). Needs polish_iterations > 0.
  bool slide_polish = false;
};

/// The PCP node values that put interior nodes k = N - n .. N - 1 on the
/// approach line through the goal along gamma_d: x_r + lambda_k (x_p(t_k) -
/// x_r) = goal - s_k (cos gamma_d, sin gamma_d) with s_k > 0 strictly
/// decreasing in k (the robot drives forward along the line to the goal).
/// Entry j is lambda_{N-n+j}. Empty when a ray is (nearly) parallel to the
/// line or any s_k or lambda_k is not positive, or the s_k do not decrease.
std::optional<Eigen::VectorXd> ApproachLineLambdas(const Lgl& lgl, const VmcGeometry& g, double gamma_d_rad, int n);

/// One robot's trajectory problem.
struct VmcpsoProblem {
  Eigen::Vector2d start{0, 0};
  Eigen::Vector2d goal{0, 0};
  std::optional<Eigen::Vector2d> reference_point;  ///< default: DefaultReferencePoint
  double t0_s = 0.0;
  CostSpec cost;
  /// Warm starts: decision vectors (PlanResult::decision of an earlier plan
  /// with the same options) that replace the first particles of the initial
  /// swarm, clamped to the bounds. Re-planning from the previous solution
  /// keeps successive plans consistent (Sect. 4.2's reactive use).
  std::vector<Eigen::VectorXd> initial_guesses;
};

/// The path information P = (lambda*, x_p, x_r, t_f) a robot broadcasts in
/// Dec-VMCPSO (Algorithm 8 line 5); enough to rebuild its nodes and times.
struct PathInfo {
  Eigen::VectorXd lambda;  ///< N+1 PCP nodes
  VmcGeometry geometry;    ///< prey line (start, goal), x_r, t0
  double tf_s = 0.0;
};

/// Result of one VMCPSO run.
struct PlanResult {
  PathInfo info;                    ///< lambda*, geometry, t_f
  Eigen::VectorXd decision;         ///< gBest decision vector (coordinates, t_f)
  VmcPath path;                     ///< nodes of the best particle
  CostTerms terms;                  ///< its cost split into terms
  double cost = 0.0;                ///< J
  Violations violations;            ///< constraint check at the nodes
  std::optional<double> t_err_s;    ///< t_d - t_est(N) when t_d is given
  std::optional<double> gamma_err_sum_rad;  ///< sum |gamma_err(k)| (4.31) when gamma_d given
  std::optional<double> heading_err_rad;    ///< |wrap(gamma_d - theta(N))| when gamma_d given
  std::vector<double> cost_history;  ///< gBest cost per iteration (Fig. 4.4 d)
  Eigen::MatrixXd particle_history;  ///< pBest cost per iteration and particle (optional)
  int iterations = 0;
  long evaluations = 0;
  bool feasible() const { return violations.feasible(); }
};

/// Cost of a whole swarm of VMCPSO decision vectors, in one call. Owns its
/// scratch space: evaluating a swarm allocates nothing after the first call.
class VmcBatchCost {
 public:
  /// basis: (N-1) x (N-1) map from decision coordinates to interior
  /// lambda - 1 (HarmonicBasis), or empty for node coordinates.
  /// dense_positions: fill the path's dense samples (VmcPath::dense_x)
  /// even when spec's own terms do not need them.
  /// pinned: (node index k in 1..N-1, lambda_k) pairs that override what
  /// the decision coordinates give at those nodes (VmcpsoOptions::
  /// exact_terminal); the decision's coordinates there are then ignored.
  VmcBatchCost(const Lgl& lgl, const VmcGeometry& geometry, const CostSpec& spec, bool repair_final_time,
               Eigen::MatrixXd basis = {}, bool dense_positions = false,
               std::vector<std::pair<int, double>> pinned = {});
  /// X: (N rows = N-1 interior coordinates + t_f) x S. Writes J(s). The
  /// swarm is evaluated node by node with the particles side by side (the
  /// loops vectorise over particles; the teammate risk, where there is one,
  /// particle by particle); it agrees with Prepare and Evaluate to rounding.
  void operator()(const Eigen::MatrixXd& X, Eigen::VectorXd& J);
  /// The same in two steps, for callers that need each particle's path:
  /// Prepare(X) maps the whole swarm at once, then Evaluate(X, s) returns
  /// J of column s and leaves its path in path() until the next call.
  void Prepare(const Eigen::MatrixXd& X);
  double Evaluate(const Eigen::MatrixXd& X, Eigen::Index s);
  const VmcPath& path() const { return path_; }
  /// Whether the swarm's matrix product is split by the reflection symmetry
  /// of the path parametrisation (see SetUpSplit); true for the harmonic
  /// basis without pinned nodes.
  bool split() const { return split_; }
  /// The basis (empty: node coordinates), the pinned nodes and N it was built with.
  const Eigen::MatrixXd& basis() const { return basis_; }
  const std::vector<std::pair<int, double>>& pinned() const { return pinned_; }
  int nodes() const { return lgl_.N; }
  /// Full lambda (N+1) and the final time of one decision vector (after the
  /// repair, when enabled), with its node-wise path.
  void Decode(const Eigen::VectorXd& x, Eigen::VectorXd* lambda, double* tf_s, VmcPath* path) const;
  /// kappa > 0: operator() replaces the final-time repair's maximum
  /// T_r = max(T, rho_v,k, rho_w,k) (T times each node's speed and turn
  /// ratios, k = 0..N) by the log-sum-exp
  /// (1/beta) log(e^(beta T) + sum_k e^(beta rho_v,k) + e^(beta rho_w,k)),
  /// beta = kappa / T: smooth, and between T_r and T_r + log(2N + 3) / beta.
  /// 0 (the default): the repair itself. Needs the repair on.
  void SetRepairSmoothing(double kappa);

 private:
  const Lgl& lgl_;
  VmcGeometry geometry_;
  const CostSpec& spec_;
  bool repair_;
  Eigen::MatrixXd basis_;
  /// Stacked linear map from decision coordinates (N-1 rows of X) to
  /// [lambda - 1; D lambda; D^2 lambda] at all N+1 nodes: one GEMM per swarm.
  Eigen::MatrixXd stacked_;
  /// What the pinned nodes add to every column of stacked_ * X: the pinned
  /// lambda_k - 1 and their share of the derivatives and dense samples
  /// (empty without pins).
  Eigen::VectorXd pinned_offset_;
  std::vector<std::pair<int, double>> pinned_;
  Eigen::MatrixXd out_;
  /// lambda at the dense points (kDenseSamples x (N+1)) when the separation
  /// risk needs them, else empty; its rows follow stacked_'s first 3(N+1).
  Eigen::MatrixXd dense_;
  Eigen::Vector2d arrival_unit_{1, 0};  ///< (cos gamma_d, sin gamma_d)
  VmcPath path_;

  // The swarm-wide evaluation of operator().
  void EvaluateSwarm(const Eigen::MatrixXd& X, Eigen::VectorXd& J);
  // risk[s] = the teammate risk sum of particle s, of final time t0 + tr[s].
  void SwarmRisk(Eigen::Index S, const double* tr, double* risk);
  // Fills mates_ from spec_.teammates.
  void SetUpMates();
  // Detects the reflection symmetry of stacked_ and sets split_ and the maps below.
  void SetUpSplit();
  bool split_ = false;
  /// What every row of stacked_ * X needs added: 1 at the lambda and dense
  /// rows (lambda = 1 + B c) and pinned_offset_.
  Eigen::VectorXd row_offset_;
  /// The split: the decision rows of even and odd reflection parity; the
  /// representative rows (one per pair of mirrored rows, transposed, per
  /// parity); per row of stacked_ its representative and the signs that give
  /// it from the two parities' products.
  std::vector<int> plus_cols_, minus_cols_;
  Eigen::MatrixXd g_plus_, g_minus_;
  std::vector<int> rep_;
  std::vector<double> sign_plus_, sign_minus_;
  // Scratch (S x ...): the parities' decision rows, the products (particles
  // along the rows), node positions, per-particle sums.
  Eigen::MatrixXd x_plus_, x_minus_, y_plus_, y_minus_, px_, py_, pdx_, pdy_;
  Eigen::MatrixXd particle_;  ///< S x kParticleScratch per-particle values
  double smooth_kappa_ = 0.0;
  Eigen::MatrixXd rho_v_, rho_w_;  ///< S x (N+1): the nodes' ratios times T, when smoothing
  Eigen::MatrixXd screen_;    ///< the separation risk's per-particle scratch
  /// Per teammate, what SwarmRisk's screening reads of it, computed once
  /// (the teammates are fixed for the batch's life): whether the swarm-wide
  /// screening applies, the teammate standing still or sampled uniformly,
  /// its fixed position, and the boxes of its dense samples in blocks of
  /// kScreenBlock, (x_lo, x_hi, y_lo, y_hi).
  static constexpr int kScreenBlock = 16;
  struct MateScreen {
    bool batched = false, still = false, uniform = false;
    double inv_dt = 0.0;
    Eigen::Vector2d q_fixed = Eigen::Vector2d::Zero();
    std::vector<Eigen::Vector4d> blocks;
  };
  std::vector<MateScreen> mates_;
  std::vector<int> seg_, near_;
};

/// B(k-1, m-1) = sin(m pi h_k), h_k = (tau_k + 1) / 2, k, m = 1..N-1: the
/// harmonics of (4.22) at the interior LGL nodes, in normalised time.
/// Decision: (4.22)'s fraction w_{0:k} / w_{0:N} approximates h_k but
/// compresses the ends (for N = 24, 1 - w_{0:N-1}/w_{0:N} = 0.0017 against
/// 1 - h_{N-1} = 0.0086), which pins lambda'(t_f) near 0 and with it the
/// arrival heading to the prey line's direction; sin(m pi h) vanishes at both
/// end nodes and leaves their slopes free.
Eigen::MatrixXd HarmonicBasis(const Lgl& lgl);

/// Harmonic initialisation (4.22) of the interior PCP nodes: column s is
/// 1 + sum_{m=0}^{M} r_{m,s} A sin(m pi w_{0:k} / w_{0:N}), r ~ U[-1, 1].
Eigen::MatrixXd HarmonicInitialLambdas(const Lgl& lgl, int particles, int harmonics, double amplitude, Rng& rng);

/// Runs Algorithm 5 on `problem`. Throws PlannerError on invalid problems or
/// options (non-finite data, start == goal, v_max <= 0, N < 2, ...).
PlanResult PlanVmcpso(const VmcpsoProblem& problem, const VmcpsoOptions& options, Rng& rng);
/// Same, reusing an LGL rule built for options.nodes.
PlanResult PlanVmcpso(const VmcpsoProblem& problem, const VmcpsoOptions& options, const Lgl& lgl, Rng& rng);

/// Two robots' plans from one joint swarm (PlanVmcpsoPair).
struct PairPlanResult {
  PlanResult a, b;  ///< b's terms include the risk against a's plan
  double cost = 0;  ///< a.cost + b.cost
};

/// Joint VMCPSO of two robots (mrsim extension; Dec-VMCPSO, Algorithm 8,
/// plans them one after the other): one swarm over the concatenated decision
/// vectors (a's (c, t_f), then b's), minimising J_a + J_b + C0 * risk(b, a),
/// J_a and J_b the (4.30)/(4.31) costs of a.cost and b.cost (their teammates
/// must not include each other) and the risk (b.cost's model and weights)
/// between the two candidate paths at their dense samples. So a robot may
/// give way to its partner by as much as the partner gives way to it, which
/// sequential planning cannot express. guesses: (a, b) pairs of decision
/// vectors (PlanResult::decision) that replace the first particles; the
/// problems' own initial_guesses are ignored. options.restarts swarms, the
/// best kept; each particle costs about two single-robot evaluations.
PairPlanResult PlanVmcpsoPair(const VmcpsoProblem& a, const VmcpsoProblem& b,
                              const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& guesses,
                              const VmcpsoOptions& options, const Lgl& lgl, Rng& rng);

/// Local refinement of a decision vector x0 of cost J0 within [lb, ub]
/// (mrsim extension after Algorithm 5): projected BFGS in coordinates scaled
/// to the box, with forward-difference gradients (one batch of n
/// evaluations per step, J at the point being known) and a line search that
/// tries 12 step lengths in one batch and keeps the best. Stops after `iterations` steps, when no step
/// length lowers J, or when a step improves J by less than 1e-12 (1 + |J|).
/// Then, with `rng`, at most `iterations` steps of a pattern search over
/// random orthonormal directions (2n evaluations per step) for the kinks
/// where gradients mislead. Never returns a point worse than x0. Adds the
/// evaluations to *evaluations.
Eigen::VectorXd PolishDecision(const BatchCost& cost, const Eigen::VectorXd& x0, double J0, const Eigen::VectorXd& lb,
                               const Eigen::VectorXd& ub, int iterations, Rng* rng, double* J, long* evaluations);

/// Polish of decision x (cost *J, within [lb, ub]) along the safe radii
/// that its path touches (mrsim extension, docs/planner_reliability.md,
/// "Sliding along the safe radii"). A plan pressed against a safe radius
/// sits on the kink of (4.28)'s obstacle term, where J rises steeply on one
/// side. A node's clearance depends on its lambda alone (4.16), and lambda
/// is linear in the decision, so moves in the null space of the touching
/// nodes' rows of the batch's basis (none: node coordinates) keep them where they
/// are. PolishDecision runs in that space (plus t_f), then from its result
/// at the smoothed repair (VmcBatchCost::SetRepairSmoothing) with kappa =
/// 300, 3000 and 30000, each stage's end scored at the true J; up to three
/// rounds, each with the nodes touching at its start. Nodes within 2 mm of
/// a safe radius touch; pinned nodes are fixed anyway. *x and *J change only
/// to a better plan; the batch is left without smoothing.
void SlidePolishDecision(VmcBatchCost& batch, const ClearanceField& obstacles, const Eigen::VectorXd& lb,
                         const Eigen::VectorXd& ub, int iterations, Rng* rng, Eigen::VectorXd* x, double* J,
                         long* evaluations);

/// Rebuilds node positions and arrival times from broadcast path information
/// (Algorithm 8: each robot reconstructs its teammates' paths).
TeammatePath ReconstructPath(const PathInfo& info);
/// Full node-wise path from path information.
VmcPath ReconstructVmcPath(const PathInfo& info);

}  // namespace mrsim::planners
