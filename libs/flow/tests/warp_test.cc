#include "vmpc/flow/warp.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

namespace vmpc::flow {
namespace {

// An 8×8 image whose value at (x, y) is 10 y + x.
torch::Tensor Ramp() {
  auto g = PixelGrid(8, 8, torch::kFloat32);
  return (g[1] * 10 + g[0]).view({1, 1, 8, 8});
}

TEST(Warp, ConventionOnHandMadeExample) {
  // warp(I, F)(p) = I(p + F(p)): with F = (1, 2) the value at (3, 4) is I(4, 6) = 64
  auto flow = torch::zeros({1, 2, 8, 8});
  flow[0][0].fill_(1);
  flow[0][1].fill_(2);
  auto out = Warp(Ramp(), flow);
  EXPECT_FLOAT_EQ(out[0][0][4][3].item<float>(), 64.0f);
  // content moved by (-1, -2): the pixel showing I(4, 6) now sits at (3, 4)
  // sub-pixel: F = (0.5, 0) samples halfway between columns
  flow.zero_();
  flow[0][0].fill_(0.5);
  EXPECT_FLOAT_EQ(Warp(Ramp(), flow)[0][0][2][2].item<float>(), 22.5f);
  // border padding: beyond the edge, the edge value
  flow.zero_();
  flow[0][0].fill_(5);
  EXPECT_FLOAT_EQ(Warp(Ramp(), flow)[0][0][0][6].item<float>(), 7.0f);
}

TEST(Warp, SamplingGridIsGridSamplesNormalisedCoordinates) {
  // grid_sample with align_corners: -1 and 1 are the centres of the border pixels
  torch::manual_seed(2);
  const int64_t H = 6, W = 7;
  auto flow = torch::randn({3, 2, H, W}) * 2;
  const auto grid = SamplingGrid(flow);
  ASSERT_EQ(grid.sizes(), (std::vector<int64_t>{3, H, W, 2}));
  for (int64_t y : {0, 2, 5})
    for (int64_t x : {0, 3, 6}) {
      const double gx = (x + flow[1][0][y][x].item<double>()) * 2.0 / (W - 1) - 1;
      const double gy = (y + flow[1][1][y][x].item<double>()) * 2.0 / (H - 1) - 1;
      EXPECT_NEAR(grid[1][y][x][0].item<double>(), gx, 1e-5);
      EXPECT_NEAR(grid[1][y][x][1].item<double>(), gy, 1e-5);
    }
  // one grid serves maps with any number of channels
  EXPECT_EQ(Sample(torch::rand({3, 5, H, W}), grid).sizes(), (std::vector<int64_t>{3, 5, H, W}));
}

TEST(Warp, ZeroFlowIsIdentity) {
  auto img = torch::rand({2, 3, 8, 8});
  EXPECT_TRUE(torch::allclose(Warp(img, torch::zeros({2, 2, 8, 8})), img, 1e-6, 1e-6));
}

TEST(Warp, SplatSumsToOneAndHitsNeighbours) {
  auto pts = torch::tensor({{{2.25f, 3.5f}, {7.0f, 0.0f}}});
  auto d = SplatPoints(pts, 8, 8);
  EXPECT_NEAR(d[0][0].sum().item<float>(), 1.0f, 1e-6);
  EXPECT_NEAR(d[0][0][3][2].item<float>(), 0.75f * 0.5f, 1e-6);
  EXPECT_NEAR(d[0][0][4][3].item<float>(), 0.25f * 0.5f, 1e-6);
  EXPECT_NEAR(d[0][1][0][7].item<float>(), 1.0f, 1e-6);
}

TEST(Warp, ConstantFlowMovesADeltaByMinusFlow) {
  // a delta at (3, 3), warped with F = (-2, -1), is found at (5, 4)
  auto d = SplatPoints(torch::tensor({{{3.0f, 3.0f}}}), 8, 8);
  auto flow = torch::zeros({1, 2, 8, 8});
  flow[0][0].fill_(-2);
  flow[0][1].fill_(-1);
  auto moved = Warp(d, flow);
  EXPECT_NEAR(moved[0][0][4][5].item<float>(), 1.0f, 1e-6);
}

TEST(Warp, SampleAtExpectedDistanceAndPosition) {
  auto s = SampleAt(Ramp(), torch::tensor({{{1.5f, 2.0f}}}));
  EXPECT_FLOAT_EQ(s[0][0][0].item<float>(), 21.5f);
  auto d = SplatPoints(torch::tensor({{{0.0f, 0.0f}}}), 8, 8);
  EXPECT_NEAR(ExpectedDistance(d, torch::tensor({{{3.0f, 4.0f}}}))[0][0].item<float>(), 5.0f, 1e-5);
  auto mean = ExpectedPosition(SplatPoints(torch::tensor({{{2.25f, 5.5f}, {7.0f, 0.0f}}}), 8, 8));  // [1, 2, 2]
  EXPECT_NEAR(mean[0][0][0].item<float>(), 2.25f, 1e-5);
  EXPECT_NEAR(mean[0][0][1].item<float>(), 5.5f, 1e-5);
  EXPECT_NEAR(mean[0][1][0].item<float>(), 7.0f, 1e-5);
  EXPECT_NEAR(mean[0][1][1].item<float>(), 0.0f, 1e-5);
  auto r = Renormalize(torch::zeros({1, 1, 8, 8}));
  EXPECT_NEAR(r.sum().item<float>(), 1.0f, 1e-6);
}

}  // namespace
}  // namespace vmpc::flow
