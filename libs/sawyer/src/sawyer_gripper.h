// The Sawyer backend's gripper: the WSG-50 through its ROS driver (a Cmd on
// goal_position, the Status of the configured driver version), or none.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include <ros/ros.h>

#include "ros_common.h"
#include "vmpc/core/log.h"
#include "vmpc/sawyer/sawyer_robot.h"

namespace vmpc::sawyer {

class SawyerGripper {
 public:
  /// Advertises the command and subscribes to the status on `nh` (its
  /// callback queue); type "none" connects to nothing.
  SawyerGripper(ros::NodeHandle& nh, const GripperOptions& options);

  /// Stops the status callback (idempotent).
  void Shutdown();

  /// Publishes a move to the closed or open width (and remembers it).
  void Set(bool closed);
  /// Waits until the fingers reach the commanded width, or (closing) report
  /// gripper.grasp_min_force on something, or gripper.wait_timeout passes (as
  /// the authors' wsg50_gripper.py does: the next move starts with the gripper
  /// where it was told to be).  Statuses older than the command do not count.
  /// No status at all in that time is a lost connection; fingers still short
  /// of the width (blocked, slow) are a warning and the step goes on.
  Problem Wait();

  /// The last command: closed or open.
  bool closed() const;
  /// Closed on an object: the driver says HOLDING, or the fingers stopped
  /// short of closed with at least grasp_min_force.
  bool Grasping() const;
  /// Why the gripper is not ready at start-up ("" when it is).
  std::string StartupProblem() const;

 private:
  /// width in mm, force in N
  void OnStatus(double width, double force, bool holding);

  GripperOptions o_;
  std::shared_ptr<spdlog::logger> log_ = Logger("sawyer");
  ros::Publisher pub_;
  ros::Subscriber sub_;
  mutable std::mutex mu_;
  double width_ = 0, force_ = 0, received_ = -1;
  bool holding_ = false;
  double commanded_at_ = -1;  ///< wall time of the last command
  bool closed_ = false;
};

}  // namespace vmpc::sawyer
