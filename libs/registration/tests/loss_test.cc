#include "vmpc/registration/loss.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "vmpc/flow/warp.h"
#include "vmpc/testing/error_of.h"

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
  // and its gradient: 2αx (x² + ε²)^(α − 1), small and large residuals of both signs
  const auto x = torch::tensor({-2.0f, -0.3f, 0.0f, 1e-3f, 0.5f, 4.0f}).requires_grad_();
  Charbonnier(x).sum().backward();
  for (int64_t i = 0; i < x.size(0); ++i) {
    const double v = x[i].item<double>();
    const double grad = 2 * 0.45 * v * std::pow(v * v + 1e-6, 0.45 - 1);
    EXPECT_NEAR(x.grad()[i].item<double>(), grad, 1e-5 * std::max(1.0, std::abs(grad))) << "x = " << v;
  }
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

TEST(RegistrationLoss, EdgeAwareSmoothnessLetsTheFlowBreakWhereTheImageDoes) {
  // a flow that jumps by 3 px between columns 7 and 8, and an image with an edge there
  auto step = torch::zeros({1, 2, 16, 16});
  step[0][0].narrow(1, 8, 8).fill_(3);
  auto edge = torch::zeros({1, 3, 16, 16});
  edge[0].narrow(2, 8, 8).fill_(1);
  const float plain = SecondOrderSmoothness(step).item<float>();
  EXPECT_GT(plain, 0.05f);
  // on a flat image the weight is 1 everywhere: the plain term
  EXPECT_NEAR(SecondOrderSmoothness(step, torch::full({1, 3, 16, 16}, 0.5), 10).item<float>(), plain, 1e-6);
  // at the edge exp(-10 · 0.5): the jump costs < 1 % of the plain term
  EXPECT_LT(SecondOrderSmoothness(step, edge, 10).item<float>(), 0.01f * plain);
  // an edge elsewhere does not excuse the jump
  EXPECT_NEAR(SecondOrderSmoothness(step, torch::roll(edge, {4}, {3}), 10).item<float>(), plain, 1e-6);
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { SecondOrderSmoothness(step, {}, 10); }),
            "SecondOrderSmoothness: edge-aware smoothness needs the image the flow is defined on, [1, C, 16, 16]");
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

TEST(RegistrationLoss, CensusIgnoresBrightnessAndFindsTheTranslation) {
  torch::manual_seed(3);
  auto a = torch::rand({1, 3, 20, 20}) * 0.8;
  const auto zero = torch::zeros({1, 2, 20, 20});
  EXPECT_NEAR(CensusLoss(a, a, zero).item<float>(), 0.0f, 1e-6);
  // a brightness offset: the census loss does not see it, the Charbonnier data term does
  EXPECT_NEAR(CensusLoss(a, a + 0.1, zero).item<float>(), 0.0f, 1e-4);
  EXPECT_GT(PhotometricLoss(a, a + 0.1, zero).item<float>(), 0.1f);
  // the translation of the test above: the right flow scores far better than zero
  auto b = torch::roll(a, {1, 2}, {2, 3});
  auto right = torch::zeros({1, 2, 20, 20});
  right[0][0].fill_(-2);
  right[0][1].fill_(-1);
  auto inner = torch::ones({1, 1, 20, 20});
  inner.narrow(2, 0, 2 + 3).zero_();  // rolled-in rows and the census window
  inner.narrow(3, 0, 3 + 3).zero_();
  EXPECT_NEAR(CensusLoss(a, b, right, inner).item<float>(), 0.0f, 1e-4);
  EXPECT_GT(CensusLoss(a, b, zero, inner).item<float>(), 1.0f);
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { CensusLoss(a, a, zero, {}, 10); }),
            "CensusLoss: radius 10 does not fit 20x20 images (need 2r+1 < the smaller side)");
}

