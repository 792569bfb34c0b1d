#pragma once
/// The cross-entropy method over macro-action sequences (docs/design.md section 7,
/// the paper's appendix): 5 macro-actions × 4-D actions = 20 variables, a
/// Gaussian over them (diagonal covariance by default; full with a ridge),
/// 3 iterations of 400 then 200 samples, refit to the best 5 %, samples
/// outside the action bounds clipped or re-drawn.  The cost is an interface,
/// so CEM is testable on toy costs.  Buffers are sized once, for the largest
/// sample count, and reused across iterations and replans.
///
///   CemPlanner cem(CemOptions{});            // defaults: the paper's numbers
///   auto plan = cem.Plan(cost);              // best macro-action sequence
///   cem.ShiftWarmStart();                    // before the next replan
#include <Eigen/Dense>

#include <cstdint>
#include <string>
#include <vector>

#include "vmpc/core/random.h"

namespace vmpc::planning {

/// Scores a population of action sequences: samples [N, D] -> costs [N].
class CostFunction {
 public:
  virtual ~CostFunction() = default;
  virtual void Evaluate(const Eigen::Ref<const Eigen::MatrixXd>& samples, Eigen::Ref<Eigen::VectorXd> costs) = 0;
};

struct CemOptions {
  int macro_actions = 5;  ///< horizon 15 = 5 macro-actions × repeat 3
  int action_dim = 4;
  int repeat = 3;
  std::vector<int> samples = {400, 200, 200};  ///< per iteration
  double elite_fraction = 0.05;
  bool full_covariance = false;
  double ridge = 1e-4;  ///< added to the full covariance's diagonal
  /// Initial standard deviation per action dimension (repeated over macro-actions).
  std::vector<double> initial_std = {0.035, 0.035, 0.08, 0.17453292519943295};
  /// Bounds of the sampled actions, action_dim values each: the robot's
  /// action space, whose one source is its `workspace()` (a deploy episode
  /// copies them in).  Not config keys; empty until set.
  std::vector<double> action_low, action_high;
  bool redraw_out_of_bounds = false;  ///< false: clip; true: re-draw (up to 10 times, then clip)
  double warm_start_std_scale = 0.2;  ///< all but the last macro-action (code)
  // iCEM's refinements (Pinneri et al. 2020; docs/design.md, "The planner"),
  // each off by default. Its shrinking population is the `samples` list
  // (e.g. [200, 160, 128] for a decay of 1.25).
  /// Exponent β of the sampling noise's power spectrum over the macro-action
  /// axis (per action dimension, 1/f^β; clipped to the bounds, never
  /// re-drawn); 0 = white noise, as CEM.
  double noise_beta = 0;
  /// Fraction of an iteration's elites put into the next iteration's
  /// population, and (shifted with the warm start) into the first iteration
  /// of the next replan; every one re-scored there. 0 = none.
  double keep_elites = 0;
  /// The distribution's mean (clipped) is one sample of the last iteration.
  bool sample_mean = false;
  /// A warm start puts every macro-action's standard deviation back at the
  /// initial one (iCEM) instead of scaling the refit one by warm_start_std_scale.
  bool reset_std = false;
  std::uint64_t seed = 0;
};

/// The config's keys, once (vmpc/config/fields.h).  Not keys: the action
/// bounds (the robot's workspace) and the seed (the episode's).
template <class V>
void VisitFields(V& v, CemOptions& o) {
  v("cem.macro_actions", o.macro_actions);
  v("cem.repeat", o.repeat);
  v("cem.samples", o.samples);
  v("cem.elite_fraction", o.elite_fraction);
  v("cem.full_covariance", o.full_covariance);
  v("cem.ridge", o.ridge);
  v("cem.initial_std", o.initial_std);
  v("cem.redraw_out_of_bounds", o.redraw_out_of_bounds);
  v("cem.warm_start_std_scale", o.warm_start_std_scale);
  v("cem.noise_beta", o.noise_beta);
  v("cem.keep_elites", o.keep_elites);
  v("cem.sample_mean", o.sample_mean);
  v("cem.reset_std", o.reset_std);
}

/// n sequences of T steps of Gaussian noise with a 1/f^β power spectrum
/// (the method of Timmer & König 1995, as iCEM samples), unit variance in
/// expectation, rows = sequences; β = 0 is white noise.
Eigen::MatrixXd ColoredNoise(int n, int T, double beta, Rng& rng);

/// @throws vmpc::Error naming the option that is out of range (the action
/// bounds only where set: a config's options get the robot's later).
void ValidateCemOptions(const CemOptions& options);

struct CemResult {
  Eigen::VectorXd best;  ///< [D] the best sample seen (macro-actions, row-major)
  double best_cost = 0;
  std::vector<double> iteration_best;  ///< best cost per iteration
};

class CemPlanner {
 public:
  /// @throws vmpc::Error naming the option.
  explicit CemPlanner(CemOptions options);

  /// Runs the iterations from the current distribution (warm or reset).
  CemResult Plan(CostFunction& cost);
  /// Back to mean 0 and the initial standard deviation.
  void Reset();
  /// Replanning every macro-action: shift the mean by one macro-action, mean
  /// 0 at the new last one; the std of all but the last scaled by
  /// warm_start_std_scale, the last at the initial std (all of it initial
  /// with reset_std).
  void ShiftWarmStart();
  /// Replanning every real step: the mean expanded to per-step actions,
  /// shifted by one step, padded with a zero step, re-grouped into blocks of
  /// `repeat` by averaging; std as in ShiftWarmStart.
  void ShiftWarmStartByStep();

  int dimension() const { return dim_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  /// Per-variable standard deviation (the diagonal for full covariance).
  Eigen::VectorXd stddev() const;
  const CemOptions& options() const { return options_; }
  /// Expands macro-actions [D] to per-step actions [macro_actions·repeat, action_dim].
  Eigen::MatrixXd Expand(const Eigen::VectorXd& macro) const;
  /// The elites that the next Plan puts into its first population (keep_elites).
  const Eigen::MatrixXd& kept_elites() const { return kept_; }

 private:
  void Sample(int n, bool last);
  void Refit(int n);
  Eigen::VectorXd InitialStd() const;
  /// Macro-actions shifted by one real step: expanded, shifted, padded with a
  /// zero step, re-grouped into blocks of `repeat` by averaging.
  Eigen::VectorXd ShiftByStep(const Eigen::VectorXd& macro) const;

  CemOptions options_;
  int dim_ = 0;
  Rng rng_;
  Eigen::VectorXd mean_, std_, low_, high_;
  Eigen::MatrixXd cov_, chol_;
  // reused buffers, sized for the largest population
  Eigen::MatrixXd samples_;
  Eigen::VectorXd costs_;
  std::vector<int> order_;
  Eigen::MatrixXd kept_;  ///< elites carried into the next population (rows)
};

}  // namespace vmpc::planning
