#include "vmpc/deploy/predictor_cost.h"

#include <torch/torch.h>

#include "vmpc/core/clock.h"
#include "vmpc/core/error.h"
#include "vmpc/flow/warp.h"

namespace vmpc::deploy {

PredictorCost::PredictorCost(predictor::Predictor& p, const planning::CemOptions& cem, PredictorCostOptions o)
    : predictor_(p), macro_actions_(cem.macro_actions), repeat_(cem.repeat), action_dim_(cem.action_dim), options_(o) {
  VMPC_CHECK(action_dim_ == 4, "planning: the predictor takes 4-D actions (dx, dy, dz, dyaw), cem.action_dim is ",
             action_dim_);
  VMPC_CHECK(o.batch > 0, "cost.batch must be > 0, got ", o.batch);
  VMPC_CHECK(o.final_step_weight >= 0, "cost.final_step_weight must be >= 0, got ", o.final_step_weight);
  const int T = horizon();
  actions_ = torch::zeros({o.batch, T, 4});
  step_weights_ = torch::ones({T});
  step_weights_[T - 1] = o.final_step_weight;
}

void PredictorCost::Set(const at::Tensor& context, const robot::State& state, const Estimates& e, std::uint64_t seed) {
  VMPC_CHECK(context.dim() == 5 && context.size(0) == 2, "planning: context must be [2, V, 3, H, W]");
  context_ = context.to(torch::kFloat32).unsqueeze(0);  // [1, 2, V, 3, H, W]
  std::vector<float> s(state.begin(), state.end());
  state_ = torch::tensor(s).unsqueeze(0);
  distributions_ = e.distributions.to(torch::kFloat32).unsqueeze(0);  // [1, V, K, H, W]
  goals_ = e.goals.to(torch::kFloat32);                                 // [V, K, 2]
  weights_ = e.weights.to(torch::kFloat32);                             // [V, K]
  // λ_vk ‖p − g_vk‖ for every pixel p, once per replan: the cost of a rollout
  // is then one product of its distributions with this map
  const int64_t V = goals_.size(0), K = goals_.size(1), H = distributions_.size(3), W = distributions_.size(4);
  const at::Tensor grid = flow::PixelGrid(H, W, goals_.options());  // [2, H, W]
  const at::Tensor dx = grid[0].view({1, 1, H, W}) - goals_.select(2, 0).view({V, K, 1, 1});
  const at::Tensor dy = grid[1].view({1, 1, H, W}) - goals_.select(2, 1).view({V, K, 1, 1});
  weighted_distance_ = ((dx * dx + dy * dy).sqrt() * weights_.view({V, K, 1, 1})).reshape({V * K * H * W});
  seed_ = seed;
}

void PredictorCost::FillActions(const Eigen::Ref<const Eigen::MatrixXd>& samples, int first, int count) {
  auto a = actions_.accessor<float, 3>();
  const int T = horizon();
  for (int n = 0; n < count; ++n)
    for (int t = 0; t < T; ++t)
      for (int k = 0; k < 4; ++k) a[n][t][k] = static_cast<float>(samples(first + n, (t / repeat_) * 4 + k));
}

void PredictorCost::Evaluate(const Eigen::Ref<const Eigen::MatrixXd>& samples, Eigen::Ref<Eigen::VectorXd> costs) {
  VMPC_CHECK(context_.defined(), "planning: PredictorCost::Set must be called before planning");
  VMPC_CHECK(samples.cols() == macro_actions_ * 4, "planning: samples have ", samples.cols(), " columns, expected ",
             macro_actions_ * 4);
  torch::NoGradGuard no_grad;
  const int N = static_cast<int>(samples.rows()), T = horizon();
  const int64_t V = goals_.size(0), K = goals_.size(1), H = distributions_.size(3), W = distributions_.size(4);
  for (int first = 0; first < N; first += options_.batch) {
    const int b = std::min(options_.batch, N - first);
    FillActions(samples, first, b);
    predictor::PredictorInput in;
    in.context = context_.expand({b, -1, -1, -1, -1, -1});
    in.state = state_.expand({b, -1});
    in.actions = actions_.narrow(0, 0, b);
    in.distributions = distributions_.expand({b, -1, -1, -1, -1});
    in.seed = seed_;
    in.want_frames = false;  // the cost reads distributions only
    auto t0 = SteadyClock::now();
    const predictor::PredictorOutput out = predictor_.Predict(in);
    timings_.predict += SecondsSince(t0);
    t0 = SteadyClock::now();
    // [b, T, V, K, H, W]: Σ_vk λ_vk E[‖p − g_vk‖] per step = P · (λ ‖p − g‖), then the step weights
    const at::Tensor P = out.distributions.to(torch::kCPU, torch::kFloat32).reshape({b * T, V * K * H * W});
    const at::Tensor c = P.mv(weighted_distance_).view({b, T}).mul(step_weights_.view({1, T})).sum(1);
    const at::Tensor cd = c.to(torch::kFloat64).contiguous();
    const double* cp = cd.data_ptr<double>();
    for (int n = 0; n < b; ++n) costs(first + n) = cp[n];
    timings_.cost += SecondsSince(t0);
  }
  timings_.samples += N;
}

predictor::PredictorOutput PredictorCost::PredictOne(const Eigen::VectorXd& macro, bool want_frames) {
  VMPC_CHECK(context_.defined(), "planning: PredictorCost::Set must be called before a rollout");
  torch::NoGradGuard no_grad;
  Eigen::MatrixXd one = macro.transpose();
  FillActions(one, 0, 1);
  predictor::PredictorInput in;
  in.context = context_;
  in.state = state_;
  in.actions = actions_.narrow(0, 0, 1).clone();
  in.distributions = distributions_;
  in.seed = seed_;
  in.want_frames = want_frames;
  return predictor_.Predict(in);
}

predictor::PredictorOutput PredictorCost::Rollout(const Eigen::VectorXd& macro) {
  predictor::PredictorOutput out = PredictOne(macro, true);
  out.frames = out.frames[0];
  if (out.distributions.defined()) out.distributions = out.distributions[0];
  out.states = out.states[0];
  return out;
}

std::vector<double> PredictorCost::PlanDistances(const Eigen::VectorXd& macro) {
  const predictor::PredictorOutput out = PredictOne(macro, false);
  const int64_t T = horizon(), n = weighted_distance_.numel();
  // [1 + T, V·K·H·W]: now, then the predicted steps
  const at::Tensor P =
      torch::cat({distributions_.reshape({1, n}), out.distributions.to(torch::kCPU, torch::kFloat32).reshape({T, n})});
  const double lambda = weights_.sum().item<double>();
  const at::Tensor d = (P.mv(weighted_distance_) / (lambda > 0 ? lambda : 1.0)).to(torch::kFloat64).contiguous();
  return std::vector<double>(d.data_ptr<double>(), d.data_ptr<double>() + d.numel());
}

}  // namespace vmpc::deploy
