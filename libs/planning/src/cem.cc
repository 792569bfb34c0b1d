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
  const bool bounds = !c.action_low.empty() || !c.action_high.empty();  // unset in a config: the robot's come later
  VMPC_CHECK(c.initial_std.size() == dims && (!bounds || (c.action_low.size() == dims && c.action_high.size() == dims)),
             "cem: initial_std, action_low and action_high need ", c.action_dim, " values each");
  for (size_t k = 0; k < dims; ++k) {
    VMPC_CHECK(c.initial_std[k] > 0, "cem.initial_std must be > 0, got ", c.initial_std[k]);
    VMPC_CHECK(!bounds || c.action_low[k] < c.action_high[k], "cem: action_low[", k, "] must be below action_high[", k,
               "]");
  }
  VMPC_CHECK(c.ridge >= 0 && c.warm_start_std_scale > 0, "cem: ridge must be >= 0 and warm_start_std_scale > 0");
  VMPC_CHECK(std::isfinite(c.noise_beta) && c.noise_beta >= 0 && c.noise_beta <= 4, "cem.noise_beta must be in [0, 4] "
             "(0 = white noise; iCEM uses 2 to 3), got ", c.noise_beta);
  VMPC_CHECK(c.noise_beta == 0 || !c.full_covariance, "cem.noise_beta > 0 samples a diagonal Gaussian: set "
             "cem.full_covariance = false");
  VMPC_CHECK(std::isfinite(c.keep_elites) && c.keep_elites >= 0 && c.keep_elites <= 1,
             "cem.keep_elites must be in [0, 1] (a fraction of the elites), got ", c.keep_elites);
  const int elites = std::max(2, static_cast<int>(std::ceil(c.elite_fraction * *std::max_element(c.samples.begin(), c.samples.end()))));
  const int kept = static_cast<int>(std::ceil(c.keep_elites * elites)) + (c.sample_mean ? 1 : 0);
  VMPC_CHECK(kept < *std::min_element(c.samples.begin(), c.samples.end()), "cem: ", kept, " kept elites",
             c.sample_mean ? " and the mean" : "", " leave no new sample in an iteration of ",
             *std::min_element(c.samples.begin(), c.samples.end()), "; lower cem.keep_elites or raise cem.samples");
}

Eigen::MatrixXd ColoredNoise(int n, int T, double beta, Rng& rng) {
  Eigen::MatrixXd out(n, T);
  if (beta == 0) {
    for (int r = 0; r < n; ++r)
      for (int t = 0; t < T; ++t) out(r, t) = rng.Normal();
    return out;
  }
  // random Fourier coefficients scaled by f^(-β/2) at the frequencies k/T,
  // k = 0..T/2 (the lowest, 0, held at 1/T), then the inverse real DFT
  const int K = T / 2 + 1;
  Eigen::VectorXd scale(K);
  for (int k = 0; k < K; ++k) scale[k] = std::pow(std::max(k, 1) / static_cast<double>(T), -beta / 2);
  // the standard deviation of each output, to normalise to unit variance:
  // the zero frequency (and Nyquist's for even T) counts 2 s², the others 4 s²
  double var = 2 * scale[0] * scale[0];
  for (int k = 1; k < K; ++k) var += (T % 2 == 0 && k == K - 1 ? 2 : 4) * scale[k] * scale[k];
  const double sigma = std::sqrt(var) / T;
  const double pi = std::acos(-1.0);
  Eigen::VectorXd re(K), im(K);
  for (int r = 0; r < n; ++r) {
    for (int k = 0; k < K; ++k) {
      re[k] = rng.Normal() * scale[k];
      im[k] = rng.Normal() * scale[k];
    }
    im[0] = 0;  // real signal: the zero frequency (and Nyquist for even T) is real
    re[0] *= std::sqrt(2.0);
    if (T % 2 == 0) {
      im[K - 1] = 0;
      re[K - 1] *= std::sqrt(2.0);
    }
    for (int t = 0; t < T; ++t) {
      double y = re[0];
      for (int k = 1; k < K; ++k) {
        const double a = 2 * pi * k * t / T, c = (T % 2 == 0 && k == K - 1) ? 1.0 : 2.0;
        y += c * (re[k] * std::cos(a) - im[k] * std::sin(a));
      }
      out(r, t) = y / T / sigma;
    }
  }
  return out;
}

