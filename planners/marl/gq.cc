#include "planners/marl/gq.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "planners/error.h"
#include "planners/marl/features.h"

namespace mrsim::planners::marl {

const char* MethodName(Method m) {
  switch (m) {
    case Method::kTdc: return "tdc";
    case Method::kGtd2: return "gtd2";
    case Method::kTd0: return "td0";
  }
  return "?";
}

void CheckParams(const GqParams& p) {
  if (!(p.gamma >= 0 && p.gamma <= 1)) throw PlannerError("marl: gamma must be in [0, 1]");
  if (!(p.alpha0 > 0) || std::isinf(p.alpha0)) throw PlannerError("marl: alpha0 must be positive and finite");
  if (!(p.eta > 0) || std::isinf(p.eta)) throw PlannerError("marl: eta must be positive and finite");
  if (!(p.kappa == 0 || (p.kappa > 0.5 && p.kappa <= 1)))
    throw PlannerError("marl: kappa must be 0 (constant step) or in (1/2, 1]");
}

double StepSize(const GqParams& p, long n) {
  CheckParams(p);
  if (n < 1) throw PlannerError("marl: the step index n starts at 1");
  return p.kappa == 0 ? p.alpha0 : p.alpha0 / std::pow(static_cast<double>(n), p.kappa);
}

double Exploration::Epsilon(long n) const {
  if (n < 1) throw PlannerError("marl: the episode index n starts at 1");
  if (!(epsilon0 >= 0 && epsilon0 <= 1 && epsilon_min >= 0 && epsilon_min <= 1 && decay > 0 && decay <= 1))
    throw PlannerError("marl: exploration needs epsilon0, epsilon_min in [0, 1] and decay in (0, 1]");
  return std::max(epsilon_min, epsilon0 * std::pow(decay, static_cast<double>(n - 1)));
}

void AccumulateCorrection(Method m, const Eigen::VectorXd& w, const Eigen::VectorXd& h, const Eigen::VectorXd& phi,
                          double reward, double discount, const Eigen::VectorXd& phi_next, double weight,
                          Eigen::VectorXd* dw, Eigen::VectorXd* dh) {
  const double delta = reward + discount * w.dot(phi_next) - w.dot(phi);
  const double ph = phi.dot(h);
  switch (m) {
    case Method::kTdc:
      *dw += weight * (delta * phi - (discount * ph) * phi_next);
      *dh += (weight * (delta - ph)) * phi;
      break;
    case Method::kGtd2:
      *dw += (weight * ph) * (phi - discount * phi_next);
      *dh += (weight * (delta - ph)) * phi;
      break;
    case Method::kTd0:
      *dw += (weight * delta) * phi;
      break;
  }
}

Eigen::VectorXd Advance(const Eigen::VectorXd& x, double step, const Eigen::VectorXd& dx) {
  Eigen::VectorXd out(x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) out[k] = x[k] + step * dx[k];
  return out;
}

double MeanReward(const std::vector<double>& rewards) {
  if (rewards.empty()) throw PlannerError("marl: an option runs for at least one SMDP step");
  double sum = 0;
  for (double r : rewards) sum += r;
  return sum / static_cast<double>(rewards.size());
}

void OptionRecord::Start(const Eigen::VectorXd& state, int option) {
  started_ = true;
  state_ = state;
  option_ = option;
  rewards_.clear();
}

void OptionRecord::AddReward(double r) {
  if (!started_) throw PlannerError("marl: a reward before any option started");
  rewards_.push_back(r);
}

std::optional<Experience> OptionRecord::Transition(const Eigen::VectorXd& next_state, bool terminal) const {
  if (!started_ || rewards_.empty()) return std::nullopt;
  return Experience{state_, option_, MeanReward(rewards_), steps(), next_state, terminal};
}

double OptionValue(const Eigen::VectorXd& w, const Eigen::VectorXd& x, int o, int options) {
  if (options < 1 || w.size() != x.size() * options) throw PlannerError("marl: weights and state basis do not match");
  if (o < 0 || o >= options) throw PlannerError("marl: option index out of range");
  return w.segment(static_cast<Eigen::Index>(o) * x.size(), x.size()).dot(x);
}

int GreedyOption(const Eigen::VectorXd& w, const Eigen::VectorXd& x, int options) {
  int best = 0;
  double best_q = OptionValue(w, x, 0, options);
  for (int o = 1; o < options; ++o) {
    const double q = OptionValue(w, x, o, options);
    if (q > best_q) best = o, best_q = q;  // strict: ties keep the lower option
  }
  return best;
}

GqLearner::GqLearner(int basis_size, int options, const GqParams& params)
    : basis_size_(basis_size), options_(options), params_(params) {
  if (basis_size < 1 || options < 1) throw PlannerError("marl: a learner needs a basis and at least one option");
  CheckParams(params);
  w_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(basis_size) * options);
  h_ = w_;
}

void GqLearner::set_weights(const Eigen::VectorXd& w) {
  if (w.size() != w_.size()) throw PlannerError("marl: weights of the wrong length");
  w_ = w;
}

void GqLearner::set_corrector(const Eigen::VectorXd& h) {
  if (h.size() != h_.size()) throw PlannerError("marl: corrector of the wrong length");
  h_ = h;
}

void GqLearner::CheckState(const Eigen::VectorXd& x) const {
  if (x.size() != basis_size_) throw PlannerError("marl: state basis of the wrong length");
}

double GqLearner::Value(const Eigen::VectorXd& x, int o) const {
  CheckState(x);
  return OptionValue(w_, x, o, options_);
}

int GqLearner::Greedy(const Eigen::VectorXd& x) const {
  CheckState(x);
  return GreedyOption(w_, x, options_);
}

int GqLearner::EpsilonGreedy(const Eigen::VectorXd& x, double epsilon, Rng& rng) const {
  if (!(epsilon >= 0 && epsilon <= 1)) throw PlannerError("marl: epsilon must be in [0, 1]");
  if (rng.Uniform() < epsilon) return static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(options_)));
  return Greedy(x);
}

void GqLearner::AccumulateCorrection(const Experience& e, double weight, Eigen::VectorXd* dw,
                                     Eigen::VectorXd* dh) const {
  CheckState(e.state);
  if (e.option < 0 || e.option >= options_) throw PlannerError("marl: experience option out of range");
  if (e.steps < 1) throw PlannerError("marl: an option runs for at least one SMDP step");
  const Eigen::VectorXd phi = StateOptionVector(e.state, e.option, options_);
  Eigen::VectorXd phi_next;
  if (e.terminal) {
    phi_next = Eigen::VectorXd::Zero(w_.size());
  } else {
    CheckState(e.next_state);
    phi_next = StateOptionVector(e.next_state, Greedy(e.next_state), options_);
  }
  const double discount = std::pow(params_.gamma, e.steps);
  marl::AccumulateCorrection(params_.method, w_, h_, phi, e.mean_reward, discount, phi_next, weight, dw, dh);
}

void GqLearner::Update(const Experience& e, long n) {
  const double alpha = StepSize(params_, n);
  Eigen::VectorXd dw = Eigen::VectorXd::Zero(w_.size()), dh = Eigen::VectorXd::Zero(h_.size());
  AccumulateCorrection(e, 1.0, &dw, &dh);
  w_ = Advance(w_, alpha, dw);
  h_ = Advance(h_, params_.eta * alpha, dh);
}

}  // namespace mrsim::planners::marl
