#include "points.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "vmpc/core/error.h"

namespace vmpc::app {

std::vector<task::Point> ParsePoints(const std::vector<std::string>& values, const std::vector<std::string>& cameras,
                                     int height, int width) {
  std::string names;
  for (const auto& c : cameras) names += (names.empty() ? "" : ", ") + c;
  VMPC_CHECK(values.size() == cameras.size(), "--point was given ", values.size(), " times; give one per camera (",
             names, "), as --point cam:x,y");
  std::vector<task::Point> points(cameras.size());
  std::vector<bool> seen(cameras.size(), false);
  const bool named = values.front().find(':') != std::string::npos;
  for (size_t i = 0; i < values.size(); ++i) {
    const std::string& s = values[i];
    const size_t colon = s.find(':');
    VMPC_CHECK((colon != std::string::npos) == named, "--point '", s,
               "': use one form for every camera, cam:x,y (e.g. front:31.5,20) or x,y in camera order");
    size_t v = i;
    if (named) {
      const std::string cam = s.substr(0, colon);
      auto it = std::find(cameras.begin(), cameras.end(), cam);
      VMPC_CHECK(it != cameras.end(), "--point '", s, "': no camera '", cam, "' on this robot");
      v = static_cast<size_t>(it - cameras.begin());
      VMPC_CHECK(!seen[v], "--point: camera '", cam, "' given twice");
    }
    seen[v] = true;
    double x = 0, y = 0;
    char end = 0;
    const std::string xy = named ? s.substr(colon + 1) : s;
    VMPC_CHECK(std::sscanf(xy.c_str(), "%lf,%lf%c", &x, &y, &end) == 2, "--point '", s,
               "': expected x,y in pixels at the stored size (e.g. --point front:31.5,20)");
    VMPC_CHECK(x >= 0 && x <= width - 1 && y >= 0 && y <= height - 1, "--point '", s, "' is outside the ", width,
               "x", height, " image (x in [0, ", width - 1, "], y in [0, ", height - 1, "])");
    points[v] = {x, y};
  }
  return points;
}

bool HaveDisplay() {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (x && *x) || (w && *w);
}

std::vector<task::Point> ClickPoints(const robot::Observation& obs, const std::string& what) {
  constexpr int kScale = 8;
  std::vector<task::Point> points;
  for (const robot::CameraFrame& f : obs.cameras) {
    cv::Mat rgb(f.image.height, f.image.width, CV_8UC3, const_cast<std::uint8_t*>(f.image.rgb.data()));
    cv::Mat big, bgr;
    cv::resize(rgb, big, {}, kScale, kScale, cv::INTER_NEAREST);
    cv::cvtColor(big, bgr, cv::COLOR_RGB2BGR);
    const std::string title = "vmpc: click " + what + " in camera '" + f.name + "' (Esc cancels)";
    struct Click { bool done = false; double x = 0, y = 0; } click;
    cv::namedWindow(title, cv::WINDOW_AUTOSIZE);
    cv::imshow(title, bgr);
    cv::setMouseCallback(title, [](int event, int x, int y, int, void* p) {
      if (event != cv::EVENT_LBUTTONDOWN) return;
      auto* c = static_cast<Click*>(p);
      c->done = true;
      c->x = (x + 0.5) / kScale - 0.5;
      c->y = (y + 0.5) / kScale - 0.5;
    }, &click);
    while (!click.done) {
      const int key = cv::waitKey(30);
      VMPC_CHECK(key != 27 && cv::getWindowProperty(title, cv::WND_PROP_VISIBLE) >= 1,
                 "cancelled while choosing ", what, " in camera '", f.name, "'");
    }
    cv::destroyWindow(title);
    points.push_back({click.x, click.y});
  }
  return points;
}

std::vector<task::Point> PointsFromFlagsOrClicks(const std::vector<std::string>& values, const robot::Robot& robot,
                                                 const robot::Observation& obs, const std::string& what) {
  if (!values.empty()) return ParsePoints(values, robot.camera_names(), robot.image_height(), robot.image_width());
  VMPC_CHECK(HaveDisplay(), "no display to click ", what, " on: pass them as --point cam:x,y, one per camera (",
             robot.camera_names().front(), ", ...), in pixels of the ", robot.image_width(), "x",
             robot.image_height(), " images");
  return ClickPoints(obs, what);
}

std::vector<task::Point> AskPoints(const robot::Robot& robot, const robot::Observation& obs, const std::string& what,
                                   std::istream& in) {
  if (HaveDisplay()) return ClickPoints(obs, what);
  std::string names;
  for (const auto& c : robot.camera_names()) names += (names.empty() ? "" : ", ") + c;
  std::printf("> type %s as cam:x,y for each camera (%s), separated by spaces: ", what.c_str(), names.c_str());
  std::fflush(stdout);
  std::string line;
  VMPC_CHECK(static_cast<bool>(std::getline(in, line)), "no answer on stdin for ", what,
             " (run where a display is to click, or pipe the answers in)");
  std::printf("\n");
  std::istringstream tokens(line);
  std::vector<std::string> values;
  for (std::string t; tokens >> t;) values.push_back(t);
  VMPC_CHECK(!values.empty(), "an empty answer for ", what, "; expected cam:x,y for each camera (", names, ")");
  return ParsePoints(values, robot.camera_names(), robot.image_height(), robot.image_width());
}

}  // namespace vmpc::app
