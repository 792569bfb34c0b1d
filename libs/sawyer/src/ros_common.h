// What the Sawyer backend's parts share: the wall clock, the master's
// address for messages, and Problem (a failed check, for StepResult).
#pragma once

#include <cstdlib>
#include <string>

#include <ros/ros.h>

#include "vmpc/robot/robot.h"

namespace vmpc::sawyer {

inline double WallNow() { return ros::WallTime::now().toSec(); }

inline std::string MasterUri() {
  const char* uri = std::getenv("ROS_MASTER_URI");
  return uri ? uri : "(unset: ROS_MASTER_URI is not set)";
}

/// A failed check: what happened, for StepResult.
struct Problem {
  robot::StepStatus status = robot::StepStatus::kOk;
  std::string detail;
  explicit operator bool() const { return status != robot::StepStatus::kOk; }
};

}  // namespace vmpc::sawyer
