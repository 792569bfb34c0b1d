#include "upsample.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "flow_step.h"

namespace vmpc::predictor {
namespace {

namespace F = torch::nn::functional;

torch::Tensor AtenUp2(const torch::Tensor& x) {
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{2 * x.size(2), 2 * x.size(3)})
                               .mode(torch::kBilinear)
                               .align_corners(false));
}

// ATen's ×2 bilinear up-sampling and its backward bit for bit, on the
// decoder's shapes and on an odd height and the smallest width.
TEST(Upsample2x, GivesAtensValuesAndGradients) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the kernels";
  for (const auto& shape : std::vector<std::vector<int64_t>>{{3, 5, 6, 8}, {2, 3, 12, 16}, {1, 3, 2, 8}, {2, 2, 5, 8}}) {
    torch::manual_seed(7);
    const auto x = torch::randn(shape), weights = torch::randn({shape[0], shape[1], 2 * shape[2], 2 * shape[3]});
    ASSERT_TRUE(detail::Upsample2xApplies(x));
    auto a = x.clone().requires_grad_(), b = x.clone().requires_grad_();
    const auto ya = AtenUp2(a), yb = detail::Upsample2x(b);
    if (shape[1] > 2) {  // a channel slice, as the flows' total variation up-samples them
      const auto sa = AtenUp2(x.narrow(1, 1, shape[1] - 1)), sb = detail::Upsample2x(x.narrow(1, 1, shape[1] - 1));
      EXPECT_TRUE(torch::equal(sa, sb)) << c10::IntArrayRef(shape);
    }
    ASSERT_EQ(ya.sizes(), yb.sizes());
    EXPECT_TRUE(torch::equal(ya, yb)) << c10::IntArrayRef(shape);
    (ya * weights).sum().backward();
    (yb * weights).sum().backward();
    EXPECT_TRUE(torch::equal(a.grad(), b.grad())) << c10::IntArrayRef(shape);
    EXPECT_GT(b.grad().abs().max().item<double>(), 0.1);
  }
}

TEST(Upsample2x, AppliesToPlainFloatCpuTensorsOnly) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the kernels";
  EXPECT_TRUE(detail::Upsample2xApplies(torch::zeros({1, 4, 6, 8})));
  EXPECT_TRUE(detail::Upsample2xApplies(torch::zeros({1, 14, 6, 8}).narrow(1, 6, 8)));  // the flows of the heads
  EXPECT_FALSE(detail::Upsample2xApplies(torch::zeros({1, 4, 6, 8}).contiguous(torch::MemoryFormat::ChannelsLast)));
  EXPECT_FALSE(detail::Upsample2xApplies(torch::zeros({1, 4, 6, 8}, torch::kDouble)));
  EXPECT_FALSE(detail::Upsample2xApplies(torch::zeros({1, 4, 1, 8})));
  EXPECT_FALSE(detail::Upsample2xApplies(torch::zeros({1, 4, 6, 4})));  // 8 outputs a row: ATen rounds them otherwise
  EXPECT_FALSE(detail::Upsample2xApplies(torch::zeros({2, 1, 6, 8})));  // one channel: ATen takes its channels-last kernel
  EXPECT_FALSE(detail::Upsample2xApplies(torch::zeros({4, 6, 8})));
  EXPECT_FALSE(detail::Upsample2xApplies(torch::Tensor()));
}

}  // namespace
}  // namespace vmpc::predictor
