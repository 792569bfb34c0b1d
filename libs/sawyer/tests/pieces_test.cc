// The ROS-free parts of the Sawyer backend.
#include <cmath>

#include <gtest/gtest.h>

#include "vmpc/sawyer/sawyer_robot.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/field_list.h"

namespace vmpc::sawyer {
namespace {

using vmpc::testing::ErrorOf;

TEST(Options, TheSawyerOptionsRoundTripThroughTheirFieldList) {
  SawyerOptions o;
  o.move_duration = 1.5;
  o.joint_names[0] = "left_j0";
  o.ik_posture = {0, -1, 0, 2, 0, 0.5, 3};
  o.workspace.low[0] = 0.5;
  o.gripper.driver = "current";
  o.max_frame_repeats = 0;
  o.reflex.enabled = false;
  vmpc::testing::ExpectFieldListRoundTrip(o, "sawyer.gripper.driver", "sawyer.gripper.drivers");
  vmpc::testing::ExpectFieldListRoundTrip(o, "sawyer.workspace.low", "sawyer.workspace.lo");
}

TEST(Orientation, YawRoundTripsForTheSawyersDownPose) {
  const std::array<double, 4> down{0, 0, 1, 0};  // 180 degrees about y
  for (double yaw : {-3.0, -1.2, 0.0, 0.4, 1.5707963, 3.1}) {
    const auto q = YawToQuaternion(yaw, down);
    EXPECT_NEAR(QuaternionToYaw(q, down), yaw, 1e-9) << yaw;
  }
  // at yaw 0 the orientation is `down` itself; at yaw pi/2 a quarter turn about z
  const auto q0 = YawToQuaternion(0, down);
  EXPECT_NEAR(q0[2], 1, 1e-12);
  const auto q90 = YawToQuaternion(M_PI / 2, down);
  EXPECT_NEAR(q90[1], -std::sqrt(0.5), 1e-12);  // (w, x, y, z) = (0, -s, s, 0)
  EXPECT_NEAR(q90[2], std::sqrt(0.5), 1e-12);
  // the sign of a quaternion does not change the yaw
  const auto q = YawToQuaternion(0.7, down);
  EXPECT_NEAR(QuaternionToYaw({-q[0], -q[1], -q[2], -q[3]}, down), 0.7, 1e-9);
}

TEST(Frames, FlipsMirrorRowsOrColumns) {
  viz::Image f(2, 3);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) f.at(r, c)[0] = static_cast<std::uint8_t>(10 * r + c);
  EXPECT_EQ(FlipFrame(f, "none").rgb, f.rgb);
  EXPECT_EQ(FlipFrame(f, "horizontal").at(0, 0)[0], 2);
  EXPECT_EQ(FlipFrame(f, "vertical").at(0, 0)[0], 10);
  EXPECT_EQ(FlipFrame(f, "both").at(0, 0)[0], 12);
  EXPECT_EQ(FlipFrame(FlipFrame(f, "both"), "both").rgb, f.rgb);
  EXPECT_EQ(ErrorOf([&] { FlipFrame(f, "180"); }),
            "camera flip '180' is not a flip; valid values are: none, horizontal, vertical, both");
}

TEST(Frames, FreshAndTogetherPass) {
  EXPECT_EQ(CheckFrames({"front", "side"}, {10.00, 10.03}, 10.1, 0.6, 0.06), "");
}

TEST(Frames, OldOrApartOrMissingFramesAreNamed) {
  EXPECT_EQ(CheckFrames({"front", "side"}, {9.0, 10.0}, 10.1, 0.6, 0.06),
            "camera 'front': latest frame is 1.1 s old (limit 0.6 s)");
  EXPECT_EQ(CheckFrames({"front", "side"}, {10.0, 10.08}, 10.1, 0.6, 0.06),
            "cameras 'front' and 'side' are 0.08 s apart (limit 0.06 s)");
  EXPECT_EQ(CheckFrames({"front", "side"}, {10.0, -1}, 10.1, 0.6, 0.06), "camera 'side': no frame received");
}

TEST(Frames, CropThenAreaResize) {
  viz::Image native(8, 8, {0, 0, 0});
  for (int y = 2; y < 6; ++y)
    for (int x = 4; x < 8; ++x) native.at(y, x)[0] = 200;
  const viz::Image out = CropAndResize(native, {4, 2, 4, 4}, 2, 2);
  ASSERT_EQ(out.height, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) EXPECT_EQ(out.at(y, x)[0], 200);
  EXPECT_EQ(CropAndResize(native, {0, 0, 0, 0}, 4, 4).at(0, 0)[0], 0);
  EXPECT_EQ(ErrorOf([&] { CropAndResize(native, {6, 0, 4, 4}, 2, 2); }),
            "crop [6, 0, 4, 4] (x, y, width, height) leaves the 8x8 camera frame; fix the camera's crop in the robot "
            "config");
}

TEST(Joints, InterpolationIsClampedToTheSegment) {
  EXPECT_EQ(InterpolateJoints({0, 1}, {2, 3}, 0.5), (std::vector<double>{1, 2}));
  EXPECT_EQ(InterpolateJoints({0, 1}, {2, 3}, 1.7), (std::vector<double>{2, 3}));
  EXPECT_EQ(InterpolateJoints({0, 1}, {2, 3}, -1), (std::vector<double>{0, 1}));
}

// Moves follow it: at rest at both ends, half way at half time, clamped.
TEST(Joints, APathIsLinearBetweenItsWaypoints) {
  const std::vector<std::vector<double>> path = {{0, 0}, {1, 2}, {3, 2}};
  EXPECT_EQ(InterpolatePath(path, 0), (std::vector<double>{0, 0}));
  EXPECT_EQ(InterpolatePath(path, 0.25), (std::vector<double>{0.5, 1}));
  EXPECT_EQ(InterpolatePath(path, 0.5), (std::vector<double>{1, 2}));
  EXPECT_EQ(InterpolatePath(path, 0.75), (std::vector<double>{2, 2}));
  EXPECT_EQ(InterpolatePath(path, 1), (std::vector<double>{3, 2}));
  EXPECT_EQ(InterpolatePath(path, 1.5), (std::vector<double>{3, 2}));
  EXPECT_EQ(InterpolatePath({{4, 5}}, 0.3), (std::vector<double>{4, 5}));
  EXPECT_EQ(vmpc::testing::ErrorOf([] { InterpolatePath({}, 0.5); }), "InterpolatePath: the path has no waypoints");
}

TEST(Joints, AStraightLineEndsAtItsTargetAndTurnsTheShortWay) {
  const auto line = StraightLine({0, 0, 0.2, 3.0}, {0.1, -0.2, 0.3, -3.0}, 4);
  ASSERT_EQ(line.size(), 4u);
  EXPECT_EQ(line.back(), (robot::Target{0.1, -0.2, 0.3, -3.0}));
  EXPECT_NEAR(line[1][0], 0.05, 1e-12);
  EXPECT_NEAR(line[1][1], -0.1, 1e-12);
  EXPECT_NEAR(line[1][2], 0.25, 1e-12);
  // from 3.0 to -3.0 through pi (0.28 rad), not through 0 (6 rad)
  EXPECT_NEAR(line[0][3], 3.0 + 0.25 * (2 * M_PI - 6), 1e-12);
  EXPECT_NEAR(std::remainder(line[2][3] - (3.0 + 0.75 * (2 * M_PI - 6)), 2 * M_PI), 0, 1e-12);
  EXPECT_EQ(StraightLine({0, 0, 0, 0}, {1, 1, 1, 0}, 1).size(), 1u);
}

TEST(Joints, TheMinimumJerkProfileStartsAndEndsAtRest) {
  EXPECT_EQ(MinimumJerk(0), 0);
  EXPECT_EQ(MinimumJerk(1), 1);
  EXPECT_NEAR(MinimumJerk(0.5), 0.5, 1e-12);
  EXPECT_EQ(MinimumJerk(-0.2), 0);
  EXPECT_EQ(MinimumJerk(1.3), 1);
  const double h = 1e-4;
  EXPECT_LT(MinimumJerk(h) / h, 1e-6);            // no velocity step at the start ...
  EXPECT_LT((1 - MinimumJerk(1 - h)) / h, 1e-6);  // ... nor at the end
  EXPECT_NEAR((MinimumJerk(0.5 + h) - MinimumJerk(0.5 - h)) / (2 * h), 1.875, 1e-6);
}

TEST(Options, BadOptionsNameTheKey) {
  SawyerOptions o;
  EXPECT_NO_THROW(ValidateSawyerOptions(o));
  SawyerOptions no_source = o;
  no_source.cameras[1].topic = "";
  EXPECT_EQ(ErrorOf([&] { ValidateSawyerOptions(no_source); }),
            "sawyer.camera.side: give either topic = \"/.../image_raw\" (a sensor_msgs/Image topic) or device = N "
            "(/dev/videoN)");
  SawyerOptions no_gripper = o;
  no_gripper.gripper.type = "none";
  no_gripper.reflex.enabled = true;
  EXPECT_EQ(ErrorOf([&] { ValidateSawyerOptions(no_gripper); }),
            "reflex.enabled = true needs a gripper: set sawyer.gripper.type = \"wsg50\" or turn the reflex off");
  SawyerOptions driver = o;
  driver.gripper.driver = "2019";
  EXPECT_EQ(ErrorOf([&] { ValidateSawyerOptions(driver); }),
            "sawyer.gripper.driver '2019' is not a wsg_50_driver version; valid values are: legacy (Status with "
            "float32 width in mm), current (float64 width in m); `rosmsg md5 wsg_50_common/Status` on the robot tells "
            "which");
  SawyerOptions joints = o;
  joints.neutral_joints.pop_back();
  EXPECT_EQ(ErrorOf([&] { ValidateSawyerOptions(joints); }), "sawyer.neutral_joints has 6 values for 7 joint names");
}

}  // namespace
}  // namespace vmpc::sawyer