CemPlanner::CemPlanner(CemOptions o) : options_(std::move(o)), rng_(options_.seed) {
  const CemOptions& c = options_;
  VMPC_CHECK(!c.action_low.empty() && !c.action_high.empty(), "cem: action_low and action_high are not set: give "
             "the planner the robot's action space (robot.workspace().action_low and action_high)");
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
  kept_.resize(0, dim_);
  mean_ = Eigen::VectorXd::Zero(dim_);
  std_ = InitialStd();
  cov_ = std_.array().square().matrix().asDiagonal();
}

Eigen::VectorXd CemPlanner::stddev() const {
  return options_.full_covariance ? Eigen::VectorXd(cov_.diagonal().array().sqrt()) : std_;
}

void CemPlanner::Sample(int n, bool last) {
  if (options_.full_covariance) {
    Eigen::LLT<Eigen::MatrixXd> llt(cov_ + options_.ridge * Eigen::MatrixXd::Identity(dim_, dim_));
    chol_ = llt.matrixL();
  }
  // first the elites kept from the last iteration (or replan) and the mean,
  // each scored afresh with the rest
  int first = 0;
  for (; first < kept_.rows(); ++first) samples_.row(first) = kept_.row(first);
  if (options_.sample_mean && last) samples_.row(first++) = mean_.cwiseMax(low_).cwiseMin(high_).transpose();
  if (options_.noise_beta > 0) {
    // per action dimension, noise correlated over the macro-actions
    const int a = options_.action_dim, T = options_.macro_actions;
    for (int k = 0; k < a; ++k) {
      const Eigen::MatrixXd z = ColoredNoise(n - first, T, options_.noise_beta, rng_);
      for (int r = first; r < n; ++r)
        for (int t = 0; t < T; ++t) {
          const int i = t * a + k;
          samples_(r, i) = std::clamp(mean_[i] + std_[i] * z(r - first, t), low_[i], high_[i]);
        }
    }
    return;
  }
  Eigen::VectorXd z(dim_);
  for (int r = first; r < n; ++r) {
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
  const int keep = static_cast<int>(std::ceil(options_.keep_elites * elites));
  kept_.resize(keep, dim_);
  for (int e = 0; e < keep; ++e) kept_.row(e) = samples_.row(order_[e]);
}

CemResult CemPlanner::Plan(CostFunction& cost) {
  CemResult result;
  result.best_cost = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < options_.samples.size(); ++i) {
    const int n = options_.samples[i];
    Sample(n, i + 1 == options_.samples.size());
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
  if (options_.reset_std) shifted = InitialStd();
  mean_ = m;
  std_ = shifted;
  cov_ = std_.array().square().matrix().asDiagonal();
  // the kept elites shifted alike, the new last macro-action the mean's (0)
  for (int e = 0; e < kept_.rows(); ++e) {
    const Eigen::RowVectorXd row = kept_.row(e);
    kept_.row(e).head(dim_ - a) = row.tail(dim_ - a);
    kept_.row(e).tail(a).setZero();
  }
}

Eigen::MatrixXd CemPlanner::Expand(const Eigen::VectorXd& macro) const {
  const int a = options_.action_dim, r = options_.repeat;
  Eigen::MatrixXd steps(options_.macro_actions * r, a);
  for (int m = 0; m < options_.macro_actions; ++m)
    for (int k = 0; k < r; ++k) steps.row(m * r + k) = macro.segment(m * a, a).transpose();
  return steps;
}

Eigen::VectorXd CemPlanner::ShiftByStep(const Eigen::VectorXd& macro) const {
  const int a = options_.action_dim, r = options_.repeat, T = options_.macro_actions * r;
  const Eigen::MatrixXd steps = Expand(macro);
  Eigen::MatrixXd shifted = Eigen::MatrixXd::Zero(T, a);
  shifted.topRows(T - 1) = steps.bottomRows(T - 1);  // shift by one step, pad with a zero step
  Eigen::VectorXd m(dim_);
  for (int k = 0; k < options_.macro_actions; ++k) m.segment(k * a, a) = shifted.middleRows(k * r, r).colwise().mean().transpose();
  return m;
}

void CemPlanner::ShiftWarmStartByStep() {
  Eigen::VectorXd s = stddev();
  WarmStd(s, InitialStd(), options_.action_dim, options_.warm_start_std_scale);
  if (options_.reset_std) s = InitialStd();
  mean_ = ShiftByStep(mean_);
  std_ = s;
  cov_ = std_.array().square().matrix().asDiagonal();
  for (int e = 0; e < kept_.rows(); ++e) kept_.row(e) = ShiftByStep(kept_.row(e).transpose()).transpose();
}

}  // namespace vmpc::planning
