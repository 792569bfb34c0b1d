#include "vmpc/planning/cem.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "vmpc/core/error.h"

namespace vmpc::planning {

void ValidateCemOptions(const CemOptions& c) {
  VMPC_CHECK(c.macro_actions >= 1 && c.action_dim >= 1 && c.repeat >= 1,
             "cem: macro_actions, action_dim and repeat must be >= 1");
  VMPC_CHECK(!c.samples.empty(), "cem.samples must list at least one iteration's sample count");
  const int elites_min = static_cast<int>(std::ceil(c.elite_fraction * *std::min_element(c.samples.begin(), c.samples.end())));
  VMPC_CHECK(c.elite_fraction > 0 && c.elite_fraction <= 1 && elites_min >= 2, "cem.elite_fraction ", c.elite_fraction,
             " leaves fewer than 2 elites in an iteration; raise it or the sample counts");
  const auto dims = static_cast<size_t>(c.action_dim);
  VMPC_CHECK(c.initial_std.size() == dims && c.action_low.size() == dims && c.action_high.size() == dims,
             "cem: initial_std, action_low and action_high need ", c.action_dim, " values each");
  for (size_t k = 0; k < dims; ++k) {
    VMPC_CHECK(c.initial_std[k] > 0, "cem.initial_std must be > 0, got ", c.initial_std[k]);
    VMPC_CHECK(c.action_low[k] < c.action_high[k], "cem: action_low[", k, "] must be below action_high[", k, "]");
  }
  VMPC_CHECK(c.ridge >= 0 && c.warm_start_std_scale > 0, "cem: ridge must be >= 0 and warm_start_std_scale > 0");
}

CemPlanner::CemPlanner(CemOptions o) : options_(std::move(o)), rng_(options_.seed) {
  const CemOptions& c = options_;
  ValidateCemOptions(c);
  dim_ = c.macro_actions * c.action_dim;
  low_.resize(dim_);
  high_.resize(dim_);
  for (int i = 0; i < dim_; ++i) {
    low_[i] = c.action_low[i % c.action_dim];
    high_[i] = c.action_high[i % c.action_dim];
  }
  const int max_n = *std::max_element(c.samples.begin(), c.samples.end());
  samples_.resize(max_n, dim_);
  costs_.resize(max_n);
  order_.resize(max_n);
  Reset();
}

Eigen::VectorXd CemPlanner::InitialStd() const {
  Eigen::VectorXd s(dim_);
  for (int i = 0; i < dim_; ++i) s[i] = options_.initial_std[i % options_.action_dim];
  return s;
}

void CemPlanner::Reset() {
  mean_ = Eigen::VectorXd::Zero(dim_);
  std_ = InitialStd();
  cov_ = std_.array().square().matrix().asDiagonal();
}

Eigen::VectorXd CemPlanner::stddev() const {
  return options_.full_covariance ? Eigen::VectorXd(cov_.diagonal().array().sqrt()) : std_;
}

void CemPlanner::Sample(int n) {
  if (options_.full_covariance) {
    Eigen::LLT<Eigen::MatrixXd> llt(cov_ + options_.ridge * Eigen::MatrixXd::Identity(dim_, dim_));
    chol_ = llt.matrixL();
  }
  Eigen::VectorXd z(dim_);
  for (int r = 0; r < n; ++r) {
    for (int attempt = 0;; ++attempt) {
      for (int i = 0; i < dim_; ++i) z[i] = rng_.Normal();
      Eigen::VectorXd x = options_.full_covariance ? Eigen::VectorXd(mean_ + chol_ * z)
                                                   : Eigen::VectorXd(mean_.array() + std_.array() * z.array());
      const bool inside = ((x.array() >= low_.array()) && (x.array() <= high_.array())).all();
      if (inside || !options_.redraw_out_of_bounds || attempt >= 10) {
        samples_.row(r) = x.cwiseMax(low_).cwiseMin(high_).transpose();
        break;
      }
    }
  }
}

void CemPlanner::Refit(int n) {
  const int elites = std::max(2, static_cast<int>(std::ceil(options_.elite_fraction * n)));
  std::iota(order_.begin(), order_.begin() + n, 0);
  std::partial_sort(order_.begin(), order_.begin() + elites, order_.begin() + n,
                    [&](int a, int b) { return costs_[a] < costs_[b]; });
  Eigen::VectorXd m = Eigen::VectorXd::Zero(dim_);
  for (int e = 0; e < elites; ++e) m += samples_.row(order_[e]).transpose();
  m /= elites;
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(dim_, dim_);
  Eigen::VectorXd var = Eigen::VectorXd::Zero(dim_);
  for (int e = 0; e < elites; ++e) {
    const Eigen::VectorXd d = samples_.row(order_[e]).transpose() - m;
    if (options_.full_covariance)
      c += d * d.transpose();
    else
      var += d.array().square().matrix();
  }
  mean_ = m;
  if (options_.full_covariance)
    cov_ = c / elites;
  else
    std_ = (var / elites).array().sqrt().max(1e-6);
}

CemResult CemPlanner::Plan(CostFunction& cost) {
  CemResult result;
  result.best_cost = std::numeric_limits<double>::infinity();
  for (int n : options_.samples) {
    Sample(n);
    cost.Evaluate(samples_.topRows(n), costs_.head(n));
    int best = 0;
    for (int r = 1; r < n; ++r)
      if (costs_[r] < costs_[best]) best = r;
    VMPC_CHECK(std::isfinite(costs_[best]), "cem: the cost returned no finite value");
    if (costs_[best] < result.best_cost) {
      result.best_cost = costs_[best];
      result.best = samples_.row(best).transpose();
    }
    result.iteration_best.push_back(costs_[best]);
    Refit(n);
  }
  return result;
}

namespace {
// scale all but the last macro-action's std; the last gets the initial std
void WarmStd(Eigen::VectorXd& s, const Eigen::VectorXd& initial, int action_dim, double scale) {
  const int D = static_cast<int>(s.size());
  s.head(D - action_dim) *= scale;
  s.tail(action_dim) = initial.tail(action_dim);
}
}  // namespace

void CemPlanner::ShiftWarmStart() {
  const int a = options_.action_dim;
  Eigen::VectorXd m = Eigen::VectorXd::Zero(dim_);
  m.head(dim_ - a) = mean_.tail(dim_ - a);
  Eigen::VectorXd s = stddev();
  Eigen::VectorXd shifted(dim_);
  shifted.head(dim_ - a) = s.tail(dim_ - a);
  shifted.tail(a).setZero();
  WarmStd(shifted, InitialStd(), a, options_.warm_start_std_scale);
  mean_ = m;
  std_ = shifted;
  cov_ = std_.array().square().matrix().asDiagonal();
}

Eigen::MatrixXd CemPlanner::Expand(const Eigen::VectorXd& macro) const {
  const int a = options_.action_dim, r = options_.repeat;
  Eigen::MatrixXd steps(options_.macro_actions * r, a);
  for (int m = 0; m < options_.macro_actions; ++m)
    for (int k = 0; k < r; ++k) steps.row(m * r + k) = macro.segment(m * a, a).transpose();
  return steps;
}

void CemPlanner::ShiftWarmStartByStep() {
  const int a = options_.action_dim, r = options_.repeat, T = options_.macro_actions * r;
  const Eigen::MatrixXd steps = Expand(mean_);
  Eigen::MatrixXd shifted = Eigen::MatrixXd::Zero(T, a);
  shifted.topRows(T - 1) = steps.bottomRows(T - 1);  // shift by one step, pad with a zero step
  Eigen::VectorXd m(dim_);
  for (int k = 0; k < options_.macro_actions; ++k) m.segment(k * a, a) = shifted.middleRows(k * r, r).colwise().mean().transpose();
  Eigen::VectorXd s = stddev();
  WarmStd(s, InitialStd(), a, options_.warm_start_std_scale);
  mean_ = m;
  std_ = s;
  cov_ = std_.array().square().matrix().asDiagonal();
}

}  // namespace vmpc::planning
