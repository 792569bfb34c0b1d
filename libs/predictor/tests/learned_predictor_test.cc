#include "vmpc/predictor/learned_predictor.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::predictor {
namespace {

PredictorRunInfo Info() {
  PredictorRunInfo info;
  info.camera_names = {"front", "side"};
  info.image_height = 16;
  info.image_width = 24;
  info.action_low = {-0.07f, -0.07f, -0.2f, -0.78f};
  info.action_high = {0.07f, 0.07f, 0.2f, 0.78f};
  info.stats.action_std = {0.03, 0.03, 0.08, 0.17};
  info.stats.state_std = {0.1, 0.1, 0.05, 1.0, 1.0};
  return info;
}

PredictorInput Input(int64_t B) {
  torch::manual_seed(1);
  PredictorInput in;
  in.context = torch::rand({1, 2, 2, 3, 16, 24}).expand({B, 2, 2, 3, 16, 24});  // broadcast, not copied
  in.state = torch::zeros({B, 5});
  in.actions = torch::randn({B, 3, 4}) * 0.03;
  in.distributions = torch::full({B, 2, 1, 16, 24}, 1.0 / (16 * 24));
  in.seed = 5;
  return in;
}

TEST(LearnedPredictor, SaveLoadGivesIdenticalOutputs) {
  vmpc::testing::TempDir dir;
  VideoPredictor net(VideoPredictorOptions(2, 16, 24).encoder_widths({4, 8, 8}).decoder_widths({8, 4}).nz(2));
  LearnedPredictor::Save(dir.path(), net, Info());
  LearnedPredictor a(net, Info(), torch::kCPU);
  auto b = LearnedPredictor::Load(dir.path(), torch::kCPU);
  const auto oa = a.Predict(Input(4)), ob = b->Predict(Input(4));
  EXPECT_TRUE(torch::equal(oa.frames, ob.frames));
  EXPECT_TRUE(torch::equal(oa.distributions, ob.distributions));
  EXPECT_EQ(oa.frames.sizes(), (std::vector<int64_t>{4, 3, 2, 3, 16, 24}));
  EXPECT_EQ(oa.distributions.sizes(), (std::vector<int64_t>{4, 3, 2, 1, 16, 24}));
  EXPECT_EQ(oa.states.sizes(), (std::vector<int64_t>{4, 3, 5}));
  EXPECT_EQ(b->info().stats.action_std[2], 0.08);
  EXPECT_EQ(b->camera_names(), Info().camera_names);
}

// The planner's cost asks for distributions only: no frames come back, and
// the distributions and states are those of the full call.
TEST(LearnedPredictor, WithoutFramesGivesTheSameDistributionsAndStates) {
  for (bool shared : {true, false}) {
    VideoPredictor net(VideoPredictorOptions(2, 16, 24).encoder_widths({4, 8, 8}).decoder_widths({8, 4}).nz(2)
                           .shared_views(shared));
    LearnedPredictor p(net, Info(), torch::kCPU);
    PredictorInput lean = Input(3);
    lean.want_frames = false;
    const auto full = p.Predict(Input(3)), part = p.Predict(lean);
    EXPECT_FALSE(part.frames.defined()) << shared;
    EXPECT_TRUE(torch::equal(full.distributions, part.distributions)) << shared;
    EXPECT_TRUE(torch::equal(full.states, part.states)) << shared;
  }
}

// On the CPU the planner's network holds its convolution weights channels-last
// (oneDNN's layout): the same predictions as the plain layout, to float rounding.
TEST(LearnedPredictor, ChannelsLastWeightsPredictWhatThePlainLayoutPredicts) {
  for (bool shared : {true, false}) {
    VideoPredictor net(VideoPredictorOptions(2, 16, 24).encoder_widths({4, 8, 8}).encoder_lstm({1, 1, 1})
                           .decoder_widths({8, 4}).nz(2).prior("learned").shared_views(shared));
    LearnedPredictor p(net, Info(), torch::kCPU);
    int64_t four_d = 0;
    for (const auto& w : p.net()->parameters())
      if (w.dim() == 4) {
        ++four_d;
        EXPECT_TRUE(w.is_contiguous(torch::MemoryFormat::ChannelsLast) && !w.is_contiguous()) << w.sizes();
      }
    EXPECT_GT(four_d, 10);
    PredictorInput lean = Input(3);
    lean.want_frames = false;
    const auto fast = p.Predict(Input(3)), fast_lean = p.Predict(lean);
    {
      torch::NoGradGuard g;
      for (auto& w : p.net()->parameters()) w.set_data(w.contiguous());
    }
    const auto plain = p.Predict(Input(3)), plain_lean = p.Predict(lean);
    EXPECT_LT((fast.frames - plain.frames).abs().max().item<double>(), 1e-5) << shared;
    EXPECT_LT((fast.distributions - plain.distributions).abs().max().item<double>(), 1e-5) << shared;
    EXPECT_LT((fast.states - plain.states).abs().max().item<double>(), 1e-5) << shared;
    EXPECT_LT((fast_lean.distributions - plain_lean.distributions).abs().max().item<double>(), 1e-5) << shared;
  }
}

TEST(LearnedPredictor, SaveLoadKeepsTheLearnedPriorAndPerCameraNetworks) {
  vmpc::testing::TempDir dir;
  VideoPredictor net(VideoPredictorOptions(2, 16, 24).encoder_widths({4, 8, 8}).decoder_widths({8, 4}).nz(2)
                         .prior("learned").prior_hidden(6).shared_views(false));
  LearnedPredictor::Save(dir.path(), net, Info());
  LearnedPredictor a(net, Info(), torch::kCPU);
  auto b = LearnedPredictor::Load(dir.path(), torch::kCPU);
  const auto oa = a.Predict(Input(4)), ob = b->Predict(Input(4));
  EXPECT_TRUE(torch::equal(oa.frames, ob.frames));
  EXPECT_TRUE(torch::equal(oa.distributions, ob.distributions));
  EXPECT_EQ(b->net()->options.prior(), "learned");
  EXPECT_EQ(b->net()->options.prior_hidden(), 6);
  EXPECT_FALSE(b->net()->options.shared_views());
}

TEST(LearnedPredictor, BadInputNamesTheTensor) {
  VideoPredictor net(VideoPredictorOptions(2, 16, 24).encoder_widths({4, 8, 8}).decoder_widths({8, 4}));
  LearnedPredictor p(net, Info(), torch::kCPU);
  auto in = Input(2);
  in.context = torch::rand({2, 2, 1, 3, 16, 24});
  try {
    p.Predict(in);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "predictor context must be [B, 2, 2, 3, 16, 24], got [2, 2, 1, 3, 16, 24]");
  }
}