// Gradient descent on a constant flow with the census loss alone finds the
// shift between two smooth, low-contrast textures (where the census
// transform does not saturate; on high-contrast edges its gradient vanishes).
TEST(RegistrationLoss, CensusGradientFindsTheShiftOfASmoothTexture) {
  const int64_t H = 32, W = 40;
  auto g = flow::PixelGrid(H, W, torch::kFloat32);
  auto x = g[0], y = g[1];
  auto grey = 0.4 + 0.01 * (torch::sin(0.7 * x + 0.3 * y) + torch::sin(0.4 * x - 0.9 * y + 1.0) + torch::sin(1.1 * y + 2.0));
  auto a = grey.unsqueeze(0).unsqueeze(0).expand({1, 3, H, W}).contiguous();
  auto truth = torch::zeros({1, 2, H, W});
  truth[0][0].fill_(1.5);
  truth[0][1].fill_(-1.0);
  auto b = flow::Warp(a, truth);  // warp(a, truth) = b exactly
  auto f = torch::zeros({1, 2, 1, 1}, torch::requires_grad());
  torch::optim::Adam opt({f}, torch::optim::AdamOptions(0.05));
  auto inner = torch::zeros({1, 1, H, W});
  inner.narrow(2, 4, H - 8).narrow(3, 4, W - 8).fill_(1);
  for (int i = 0; i < 300; ++i) {
    auto loss = CensusLoss(a, b, f.expand({1, 2, H, W}), inner, 2);
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  EXPECT_NEAR(f[0][0][0][0].item<float>(), 1.5f, 0.15f);
  EXPECT_NEAR(f[0][1][0][0].item<float>(), -1.0f, 0.15f);
}

TEST(RegistrationLoss, PooledFlowsAreInPixelsOfThePooledGrid) {
  auto f = torch::zeros({1, 2, 8, 16});
  f[0][0].fill_(4);
  f[0][1].fill_(2);
  const auto pooled = PoolFlow(f, 2);
  ASSERT_EQ(pooled.sizes(), (std::vector<int64_t>{1, 2, 2, 4}));
  EXPECT_NEAR(pooled[0][0].mean().item<float>(), 1.0f, 1e-6);
  EXPECT_NEAR(pooled[0][1].mean().item<float>(), 0.5f, 1e-6);
  EXPECT_TRUE(PoolImage(f, 0).equal(f));
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { PoolImage(f, 4); }),
            "PoolImage: 8x16 images do not divide into pyramid level 4 (need the size divisible by 2^level)");
}

// A 4×4 square moved 8 px, twice its size: at full resolution the data term
// is flat until the squares overlap (no gradient towards the match); summed
// with the levels pooled by 2, 4 and 8 it falls all the way from 0 to the
// match, and descent from the zero flow finds it.
TEST(RegistrationLoss, APyramidOfDataTermsFindsAShiftLargerThanTheObject) {
  const int64_t H = 32, W = 32;
  auto square = [&](int64_t x0) {
    auto img = torch::full({1, 3, H, W}, 0.2);
    img.narrow(2, 14, 4).narrow(3, x0, 4).fill_(0.8);
    return img;
  };
  const auto a = square(9), b = square(17);  // b(p) = a(p − (8, 0)): the flow is (−8, 0)
  auto loss_of = [&](const torch::Tensor& f, int levels) {
    auto full = f.expand({1, 2, H, W});
    auto loss = torch::zeros({});
    for (int l = 0; l < levels; ++l) loss = loss + PhotometricLoss(PoolImage(a, l), PoolImage(b, l), PoolFlow(full, l));
    return loss;
  };
  auto at = [&](double fx, int levels) { return loss_of(torch::tensor({fx, 0.0}).view({1, 2, 1, 1}), levels).item<float>(); };
  EXPECT_NEAR(at(-3, 1), at(0, 1), 1e-6);  // flat: the squares do not meet
  for (double fx = 0; fx > -8; fx -= 0.5) EXPECT_LT(at(fx - 0.5, 4), at(fx, 4)) << "at flow " << fx;
  auto descend = [&](int levels) {
    auto f = torch::zeros({1, 2, 1, 1}, torch::requires_grad());
    torch::optim::Adam opt({f}, torch::optim::AdamOptions(0.1));
    for (int i = 0; i < 300; ++i) {
      auto loss = loss_of(f, levels);
      opt.zero_grad();
      loss.backward();
      opt.step();
    }
    return f.detach().flatten();
  };
  const auto pyramid = descend(4), plain = descend(1);
  EXPECT_NEAR(pyramid[0].item<float>(), -8.0f, 0.3f);
  EXPECT_NEAR(pyramid[1].item<float>(), 0.0f, 0.3f);
  EXPECT_GT(plain[0].item<float>(), -2.0f);  // stuck short of the overlap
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
