#pragma once
// Designated points from the command line (--point) or from clicks on a
// camera frame (an OpenCV window; needs a display).
#include <istream>
#include <string>
#include <vector>

#include "vmpc/robot/robot.h"
#include "vmpc/task/task.h"

namespace vmpc::app {

/// `--point` values, one point per camera: either all "cam:x,y" (any order)
/// or all "x,y" (in camera order); pixels at the stored size.
/// @throws vmpc::Error naming the flag value and what was expected.
std::vector<task::Point> ParsePoints(const std::vector<std::string>& values, const std::vector<std::string>& cameras,
                                     int height, int width);

/// Whether an OpenCV window can open here (DISPLAY or WAYLAND_DISPLAY).
bool HaveDisplay();

/// Shows each camera's frame (enlarged) and returns the point clicked on it.
/// @throws vmpc::Error if the window is closed or Esc is pressed.
std::vector<task::Point> ClickPoints(const robot::Observation& obs, const std::string& what);

/// Points from `values`, else clicked where there is a display, else an
/// error that says to pass --point cam:x,y.
std::vector<task::Point> PointsFromFlagsOrClicks(const std::vector<std::string>& values, const robot::Robot& robot,
                                                 const robot::Observation& obs, const std::string& what);

/// An operator's answer: clicks where there is a display, else one line on
/// `in` with "cam:x,y" per camera separated by spaces (prompted on stdout).
/// @throws vmpc::Error on end of input or a malformed line.
std::vector<task::Point> AskPoints(const robot::Robot& robot, const robot::Observation& obs, const std::string& what,
                                   std::istream& in);

}  // namespace vmpc::app
