#pragma once
/// A control task (docs/design.md section 8): per camera a goal image with the goal
/// points d_g and, optionally, a start image with the designated points d_0.
/// A simulated task also carries its scene seed, task set, which object and
/// the object's start and goal poses, so that `deploy` can rebuild the scene.
///
///   Task t = ReadTask("tasks/long_3.toml");          // images load with it
///   CheckTaskMatchesRobot(t, robot->camera_names(), 48, 64);
///   WriteTask("out/task.toml", t);                    // PNGs written next to it
///
/// File format (paths relative to the task file):
///
///   cameras = ["front", "side"]
///   [camera.front]
///   goal_image = "long_3_goal_front.png"
///   goal_points = [[31.5, 20.0]]
///   start_image = "long_3_start_front.png"    # optional
///   start_points = [[12.0, 30.5]]             # optional; else --point at deploy
///   [sim]                                     # simulated tasks only
///   seed = 3
///   task_set = "long"
///   object = 1
///   start_position = [x, y, z]
///   goal_position = [x, y, z]
///   goal_quaternion = [w, x, y, z]
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vmpc/robot/robot.h"
#include "vmpc/viz/image.h"

namespace vmpc::task {

/// (x, y) pixel at the stored size (docs/design.md pixel order).
using Point = std::array<double, 2>;

struct CameraTask {
  std::string name;
  viz::Image goal_image;
  std::vector<Point> goal_points;
  viz::Image start_image;           ///< empty when the task has none
  std::vector<Point> start_points;  ///< empty: chosen at deploy time
};

struct SimTaskInfo {
  bool present = false;
  std::uint64_t seed = 0;  ///< the scene: robot->Reset(seed)
  std::string task_set;
  int object = 0;
  robot::Pose start_pose;
  robot::Pose goal_pose;
  /// Start-to-goal distance of the object, m.
  double distance() const;
};

struct Task {
  std::vector<CameraTask> cameras;
  SimTaskInfo sim;
  int num_points() const { return cameras.empty() ? 0 : static_cast<int>(cameras[0].goal_points.size()); }
  bool has_start() const;
};

/// Reads a task file and its images.  @throws vmpc::Error naming the file and
/// the field (missing image, a point that is not [x, y], points outside the
/// image, camera lists that disagree, ...).
Task ReadTask(const std::string& path);

/// Writes `path` and the images next to it (<stem>_goal_<camera>.png, ...),
/// atomically.
void WriteTask(const std::string& path, const Task& task);

/// Consistency of a task on its own: every camera has a goal image of one
/// size, the same number of goal (and start) points, points inside the image.
/// @throws vmpc::Error naming `source`, the camera and the field.
void ValidateTask(const Task& task, const std::string& source);

/// The task fits the robot: same cameras in the same order and image size.
/// @throws vmpc::Error naming the mismatch.
void CheckTaskMatchesRobot(const Task& task, const std::vector<std::string>& cameras, int height, int width,
                           const std::string& source);

/// A task set of the benchmark (docs/design.md section 9): the object's start-to-goal
/// distance is drawn uniformly from [distance_min, distance_max].
struct TaskSetOptions {
  std::string name;
  double distance_min = 0;
  double distance_max = 0;
  /// The goal stays this far inside the workspace's x, y box, m.
  double margin = 0.04;
  /// The object's start at least this far from its goal in the first camera,
  /// px at the stored size (TaskSetByName: twice the success threshold, so
  /// that success means the push was done and doing nothing always fails).
  double min_start_px = 0;
};

/// How far beyond the success threshold every generated task starts (the
/// one place the task sets follow the camera framing and the threshold).
inline constexpr double kStartBeyondSuccess = 2.0;

/// "long" (0.25–0.35 m, around the real benchmark's 30 cm) or "short"
/// (0.12–0.18 m), starting at least kStartBeyondSuccess × `success_px` from
/// the goal in the first camera.  @throws vmpc::Error listing the valid names.
TaskSetOptions TaskSetByName(const std::string& name, double success_px);

/// Generates a simulated task from a seed: resets the robot's scene with a
/// seed derived from `seed`, picks an object and a goal pose at a distance
/// from the set, renders the goal image with the object placed at the goal
/// and puts it back.  The designated points are the object's projected centres.
/// The same seed and robot options give the same task.
/// @throws vmpc::Error if the robot is not a simulation, or no goal fits after
/// many draws (the workspace is too small for the set).
Task GenerateSimTask(robot::Robot& robot, std::uint64_t seed, const TaskSetOptions& set);

/// Puts a simulated robot into the task's start scene and checks that it is
/// the one the task was made in (same object poses).
/// @throws vmpc::Error if the scene differs (the task was made with other
/// sim settings) or the task is not a simulated one.
robot::Observation ResetToTask(robot::Robot& robot, const Task& task);

}  // namespace vmpc::task
