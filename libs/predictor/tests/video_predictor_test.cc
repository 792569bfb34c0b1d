#include "vmpc/predictor/video_predictor.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/flow/warp.h"
#include "vmpc/testing/error_of.h"

namespace vmpc::predictor {
namespace {

VideoPredictorOptions Small(int64_t H = 16, int64_t W = 24) {
  return VideoPredictorOptions(2, H, W).encoder_widths({4, 8, 8}).decoder_widths({8, 4}).num_flows(2).nz(2);
}

RolloutInput Input(int64_t N, int64_t T, int64_t H, int64_t W, int64_t K = 2) {
  torch::manual_seed(0);
  RolloutInput in;
  in.context = torch::rand({N, 2, 3, H, W});
  in.camera = torch::arange(N, torch::kLong) % 2;
  in.state = torch::randn({N, 5});
  in.actions = torch::randn({N, T, 4});
  in.distributions = flow::Renormalize(torch::rand({N, K, H, W}));
  return in;
}

TEST(VideoPredictor, ShapesForSmallAndPaperConfigs) {
  VideoPredictor small(Small());
  auto out = small->forward(Input(3, 4, 16, 24));
  EXPECT_EQ(out.frames.sizes(), (std::vector<int64_t>{3, 4, 3, 16, 24}));
  EXPECT_EQ(out.distributions.sizes(), (std::vector<int64_t>{3, 4, 2, 16, 24}));
  EXPECT_EQ(out.states.sizes(), (std::vector<int64_t>{3, 4, 5}));
  EXPECT_EQ(out.masks.size(2), 2 * 2 + 2);
  // the authors' widths (docs/design.md section 4) at 48×64
  VideoPredictor paper(VideoPredictorOptions(2, 48, 64).encoder_widths({32, 64, 128}).encoder_lstm({1, 1, 1}).decoder_widths({64, 32}).kernel_size(5));
  auto big = paper->forward(Input(1, 2, 48, 64));
  EXPECT_EQ(big.frames.sizes(), (std::vector<int64_t>{1, 2, 3, 48, 64}));
  EXPECT_EQ(big.masks.size(2), 10);  // 2 frames × 4 flows + 2 backgrounds
}

TEST(VideoPredictor, MasksAndDistributionsSumToOne) {
  for (const std::string transform : {"flow", "cdna"}) {
    torch::manual_seed(3);
    VideoPredictor net(Small().transform(transform));
    // random weights, far from the initialisation
    {
      torch::NoGradGuard g;
      for (auto& p : net->parameters()) p.normal_(0, 0.3);
    }
    auto out = net->forward(Input(4, 5, 16, 24, 3));
    EXPECT_TRUE(torch::allclose(out.masks.sum(2), torch::ones({4, 5, 16, 24}), 1e-5, 1e-5)) << transform;
    EXPECT_LT((out.distributions.sum({-2, -1}) - 1).abs().max().item<float>(), 1e-4) << transform;
    EXPECT_GE(out.distributions.min().item<float>(), 0.0f);
  }
}

TEST(VideoPredictor, LearnedPriorAndPerCameraNetworksKeepTheInvariants) {
  for (const auto& o : {Small().prior("learned"), Small().shared_views(false), Small().prior("learned").shared_views(false)}) {
    torch::manual_seed(4);
    VideoPredictor net(o);
    {
      torch::NoGradGuard g;
      for (auto& p : net->parameters()) p.normal_(0, 0.3);
    }
    auto out = net->forward(Input(5, 4, 16, 24, 2));
    const std::string what = o.prior() + (o.shared_views() ? " shared" : " per camera");
    EXPECT_EQ(out.frames.sizes(), (std::vector<int64_t>{5, 4, 3, 16, 24})) << what;
    EXPECT_TRUE(torch::allclose(out.masks.sum(2), torch::ones({5, 4, 16, 24}), 1e-5, 1e-5)) << what;
    EXPECT_LT((out.distributions.sum({-2, -1}) - 1).abs().max().item<float>(), 1e-4) << what;
  }
}

TEST(VideoPredictor, TheLearnedPriorIsTrainedByTheKlAndSampledFrom) {
  VideoPredictor net(Small().prior("learned"));
  auto in = Input(3, 3, 16, 24);
  in.targets = torch::rand({3, 3, 3, 16, 24});
  auto out = net->forward(in);
  EXPECT_GT(out.kl.item<float>(), 0.0f);
  out.kl.backward();
  auto params = net->named_parameters();
  ASSERT_TRUE(params.contains("p_head.weight") && params.contains("p_lstm.weight_ih"));
  EXPECT_GT(params["p_head.weight"].grad().abs().sum().item<float>(), 0.0f) << "the KL must reach the prior";
  EXPECT_GT(params["q_head.weight"].grad().abs().sum().item<float>(), 0.0f);
  // test time: z ~ p(z | x), so moving the prior's mean changes the prediction
  torch::NoGradGuard g;
  auto test = Input(3, 3, 16, 24);
  const auto before = net->forward(test).frames;
  params["p_head.bias"].narrow(0, 0, 2).fill_(3.0);  // the means
  EXPECT_FALSE(torch::allclose(net->forward(test).frames, before));
  EXPECT_THROW(VideoPredictor(Small().prior("vamp")), Error);
}

TEST(VideoPredictor, EachCameraHasItsOwnNetwork) {
  torch::manual_seed(5);
  VideoPredictor net(Small().shared_views(false));
  auto params = net->named_parameters();
  EXPECT_TRUE(params.contains("views.0.mask_head.weight") && params.contains("views.1.mask_head.weight"));
  EXPECT_FALSE(params.contains("camera_embedding.weight"));
  torch::NoGradGuard g;
  auto in = Input(4, 3, 16, 24);  // cameras 0, 1, 0, 1
  const auto before = net->forward(in).frames;
  for (auto& p : net->named_parameters())
    if (p.key().rfind("views.1.", 0) == 0) p.value().normal_(0, 0.5);
  const auto after = net->forward(in).frames;
  EXPECT_TRUE(torch::equal(after.index_select(0, torch::tensor({0, 2})), before.index_select(0, torch::tensor({0, 2}))))
      << "camera 0's rows must not depend on camera 1's network";
  EXPECT_FALSE(torch::allclose(after.index_select(0, torch::tensor({1, 3})), before.index_select(0, torch::tensor({1, 3}))));
  EXPECT_EQ(net->MacsPerFrame(), VideoPredictor(Small().num_cameras(1).camera_embedding(0))->MacsPerFrame());
}

// Sets the heads so that every pixel takes candidate `mask` and every flow is (a, b).
void ForceHeads(VideoPredictor& net, int64_t mask, double a, double b) {
  torch::NoGradGuard g;
  auto flow = net->named_parameters()["flow_head.weight"];
  flow.zero_();
  auto fb = net->named_parameters()["flow_head.bias"];
  // channels are (candidate, x|y); flows come at half resolution, in half-resolution pixels
  for (int64_t c = 0; c < fb.size(0); ++c) fb[c] = (c % 2 == 0 ? a : b) / 2.0;
  net->named_parameters()["mask_head.weight"].zero_();
  auto mb = net->named_parameters()["mask_head.bias"];
  mb.fill_(-50);
  mb[mask] = 50;
}

TEST(VideoPredictor, ZeroFlowWithPreviousImageMaskCopiesThePreviousFrame) {
  VideoPredictor net(Small().nz(0));
  ForceHeads(net, net->num_masks() - 1, 0, 0);  // the last candidate is the previous frame
  auto in = Input(2, 3, 16, 24);
  auto out = net->forward(in);
  for (int t = 0; t < 3; ++t)
    EXPECT_TRUE(torch::allclose(out.frames.select(1, t), in.context.select(1, 1), 1e-5, 1e-5)) << "step " << t;
}

TEST(VideoPredictor, ConstantFlowMovesContentAndDeltaByMinusFlow) {
  const int64_t H = 16, W = 24;
  VideoPredictor net(Small(H, W).nz(0));
  ForceHeads(net, 0, 2.0, -1.0);  // candidate 0: the last frame warped by F = (2, -1)
  auto in = Input(1, 1, H, W, 1);
  in.distributions = flow::SplatPoints(torch::tensor({{{10.0f, 6.0f}}}), H, W);
  auto out = net->forward(in);
  auto expected = flow::Warp(in.context.select(1, 1), torch::tensor({2.0f, -1.0f}).view({1, 2, 1, 1}).expand({1, 2, H, W}));
  EXPECT_TRUE(torch::allclose(out.frames.select(1, 0), expected, 1e-4, 1e-4));
  // content at (x, y) shows up at (x - 2, y + 1): the delta at (10, 6) is now at (8, 7)
  EXPECT_NEAR(out.distributions[0][0][0][7][8].item<float>(), 1.0f, 1e-4);
}

// At initialisation: "previous" gives the previous frame e²/(e² + M − 1) of
// the mask (0.71 of 4 masks, the copy-last start), "uniform" about 1/M each.
TEST(VideoPredictor, MaskInitialisation) {
  for (const std::string init : {"previous", "uniform"}) {
    torch::manual_seed(5);
    VideoPredictor net(Small().num_flows(1).mask_init(init));  // 4 masks
    auto in = Input(2, 3, 16, 24);
    in.keep_masks = true;
    torch::NoGradGuard g;
    const auto mean = net->forward(in).masks.mean({0, 1, 3, 4});  // per mask
    const double want_previous = init == "previous" ? std::exp(2.0) / (std::exp(2.0) + 3) : 0.25;
    EXPECT_NEAR(mean[3].item<double>(), want_previous, 0.05) << init;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c].item<double>(), (1 - want_previous) / 3, 0.05) << init << " mask " << c;
  }
  EXPECT_EQ(vmpc::testing::ErrorOf([] { VideoPredictor net(Small().mask_init("random")); }),
            "VideoPredictor: model.mask_init 'random' is not a mask initialisation; valid values are: previous, uniform");
}

