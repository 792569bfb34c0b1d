#include "vmpc/robot/exploration.h"

#include <cmath>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/testing/field_list.h"

namespace vmpc::robot {
namespace {

TEST(Exploration, MacroActionsRepeatedAndClipped) {
  ExplorationOptions o;
  Rng rng(1);
  const auto a = SampleExploration(o, rng);
  ASSERT_EQ(a.size(), 30u);
  for (size_t m = 0; m < 10; ++m)
    for (size_t r = 1; r < 3; ++r) EXPECT_EQ(a[3 * m + r], a[3 * m]);
  o.sigma_xy = 1.0;  // clipping must bite
  o.sigma_yaw = 10.0;
  Rng rng2(2);
  int clipped = 0;
  for (const auto& x : SampleExploration(o, rng2)) {
    EXPECT_LE(std::abs(x[0]), 0.07);
    EXPECT_LE(std::abs(x[1]), 0.07);
    EXPECT_LE(std::abs(x[3]), M_PI / 4 + 1e-12);
    clipped += std::abs(x[0]) == 0.07;
  }
  EXPECT_GT(clipped, 0);
}

TEST(Exploration, SpreadMatchesSigma) {
  ExplorationOptions o;
  o.repeat = 1;
  o.macro_actions = 4000;
  Rng rng(3);
  double sz = 0;
  for (const auto& x : SampleExploration(o, rng)) sz += x[2] * x[2];
  EXPECT_NEAR(std::sqrt(sz / 4000), 0.08, 0.005);
}

TEST(Exploration, NegativeSigmaIsAnError) {
  ExplorationOptions o;
  o.sigma_z = -0.1;
  Rng rng(0);
  try {
    SampleExploration(o, rng);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "explore.sigma_z must be >= 0, got -0.1");
  }
}

// Counts are bounded before anything is allocated (1e9 macro actions was a bad_alloc).
TEST(Exploration, HugeCountsAreRefused) {
  ExplorationOptions o;
  o.macro_actions = 1000000000;
  EXPECT_THROW(ValidateExploration(o), Error);
  o.macro_actions = 1000;
  o.repeat = 200;
  try {
    ValidateExploration(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "explore.macro_actions × explore.repeat must be < 100000 actions (a trajectory holds at most "
                           "100000 frames), got 1000 × 200");
  }
}

TEST(Exploration, TheOptionsRoundTripThroughTheirFieldList) {
  ExplorationOptions o;
  o.macro_actions = 7;
  o.sigma_z = 0.01;
  o.max_yaw = 0.5;
  vmpc::testing::ExpectFieldListRoundTrip(o, "explore.sigma_z", "explore.sigma");
}

}  // namespace
}  // namespace vmpc::robot
