#include "lstm_gates.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "flow_step.h"

namespace vmpc::predictor {
namespace {

// ATen's chain: the layer norm over each sample's gates, then the cell update.
std::pair<torch::Tensor, torch::Tensor> Chain(const torch::Tensor& g, const torch::Tensor& c, const torch::Tensor& gamma,
                                              const torch::Tensor& beta) {
  auto n = torch::group_norm(g, 1, gamma, beta, 1e-5).chunk(4, 1);
  auto cn = torch::sigmoid(n[1] + 1.0) * c + torch::sigmoid(n[0]) * torch::tanh(n[3]);
  return {torch::sigmoid(n[2]) * torch::tanh(cn), cn};
}

TEST(LstmGates, TheFusedPassGivesTheChainsNumbers) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the fused kernels";
  torch::manual_seed(5);
  const int64_t hidden = 16;
  const auto cl = torch::MemoryFormat::ChannelsLast;
  const auto g = (torch::randn({3, 4 * hidden, 6, 8}) * 3 + 1).contiguous(cl), c = torch::randn({3, hidden, 6, 8});
  const auto gamma = torch::rand({4 * hidden}) + 0.5, beta = torch::randn({4 * hidden}) * 0.3;
  const auto [h0, c0] = Chain(g, c, gamma, beta);
  const auto fused = detail::FusedLstmGates(g, &c, &gamma, &beta, 1e-5, hidden);
  ASSERT_TRUE(fused.has_value());
  EXPECT_LT((fused->first - h0).abs().max().item<double>(), 1e-5);
  EXPECT_LT((fused->second - c0).abs().max().item<double>(), 1e-5);
  EXPECT_TRUE(fused->first.is_contiguous(cl) && fused->second.is_contiguous(cl));
  // the zero state, without layer norm: c' = σ(i)·tanh(u), h' = σ(o)·tanh(c')
  const auto raw = g.chunk(4, 1);
  const auto c1 = torch::sigmoid(raw[0]) * torch::tanh(raw[3]), h1 = torch::sigmoid(raw[2]) * torch::tanh(c1);
  const auto bare = detail::FusedLstmGates(g, nullptr, nullptr, nullptr, 0, hidden);
  ASSERT_TRUE(bare.has_value());
  EXPECT_LT((bare->first - h1).abs().max().item<double>(), 1e-5);
  EXPECT_LT((bare->second - c1).abs().max().item<double>(), 1e-5);
}

// Where it applies: channels-last gates, hidden a multiple of 8, no gradient wanted.
TEST(LstmGates, AppliesWhereNoGradientIsWantedToChannelsLastGates) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the fused kernels";
  const auto cl = torch::MemoryFormat::ChannelsLast;
  for (const int64_t hidden : {8, 4}) {
    const auto gates = torch::randn({2, 4 * hidden, 3, 8});
    EXPECT_EQ(detail::FusedLstmGates(gates.contiguous(cl), nullptr, nullptr, nullptr, 0, hidden).has_value(),
              hidden % 8 == 0) << hidden;
    EXPECT_FALSE(detail::FusedLstmGates(gates, nullptr, nullptr, nullptr, 0, hidden).has_value()) << "plain layout";
    // parameters (γ, β) require a gradient: only grad mode would compute it
    const auto gamma = torch::ones({4 * hidden}).requires_grad_(), beta = torch::zeros({4 * hidden}).requires_grad_();
    {
      torch::NoGradGuard off;
      EXPECT_EQ(detail::FusedLstmGates(gates.contiguous(cl), nullptr, &gamma, &beta, 1e-5, hidden).has_value(),
                hidden % 8 == 0) << hidden;
    }
    EXPECT_FALSE(detail::FusedLstmGates(gates.contiguous(cl), nullptr, &gamma, &beta, 1e-5, hidden).has_value());
    EXPECT_FALSE(detail::FusedLstmGates(gates.contiguous(cl).requires_grad_(), nullptr, nullptr, nullptr, 0, hidden)
                     .has_value());
    const auto wrong_cell = torch::zeros({2, hidden + 1, 3, 8});
    EXPECT_FALSE(detail::FusedLstmGates(gates.contiguous(cl), &wrong_cell, nullptr, nullptr, 0, hidden).has_value());
  }
}

}  // namespace
}  // namespace vmpc::predictor
