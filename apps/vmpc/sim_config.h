#pragma once
// Reading the robot and exploration settings from a config (shared by
// collect, make-task, deploy and benchmark).
#include "vmpc/config/config_reader.h"
#include "vmpc/data_collection/explorer.h"
#include "vmpc/sim/sim_robot.h"

namespace vmpc::app {

/// Keys under [sim], [sim.workspace], [sim.objects], [sim.camera.<name>],
/// [render], [image] and [reflex].
sim::SimRobotOptions ReadSimRobotOptions(ConfigReader& cfg);

/// The robot's name from `key` ("sim" or "sawyer").  @throws vmpc::Error naming the flag.
std::string ReadRobotName(ConfigReader& cfg, const std::string& key);

/// Keys reflex.enabled, reflex.zthresh, reflex.reopen over `base`.
robot::ReflexOptions ReadReflex(ConfigReader& cfg, robot::ReflexOptions base);

/// Keys under [explore].
data_collection::ExplorationOptions ReadExploration(ConfigReader& cfg);

}  // namespace vmpc::app
