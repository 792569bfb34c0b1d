#include "sawyer_cameras.h"

#include <algorithm>
#include <chrono>
#include <string_view>

#include <sensor_msgs/Image.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "vmpc/core/error.h"

namespace vmpc::sawyer {
namespace {

/// sensor_msgs/Image (rgb8, bgr8, mono8) -> RGB.  Empty + error otherwise.
viz::Image ToRgb(const sensor_msgs::Image& m, std::string& error) {
  const int h = static_cast<int>(m.height), w = static_cast<int>(m.width);
  int channels = 0;
  if (m.encoding == "rgb8" || m.encoding == "bgr8") channels = 3;
  if (m.encoding == "mono8") channels = 1;
  if (channels == 0) {
    error = StrCat("unsupported image encoding '", m.encoding, "'; publish rgb8, bgr8 or mono8");
    return {};
  }
  if (h <= 0 || w <= 0 || m.step < static_cast<unsigned>(w * channels) || m.data.size() < m.step * m.height) {
    error = StrCat("malformed image (", w, "x", h, ", step ", m.step, ", ", m.data.size(), " bytes)");
    return {};
  }
  viz::Image img(h, w);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = m.data.data() + static_cast<size_t>(y) * m.step;
    std::uint8_t* out = img.at(y, 0);
    for (int x = 0; x < w; ++x) {
      if (channels == 1) {
        out[3 * x] = out[3 * x + 1] = out[3 * x + 2] = row[x];
      } else if (m.encoding == "rgb8") {
        std::copy_n(row + 3 * x, 3, out + 3 * x);
      } else {
        out[3 * x] = row[3 * x + 2], out[3 * x + 1] = row[3 * x + 1], out[3 * x + 2] = row[3 * x];
      }
    }
  }
  error.clear();
  return img;
}

}  // namespace

SawyerCameras::SawyerCameras(ros::NodeHandle& nh, const SawyerOptions& options)
    : cameras_(options.cameras),
      height_(options.image_height),
      width_(options.image_width),
      max_frame_age_(options.max_frame_age),
      max_frame_skew_(options.max_frame_skew),
      max_frame_repeats_(options.max_frame_repeats),
      frames_(options.cameras.size()) {
  for (size_t i = 0; i < cameras_.size(); ++i) {
    if (!cameras_[i].topic.empty()) {
      subs_.push_back(nh.subscribe<sensor_msgs::Image>(cameras_[i].topic, 1, [this, i](const sensor_msgs::ImageConstPtr& m) {
        std::string error;
        const viz::Image rgb = ToRgb(*m, error);
        Store(i, rgb, m->header.stamp.toSec(), error);
      }));
    } else {
      v4l2_.emplace_back([this, i] { CaptureV4l2(i); });
    }
  }
}

SawyerCameras::~SawyerCameras() { Shutdown(); }

void SawyerCameras::Shutdown() {
  quit_ = true;
  for (auto& t : v4l2_)
    if (t.joinable()) t.join();
  for (auto& s : subs_) s.shutdown();
}

void SawyerCameras::Store(size_t i, const viz::Image& rgb, double stamp, std::string error) {
  viz::Image cropped;
  if (error.empty()) {
    try {
      cropped = CropFrame(FlipFrame(rgb, cameras_[i].flip), cameras_[i].crop);
    } catch (const Error& e) {
      error = e.what();
    }
  }
  const std::size_t hash = error.empty() ? std::hash<std::string_view>()(std::string_view(
                                               reinterpret_cast<const char*>(cropped.rgb.data()), cropped.rgb.size()))
                                         : 0;
  std::lock_guard<std::mutex> lock(mu_);
  Frame& f = frames_[i];
  f.error = error;
  if (error.empty()) {
    f.repeats = f.stamp >= 0 && hash == f.hash ? f.repeats + 1 : 0;
    f.hash = hash;
    f.native = std::move(cropped);
    f.stamp = stamp;
  }
  cv_.notify_all();
}

