#include "vmpc/flow/patch.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

namespace vmpc::flow {
namespace {

TEST(PatchMedian, IsTheMedianOfEachChannelOverThePatch) {
  auto flow = torch::zeros({2, 8, 8});
  // a 5x5 patch around (3, 4): x values 0..24, y all 2 except 12 outliers of 100
  int n = 0;
  for (int y = 2; y <= 6; ++y)
    for (int x = 1; x <= 5; ++x) {
      flow[0][y][x] = static_cast<float>(n);
      flow[1][y][x] = n < 12 ? 100.0f : 2.0f;
      ++n;
    }
  flow[0][0][0] = 1000;  // outside the patch
  const auto m = PatchMedian(flow, {3.2, 3.6}, 5);  // nearest pixel (3, 4)
  EXPECT_FLOAT_EQ(m[0], 12);
  EXPECT_FLOAT_EQ(m[1], 2);
  // at the corner the patch is clipped to 3x3 = pixels x, y in 0..2
  auto g = torch::zeros({2, 8, 8});
  g[0][0][0] = 9;
  g[0][1][1] = 9;
  g[0][2][2] = 9;
  g[0][0][1] = 9;
  g[0][0][2] = 9;  // 5 of 9 values are 9: the median is 9
  EXPECT_FLOAT_EQ(PatchMedian(g, {0, 0}, 5)[0], 9);
  // an even count takes the mean of the middle two: 2x2 patch of 1, 2, 3, 4
  auto h = torch::zeros({2, 2, 2});
  h[0][0][0] = 1;
  h[0][0][1] = 2;
  h[0][1][0] = 3;
  h[0][1][1] = 4;
  EXPECT_FLOAT_EQ(PatchMedian(h, {0, 0}, 5)[0], 2.5);
  EXPECT_EQ(PatchSize(48), 5);
  EXPECT_EQ(PatchSize(96), 11);
}

TEST(PatchError, IsTheMeanAbsoluteDifferenceOverThePatch) {
  auto a = torch::zeros({3, 10, 10}), b = torch::zeros({3, 10, 10});
  b[0][5][5] = 0.75;  // one value in a 5x5x3 patch
  EXPECT_NEAR(PatchError(a, b, {5, 5}, 5), 0.75 / 75, 1e-7);
  EXPECT_NEAR(PatchError(a, b, {0, 0}, 5), 0, 1e-9);
}

}  // namespace
}  // namespace vmpc::flow
