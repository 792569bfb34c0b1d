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
                      const torch::Tensor& prev, int64_t M, int64_t nf, const torch::Tensor& residual = {}) {
  const int64_t N = first.size(0), H = first.size(2), W = first.size(3);
  auto up = F::interpolate(
      heads, F::InterpolateFuncOptions().size(std::vector<int64_t>{H, W}).mode(torch::kBilinear).align_corners(false));
  if (residual.defined()) up = up + residual;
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

TEST(FusedFlowStep, TheKernelsRunOnEveryThread) {
  const int threads = at::get_num_threads();
  at::set_num_threads(2);
  const int used = detail::KernelThreads();
  at::set_num_threads(1);
  const int alone = detail::KernelThreads();
  at::set_num_threads(threads);
  EXPECT_EQ(used, 2) << "the predictor's at::parallel_for runs serially: its library is compiled without OpenMP";
  EXPECT_EQ(alone, 1);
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
  EXPECT_TRUE(detail::FusedFlowStepApplies(s.heads.clone().requires_grad_(), s.first, s.cur, s.prev, 6, 2));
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

// max |a - b| over max |b|
float RelativeError(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<float>() / std::max(b.abs().max().item<float>(), 1e-12f);
}

TEST(FusedFlowStep, ItsGradientsAreTheUnfusedChainsGradients) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the fused kernel";
  // C <= 8: the interleaved path; 10: the gathers'
  for (const auto& [C, nf] : {std::pair<int64_t, int64_t>{5, 2}, {3, 1}, {4, 4}, {10, 2}}) {
    const auto s = RandomStep(4, C, 48, 64, nf, 4.0);
    const int64_t M = 2 * nf + 2;
    const auto weights = torch::randn({4, C, 48, 64});  // loss = Σ weights · composite
    std::vector<torch::Tensor> grads[2];
    for (const bool fused : {true, false}) {
      std::vector<torch::Tensor> in{s.heads.clone().requires_grad_(), s.first.clone().requires_grad_(),
                                    s.cur.clone().requires_grad_(), s.prev.clone().requires_grad_()};
      const auto out = fused ? detail::FusedFlowStep(in[0], in[1], in[2], in[3], M, nf)
                             : Unfused(in[0], in[1], in[2], in[3], M, nf);
      (out * weights).sum().backward();
      for (const auto& t : in) grads[fused].push_back(t.grad());
    }
    const char* names[] = {"heads", "first", "cur", "prev"};
    for (size_t i = 0; i < 4; ++i) {
      ASSERT_TRUE(grads[1][i].defined()) << names[i];
      EXPECT_LE(RelativeError(grads[1][i], grads[0][i]), 1e-5f) << names[i] << " C " << C << " nf " << nf;
    }
    // the flows' part of the heads gets a gradient (not all clamped away)
    EXPECT_GT(grads[1][0].narrow(1, M, 4 * nf).abs().mean().item<float>(), 1e-3f);
  }
}

TEST(FusedFlowStep, AFullResolutionResidualOnTheHeadsGivesTheUnfusedNumbersAndGradients) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the fused kernel";
  const int64_t C = 4, nf = 2, M = 6;
  const auto s = RandomStep(3, C, 48, 64, nf, 3.0);
  torch::manual_seed(11);
  const auto residual = torch::randn({3, M + 4 * nf, 48, 64});
  EXPECT_FALSE(detail::FusedFlowStepApplies(s.heads, s.first, s.cur, s.prev, M, nf, residual.narrow(2, 0, 24)));
  ASSERT_TRUE(detail::FusedFlowStepApplies(s.heads, s.first, s.cur, s.prev, M, nf, residual));
  const auto weights = torch::randn({3, C, 48, 64});
  std::vector<torch::Tensor> grads[2];
  torch::Tensor outs[2];
  for (const bool fused : {true, false}) {
    std::vector<torch::Tensor> in{s.heads.clone().requires_grad_(), s.cur.clone().requires_grad_(),
                                  residual.clone().requires_grad_()};
    const auto out = fused ? detail::FusedFlowStep(in[0], s.first, in[1], s.prev, M, nf, in[2])
                           : Unfused(in[0], s.first, in[1], s.prev, M, nf, in[2]);
    (out * weights).sum().backward();
    outs[fused] = out.detach();
    for (const auto& t : in) grads[fused].push_back(t.grad());
  }
  EXPECT_LE((outs[1] - outs[0]).abs().max().item<float>(), 1e-6f);
  // the residual changes the step (a kernel that ignored it would match the residual-free chain)
  EXPECT_GT((outs[1] - Unfused(s.heads, s.first, s.cur, s.prev, M, nf)).abs().max().item<float>(), 0.1f);
  const char* names[] = {"heads", "cur", "residual"};
  for (size_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(grads[1][i].defined()) << names[i];
    EXPECT_LE(RelativeError(grads[1][i], grads[0][i]), 1e-5f) << names[i];
  }
}

