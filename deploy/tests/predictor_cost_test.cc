#include "vmpc/deploy/predictor_cost.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "vmpc/flow/warp.h"

namespace vmpc::deploy {
namespace {

// Moves every distribution by (dx, dy) pixels per unit of action x, y,
// summed over the steps so far; frames are the last context frame.
class ShiftPredictor : public predictor::Predictor {
 public:
  explicit ShiftPredictor(double px_per_m) : k_(px_per_m) {}
  predictor::PredictorOutput Predict(const predictor::PredictorInput& in) override {
    ++calls;
    max_batch = std::max<int>(max_batch, static_cast<int>(in.actions.size(0)));
    const int64_t B = in.actions.size(0), T = in.actions.size(1), V = in.distributions.size(1),
                  K = in.distributions.size(2), H = in.distributions.size(3), W = in.distributions.size(4);
    const at::Tensor shift = in.actions.narrow(2, 0, 2).cumsum(1) * k_;  // [B, T, 2]
    const at::Tensor d = in.distributions.unsqueeze(1).expand({B, T, V, K, H, W}).reshape({B * T * V, K, H, W});
    const at::Tensor f = (-shift).unsqueeze(2).expand({B, T, V, 2}).reshape({B * T * V, 2, 1, 1}).expand({B * T * V, 2, H, W});
    predictor::PredictorOutput out;
    out.distributions = flow::Warp(d, f).view({B, T, V, K, H, W});
    out.frames = in.context.select(1, 1).unsqueeze(1).expand({B, T, V, 3, H, W});
    out.states = in.state.unsqueeze(1).expand({B, T, 5});
    return out;
  }
  std::vector<std::string> camera_names() const override { return {"front"}; }
  int image_height() const override { return 16; }
  int image_width() const override { return 16; }
  int calls = 0, max_batch = 0;

 private:
  double k_;
};

Estimates OnePoint(Point p, Point goal) {
  Estimates e;
  e.distributions = flow::SplatPoints(torch::tensor({{static_cast<float>(p[0]), static_cast<float>(p[1])}}).view({1, 1, 2}), 16, 16);
  e.goals = torch::tensor({static_cast<float>(goal[0]), static_cast<float>(goal[1])}).view({1, 1, 2});
  e.weights = torch::ones({1, 1});
  e.points = {{p}};
  e.labels = {"est0"};
  return e;
}

TEST(PredictorCost, IsTheWeightedSumOfExpectedDistances) {
  ShiftPredictor model(0);  // nothing moves
  planning::CemOptions cem;
  PredictorCost cost(model, cem, {10, 200});
  cost.Set(torch::zeros({2, 1, 3, 16, 16}), {}, OnePoint({3, 4}, {6, 8}), 0);  // 5 px away
  Eigen::MatrixXd samples = Eigen::MatrixXd::Zero(3, 20);
  Eigen::VectorXd costs(3);
  cost.Evaluate(samples, costs);
  // 14 steps of weight 1 and a final step of weight 10, each 5 px away
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(costs[i], 24 * 5, 1e-3);
}

TEST(PredictorCost, PrefersActionsTowardsTheGoalAndBatchesThePopulation) {
  ShiftPredictor model(20);  // 1 cm = 0.2 px
  planning::CemOptions cem;
  PredictorCost small_batch(model, cem, {10, 64});
  small_batch.Set(torch::zeros({2, 1, 3, 16, 16}), {}, OnePoint({4, 8}, {12, 8}), 0);
  Eigen::MatrixXd samples = Eigen::MatrixXd::Zero(150, 20);
  for (int n = 0; n < 150; ++n)
    for (int m = 0; m < 5; ++m) samples(n, m * 4) = (n - 50) * 0.0002;  // x from -0.01 to 0.0198: stays in the image
  Eigen::VectorXd a(150), b(150);
  small_batch.Evaluate(samples, a);
  EXPECT_EQ(model.calls, 3);  // 64 + 64 + 22
  EXPECT_EQ(model.max_batch, 64);
  EXPECT_EQ(small_batch.timings().samples, 150);
  PredictorCost one_batch(model, cem, {10, 1000});
  one_batch.Set(torch::zeros({2, 1, 3, 16, 16}), {}, OnePoint({4, 8}, {12, 8}), 0);
  one_batch.Evaluate(samples, b);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-3);
  // moving right (towards the goal) costs less than standing still or moving left
  EXPECT_LT(a[149], a[50]);
  EXPECT_LT(a[50], a[0]);
  // one rollout of a plan: the distribution's mean ends 5 macro × 3 × dx × 20 px further right
  Eigen::VectorXd plan = samples.row(100).transpose();  // dx = 0.01
  const auto ro = one_batch.Rollout(plan);
  const at::Tensor grid = flow::PixelGrid(16, 16, torch::kFloat32);
  const double x = (ro.distributions[14][0][0] * grid[0]).sum().item<double>();
  EXPECT_NEAR(x, 4 + 15 * 0.01 * 20, 1e-3);
}

// A plan's promise: the expected distance now and after each predicted step,
// in pixels whatever λ is.
TEST(PredictorCost, PlanDistancesAreThePlansExpectedDistancesPerStep) {
  ShiftPredictor model(20);  // 1 cm = 0.2 px
  planning::CemOptions cem;
  PredictorCost cost(model, cem, {10, 200});
  Estimates e = OnePoint({4, 8}, {12, 8});
  e.weights = torch::full({1, 1}, 2.0);
  cost.Set(torch::zeros({2, 1, 3, 16, 16}), {}, e, 0);
  Eigen::VectorXd plan = Eigen::VectorXd::Zero(20);
  for (int m = 0; m < 5; ++m) plan[m * 4] = 0.01;  // 0.2 px right a step
  const std::vector<double> d = cost.PlanDistances(plan);
  ASSERT_EQ(d.size(), 16u);
  EXPECT_NEAR(d[0], 8, 1e-4);
  EXPECT_NEAR(d[1], 7.8, 1e-4);
  EXPECT_NEAR(d[15], 8 - 15 * 0.2, 1e-4);
}

}  // namespace
}  // namespace vmpc::deploy
