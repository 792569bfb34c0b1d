#include "vmpc/predictor/ensemble_predictor.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "vmpc/predictor/learned_predictor.h"
#include "vmpc/testing/error_of.h"

namespace vmpc::predictor {
namespace {

using vmpc::testing::ErrorOf;

PredictorRunInfo MemberInfo(std::vector<std::string> cameras, int H = 16, int W = 24) {
  PredictorRunInfo info;
  info.camera_names = std::move(cameras);
  info.image_height = H;
  info.image_width = W;
  info.action_low = {-0.07f, -0.07f, -0.2f, -0.78f};
  info.action_high = {0.07f, 0.07f, 0.2f, 0.78f};
  info.stats.action_std = {0.03, 0.03, 0.08, 0.17};
  info.stats.state_std = {0.1, 0.1, 0.05, 1.0, 1.0};
  return info;
}

// A tiny predictor with its own random weights (torch's generator seeded with `seed`).
std::shared_ptr<LearnedPredictor> TinyMember(int seed, std::vector<std::string> cameras = {"front"}, int H = 16) {
  torch::manual_seed(seed);
  const int64_t V = static_cast<int64_t>(cameras.size());
  VideoPredictor net(VideoPredictorOptions(V, H, 24).encoder_widths({4, 8, 8}).decoder_widths({8, 4}));
  return std::make_shared<LearnedPredictor>(net, MemberInfo(std::move(cameras), H), torch::kCPU);
}

PredictorInput EnsembleInput(int64_t B) {
  torch::manual_seed(7);
  PredictorInput in;
  in.context = torch::rand({1, 2, 1, 3, 16, 24}).expand({B, 2, 1, 3, 16, 24});
  in.state = torch::zeros({B, 5});
  in.actions = torch::randn({B, 3, 4}) * 0.03;
  in.distributions = torch::softmax(torch::randn({B, 1, 2, 16 * 24}), -1).view({B, 1, 2, 16, 24});
  return in;
}

// The mixture's outputs are the members' means, and a linear cost of its
// distributions is the mean of the members' costs.
TEST(EnsemblePredictor, PredictsTheMembersMean) {
  auto a = TinyMember(1), b = TinyMember(2);
  EnsemblePredictor both({a, b}, {"a", "b"});
  EXPECT_EQ(both.size(), 2);
  const PredictorInput in = EnsembleInput(3);
  const PredictorOutput oa = a->Predict(in), ob = b->Predict(in), o = both.Predict(in);
  ASSERT_FALSE(torch::allclose(oa.distributions, ob.distributions)) << "the members must differ for this test";
  EXPECT_TRUE(torch::allclose(o.frames, (oa.frames + ob.frames) / 2, 1e-6, 1e-7));
  EXPECT_TRUE(torch::allclose(o.distributions, (oa.distributions + ob.distributions) / 2, 1e-6, 1e-7));
  EXPECT_TRUE(torch::allclose(o.states, (oa.states + ob.states) / 2, 1e-6, 1e-7));
  const auto map = torch::rand({16 * 24});  // a distance map: cost = P · map
  auto cost = [&](const at::Tensor& P) { return P.reshape({-1, 16 * 24}).mv(map).sum().item<double>(); };
  EXPECT_NEAR(cost(o.distributions), (cost(oa.distributions) + cost(ob.distributions)) / 2, 1e-4);
  // still probability distributions
  EXPECT_TRUE(torch::allclose(o.distributions.sum({-1, -2}), torch::ones({3, 3, 1, 2}), 1e-5, 1e-5));

  PredictorInput no_frames = in;
  no_frames.want_frames = false;
  EXPECT_TRUE(torch::allclose(both.Predict(no_frames).distributions, o.distributions, 1e-6, 1e-7));
  // one member: that member
  EnsemblePredictor one({a}, {"a"});
  EXPECT_TRUE(torch::equal(one.Predict(in).distributions, oa.distributions));
}

TEST(EnsemblePredictor, RefusesMembersThatDoNotFitTogether) {
  EXPECT_EQ(ErrorOf([] { EnsemblePredictor({}, {}); }), "an ensemble of predictors needs at least one member");
  EXPECT_EQ(ErrorOf([] { EnsemblePredictor({TinyMember(1), TinyMember(2, {"side"})}, {"runs/a", "runs/b"}); }),
            "ensemble member runs/b predicts cameras [side] but runs/a predicts [front]; an ensemble's members must "
            "share their cameras");
  EXPECT_EQ(ErrorOf([] { EnsemblePredictor({TinyMember(1), TinyMember(2, {"front"}, 32)}, {"runs/a", "runs/b"}); }),
            "ensemble member runs/b predicts 32x24 images but runs/a predicts 16x24");
  EXPECT_EQ(ErrorOf([] { EnsemblePredictor({TinyMember(1), nullptr}, {"runs/a", "runs/b"}); }),
            "ensemble member runs/b is null");
}

}  // namespace
}  // namespace vmpc::predictor
