#pragma once
/// @file
/// One agent's option-value learner in the SMDP (thesis Sect. 5.2.3):
/// GQ-learning by TDC, Algorithm 9 ((5.21), (5.25) with gamma^K), GTD2
/// ((5.21), (5.24)) as an alternative and semi-gradient TD(0) ((5.16)–(5.17)
/// with the gradient of the target dropped) as a baseline, all on the linear
/// option values Q(s, o) = phi(s, o)^T varphi of (5.10)–(5.11). Decisions
/// (step sizes, exploration, terminal states): docs/learning.md.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "planners/rng.h"

namespace mrsim::planners::marl {

enum class Method {
  kTdc,   ///< GQ / TDC, Algorithm 9 (the thesis's learner).
  kGtd2,  ///< GTD2, (5.24).
  kTd0,   ///< Semi-gradient TD(0) (no corrector; can diverge off-policy).
};

/// "tdc", "gtd2", "td0".
const char* MethodName(Method m);

/// Learning parameters.
struct GqParams {
  Method method = Method::kTdc;
  double gamma = 0.95;  ///< Discount per SMDP step; an option of K steps discounts by gamma^K.
  /// alpha_n = alpha0 / n^kappa (5.27), n = 1, 2, ... (the episode);
  /// kappa in (1/2, 1], or kappa = 0 for a constant alpha0.
  double alpha0 = 1.0;
  double kappa = 1.0;
  double eta = 0.1;  ///< beta_n = eta * alpha_n (> 0).
};

/// alpha_n of p for n >= 1. Throws PlannerError on invalid parameters.
double StepSize(const GqParams& p, long n);
/// Throws PlannerError unless 0 <= gamma <= 1, alpha0 > 0, eta > 0 and
/// kappa = 0 or 1/2 < kappa <= 1.
void CheckParams(const GqParams& p);

/// Decaying exploration: epsilon_n = max(epsilon_min, epsilon0 * decay^(n-1)).
struct Exploration {
  double epsilon0 = 0.5;
  double decay = 0.999;
  double epsilon_min = 0.01;
  double Epsilon(long n) const;
};

/// The correction of one transition (phi -> phi_next with reward r and
/// discount d = gamma^K) at parameters (w, h), times `weight`, added to
/// (*dw, *dh). With delta = r + d w^T phi_next - w^T phi:
///   TDC:  dw += weight (delta phi - d phi_next (phi^T h)),  dh += weight (delta - phi^T h) phi;
///   GTD2: dw += weight (phi - d phi_next) (phi^T h),        dh as TDC;
///   TD(0): dw += weight delta phi,                          dh unchanged.
/// The update itself is w + alpha dw, h + beta dh (Advance). A weighted sum of
/// corrections at fixed (w, h) is the expected update over a distribution of
/// transitions, and the adaptation step of diffusion (Algorithm 10).
void AccumulateCorrection(Method m, const Eigen::VectorXd& w, const Eigen::VectorXd& h, const Eigen::VectorXd& phi,
                          double reward, double discount, const Eigen::VectorXd& phi_next, double weight,
                          Eigen::VectorXd* dw, Eigen::VectorXd* dh);
/// x + step * dx (the one place a step is applied, so that every learner
/// rounds alike).
Eigen::VectorXd Advance(const Eigen::VectorXd& x, double step, const Eigen::VectorXd& dx);

/// phi(s, o)^T w for a state basis x: block o of w (length x.size()) dotted
/// with x. Throws PlannerError unless w.size() == x.size() * options.
double OptionValue(const Eigen::VectorXd& w, const Eigen::VectorXd& x, int o, int options);
/// The option of the highest OptionValue; ties go to the lower index.
int GreedyOption(const Eigen::VectorXd& w, const Eigen::VectorXd& x, int options);

/// One SMDP transition of an agent: the option `option` (0-based), started
/// in a state with basis `state` (e.g. StateBasis), ran `steps` = K >= 1
/// steps with mean reward `mean_reward` (5.26) and ended in a state with
/// basis `next_state`. `terminal`: the episode ended for the agent (it was
/// destroyed, or the mission is over), so Q(s', .) counts as 0.
struct Experience {
  Eigen::VectorXd state;
  int option = 0;
  double mean_reward = 0;
  int steps = 1;
  Eigen::VectorXd next_state;
  bool terminal = false;
};

/// R-bar of (5.26): (R_1 + ... + R_K) / K of the rewards recorded over the
/// option's K SMDP steps (R_0 = 0 in Algorithm 11). Throws on an empty list.
double MeanReward(const std::vector<double>& rewards);

/// Algorithm 11's bookkeeping of one agent's running option: the state and
/// option it started in and the rewards R_1 .. R_k recorded since.
class OptionRecord {
 public:
  /// A new option starts (k = 0, no rewards).
  void Start(const Eigen::VectorXd& state, int option);
  /// One SMDP step's reward (R_{k+1} = r, k = k + 1); throws before Start.
  void AddReward(double r);
  bool started() const { return started_; }
  int steps() const { return static_cast<int>(rewards_.size()); }
  /// The transition so far, ending in next_state: K = steps(), R-bar =
  /// MeanReward of the rewards (5.26). nullopt before Start or before the
  /// first step. The record is not reset, so this also serves for a
  /// neighbour's partial transition when another agent asks (Algorithm 11).
  std::optional<Experience> Transition(const Eigen::VectorXd& next_state, bool terminal) const;

 private:
  bool started_ = false;
  Eigen::VectorXd state_;
  int option_ = 0;
  std::vector<double> rewards_;
};

/// One agent's learner: weights varphi and corrector chi, both
/// basis_size * options long and zero at start (Algorithm 9); block o holds
/// option o's weights, as phi(s, o) of (5.11).
class GqLearner {
 public:
  GqLearner(int basis_size, int options, const GqParams& params);

  int basis_size() const { return basis_size_; }
  int options() const { return options_; }
  const GqParams& params() const { return params_; }
  const Eigen::VectorXd& weights() const { return w_; }
  const Eigen::VectorXd& corrector() const { return h_; }
  /// Replace varphi / chi (size basis_size * options, else PlannerError).
  void set_weights(const Eigen::VectorXd& w);
  void set_corrector(const Eigen::VectorXd& h);

  /// Q(s, o) = phi(s, o)^T varphi for a state basis x.
  double Value(const Eigen::VectorXd& x, int o) const;
  /// The greedy option under varphi; ties go to the lower index.
  int Greedy(const Eigen::VectorXd& x) const;
  /// With probability epsilon a uniform option, else Greedy. Draws one
  /// rng.Uniform() always and one rng.UniformInt(options) when exploring.
  int EpsilonGreedy(const Eigen::VectorXd& x, double epsilon, Rng& rng) const;

  /// Algorithm 9 with step index n >= 1: o' greedy under varphi (not the
  /// option the behaviour takes next), discount gamma^K.
  void Update(const Experience& e, long n);
  /// weight times e's correction at this learner's (varphi, chi), o' greedy
  /// under this learner's varphi (5.38), added to (*dw, *dh).
  void AccumulateCorrection(const Experience& e, double weight, Eigen::VectorXd* dw, Eigen::VectorXd* dh) const;

 private:
  void CheckState(const Eigen::VectorXd& x) const;
  int basis_size_, options_;
  GqParams params_;
  Eigen::VectorXd w_, h_;
};

}  // namespace mrsim::planners::marl
