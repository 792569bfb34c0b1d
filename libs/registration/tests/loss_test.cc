#include "vmpc/registration/loss.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "vmpc/flow/warp.h"

namespace vmpc::registration {
namespace {

TEST(RegistrationLoss, ZeroFlowOnIdenticalImagesCostsNothing) {
  auto img = torch::rand({2, 3, 8, 8});
  EXPECT_NEAR(PhotometricLoss(img, img, torch::zeros({2, 2, 8, 8})).item<float>(), 0.0f, 1e-8);  // float rounding of ε^(2α)
  EXPECT_GT(PhotometricLoss(img, torch::rand({2, 3, 8, 8}), torch::zeros({2, 2, 8, 8})).item<float>(), 0.01f);
}

TEST(RegistrationLoss, CharbonnierValues) {
  // ρ(x) = (x² + ε²)^α − ε^(2α)
  const double want = std::pow(0.25 + 1e-6, 0.45) - std::pow(1e-6, 0.45);
  EXPECT_NEAR(Charbonnier(torch::tensor({0.5})).item<double>(), want, 1e-6);
}

TEST(RegistrationLoss, ConstantAndAffineFlowsAreSmooth) {
  auto constant = torch::zeros({1, 2, 8, 8});
  constant[0][0].fill_(1.5);
  constant[0][1].fill_(-2);
  EXPECT_NEAR(SecondOrderSmoothness(constant).item<float>(), 0.0f, 1e-8);
  auto affine = flow::PixelGrid(8, 8, torch::kFloat32).unsqueeze(0) * 0.5;
  EXPECT_NEAR(SecondOrderSmoothness(affine).item<float>(), 0.0f, 1e-6);
  EXPECT_GT(SecondOrderSmoothness(torch::randn({1, 2, 8, 8})).item<float>(), 0.1f);
}

TEST(RegistrationLoss, TheRightFlowExplainsATranslation) {
  // b is a shifted by (+2, +1): b(p) = a(p - (2, 1)), so warp(a, F = (-2, -1)) = b away from the border
  auto a = torch::rand({1, 3, 16, 16});
  auto b = torch::roll(a, {1, 2}, {2, 3});
  auto right = torch::zeros({1, 2, 16, 16});
  right[0][0].fill_(-2);
  right[0][1].fill_(-1);
  auto inner = torch::ones({1, 1, 16, 16});
  inner.narrow(2, 0, 2).zero_();
  inner.narrow(3, 0, 3).zero_();
  EXPECT_NEAR(PhotometricLoss(a, b, right, inner).item<float>(), 0.0f, 1e-5);
  EXPECT_GT(PhotometricLoss(a, b, torch::zeros({1, 2, 16, 16}), inner).item<float>(), 0.05f);
}

TEST(RegistrationLoss, ForwardBackwardConsistency) {
  auto f = torch::zeros({1, 2, 8, 8});
  f[0][0].fill_(1);
  auto mask = NonOccludedMask(f, -f);
  EXPECT_EQ(mask.sum().item<float>(), 64.0f);
  EXPECT_NEAR(ForwardBackwardLoss(f, -f, mask).item<float>(), 0.0f, 1e-6);
  EXPECT_LT(NonOccludedMask(f * 3, f * 3).sum().item<float>(), 64.0f);  // inconsistent: occluded
}

TEST(RegistrationLoss, CurriculumHasThePapersSchedule) {
  CurriculumOptions c;
  EXPECT_EQ(HMax(c, 0), 1);
  EXPECT_EQ(HMax(c, 2856), 1);
  EXPECT_EQ(HMax(c, 2858), 2);
  EXPECT_EQ(HMax(c, 10000), 4);
  EXPECT_EQ(HMax(c, 20000), 8);
  EXPECT_EQ(HMax(c, 60000), 8);
}

}  // namespace
}  // namespace vmpc::registration
