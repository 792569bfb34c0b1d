// The Sawyer backend's cameras: sensor_msgs/Image topics or V4L2 devices,
// each frame flipped and cropped as configured; the latest frame of each,
// and the checks that a step's frames are fresh, in sync and not frozen.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <ros/ros.h>

#include "ros_common.h"
#include "vmpc/sawyer/sawyer_robot.h"

namespace vmpc::sawyer {

class SawyerCameras {
 public:
  /// Subscribes to the topics on `nh` (its callback queue) and starts a
  /// capture thread per V4L2 device.  Reads the cameras, the image size and
  /// the frame checks (max_frame_age, max_frame_skew, max_frame_repeats).
  SawyerCameras(ros::NodeHandle& nh, const SawyerOptions& options);
  ~SawyerCameras();

  /// Stops the capture threads and the callbacks (idempotent).
  void Shutdown();

  /// Waits for a frame stamped at or after `since` from every camera (at most
  /// max_frame_age), then checks age and synchronisation.  `frames` is left
  /// empty when a camera reports an error, else holds the latest frames.
  Problem Fresh(double since, std::vector<robot::CameraFrame>& frames);
  /// The latest frame of each camera, resized to the image size (black before
  /// the first).
  std::vector<robot::CameraFrame> Latest() const;
  /// Why the cameras are not ready at start-up ("" when each sent a frame).
  std::string StartupProblem() const;

 private:
  struct Frame {
    viz::Image native;     // cropped, RGB
    double stamp = -1;     // ROS time, s
    std::string error;     // e.g. an unsupported encoding
    std::size_t hash = 0;  // of the native image, to tell a frozen driver
    int repeats = 0;       // frames in a row equal to the one before
  };

  /// Crops a new frame of camera i and makes it the latest (or records why not).
  void Store(size_t i, const viz::Image& rgb, double stamp, std::string error);
  void CaptureV4l2(size_t i);
  std::vector<robot::CameraFrame> LatestLocked() const;
  std::string Where(size_t i) const;

  const std::vector<CameraSource> cameras_;
  const int height_, width_;
  const double max_frame_age_, max_frame_skew_;
  const int max_frame_repeats_;
  std::vector<ros::Subscriber> subs_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Frame> frames_;
  std::atomic<bool> quit_{false};
  std::vector<std::thread> v4l2_;
};

}  // namespace vmpc::sawyer
