#pragma once
// Reading the robot and exploration settings from a config (shared by
// collect, make-task, deploy and benchmark).
#include <string>
#include <vector>

#include "vmpc/config/config_reader.h"
#include "vmpc/robot/exploration.h"
#include "vmpc/sim/sim_robot.h"

namespace vmpc::app {

/// Keys under [sim], [sim.workspace], [sim.objects], [sim.camera.<name>],
/// [render], [image] and [reflex].
sim::SimRobotOptions ReadSimRobotOptions(ConfigReader& cfg);

/// The scene (cameras, objects, workspace, physics, rendering; not where an
/// episode starts) as "key = value" lines, cameras first: two scenes are the
/// same when their lines are.
std::vector<std::string> SceneLines(const sim::SceneOptions& scene);

/// A run folder's record of the scene its training data were collected in.
inline constexpr const char* kSceneFile = "scene.toml";

/// Writes <run_dir>/scene.toml from the data's collect config
/// (<data>/config.toml) when every data directory was collected in one
/// simulated scene; nothing when none was (synthetic or real-robot data) or
/// when they differ (said on stdout).
void RecordDataScene(const std::vector<std::string>& data_dirs, const std::string& run_dir);

/// The robot's scene (`config_source`'s [sim]) is the one the run folder's
/// data were collected in, where the folder records it.  @throws vmpc::Error
/// naming the first key that differs, both values and both files.
void CheckRunScene(const std::vector<std::string>& scene, const std::string& config_source,
                   const std::string& run_dir, const std::string& what);

/// The robot's name from `key` ("sim" or "sawyer").  @throws vmpc::Error naming the flag.
std::string ReadRobotName(ConfigReader& cfg, const std::string& key);

/// Keys reflex.enabled, reflex.zthresh, reflex.reopen over `base`.
robot::ReflexOptions ReadReflex(ConfigReader& cfg, robot::ReflexOptions base);

/// Keys under [explore].
robot::ExplorationOptions ReadExploration(ConfigReader& cfg);

}  // namespace vmpc::app
