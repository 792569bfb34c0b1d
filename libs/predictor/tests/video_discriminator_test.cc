#include "vmpc/predictor/video_discriminator.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

namespace vmpc::predictor {
namespace {

TEST(VideoDiscriminator, OneScorePerClip) {
  VideoDiscriminator d(VideoDiscriminatorOptions().widths({4, 8}));
  EXPECT_EQ(d->forward(torch::rand({3, 5, 3, 16, 24})).sizes(), (std::vector<int64_t>{3}));
  EXPECT_THROW(d->forward(torch::rand({3, 5, 16, 24})), c10::Error);
}

TEST(VideoDiscriminator, LsganLossesOnHandMadeScores) {
  // D: ½(D(real) − 1)² + ½D(fake)²; G: ½(D(fake) − 1)²
  const auto real = torch::tensor({1.0, 0.5}), fake = torch::tensor({0.0, 1.0});
  EXPECT_NEAR(LsganDiscriminatorLoss(real, fake).item<double>(), 0.5 * 0.125 + 0.5 * 0.5, 1e-9);
  EXPECT_NEAR(LsganGeneratorLoss(fake).item<double>(), 0.5 * 0.5, 1e-9);
  EXPECT_NEAR(LsganDiscriminatorLoss(torch::ones({4}), torch::zeros({4})).item<double>(), 0.0, 1e-12);
}

TEST(VideoDiscriminator, LearnsToTellStillClipsFromFlicker) {
  // real: one frame repeated (a still scene); fake: independent noise per frame
  torch::manual_seed(0);
  VideoDiscriminator d(VideoDiscriminatorOptions().widths({4, 8}));
  torch::optim::Adam opt(d->parameters(), torch::optim::AdamOptions(2e-3).betas({0.5, 0.999}));
  auto batch = [](int n) {
    auto real = torch::rand({n, 1, 3, 16, 24}).expand({n, 4, 3, 16, 24}).contiguous();
    return std::make_pair(real, torch::rand({n, 4, 3, 16, 24}));
  };
  double first = 0, last = 0;
  for (int step = 0; step < 60; ++step) {
    auto [real, fake] = batch(8);
    auto loss = LsganDiscriminatorLoss(d->forward(real), d->forward(fake));
    opt.zero_grad();
    loss.backward();
    opt.step();
    if (step == 0) first = loss.item<double>();
    last = loss.item<double>();
  }
  EXPECT_LT(last, 0.25 * first) << "first " << first << " last " << last;
  torch::NoGradGuard g;
  auto [real, fake] = batch(16);
  EXPECT_GT(d->forward(real).mean().item<float>(), d->forward(fake).mean().item<float>() + 0.5f);
}

}  // namespace
}  // namespace vmpc::predictor
