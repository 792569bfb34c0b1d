#pragma once
// The robot a command runs on, from its config: the simulation ([sim] ...) or
// the Sawyer ([sawyer] ..., builds with VMPC_WITH_ROS=ON).
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vmpc/config/config_reader.h"
#include "vmpc/robot/robot.h"

namespace vmpc::app {

struct RobotSetup {
  std::string name;  ///< "sim" or "sawyer"
  std::function<std::unique_ptr<robot::Robot>()> make;
  bool reflex = false;  ///< reflex.enabled
  /// sim: the scene as SceneLines (checked against the models' data); empty for a real robot.
  std::vector<std::string> scene;
};

/// Reads the robot named by `key` and its section.  `stop` (Ctrl-C) ends a
/// real robot's step in progress.  @throws vmpc::Error naming the flag or
/// key (sawyer in a build without ROS, a sim config for the Sawyer, ...).
RobotSetup ReadRobot(ConfigReader& cfg, const std::string& key, const std::atomic<bool>* stop);

}  // namespace vmpc::app