TEST(VideoPredictor, CountsMacs) {
  VideoPredictor net(Small());
  EXPECT_GT(net->MacsPerFrame(), 1e3);
  // the learned prior's frame encoder (3x3, 3 -> 4 -> 8 -> 8 at 8x12, 4x6, 2x3) runs at every frame
  VideoPredictor learned(Small().prior("learned"));
  EXPECT_EQ(learned->MacsPerFrame() - net->MacsPerFrame(), 96 * 3 * 4 * 9 + 24 * 4 * 8 * 9 + 6 * 8 * 8 * 9);
  // added conv-LSTMs: (in + hidden) -> 4 gates, 3x3, at 8x12 (4 channels) and in the decoder at 4x6 (8) and 8x12 (4)
  VideoPredictor added(Small().encoder_added_lstm({1, 0, 0}).decoder_added_lstm({1, 1}));
  EXPECT_EQ(added->MacsPerFrame() - net->MacsPerFrame(), 96 * 8 * 16 * 9 + 24 * 16 * 32 * 9 + 96 * 8 * 16 * 9);
}

TEST(VideoPredictor, AddedConvLstmsKeepTheInvariantsAndStartAddingNothing) {
  VideoPredictor plain(Small().nz(0));
  auto added_options = Small().nz(0).encoder_added_lstm({1, 1, 0}).decoder_added_lstm({0, 1});
  VideoPredictor added(added_options);
  // the same weights where both have them: equal predictions while the scales are zero
  {
    torch::NoGradGuard g;
    const auto mine = added->named_parameters();
    for (const auto& p : plain->named_parameters()) mine[p.key()].copy_(p.value());
  }
  auto in = Input(3, 4, 16, 24);
  plain->eval();
  added->eval();
  torch::NoGradGuard g;
  const auto a = plain->forward(in), b = added->forward(in);
  EXPECT_TRUE(torch::allclose(a.frames, b.frames, 0, 1e-6));
  // with the scales moved, the cells change the prediction and the invariants hold
  for (auto& p : added->named_parameters())
    if (p.key().find("_scale") != std::string::npos) p.value().fill_(0.5);
  const auto c = added->forward(in);
  EXPECT_GT((c.frames - a.frames).abs().max().item<double>(), 1e-4);
  EXPECT_LT((c.distributions.sum({-2, -1}) - 1).abs().max().item<float>(), 1e-4);
  EXPECT_EQ(vmpc::testing::ErrorOf([] { VideoPredictor net(Small().decoder_added_lstm({1, 1, 1})); }),
            "VideoPredictor: model.decoder_added_lstm must be empty (none) or have 2 entries (one per decoder "
            "level), got [1, 1, 1]");
  EXPECT_EQ(vmpc::testing::ErrorOf([] { VideoPredictor net(Small().encoder_added_lstm({0, 2, 0})); }),
            "VideoPredictor: model.encoder_added_lstm entries must be 0 (none) or 1 (a conv-LSTM added), got [0, 2, 0]");
}

