#include "vmpc/robot/robot.h"

#include <gtest/gtest.h>

namespace vmpc::robot {
namespace {

TEST(Robot, StatusNames) {
  EXPECT_STREQ(StatusName(StepStatus::kOk), "ok");
  EXPECT_STREQ(StatusName(StepStatus::kIkFailed), "ik_failed");
  EXPECT_STREQ(StatusName(StepStatus::kStaleCamera), "stale_camera");
  EXPECT_STREQ(StatusName(StepStatus::kDisabled), "disabled");
  EXPECT_STREQ(StatusName(StepStatus::kStopped), "stopped");
  EXPECT_STREQ(StatusName(StepStatus::kConnectionLost), "connection_lost");
  EXPECT_STREQ(StatusName(StepStatus::kCollision), "collision");
}

}  // namespace
}  // namespace vmpc::robot
