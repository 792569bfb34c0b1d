#pragma once
/// Runs one exploration episode on a robot and records it in the trajectory
/// schema (images at the stored size, actions, states, gripper, and on a
/// simulation the object ground truth).
#include <cstdint>
#include <string>

#include "vmpc/robot/exploration.h"
#include "vmpc/dataset/schema.h"
#include "vmpc/robot/robot.h"

namespace vmpc::data_collection {

struct EpisodeStats {
  double max_object_displacement = 0;  ///< m, over objects and frames (sim)
  bool grasp = false;                  ///< the gripper closed on an object at some frame
  robot::StepStatus status = robot::StepStatus::kOk;
  std::string detail;
};

struct RecordedEpisode {
  dataset::Trajectory trajectory;
  EpisodeStats stats;
};

/// Trajectory `index` of a collection: the robot is reset with
/// DeriveSeed(seed, {index}) (DeriveSeed(seed, {index, attempt}) for a
/// re-drawn attempt > 0) and the exploration drawn from the same stream, so
/// the result depends only on (seed, index, attempt).  The stored actions are
/// the executed ones (clipped to the workspace's action bounds).  An episode
/// that a step ends early (not kOk) is returned with its status and is not to
/// be stored.
RecordedEpisode RecordEpisode(robot::Robot& robot, const robot::ExplorationOptions& explore, std::uint64_t seed,
                              std::int64_t index, bool reflex, const std::string& config_hash, int attempt = 0);

}  // namespace vmpc::data_collection
