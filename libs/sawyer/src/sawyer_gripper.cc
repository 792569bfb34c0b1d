#include "sawyer_gripper.h"

#include <chrono>
#include <cmath>
#include <thread>

#include "ros_msgs.h"
#include "vmpc/core/error.h"

namespace vmpc::sawyer {

SawyerGripper::SawyerGripper(ros::NodeHandle& nh, const GripperOptions& options) : o_(options) {
  if (o_.type != "wsg50") return;
  pub_ = nh.advertise<wsg_50_common::Cmd>(o_.command_topic, 1, /*latch=*/true);
  // the two driver versions' Status differ in fields and units (m or mm)
  if (o_.driver == "legacy")
    sub_ = nh.subscribe<wsg_50_common_legacy::Status>(
        o_.status_topic, 1, [this](const wsg_50_common_legacy::StatusConstPtr& m) { OnStatus(m->width, m->force, false); });
  else
    sub_ = nh.subscribe<wsg_50_common_current::Status>(
        o_.status_topic, 1, [this](const wsg_50_common_current::StatusConstPtr& m) {
          OnStatus(1000.0 * m->width, m->current_force, m->grasping_state_id == wsg_50_common_current::Status::HOLDING);
        });
}

void SawyerGripper::Shutdown() { sub_.shutdown(); }

void SawyerGripper::OnStatus(double width, double force, bool holding) {
  std::lock_guard<std::mutex> lock(mu_);
  width_ = width;
  force_ = force;
  holding_ = holding;
  received_ = WallNow();
}

void SawyerGripper::Set(bool closed) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    closed_ = closed;
  }
  if (o_.type == "none") return;
  wsg_50_common::Cmd cmd;
  cmd.mode = "move";
  cmd.pos = static_cast<float>(closed ? o_.closed_width : o_.open_width);
  cmd.speed = static_cast<float>(o_.speed);
  pub_.publish(cmd);
  std::lock_guard<std::mutex> lock(mu_);
  commanded_at_ = WallNow();
}

Problem SawyerGripper::Wait() {
  if (o_.type == "none") return {};
  double width = 0, force = 0, received = -1, commanded_at = -1;
  bool closed = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    commanded_at = commanded_at_, closed = closed_;
  }
  const double target = closed ? o_.closed_width : o_.open_width;
  const double end = commanded_at + o_.wait_timeout;
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      width = width_, force = force_, received = received_;
    }
    if (received > commanded_at &&
        (std::abs(width - target) <= o_.width_tolerance || (closed && force >= o_.grasp_min_force)))
      return {};
    if (WallNow() >= end) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (received <= commanded_at)
    return {robot::StepStatus::kConnectionLost,
            StrCat("no gripper status on ", o_.status_topic, " for ", o_.wait_timeout,
                   " s after a command (is the wsg_50_driver running, and is sawyer.gripper.driver = \"", o_.driver,
                   "\" its version?)")};
  log_->warn("gripper at {:.1f} mm ({:.1f} N) {} s after the command to {} mm; going on", width, force, o_.wait_timeout,
             target);
  return {};
}

bool SawyerGripper::closed() const {
  std::lock_guard<std::mutex> lock(mu_);
  return closed_;
}

bool SawyerGripper::Grasping() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (!closed_ || received_ < 0) return false;
  return holding_ || (width_ > o_.grasp_min_width && force_ >= o_.grasp_min_force);
}

std::string SawyerGripper::StartupProblem() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (o_.type != "wsg50" || received_ >= 0) return "";
  return StrCat("no gripper status on ", o_.status_topic, " (is the wsg_50_driver running, and does ",
                "`rosmsg md5 wsg_50_common/Status` on the robot give the MD5 of sawyer.gripper.driver = \"", o_.driver,
                "\"? see libs/sawyer/msg/wsg_50_common/README.md)");
}

}  // namespace vmpc::sawyer
