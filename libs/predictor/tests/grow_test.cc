#include "vmpc/predictor/grow.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/flow/warp.h"
#include "vmpc/testing/error_of.h"

namespace vmpc::predictor {
namespace {

// the shipped network's layout at a test's size: 3 levels, conv-LSTMs at the
// two coarse ones, deterministic
VideoPredictorOptions Shipped() {
  return VideoPredictorOptions(1, 16, 24).encoder_widths({4, 6, 8}).decoder_widths({6, 4}).num_flows(2).nz(0);
}

// a network far from its initialisation, as a trained one is
VideoPredictor Trained(const VideoPredictorOptions& o, int seed = 1) {
  torch::manual_seed(seed);
  VideoPredictor net(o);
  torch::NoGradGuard g;
  for (auto& p : net->parameters()) p.add_(torch::randn_like(p) * 0.2);
  return net;
}

RolloutInput Batch(int64_t cameras, bool with_targets = false) {
  torch::manual_seed(7);
  const int64_t N = 4, T = 5, H = 16, W = 24;
  RolloutInput in;
  in.context = torch::rand({N, 2, 3, H, W});
  in.camera = torch::arange(N, torch::kLong) % cameras;
  in.state = torch::randn({N, 5});
  in.actions = torch::randn({N, T, 4});
  in.distributions = flow::Renormalize(torch::rand({N, 2, H, W}));
  in.keep_masks = false;  // the planner's and the trainer's path (the fused step)
  in.seed = 3;
  if (with_targets) in.targets = torch::rand({N, T, 3, H, W});
  return in;
}

double MaxDiff(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

void ExpectSamePredictions(VideoPredictor a, VideoPredictor b, const RolloutInput& in, const std::string& what) {
  torch::NoGradGuard g;
  a->eval();
  b->eval();
  const auto x = a->forward(in), y = b->forward(in);
  EXPECT_LT(MaxDiff(x.frames, y.frames), 1e-5) << what;
  EXPECT_LT(MaxDiff(x.distributions, y.distributions), 1e-5) << what;
  EXPECT_LT(MaxDiff(x.states, y.states), 1e-5) << what;
  // a change that mattered would show far above rounding
  EXPECT_GT(x.frames.abs().max().item<double>(), 0.1) << what;
}

// the first training step's backward (an L1 frame loss); the parameters with their gradients
torch::OrderedDict<std::string, torch::Tensor> FirstBackward(VideoPredictor& net) {
  const auto in = Batch(1, /*with_targets=*/true);
  net->train();
  (net->forward(in).frames - in.targets).abs().mean().backward();
  return net->named_parameters();
}

TEST(GrowPredictor, TheWiderNetworkPredictsWhatTheTrainedOneDoes) {
  auto small = Trained(Shipped());
  auto to = Shipped().encoder_widths({8, 12, 16}).decoder_widths({12, 8});
  auto grown = GrowPredictor(small, to);
  EXPECT_EQ(grown->options.encoder_widths(), (std::vector<int64_t>{8, 12, 16}));
  ExpectSamePredictions(small, grown, Batch(1), "widths x2");
  // widths that are not multiples where no layer norm reads them
  auto odd = GrowPredictor(small, Shipped().encoder_widths({5, 12, 16}).decoder_widths({9, 7}));
  ExpectSamePredictions(small, odd, Batch(1), "plain levels widened by 1, 3, 3");
}

TEST(GrowPredictor, LargerKernelsALatentAndPerCameraNetworksPreserveThePredictions) {
  auto small = Trained(Shipped());
  auto k5 = GrowPredictor(small, Shipped().kernel_size(5));
  ExpectSamePredictions(small, k5, Batch(1), "kernels 3 -> 5");
  for (const std::string prior : {"fixed", "learned"}) {
    auto latent = GrowPredictor(small, Shipped().nz(4).prior(prior).encoder_widths({8, 12, 16}));
    ExpectSamePredictions(small, latent, Batch(1), "nz 0 -> 4, prior " + prior);
  }
  // a stochastic network grows with its inference network and learned prior
  auto stochastic = Trained(Shipped().nz(2).prior("learned"));
  auto wide = GrowPredictor(stochastic, Shipped().nz(2).prior("learned").encoder_widths({8, 12, 24}));
  ExpectSamePredictions(stochastic, wide, Batch(1), "stochastic, widened");
  auto cams = VideoPredictorOptions(2, 16, 24).encoder_widths({4, 6, 8}).decoder_widths({6, 4}).num_flows(2).nz(0);
  auto two = Trained(cams);
  ExpectSamePredictions(two, GrowPredictor(two, VideoPredictorOptions(cams).encoder_widths({8, 12, 16})), Batch(2),
                        "two cameras");
  auto per_camera = Trained(VideoPredictorOptions(cams).shared_views(false));
  ExpectSamePredictions(per_camera,
                        GrowPredictor(per_camera, VideoPredictorOptions(cams).shared_views(false).kernel_size(5)
                                                      .decoder_widths({8, 8})),
                        Batch(2), "one network per camera");
}

TEST(GrowPredictor, TrainingGivesTheLossOfTheTrainedNetworkAndSeparatesTheCopies) {
  auto small = Trained(Shipped());
  auto to = Shipped().encoder_widths({8, 12, 16}).decoder_widths({12, 8});
  auto in = Batch(1, /*with_targets=*/true);
  in.teacher_forcing = 0.5;
  auto loss = [&](VideoPredictor& net) {
    net->train();
    auto out = net->forward(in);
    return (out.frames - in.targets).abs().mean() + out.flow_tv * 1e-3;
  };
  for (const double noise : {0.0, 0.1}) {
    GrowOptions g;
    g.split_noise = noise;
    auto grown = GrowPredictor(small, to, g);
    auto l = loss(grown);
    EXPECT_NEAR(l.item<double>(), loss(small).item<double>(), 1e-6);
    l.backward();
    // the gradients of a channel and its copy (channel + 4 at level 0)
    const auto grad = grown->named_parameters()["enc_convs.0.weight"].grad();
    const double apart = MaxDiff(grad.narrow(0, 0, 4), grad.narrow(0, 4, 4));
    if (noise == 0)
      EXPECT_LT(apart, 1e-7) << "equal shares: the copies get equal gradients and stay copies";
    else
      EXPECT_GT(apart, 1e-5) << "unequal shares: the copies learn apart";
  }
}

TEST(GrowPredictor, AddedConvLstmsStartAddingZeroThenLearn) {
  auto small = Trained(Shipped());
  const auto added = Shipped().encoder_added_lstm({1, 0, 0}).decoder_added_lstm({1, 1});
  auto grown = GrowPredictor(small, added);
  ExpectSamePredictions(small, grown, Batch(1), "conv-LSTMs added at 8x12 and in both decoder levels");
  // the scales get a gradient at once: the cells join in from the first step
  const auto params = FirstBackward(grown);
  for (const char* name : {"enc_added_0_scale", "dec_added_0_scale", "dec_added_1_scale"}) {
    ASSERT_TRUE(params.contains(name)) << name;
    EXPECT_EQ(params[name].abs().max().item<double>(), 0.0) << name;
    EXPECT_GT(params[name].grad().abs().max().item<double>(), 0.0) << name;
  }
  // a trained network with added cells widens like any other
  auto with_cells = Trained(added);
  ExpectSamePredictions(with_cells, GrowPredictor(with_cells, VideoPredictorOptions(added).encoder_widths({8, 12, 16})
                                                                  .decoder_widths({12, 8})),
                        Batch(1), "added cells, widths x2");
  EXPECT_EQ(testing::ErrorOf([&] { CheckGrowth(added, Shipped().decoder_added_lstm({1, 0}), "x"); }),
            "x: model.encoder_added_lstm [] removes the trained network's added conv-LSTM at level 0 ([1, 0, 0]); "
            "growth only adds");
  EXPECT_EQ(testing::ErrorOf([&] { CheckGrowth(added, VideoPredictorOptions(added).decoder_widths({6, 6}), "x"); }),
            "x: the added conv-LSTM at level 1 (model.decoder_added_lstm) grows by a whole multiple of its width 4, "
            "got 6");
}

TEST(GrowPredictor, AFullResolutionHeadStartsAddingZeroThenLearns) {
  auto small = Trained(Shipped());
  auto grown = GrowPredictor(small, Shipped().full_res_head(4));
  ExpectSamePredictions(small, grown, Batch(1), "a full-resolution head added");
  // its output layer gets a gradient at once, and a step of it changes the prediction
  const auto params = FirstBackward(grown);
  ASSERT_TRUE(params.contains("full_res_out.weight"));
  EXPECT_EQ(params["full_res_out.weight"].abs().max().item<double>(), 0.0);
  EXPECT_GT(params["full_res_out.weight"].grad().abs().max().item<double>(), 0.0);
  {
    torch::NoGradGuard g;
    params["full_res_out.weight"].sub_(params["full_res_out.weight"].grad().sign() * 0.05);
  }
  grown->eval();
  small->eval();
  torch::NoGradGuard g;
  EXPECT_GT(MaxDiff(grown->forward(Batch(1)).frames, small->forward(Batch(1)).frames), 1e-4);
  // a trained network with the head widens like any other
  auto with_head = Trained(Shipped().full_res_head(4));
  ExpectSamePredictions(with_head, GrowPredictor(with_head, Shipped().full_res_head(4).encoder_widths({8, 12, 16})
                                                                .decoder_widths({12, 8})),
                        Batch(1), "a full-resolution head, widths x2");
  EXPECT_EQ(testing::ErrorOf([&] { CheckGrowth(Shipped().full_res_head(4), Shipped().full_res_head(8), "x"); }),
            "x: model.full_res_head must stay 4 (a full-resolution head can be added, not resized), got 8");
  EXPECT_EQ(testing::ErrorOf([&] { VideoPredictor(Shipped().full_res_head(4).transform("cdna")); }),
            "VideoPredictor: model.full_res_head refines the flow transform's heads; set it to 0 with model.transform "
            "= 'cdna'");
}

// A grown network's new inputs of `param` (its input channels from..from+count
// of `inputs`): zero weights, a gradient at the first step, and wired (weights
// on them alone change the prediction).
void ExpectNewInputsStartAtZeroAndMatter(VideoPredictor small, VideoPredictor grown, const std::string& param,
                                         int64_t inputs, int64_t from, int64_t count) {
  const auto params = FirstBackward(grown);
  const auto w = params[param];
  ASSERT_EQ(w.size(1), inputs) << param;
  EXPECT_EQ(w.narrow(1, from, count).abs().max().item<double>(), 0.0) << param;
  EXPECT_GT(w.grad().narrow(1, from, count).abs().max().item<double>(), 0.0) << param;
  {
    torch::NoGradGuard g;
    w.narrow(1, from, count).add_(torch::randn_like(w.narrow(1, from, count)) * 0.2);
  }
  grown->eval();
  small->eval();
  torch::NoGradGuard g;
  EXPECT_GT(MaxDiff(grown->forward(Batch(1)).frames, small->forward(Batch(1)).frames), 1e-4) << param;
}

// A network grown with one input added (`with`: the shipped options and it):
// the same predictions, the new inputs of `param` at zero and wired, a network
// trained with it widens to the same predictions, and growth cannot take it
// away (`refusal`: CheckGrowth's message, where = "x"). Returns the trained one.
VideoPredictor ExpectAnAddedInput(const VideoPredictorOptions& with, const std::string& what, const std::string& param,
                                  int64_t inputs, int64_t from, int64_t count, const std::string& refusal) {
  auto small = Trained(Shipped());
  auto grown = GrowPredictor(small, with);
  ExpectSamePredictions(small, grown, Batch(1), what);
  ExpectNewInputsStartAtZeroAndMatter(small, grown, param, inputs, from, count);
  auto trained = Trained(with);
  auto wider = with;
  wider.encoder_widths({8, 12, 16}).decoder_widths({12, 8});
  ExpectSamePredictions(trained, GrowPredictor(trained, wider), Batch(1), what + ", widths x2");
  EXPECT_EQ(testing::ErrorOf([&] { CheckGrowth(with, Shipped(), "x"); }), refusal);
  return trained;
}

TEST(GrowPredictor, TheActionAtEveryLevelStartsWithZeroWeightsThenLearns) {
  // level 0 (a convolution) reads its width 4, then 4 + 5 + 4 more channels (action, state, camera embedding)
  ExpectAnAddedInput(Shipped().condition_all_levels(true), "the condition at every level", "enc_lstms.0.weight",
                     4 + 4 + 5 + 4, 4, 13,
                     "x: model.condition_all_levels must stay true (the trained network reads the action at every "
                     "level; growth only adds inputs)");
}

TEST(GrowPredictor, ThePreviousFrameAsAnInputStartsWithZeroWeightsThenLearns) {
  // the first convolution reads the frame fed in, then the 3 channels of the one before
  auto with_prev = ExpectAnAddedInput(Shipped().previous_frame_input(true), "the previous frame as an input",
                                      "enc_convs.0.weight", 6, 3, 3,
                                      "x: model.previous_frame_input must stay true (the trained network reads the "
                                      "frame before; growth only adds inputs)");
  EXPECT_GT(with_prev->MacsPerFrame(), Trained(Shipped())->MacsPerFrame());
}

TEST(GrowPredictor, TheCarriedFlowsStartWithZeroWeightsThenLearn) {
  // the 1×1 convolution reads the step before's motion (x, y)
  auto with_carry = ExpectAnAddedInput(Shipped().carry_flows(true), "the flows carried on", "carry_head.weight", 2, 0, 2,
                                       "x: model.carry_flows must stay true (the trained network carries its flows "
                                       "on; growth only adds inputs)");
  EXPECT_GT(with_carry->MacsPerFrame(), Trained(Shipped())->MacsPerFrame());
  EXPECT_EQ(testing::ErrorOf([&] { CheckOptions(Shipped().carry_flows(true).transform("cdna"), "x"); }),
            "x: model.carry_flows carries the flow transform's flows on; set it to false with model.transform = 'cdna'");
}

TEST(GrowPredictor, RefusesWhatIsNotGrowth) {
  auto small = Trained(Shipped());
  EXPECT_EQ(testing::ErrorOf([&] { GrowPredictor(small, Shipped().encoder_widths({4, 9, 8})); }),
            "growing the predictor: model.encoder_widths [4, 9, 8]: the conv-LSTM at level 1 grows by a whole multiple "
            "of its width 6 (its layer norm must see every value equally often), got 9");
  EXPECT_EQ(testing::ErrorOf([&] { GrowPredictor(small, Shipped().encoder_widths({2, 6, 8})); }),
            "growing the predictor: model.encoder_widths [2, 6, 8] is narrower than the trained [4, 6, 8] at level 0; "
            "growth only widens");
  EXPECT_EQ(testing::ErrorOf([&] { CheckGrowth(Shipped(), Shipped().encoder_widths({4, 6, 8, 8}).decoder_widths({8, 6, 4})
                                                   .encoder_lstm({0, 1, 1, 1}), "run.toml"); }),
            "run.toml: model.encoder_lstm must stay [0, 1, 1] to grow the trained network (got [0, 1, 1, 1]); growth "
            "widens levels, enlarges kernels, adds conv-LSTMs, a full-resolution head, the condition at every level, "
            "the previous frame as an input, the flows carried on and a latent, nothing else");
  EXPECT_EQ(testing::ErrorOf([&] { CheckGrowth(Shipped(), Shipped().kernel_size(1), "x"); }),
            "x: model.kernel_size 1 is smaller than the trained network's 3; growth only enlarges kernels");
  EXPECT_EQ(testing::ErrorOf([&] { CheckGrowth(Shipped().nz(2), Shipped().nz(4), "x"); }),
            "x: model.nz must stay 2 (a latent can be added to a deterministic network, not resized), got 4");
  EXPECT_EQ(testing::ErrorOf([&] { CheckGrowth(Shipped(), Shipped().transform("cdna"), "x"); }),
            "x: model.transform must stay flow to grow the trained network (got cdna); growth widens levels, enlarges "
            "kernels, adds conv-LSTMs, a full-resolution head, the condition at every level, the previous frame as an "
            "input, the flows carried on and a latent, nothing else");
}

}  // namespace
}  // namespace vmpc::predictor
