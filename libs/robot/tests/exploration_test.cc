#include "vmpc/robot/exploration.h"

#include <cmath>

#include <gtest/gtest.h>

#include "vmpc/config/config_reader.h"
#include "vmpc/config/fields.h"
#include "vmpc/core/error.h"
#include "vmpc/testing/error_of.h"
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

TEST(Exploration, AnAimedMacroActionHeadsThroughTheObject) {
  ExplorationOptions o;
  o.aim_sigma = 0;  // the mean alone
  o.aim_through = 0.03;
  Rng rng(4);
  // 6 cm ahead in x: 9 cm over 3 steps; 6 cm down to the object's centre: 2 cm a step
  const AimPoints aim{{0.1, -0.2, 0.08}, {0.16, -0.2, 0.02}};
  const Action a = SampleMacroAction(o, rng, &aim);
  EXPECT_NEAR(a[0], 0.03, 1e-12);
  EXPECT_NEAR(a[1], 0.0, 1e-12);
  EXPECT_NEAR(a[2], -0.02, 1e-12);
  const AimPoints far{{0.0, 0.0, 0.02}, {0.0, -0.5, 0.02}};  // clipped to max_xy per step
  EXPECT_EQ(SampleMacroAction(o, rng, &far)[1], -o.max_xy);
  const AimPoints at_centre{{0.1, 0.1, 0.02}, {0.1, 0.1, 0.02}};  // no direction: no mean
  const Action c = SampleMacroAction(o, rng, &at_centre);
  EXPECT_EQ(c[0], 0.0);
  EXPECT_EQ(c[1], 0.0);
  // the noise; yaw as unaimed
  o.aim_sigma = 0.01;
  double sx = 0, sz = 0, syaw = 0;
  for (int i = 0; i < 4000; ++i) {
    const Action n = SampleMacroAction(o, rng, &aim);
    sx += (n[0] - 0.03) * (n[0] - 0.03);
    sz += (n[2] + 0.02) * (n[2] + 0.02);
    syaw += n[3] * n[3];
  }
  EXPECT_NEAR(std::sqrt(sx / 4000), 0.01, 0.001);
  EXPECT_NEAR(std::sqrt(sz / 4000), 0.01, 0.001);
  EXPECT_NEAR(std::sqrt(syaw / 4000), o.sigma_yaw, 0.01);
}

// The unaimed draws keep their order (the data sets' bytes): the first values of seed 1, pinned.
TEST(Exploration, UnaimedDrawsArePinned) {
  Rng rng(1);
  const auto a = SampleExploration(ExplorationOptions{}, rng);
  Rng again(1);
  const Action m = SampleMacroAction(ExplorationOptions{}, again);
  EXPECT_EQ(a[0], m);
  EXPECT_NEAR(a[0][0], 0.045949803514494687, 1e-15);
  EXPECT_NEAR(a[0][3], 0.19124438596750512, 1e-15);
}

TEST(Exploration, AimOptionsOutOfRangeAreErrors) {
  ExplorationOptions o;
  o.aim_at_object = 1.5;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { ValidateExploration(o); }),
            "explore.aim_at_object must be a probability (0 to 1), got 1.5");
  o.aim_at_object = 0.5;
  o.aim_through = -0.01;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { ValidateExploration(o); }), "explore.aim_through must be >= 0 m, got -0.01");
}

// Configs that do not set the aim keys keep their fingerprints (the data sets' config hashes).
TEST(Exploration, TheAimKeysStayOutOfConfigsThatDoNotSetThem) {
  auto plain = ConfigReader::FromString("[explore]\nrepeat = 3\n", "plain.toml");
  ExplorationOptions a;
  ReadFields(plain, a);
  EXPECT_EQ(plain.EffectiveToml().find("aim"), std::string::npos) << plain.EffectiveToml();
  auto aimed = ConfigReader::FromString("[explore]\nrepeat = 3\naim_at_object = 0.5\n", "aimed.toml");
  ExplorationOptions b;
  ReadFields(aimed, b);
  EXPECT_EQ(b.aim_at_object, 0.5);
  EXPECT_NE(aimed.Fingerprint(), plain.Fingerprint());
  // and a misspelt key is told apart from them
  auto typo = ConfigReader::FromString("[explore]\naim_at_objects = 0.5\n", "typo.toml");
  ExplorationOptions c;
  ReadFields(typo, c);
  EXPECT_NE(vmpc::testing::ErrorOf([&] { typo.CheckAllUsed(); }).find("valid keys in [explore] are: aim_at_object, aim_sigma, aim_through, macro_actions"),
            std::string::npos);
}

TEST(Exploration, TheOptionsRoundTripThroughTheirFieldList) {
  ExplorationOptions o;
  o.macro_actions = 7;
  o.sigma_z = 0.01;
  o.max_yaw = 0.5;
  o.aim_at_object = 0.25;
  o.aim_through = 0.02;
  vmpc::testing::ExpectFieldListRoundTrip(o, "explore.sigma_z", "explore.sigma");
}

}  // namespace
}  // namespace vmpc::robot
