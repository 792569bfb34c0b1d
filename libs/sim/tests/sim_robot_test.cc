#include "vmpc/sim/sim_robot.h"

#include <cmath>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/robot/testing/conformance.h"
#include "vmpc/testing/field_list.h"
#include "vmpc/viz/image.h"

namespace vmpc::sim {
namespace {

using robot::testing::RobotConformance;
using robot::testing::RobotFactory;

SimRobotOptions Small() {
  SimRobotOptions o;
  o.scene.objects.count = 2;
  return o;
}

INSTANTIATE_TEST_SUITE_P(Sim, RobotConformance,
                         ::testing::Values(RobotFactory{"sim", [] { return MakeSimRobot(Small()); }}));

TEST(SimRobot, SameSeedSameImagesAndPhysics) {
  auto a = MakeSimRobot(Small());
  auto b = MakeSimRobot(Small());
  auto oa = a->Reset(5), ob = b->Reset(5);
  EXPECT_EQ(oa.cameras[0].image.rgb, ob.cameras[0].image.rgb);
  for (int i = 0; i < 3; ++i) {
    oa = a->Step({0.03, -0.02, -0.05, 0.1}).observation;
    ob = b->Step({0.03, -0.02, -0.05, 0.1}).observation;
  }
  EXPECT_EQ(oa.cameras[1].image.rgb, ob.cameras[1].image.rgb);
  EXPECT_EQ(oa.state, ob.state);
  EXPECT_NE(a->Reset(6).cameras[0].image.rgb, ob.cameras[0].image.rgb);
}

// The projection of the object's centre lands on the centroid of its colour
// blob, in every camera, at the stored 48×64 size.
TEST(SimRobot, ObjectPixelsMatchTheRenderedBlob) {
  SimRobotOptions o = Small();
  o.scene.objects.count = 1;
  o.scene.objects.height = 0.01;  // flat: the visible top face is centred on the projected centre
  o.scene.objects.colour_min = o.scene.objects.colour_max = 1.0;
  auto robot = MakeSimRobot(o);
  robot->Reset(3);
  auto* sim = robot->privileged();
  ASSERT_NE(sim, nullptr);
  // lift the gripper out of the way, then recolour test: pure white object
  for (int i = 0; i < 4; ++i) robot->Step({0, 0, 0.2, 0});
  for (double x : {-0.1, 0.0, 0.12}) {
    robot::Pose pose;
    pose.position = {x, 0.08 - x, 0.005};
    const auto obs = sim->PlaceObject(0, pose);
    const auto pixels = sim->ObjectPixels();
    for (size_t c = 0; c < obs.cameras.size(); ++c) {
      const viz::Image& img = obs.cameras[c].image;
      double sx = 0, sy = 0, sw = 0;
      for (int y = 0; y < img.height; ++y)
        for (int xx = 0; xx < img.width; ++xx) {
          const auto* p = img.at(y, xx);
          const int lo = std::min({p[0], p[1], p[2]});
          const double w = std::max(0, lo - 200);  // near-white: the object
          sx += w * xx;
          sy += w * y;
          sw += w;
        }
      ASSERT_GT(sw, 0) << "object not visible in camera " << c;
      EXPECT_NEAR(sx / sw, pixels[c][0][0], 1.5) << "camera " << obs.cameras[c].name << " x=" << x;
      EXPECT_NEAR(sy / sw, pixels[c][0][1], 1.5) << "camera " << obs.cameras[c].name << " x=" << x;
    }
  }
}

TEST(SimRobot, ReflexClosesWhenLowAndReopensWhenEmpty) {
  SimRobotOptions o = Small();
  o.reflex.enabled = true;
  o.start_near_object = 0;
  auto robot = MakeSimRobot(o);
  auto obs = robot->Reset(4);
  EXPECT_FALSE(obs.gripper_closed);
  for (int i = 0; i < 3; ++i) obs = robot->Step({0, 0, -0.2, 0}).observation;  // down to the table
  EXPECT_TRUE(obs.gripper_closed);
  EXPECT_EQ(obs.state[4], 1.0);
  for (int i = 0; i < 3; ++i) obs = robot->Step({0, 0, 0.2, 0}).observation;  // up, empty-handed
  EXPECT_FALSE(obs.gripper_closed);
}

TEST(SimRobot, TheOptionsRoundTripThroughTheirFieldList) {
  SimRobotOptions o;
  o.substeps = 12;
  o.start_height = {0.0, 0.25};
  o.image_width = 32;
  o.reflex.enabled = false;
  o.scene.finger_open = 0.02;
  o.scene.workspace.high[2] = 0.2;
  o.scene.objects.count = 2;
  o.scene.shadows = true;
  vmpc::testing::ExpectFieldListRoundTrip(o, "sim.start_height", "sim.start_heights");
  vmpc::testing::ExpectFieldListRoundTrip(o, "render.shadows", "render.shadow");
  vmpc::testing::ExpectFieldListRoundTrip(o, "sim.workspace.action_high", "sim.workspace.action_hi");
}

// sim.start_height: the starts away from objects are drawn in that band of
// the workspace's z range, and one that would start inside an object is
// lifted just above it (objects 4 cm tall: to 7 cm).
TEST(SimRobot, StartHeightIsABandOfTheWorkspace) {
  SimRobotOptions o = Small();
  o.render = false;
  o.start_near_object = 0;
  o.start_height = {0.0, 0.25};
  const robot::Workspace& ws = o.scene.workspace;
  const double band_top = ws.low[2] + 0.25 * (ws.high[2] - ws.low[2]);
  auto robot = MakeSimRobot(o);
  int low = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const double z = robot->Reset(seed).state[2];
    const bool lifted = std::abs(z - 0.07) < 0.003;
    EXPECT_TRUE(lifted || (z > ws.low[2] - 0.003 && z < band_top + 0.003)) << "seed " << seed << " z " << z;
    low += lifted ? 0 : 1;
  }
  EXPECT_GE(low, 15);
  o.start_height = {0.3, 1.0};
  robot = MakeSimRobot(o);
  for (std::uint64_t seed = 0; seed < 10; ++seed)
    EXPECT_GT(robot->Reset(seed).state[2], ws.low[2] + 0.3 * (ws.high[2] - ws.low[2]) - 0.003) << "seed " << seed;
}

TEST(SimRobot, ProjectPointCentre) {
  // a camera at the origin looking along -z: the optical axis hits the image centre
  const double pos[3] = {0, 0, 0}, xmat[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, p[3] = {0, 0, -1};
  double xy[2];
  ASSERT_TRUE(ProjectPoint(p, pos, xmat, 90, 48, 64, xy));
  EXPECT_DOUBLE_EQ(xy[0], 31.5);
  EXPECT_DOUBLE_EQ(xy[1], 23.5);
  // 45° up at fovy 90: the top edge of the image (y = -0.5)
  const double up[3] = {0, 1, -1};
  ProjectPoint(up, pos, xmat, 90, 48, 64, xy);
  EXPECT_NEAR(xy[1], -0.5, 1e-12);
}

TEST(SimRobot, BadOptions) {
  SimRobotOptions o = Small();
  o.scene.native_height = 100;
  try {
    MakeSimRobot(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "render native size 100×128 must have the aspect ratio of the stored size 48×64");
  }
  o = Small();
  o.start_height = {0.5, 0.2};
  try {
    MakeSimRobot(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "sim.start_height must be [low, high] with 0 <= low <= high <= 1 (fractions of the workspace's "
                           "z range), got [0.5, 0.2]");
  }
}

}  // namespace
}  // namespace vmpc::sim
