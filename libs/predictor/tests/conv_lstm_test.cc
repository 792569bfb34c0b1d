#include "vmpc/predictor/conv_lstm.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace vmpc::predictor
