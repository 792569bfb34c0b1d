#include "vmpc/training/image_metrics.h"

#include <torch/torch.h>

#include <cmath>

#include <gtest/gtest.h>

namespace vmpc::training {
namespace {

TEST(ImageMetrics, PsnrOfAKnownError) {
  auto a = torch::full({1, 3, 16, 16}, 0.5), b = torch::full({1, 3, 16, 16}, 0.6);
  EXPECT_NEAR(Psnr(a, b).item<double>(), 20.0, 1e-4);  // MSE 0.01
}

TEST(ImageMetrics, SsimIsOneForEqualImagesAndLowerOtherwise) {
  torch::manual_seed(0);
  auto a = torch::rand({2, 3, 16, 16});
  EXPECT_NEAR(Ssim(a, a).mean().item<double>(), 1.0, 1e-5);
  auto noisy = (a + 0.2 * torch::randn_like(a)).clamp(0, 1);
  const double s = Ssim(a, noisy).mean().item<double>();
  EXPECT_LT(s, 0.9);
  EXPECT_GT(s, 0.0);
}

TEST(ImageMetrics, SsimOfImagesSmallerThanItsWindow) {
  torch::manual_seed(0);
  for (int64_t side : {8, 5, 1}) {
    auto a = torch::rand({2, 3, side, side + 1});
    EXPECT_NEAR(Ssim(a, a).mean().item<double>(), 1.0, 1e-5) << side;
    EXPECT_LT(Ssim(a, 1 - a).mean().item<double>(), 0.9) << side;
  }
}

}  // namespace
}  // namespace vmpc::training