void SawyerCameras::CaptureV4l2(size_t i) {
  const CameraSource& c = cameras_[i];
  cv::VideoCapture cap(c.device, cv::CAP_V4L2);
  if (cap.isOpened()) {
    cap.set(cv::CAP_PROP_FRAME_WIDTH, c.capture_width);
    cap.set(cv::CAP_PROP_FRAME_HEIGHT, c.capture_height);
    cap.set(cv::CAP_PROP_BUFFERSIZE, 1);
  } else {
    std::lock_guard<std::mutex> lock(mu_);
    frames_[i].error = StrCat("cannot open /dev/video", c.device, " (V4L2); check `v4l2-ctl --list-devices`");
    return;
  }
  cv::Mat bgr, rgb;
  while (!quit_) {
    if (!cap.read(bgr) || bgr.empty()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    const double stamp = ros::Time::now().toSec();
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    Store(i, viz::Image::FromRgb(rgb.rows, rgb.cols, rgb.data), stamp, "");
  }
}

std::vector<robot::CameraFrame> SawyerCameras::LatestLocked() const {
  std::vector<robot::CameraFrame> out;
  for (size_t i = 0; i < cameras_.size(); ++i) {
    robot::CameraFrame f;
    f.name = cameras_[i].name;
    f.native = frames_[i].native;
    f.stamp = frames_[i].stamp;
    f.image = f.native.height > 0 ? viz::ResizeArea(f.native, height_, width_) : viz::Image(height_, width_);
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<robot::CameraFrame> SawyerCameras::Latest() const {
  std::lock_guard<std::mutex> lock(mu_);
  return LatestLocked();
}

Problem SawyerCameras::Fresh(double since, std::vector<robot::CameraFrame>& frames) {
  frames.clear();
  std::unique_lock<std::mutex> lock(mu_);
  auto fresh = [&] {
    for (const Frame& f : frames_)
      if (f.stamp < since) return false;
    return true;
  };
  cv_.wait_for(lock, std::chrono::duration<double>(max_frame_age_), fresh);
  std::vector<std::string> names;
  std::vector<double> stamps;
  for (size_t i = 0; i < frames_.size(); ++i) {
    if (!frames_[i].error.empty())
      return {robot::StepStatus::kStaleCamera, StrCat("camera '", cameras_[i].name, "' (", Where(i), "): ", frames_[i].error)};
    names.push_back(cameras_[i].name);
    stamps.push_back(frames_[i].stamp);
  }
  std::string why = CheckFrames(names, stamps, ros::Time::now().toSec(), max_frame_age_, max_frame_skew_);
  for (size_t i = 0; i < frames_.size() && why.empty() && max_frame_repeats_ > 0; ++i)
    if (frames_[i].repeats >= max_frame_repeats_)
      why = StrCat("camera '", cameras_[i].name, "' sent the same image ", frames_[i].repeats + 1,
                   " times in a row (a frozen camera or driver; sawyer.max_frame_repeats = ", max_frame_repeats_, ")");
  frames = LatestLocked();
  if (!why.empty()) return {robot::StepStatus::kStaleCamera, why};
  return {};
}

std::string SawyerCameras::StartupProblem() const {
  std::lock_guard<std::mutex> lock(mu_);
  for (size_t i = 0; i < frames_.size(); ++i) {
    if (!frames_[i].error.empty()) return StrCat("camera '", cameras_[i].name, "' (", Where(i), "): ", frames_[i].error);
    if (frames_[i].stamp < 0) return StrCat("no frame from camera '", cameras_[i].name, "' (", Where(i), ")");
  }
  return "";
}

std::string SawyerCameras::Where(size_t i) const {
  const CameraSource& c = cameras_[i];
  return c.topic.empty() ? StrCat("/dev/video", c.device) : StrCat("topic ", c.topic);
}

}  // namespace vmpc::sawyer
