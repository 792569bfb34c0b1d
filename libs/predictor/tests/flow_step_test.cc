#include "flow_step.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/flow/warp.h"
#include "vmpc/predictor/video_predictor.h"
#include "vmpc/testing/error_of.h"

namespace vmpc::predictor {
namespace {
namespace F = torch::nn::functional;

// the unfused chain, as video_predictor.cc's ATen branch computes it
torch::Tensor Unfused(const torch::Tensor& heads, const torch::Tensor& first, const torch::Tensor& cur,
                      const torch::Tensor& prev, int64_t M, int64_t nf) {
  const int64_t N = first.size(0), H = first.size(2), W = first.size(3);
  const auto up = F::interpolate(
      heads, F::InterpolateFuncOptions().size(std::vector<int64_t>{H, W}).mode(torch::kBilinear).align_corners(false));
  const auto parts = up.split({M, 4 * nf}, 1);
  const auto ms = torch::softmax(parts[0], 1).split(1, 1);
  const auto flows = parts[1].view({N, 2 * nf, 2, H, W}).unbind(1);
  torch::Tensor y = first * ms[M - 2];
  y.addcmul_(cur, ms[M - 1]);
  for (int64_t k = 0; k < 2 * nf; ++k)
    y.addcmul_(flow::Sample(k < nf ? cur : prev, flow::SamplingGrid(flows[k])), ms[k]);
  return y;
}

struct Step {
  torch::Tensor heads, first, cur, prev;
};

Step RandomStep(int64_t N, int64_t C, int64_t H, int64_t W, int64_t nf, double flow_px) {
  torch::manual_seed(7);
  const int64_t M = 2 * nf + 2;
  Step s;
  s.heads = torch::randn({N, M + 4 * nf, H / 2, W / 2});
  s.heads.narrow(1, M, 4 * nf).mul_(flow_px);  // flows of a few pixels, many reaching past the border
  s.first = torch::rand({N, C, H, W});
  s.cur = torch::rand({N, C, H, W});
  s.prev = torch::rand({N, C, H, W});
  return s;
}

TEST(FusedFlowStep, GivesTheUnfusedChainsNumbers) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the fused kernel";
  torch::NoGradGuard no_grad;
  for (const auto& [C, nf] : {std::pair<int64_t, int64_t>{4, 2}, {3, 1}, {5, 4}}) {
    const auto s = RandomStep(6, C, 48, 64, nf, 4.0);
    const int64_t M = 2 * nf + 2;
    ASSERT_TRUE(detail::FusedFlowStepApplies(s.heads, s.first, s.cur, s.prev, M, nf));
    const auto fused = detail::FusedFlowStep(s.heads, s.first, s.cur, s.prev, M, nf);
    const auto ref = Unfused(s.heads, s.first, s.cur, s.prev, M, nf);
    const auto unequal = (fused != ref).sum().item<int64_t>();
    // bit for bit where ATen runs its AVX2 kernels (this project's machines);
    // within float rounding wherever it runs others
    EXPECT_LE((fused - ref).abs().max().item<float>(), 1e-6f) << "C " << C << " nf " << nf;
    RecordProperty("unequal_elements_C" + std::to_string(C), static_cast<int>(unequal));
  }
}

TEST(FusedFlowStep, AppliesOnlyWhereItCanComputeTheStep) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the fused kernel";
  const auto s = RandomStep(2, 4, 48, 64, 2, 1.0);
  EXPECT_TRUE(detail::FusedFlowStepApplies(s.heads, s.first, s.cur, s.prev, 6, 2));
  EXPECT_FALSE(detail::FusedFlowStepApplies(s.heads.clone().requires_grad_(), s.first, s.cur, s.prev, 6, 2));
  EXPECT_FALSE(detail::FusedFlowStepApplies(s.heads.to(torch::kDouble), s.first, s.cur, s.prev, 6, 2));
  EXPECT_FALSE(detail::FusedFlowStepApplies(s.heads, s.first, s.cur, s.prev, 6, 3));  // the heads' channels
  const auto odd = RandomStep(2, 4, 48, 60, 2, 1.0);  // W = 60: not a multiple of 8
  EXPECT_FALSE(detail::FusedFlowStepApplies(odd.heads, odd.first, odd.cur, odd.prev, 6, 2));
  EXPECT_EQ(testing::ErrorOf([&] { detail::FusedFlowStep(odd.heads, odd.first, odd.cur, odd.prev, 6, 2); }),
            "FusedFlowStep: not applicable to heads [2, 14, 24, 30] and frames [2, 4, 48, 60] (ask "
            "FusedFlowStepApplies first)");
}

TEST(FusedFlowStep, ARolloutGivesTheUnfusedRolloutsNumbers) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the fused kernel";
  torch::manual_seed(3);
  VideoPredictor net(VideoPredictorOptions(1, 48, 64).encoder_widths({4, 8, 8}).decoder_widths({8, 4}).num_flows(2).nz(0));
  torch::NoGradGuard no_grad;
  for (auto& p : net->parameters()) p.normal_(0, 0.3);  // far from the initialisation: flows of pixels
  RolloutInput in;
  in.context = torch::rand({5, 2, 3, 48, 64});
  in.camera = torch::zeros({5}, torch::kLong);
  in.state = torch::randn({5, 5});
  in.actions = torch::randn({5, 15, 4});
  in.keep_masks = false;
  for (const bool with_distributions : {true, false}) {
    in.distributions = with_distributions ? flow::Renormalize(torch::rand({5, 1, 48, 64})) : torch::Tensor();
    in.fused = true;
    const auto fused = net->forward(in);
    in.fused = false;
    const auto ref = net->forward(in);
    EXPECT_LE((fused.frames - ref.frames).abs().max().item<float>(), 1e-5f) << with_distributions;
    EXPECT_LE((fused.states - ref.states).abs().max().item<float>(), 1e-5f) << with_distributions;
    if (with_distributions) {
      EXPECT_LE((fused.distributions - ref.distributions).abs().max().item<float>(), 1e-5f);
    }
    // the chain moved something: the frames are not the context's
    EXPECT_GT((ref.frames.select(1, 14) - in.context.select(1, 1)).abs().mean().item<float>(), 1e-3f);
  }
}

}  // namespace
}  // namespace vmpc::predictor
