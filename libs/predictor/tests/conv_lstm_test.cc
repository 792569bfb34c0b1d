#include "vmpc/predictor/conv_lstm.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "flow_step.h"

namespace vmpc::predictor {
namespace {

TEST(ConvLstm, ShapesAndABoundedState) {
  torch::manual_seed(0);
  ConvLstmCell cell(ConvLstmCellOptions(3, 8).kernel_size(3));
  auto x = torch::randn({2, 3, 6, 8}) * 10;
  auto [h, c] = cell->forward(x, std::nullopt);
  EXPECT_EQ(h.sizes(), (std::vector<int64_t>{2, 8, 6, 8}));
  EXPECT_EQ(c.sizes(), h.sizes());
  EXPECT_LT(h.abs().max().item<float>(), 1.0f);  // o · tanh(c)
  // the state carries over: a second step from (h, c) differs from one from zeros
  auto [h2, c2] = cell->forward(x, LstmState{h, c});
  auto [h0, c0] = cell->forward(x, std::nullopt);
  EXPECT_TRUE(torch::equal(h0, h));
  EXPECT_FALSE(torch::allclose(h2, h));
}

// Without gradients and with channels-last weights (the planner's network) the
// gates run as one fused pass: the numbers of ATen's chain to float rounding,
// with and without layer norm, from zeros and from a state, over three steps.
TEST(ConvLstm, TheFusedGatesGiveTheChainsNumbers) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the fused kernels";
  for (const bool layer_norm : {true, false})
    for (const int64_t hidden : {8, 16, 4}) {  // 4: not a multiple of 8, ATen's chain either way
      torch::manual_seed(3);
      ConvLstmCell cell(ConvLstmCellOptions(5, hidden).kernel_size(3).layer_norm(layer_norm));
      if (layer_norm) {
        torch::NoGradGuard g;
        cell->norm->weight.uniform_(0.5, 1.5);
        cell->norm->bias.uniform_(-0.5, 0.5);
      }
      const auto x = torch::randn({3, 5, 6, 8}) * 2;
      torch::NoGradGuard g;
      std::vector<LstmState> plain, fused;
      for (int t = 0; t < 3; ++t)
        plain.push_back(cell->forward(x * (t + 1), t ? std::optional<LstmState>(plain.back()) : std::nullopt));
      for (auto& p : cell->parameters())
        if (p.dim() == 4) p.set_data(p.contiguous(torch::MemoryFormat::ChannelsLast));
      const auto x_cl = x.contiguous(torch::MemoryFormat::ChannelsLast);
      for (int t = 0; t < 3; ++t)
        fused.push_back(cell->forward(x_cl * (t + 1), t ? std::optional<LstmState>(fused.back()) : std::nullopt));
      for (int t = 0; t < 3; ++t) {
        const auto& [h0, c0] = plain[t];
        const auto& [h1, c1] = fused[t];
        EXPECT_LT((h0 - h1).abs().max().item<double>(), 1e-5) << layer_norm << " " << hidden << " step " << t;
        EXPECT_LT((c0 - c1).abs().max().item<double>(), 1e-5) << layer_norm << " " << hidden << " step " << t;
        EXPECT_GT(c1.abs().max().item<double>(), 0.1);
      }
    }
}

// fused = false keeps ATen's chain on the planner's layout too (RolloutInput::fused)
TEST(ConvLstm, FusedFalseKeepsTheChain) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the fused kernels";
  torch::manual_seed(4);
  ConvLstmCell cell(ConvLstmCellOptions(5, 16).kernel_size(3));
  torch::NoGradGuard g;
  cell->norm->weight.uniform_(0.5, 1.5);
  cell->norm->bias.uniform_(-0.5, 0.5);
  for (auto& p : cell->parameters())
    if (p.dim() == 4) p.set_data(p.contiguous(torch::MemoryFormat::ChannelsLast));
  const auto x = (torch::randn({3, 5, 6, 8}) * 2).contiguous(torch::MemoryFormat::ChannelsLast);
  const auto state = cell->forward(x, std::nullopt);
  const auto [h, c] = cell->forward(x, state, /*fused=*/false);
  // ATen's chain, written out
  auto n = cell->norm(cell->gates(torch::cat({x, std::get<0>(state)}, 1))).chunk(4, 1);
  const auto c_chain = torch::sigmoid(n[1] + 1.0) * std::get<1>(state) + torch::sigmoid(n[0]) * torch::tanh(n[3]);
  EXPECT_TRUE(torch::equal(c, c_chain));
  EXPECT_TRUE(torch::equal(h, torch::sigmoid(n[2]) * torch::tanh(c_chain)));
}

}  // namespace
}  // namespace vmpc::predictor
