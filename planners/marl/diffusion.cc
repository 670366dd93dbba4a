#include "planners/marl/diffusion.h"

#include <cmath>

#include "planners/error.h"

namespace mrsim::planners::marl {
namespace {

void CheckColumnStochastic(const Eigen::MatrixXd& m, int n, const char* name) {
  if (m.rows() != n || m.cols() != n) throw PlannerError(std::string("marl diffusion: ") + name + " must be N x N");
  for (int i = 0; i < n; ++i) {
    double sum = 0;
    for (int l = 0; l < n; ++l) {
      if (!(m(l, i) >= 0) || std::isinf(m(l, i)))
        throw PlannerError(std::string("marl diffusion: ") + name + " must be non-negative and finite");
      sum += m(l, i);
    }
    if (std::abs(sum - 1) > 1e-12)
      throw PlannerError(std::string("marl diffusion: the columns of ") + name + " must sum to 1");
  }
}

}  // namespace

Eigen::MatrixXd SameTypeWeights(const std::vector<int>& types, const std::vector<bool>& alive) {
  const int n = static_cast<int>(types.size());
  if (!alive.empty() && static_cast<int>(alive.size()) != n)
    throw PlannerError("marl diffusion: one alive flag per agent");
  auto live = [&](int i) { return alive.empty() || alive[i]; };
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    if (!live(i)) {
      m(i, i) = 1;
      continue;
    }
    int count = 0;
    for (int l = 0; l < n; ++l) count += live(l) && types[l] == types[i];
    for (int l = 0; l < n; ++l)
      if (live(l) && types[l] == types[i]) m(l, i) = 1.0 / count;
  }
  return m;
}

DiffusionGq::DiffusionGq(int agents, int basis_size, int options, const GqParams& params) {
  if (agents < 1) throw PlannerError("marl diffusion: at least one agent");
  learners_.assign(agents, GqLearner(basis_size, options, params));
  a_ = c_ = Eigen::MatrixXd::Identity(agents, agents);
}

void DiffusionGq::SetMatrices(const Eigen::MatrixXd& combination_a, const Eigen::MatrixXd& adaptation_c) {
  CheckColumnStochastic(combination_a, agents(), "A");
  CheckColumnStochastic(adaptation_c, agents(), "C");
  a_ = combination_a;
  c_ = adaptation_c;
}

const GqLearner& DiffusionGq::agent(int i) const {
  if (i < 0 || i >= agents()) throw PlannerError("marl diffusion: agent index out of range");
  return learners_[i];
}

GqLearner& DiffusionGq::agent(int i) {
  if (i < 0 || i >= agents()) throw PlannerError("marl diffusion: agent index out of range");
  return learners_[i];
}

void DiffusionGq::Update(const std::vector<std::optional<Experience>>& experiences, long n) {
  const int agents_n = agents();
  if (static_cast<int>(experiences.size()) != agents_n)
    throw PlannerError("marl diffusion: one experience slot per agent");
  const GqParams& p = learners_[0].params();
  const double alpha = StepSize(p, n), beta = p.eta * alpha;
  // Adapt (Algorithm 10, lines 2, 4 and 7), every agent at its own estimates.
  std::vector<Eigen::VectorXd> sigma(agents_n), varsigma(agents_n);
  for (int i = 0; i < agents_n; ++i) {
    const GqLearner& learner = learners_[i];
    Eigen::VectorXd dw = Eigen::VectorXd::Zero(learner.weights().size());
    Eigen::VectorXd dh = Eigen::VectorXd::Zero(learner.corrector().size());
    for (int l = 0; l < agents_n; ++l)
      if (c_(l, i) != 0 && experiences[l]) learner.AccumulateCorrection(*experiences[l], c_(l, i), &dw, &dh);
    sigma[i] = Advance(learner.weights(), alpha, dw);
    varsigma[i] = Advance(learner.corrector(), beta, dh);
  }
  // Combine (lines 5 and 8).
  for (int i = 0; i < agents_n; ++i) {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(sigma[i].size()), h = Eigen::VectorXd::Zero(varsigma[i].size());
    for (int l = 0; l < agents_n; ++l)
      if (a_(l, i) != 0) {
        w = Advance(w, a_(l, i), sigma[l]);
        h = Advance(h, a_(l, i), varsigma[l]);
      }
    learners_[i].set_weights(w);
    learners_[i].set_corrector(h);
  }
}

}  // namespace mrsim::planners::marl
