#include "vmpc/core/random.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vmpc {
namespace {

TEST(Random, DeriveSeedIsDeterministicAndSpreads) {
  EXPECT_EQ(DeriveSeed(7, {1, 2}), DeriveSeed(7, {1, 2}));
  EXPECT_NE(DeriveSeed(7, {1, 2}), DeriveSeed(7, {2, 1}));
  EXPECT_NE(DeriveSeed(7, {1}), DeriveSeed(8, {1}));
  EXPECT_NE(DeriveSeed(7, {}), DeriveSeed(7, {0}));
}

TEST(Random, SameSeedSameStream) {
  Rng a(42), b(42);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.Normal(), b.Normal());
}

TEST(Random, DistributionMoments) {
  Rng rng(3);
  const int n = 20000;
  double sum = 0, sq = 0, usum = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.Normal(1.0, 2.0);
    sum += x;
    sq += x * x;
    usum += rng.Uniform(-1, 3);
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 1.0, 0.05);
  EXPECT_NEAR(std::sqrt(sq / n - mean * mean), 2.0, 0.05);
  EXPECT_NEAR(usum / n, 1.0, 0.03);
}

TEST(Random, IntCoversInclusiveRange) {
  Rng rng(5);
  int seen[4] = {0, 0, 0, 0};
  for (int i = 0; i < 400; ++i) {
    const auto v = rng.Int(0, 3);
    ASSERT_GE(v, 0);
    ASSERT_LE(v, 3);
    ++seen[v];
  }
  for (int c : seen) EXPECT_GT(c, 50);
}

}  // namespace
}  // namespace vmpc