TEST(LearnedPredictor, LoadFromAMissingFolder) {
  try {
    LearnedPredictor::Load("/nonexistent/run", torch::kCPU);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/run is not a predictor run folder (needs model.pt and predictor.toml; "
                                     "train one with `vmpc train-predictor`)");
  }
}

TEST(LearnedPredictor, AnInconsistentRunFolderIsRefusedOnLoad) {
  vmpc::testing::TempDir dir;
  VideoPredictor net(VideoPredictorOptions(2, 16, 24).encoder_widths({4, 8, 8}).decoder_widths({8, 4}).nz(0));
  LearnedPredictor::Save(dir.path(), net, Info());
  const std::string toml = dir.path() + "/predictor.toml", text = ReadTextFile(toml);
  auto load_with = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    WriteTextFile(toml, t);
    return vmpc::testing::ErrorOf([&] { LearnedPredictor::Load(dir.path(), torch::kCPU); });
  };
  EXPECT_EQ(load_with("image_height = 16", "image_height = 32"),
            toml + ": [model] is 16x24 but [data] says the images are 32x24; the run folder is inconsistent (retrain, "
                   "or restore its predictor.toml)");
  EXPECT_EQ(load_with("kernel_size = 3", "kernel_size = 0"),
            toml + ": model.kernel_size must be an odd number from 1 to 15, got 0");
}

TEST(LearnedPredictor, TheRunTomlReadsBackEveryFieldEqualAndOlderFoldersReadTheirDefaults) {
  vmpc::testing::TempDir dir;
  VideoPredictorOptions o(2, 16, 24);  // every saved field off its default
  o.encoder_widths({4, 8, 12}).encoder_lstm({1, 0, 1}).decoder_widths({8, 6}).kernel_size(5).layer_norm(false);
  o.transform("cdna").num_flows(3).num_cdna_kernels(6).cdna_kernel_size(7).nz(2).prior("learned").prior_hidden(9);
  o.camera_embedding(3).shared_views(false);
  PredictorRunInfo info = Info();
  info.stats.action_mean = {1.0 / 3.0, -2.0 / 3.0, 1e-7, 0.1};
  const std::string toml = dir.path() + "/predictor.toml", text = PredictorRunToml(o, info);
  WriteTextFile(toml, text);
  VideoPredictorOptions back(1, 8, 8);
  PredictorRunInfo back_info;
  ParsePredictorRunToml(toml, &back, &back_info);
  EXPECT_EQ(PredictorRunToml(back, back_info), text);
  EXPECT_EQ(back_info.stats.action_mean, info.stats.action_mean);  // every digit
  EXPECT_EQ(back.encoder_lstm(), o.encoder_lstm());
  EXPECT_EQ(back.prior_hidden(), 9);
  // a folder of before the learned prior and per-camera networks
  std::string old = text;
  for (const char* key : {"prior = ", "prior_hidden = ", "shared_views = "}) {
    const auto at = old.find(std::string("\n") + key) + 1;
    old.erase(at, old.find('\n', at) + 1 - at);
  }
  WriteTextFile(toml, old);
  ParsePredictorRunToml(toml, &back, &back_info);
  EXPECT_EQ(back.prior(), "fixed");
  EXPECT_EQ(back.prior_hidden(), 32);
  EXPECT_TRUE(back.shared_views());
  // any other key is required
  std::string no_nz = text;
  no_nz.erase(no_nz.find("nz = 2\n"), 7);
  WriteTextFile(toml, no_nz);
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { ParsePredictorRunToml(toml, &back, &back_info); }),
            toml + ": required key 'model.nz' is missing (an integer)");
}

}  // namespace
}  // namespace vmpc::predictor