TEST(FusedFlowStep, ItsGradientsGiveTheLossesFiniteDifferences) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the fused kernel";
  // a central difference along random directions, in float: the loss is
  // piecewise smooth (bilinear taps, clamped borders), so a loose tolerance
  const auto s = RandomStep(2, 5, 48, 64, 2, 2.0);
  const auto weights = torch::randn({2, 5, 48, 64});
  const auto loss = [&](const torch::Tensor& heads, const torch::Tensor& cur) {
    return (detail::FusedFlowStep(heads, s.first, cur, s.prev, 6, 2) * weights).sum();
  };
  const auto heads = s.heads.clone().requires_grad_(), cur = s.cur.clone().requires_grad_();
  loss(heads, cur).backward();
  torch::NoGradGuard no_grad;
  for (int trial = 0; trial < 3; ++trial) {
    const auto dh = torch::randn_like(heads), dc = torch::randn_like(cur);
    const double eps = 1e-3;
    const double numeric = (loss(s.heads + eps * dh, s.cur + eps * dc) - loss(s.heads - eps * dh, s.cur - eps * dc))
                               .item<double>() / (2 * eps);
    const double analytic = ((heads.grad() * dh).sum() + (cur.grad() * dc).sum()).item<double>();
    EXPECT_NEAR(numeric, analytic, 0.02 * std::abs(analytic) + 1.0) << "trial " << trial;
  }
}

TEST(FusedFlowStep, ATrainingRolloutGivesTheUnfusedLossAndGradients) {
  if (!detail::FusedFlowStepAvailable()) GTEST_SKIP() << "no AVX2 + FMA here, or built without the fused kernel";
  for (const int64_t full_res_head : {0, 4}) {
    SCOPED_TRACE("model.full_res_head " + std::to_string(full_res_head));
    torch::manual_seed(5);
    VideoPredictor net(VideoPredictorOptions(1, 48, 64)
                           .encoder_widths({4, 8, 8})
                           .decoder_widths({8, 4})
                           .num_flows(2)
                           .nz(0)
                           .full_res_head(full_res_head));
    {
      torch::NoGradGuard no_grad;
      for (auto& p : net->parameters()) p.normal_(0, 0.3);
    }
    RolloutInput in;
    in.context = torch::rand({3, 2, 3, 48, 64});
    in.camera = torch::zeros({3}, torch::kLong);
    in.state = torch::randn({3, 5});
    in.actions = torch::randn({3, 6, 4});
    in.targets = torch::rand({3, 6, 3, 48, 64});
    in.target_states = torch::randn({3, 6, 5});
    in.teacher_forcing = 0.5;
    in.keep_masks = false;
    in.distributions = flow::Renormalize(torch::rand({3, 2, 48, 64}));
    std::vector<torch::Tensor> grads[2];
    double losses[2] = {0, 0};
    for (const bool fused : {true, false}) {
      in.fused = fused;
      net->zero_grad();
      const auto out = net->forward(in);
      // the trainer's terms: frames, the flows' total variation, the distributions
      const auto loss =
          (out.frames - in.targets).abs().mean() + 0.1 * out.flow_tv + out.distributions.pow(2).sum() * 10;
      loss.backward();
      losses[fused] = loss.item<double>();
      for (const auto& p : net->parameters()) grads[fused].push_back(p.grad().clone());
    }
    EXPECT_NEAR(losses[1], losses[0], 1e-6 * std::abs(losses[0]));
    for (size_t i = 0; i < grads[0].size(); ++i)
      EXPECT_LE(RelativeError(grads[1][i], grads[0][i]), 1e-4f) << net->named_parameters().keys()[i];
  }
}

}  // namespace
}  // namespace vmpc::predictor
