#include "vmpc/dataset/synth.h"

#include <cmath>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "vmpc/core/error.h"
#include "vmpc/testing/field_list.h"

namespace vmpc::dataset {
namespace {

TEST(Synth, TheDataHashesOfTheDefaultsStayWhatTheyWere) {
  // the exploration options now come from robot::ExplorationOptions, the data they shape must not move
  SynthOptions o;
  EXPECT_EQ(SynthConfigHash(o), "6aae8182e801c55e");
  o.num_cameras = 2;
  EXPECT_EQ(SynthConfigHash(o), "95af2b8368a48077");
  o.explore.sigma_xy = 0.05;
  EXPECT_NE(SynthConfigHash(o), "95af2b8368a48077");
}

TEST(Synth, DeterministicForASeed) {
  const auto o = testing::TinySynth();
  const Trajectory a = SynthTrajectory(o, 4), b = SynthTrajectory(o, 4), c = SynthTrajectory(o, 5);
  EXPECT_EQ(a.images, b.images);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_NE(a.images, c.images);
  EXPECT_NO_THROW(ValidateTrajectory(a, "synth"));
  EXPECT_EQ(a.num_frames, 31);
}

TEST(Synth, GripperFollowsActionsInsideTheWorkspace) {
  SynthOptions o;  // default 48×64
  const Trajectory t = SynthTrajectory(o, 0);
  for (int s = 0; s < 30; ++s) {
    for (int k = 0; k < 2; ++k) {
      const double before = t.states[s * 5 + k], after = t.states[(s + 1) * 5 + k];
      const double limit = k == 0 ? o.workspace_x : o.workspace_y;
      const double want = std::clamp(before + t.actions[s * 4 + k], -limit, limit);
      EXPECT_NEAR(after, want, 1e-6);
    }
    EXPECT_LE(std::abs(t.actions[s * 4 + 0]), o.explore.max_xy + 1e-7);
  }
  // actions repeat in blocks of 3
  EXPECT_EQ(t.actions[0], t.actions[4]);
  EXPECT_EQ(t.actions[0], t.actions[8]);
}

TEST(Synth, ObjectPixelsAreTheCentresOfTheColouredSquares) {
  SynthOptions o;
  o.num_cameras = 2;
  o.num_objects = 1;
  const Trajectory t = SynthTrajectory(o, 1);
  const int H = 48, W = 64;
  for (int c = 0; c < 2; ++c) {
    // the object's colour is saturated in channel 1 (i = 1): find pixels that
    // differ from frame 0 with the gripper masked out by comparing to the
    // rendered background is hard; instead check the projected centre's pixel
    // carries the object colour
    const float x = t.obj_pixels[(c * 1 + 0) * 2 + 0], y = t.obj_pixels[(c * 1 + 0) * 2 + 1];
    const int px = static_cast<int>(std::lround(x)), py = static_cast<int>(std::lround(y));
    ASSERT_GE(px, 0);
    ASSERT_LT(px, W);
    ASSERT_GE(py, 0);
    ASSERT_LT(py, H);
    const uint8_t* p = &t.images[((static_cast<size_t>(c) * H + py) * W + px) * 3];
    EXPECT_EQ(p[1], 255) << "camera " << c << " at (" << x << ", " << y << ")";
  }
  // camera 1 mirrors camera 0
  EXPECT_NEAR(t.obj_pixels[2], (W - 1) - t.obj_pixels[0], 1e-4);
  EXPECT_NEAR(t.obj_pixels[3], t.obj_pixels[1], 1e-4);
}

TEST(Synth, BadOptionsNameTheOption) {
  SynthOptions o;
  o.num_cameras = 3;
  try {
    SynthTrajectory(o, 0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "synth.num_cameras must be 1 or 2, got 3");
  }
}

// `vmpc synth` reads its [synth] table through this one list.
TEST(Synth, TheOptionsRoundTripThroughTheirFieldList) {
  SynthOptions o;
  o.seed = 7;
  o.num_cameras = 2;
  o.square_size_px = 5;
  o.workspace_y = 0.11;
  vmpc::testing::ExpectFieldListRoundTrip(o, "synth.workspace_y", "synth.square_size");
}

}  // namespace
}  // namespace vmpc::dataset
