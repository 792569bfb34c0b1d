#pragma once
/// The planning cost of docs/design.md section 6, steps 4 and 5: every CEM sample's
/// actions are rolled out by the predictor, which moves the estimates'
/// distributions; c = Σ_j λ_j Σ_τ w_τ Σ_p P_τ(p) ‖p − d_g‖₂ with w_τ = 1 and
/// the final step weighted more (10, the authors' code).  The population is
/// predicted in batches of `batch` samples; the context is broadcast over the
/// batch without copying; the action buffer is sized once.
///
///   PredictorCost cost(predictor, cem.options(), {});
///   cost.Set(context, obs.state, estimator->Estimate(obs), seed);
///   auto plan = cem.Plan(cost);
#include <ATen/core/Tensor.h>
#include <Eigen/Dense>

#include <cstdint>
#include <vector>

#include "vmpc/deploy/estimators.h"
#include "vmpc/planning/cem.h"
#include "vmpc/predictor/predictor.h"

namespace vmpc::deploy {

struct PredictorCostOptions {
  double final_step_weight = 10;
  int batch = 200;  ///< samples per predictor call
};

/// The config's keys, once (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, PredictorCostOptions& o) {
  v("cost.final_step_weight", o.final_step_weight);
  v("cost.batch", o.batch);
}

/// Where planning time goes (seconds, accumulated until Clear).
struct CostTimings {
  double predict = 0;  ///< inside the predictor
  double cost = 0;     ///< expected distances and sums
  int samples = 0;
  void Clear() { *this = CostTimings{}; }
};

class PredictorCost : public planning::CostFunction {
 public:
  /// `predictor` is not owned.  @throws vmpc::Error on a bad option.
  PredictorCost(predictor::Predictor& predictor, const planning::CemOptions& cem, PredictorCostOptions options = {});

  /// The current real step: context [2, V, 3, H, W] (I_{t−1}, I_t; at t = 0
  /// I_0 twice), the state, the estimates, the seed of the latent samples.
  void Set(const at::Tensor& context, const robot::State& state, const Estimates& estimates, std::uint64_t seed);

  void Evaluate(const Eigen::Ref<const Eigen::MatrixXd>& samples, Eigen::Ref<Eigen::VectorXd> costs) override;

  /// One rollout of a macro-action plan (for pictures and logs).
  predictor::PredictorOutput Rollout(const Eigen::VectorXd& macro);

  /// What a plan promises: the λ-weighted expected distance to the goals, px
  /// (Σ_vk λ_vk E‖p − g_vk‖ / Σ_vk λ_vk), of the current distributions (entry 0)
  /// and of the plan's predicted steps 1..T (entries 1..T).
  std::vector<double> PlanDistances(const Eigen::VectorXd& macro);

  CostTimings& timings() { return timings_; }
  int horizon() const { return macro_actions_ * repeat_; }

 private:
  void FillActions(const Eigen::Ref<const Eigen::MatrixXd>& samples, int first, int count);
  /// One plan through the predictor, batch 1.
  predictor::PredictorOutput PredictOne(const Eigen::VectorXd& macro, bool want_frames);

  predictor::Predictor& predictor_;
  int macro_actions_, repeat_, action_dim_;
  PredictorCostOptions options_;
  at::Tensor context_, state_, distributions_, goals_, weights_, step_weights_;
  at::Tensor weighted_distance_;  // [V·K·H·W]: λ_vk ‖p − g_vk‖, from Set
  at::Tensor actions_;  // [batch, T, 4], reused
  std::uint64_t seed_ = 0;
  CostTimings timings_;
};

}  // namespace vmpc::deploy