TEST(VideoPredictor, BadOptionsAreClearErrors) {
  // the constructor validates through CheckOptions, the one list of the rules
  EXPECT_THROW(VideoPredictor(Small().decoder_widths({8})), Error);
  EXPECT_THROW(VideoPredictor(VideoPredictorOptions(1, 20, 24)), Error);  // 20 not divisible by 8
  EXPECT_EQ(vmpc::testing::ErrorOf([] { VideoPredictor net(Small().transform("affine")); }),
            "VideoPredictor: model.transform 'affine' is not a transform; valid values are: flow, cdna");
}

TEST(VideoPredictor, CheckOptionsNamesTheConfigKey) {
  using vmpc::testing::ErrorOf;
  const VideoPredictorOptions ok(1, 48, 64);
  EXPECT_EQ(ErrorOf([&] { CheckOptions(ok, "c.toml"); }), "<no error>");
  auto check = [&](VideoPredictorOptions o) { return ErrorOf([&] { CheckOptions(o, "c.toml"); }); };
  EXPECT_EQ(check(VideoPredictorOptions(ok).encoder_widths({})),
            "c.toml: model.encoder_widths must list 2 to 8 levels (each halves the image), got []");
  EXPECT_EQ(check(VideoPredictorOptions(ok).encoder_widths({0, 16, 32})),
            "c.toml: model.encoder_widths entries must be 1 to 4096 channels, got [0, 16, 32]");
  EXPECT_EQ(check(VideoPredictorOptions(ok).encoder_lstm({1})),
            "c.toml: model.encoder_lstm must have 3 entries (one per level of model.encoder_widths), got [1]");
  EXPECT_EQ(check(VideoPredictorOptions(ok).encoder_lstm({0, 2, 1})),
            "c.toml: model.encoder_lstm entries must be 0 (a convolution) or 1 (a conv-LSTM), got [0, 2, 1]");
  EXPECT_EQ(check(VideoPredictorOptions(ok).decoder_widths({8})),
            "c.toml: model.decoder_widths must have 2 entries (model.encoder_widths' levels - 1), got [8]");
  for (int64_t k : {0, 4, 17})
    EXPECT_EQ(check(VideoPredictorOptions(ok).kernel_size(k)),
              "c.toml: model.kernel_size must be an odd number from 1 to 15, got " + std::to_string(k));
  EXPECT_EQ(check(VideoPredictorOptions(1, 3, 5)),
            "c.toml: images of 3x5 cannot be encoded in 3 levels (model.encoder_widths has 3 entries): height and "
            "width must be divisible by 8; collect at another size or use fewer levels");
  EXPECT_EQ(check(VideoPredictorOptions(ok).transform("warp")),
            "c.toml: model.transform 'warp' is not a transform; valid values are: flow, cdna");
  EXPECT_EQ(check(VideoPredictorOptions(ok).num_flows(0)), "c.toml: model.num_flows must be 1 to 64, got 0");
  EXPECT_EQ(check(VideoPredictorOptions(ok).nz(-1)), "c.toml: model.nz must be 0 (deterministic) to 1024, got -1");
  EXPECT_EQ(check(VideoPredictorOptions(ok).cdna_kernel_size(2)),
            "c.toml: model.cdna_kernel_size must be an odd number from 1 to 15, got 2");
  EXPECT_EQ(check(VideoPredictorOptions(ok).prior("lp")),
            "c.toml: model.prior 'lp' is not a prior; valid values are: fixed, learned");
}

}  // namespace
}  // namespace vmpc::predictor
