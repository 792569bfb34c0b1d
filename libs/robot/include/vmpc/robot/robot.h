#pragma once
/// The robot interface (docs/design.md section 8).  The MuJoCo simulation and the
/// Sawyer implement it with the same calls; collection, deploy and the
/// benchmark see only this.
///
///   std::unique_ptr<vmpc::robot::Robot> robot = MakeSimRobot(options);
///   auto obs = robot->Reset(seed);
///   auto result = robot->Step({0.02, 0.0, -0.05, 0.0});
///   if (result.status != vmpc::robot::StepStatus::kOk) ...   // expected outcome, not an exception
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vmpc/robot/workspace.h"
#include "vmpc/core/image.h"

namespace vmpc::robot {

/// (dx, dy, dz, dyaw): a Cartesian delta of the end effector, gripper down.
using Action = std::array<double, 4>;
/// (x, y, z, yaw, gripper): gripper 1 = closed.
using State = std::array<double, 5>;

struct CameraFrame {
  std::string name;
  Image image;   ///< at the stored size (48×64), area-resized
  Image native;  ///< as captured / rendered
  double stamp = 0;   ///< seconds (robot clock; simulated time in sim)
};

struct Observation {
  std::vector<CameraFrame> cameras;
  State state{};
  bool gripper_closed = false;
  /// The gripper holds something (finger force / width test; touch sensors in sim).
  bool grasping = false;
};

/// Expected outcomes of a step.  Anything but kOk ends an episode; the arm
/// holds its position.  kCollision: the robot's own collision detection fired
/// (a real arm only).
enum class StepStatus { kOk, kIkFailed, kStaleCamera, kDisabled, kStopped, kConnectionLost, kCollision };
const char* StatusName(StepStatus status);

struct StepResult {
  StepStatus status = StepStatus::kOk;
  std::string detail;  ///< why, for logs
  Observation observation;
};

/// A pose: position (m) and quaternion (w, x, y, z).
struct Pose {
  std::array<double, 3> position{};
  std::array<double, 4> quaternion{1, 0, 0, 0};
};

/// Privileged access that only a simulation has; used by task generation,
/// the oracle cost and evaluation, never as a training input.
class SimPrivileged {
 public:
  virtual ~SimPrivileged() = default;
  virtual int num_objects() const = 0;
  virtual std::vector<Pose> ObjectPoses() const = 0;
  /// [camera][object] -> (x, y) pixel of the object's centre at the stored size.
  virtual std::vector<std::vector<std::array<double, 2>>> ObjectPixels() const = 0;
  /// Moves object `i` to `pose` (at rest) and re-renders; for goal images.
  virtual Observation PlaceObject(int i, const Pose& pose) = 0;
  /// [camera] -> (x, y) pixel of a world point at the stored size; for the
  /// gripper (whose origin is at the fingertips, at the state's x, y, z).
  virtual std::vector<std::array<double, 2>> ProjectToCameras(const std::array<double, 3>& world) const = 0;
};

class Robot {
 public:
  virtual ~Robot() = default;
  /// Starts an episode: a new scene in simulation, the reset routine on a real robot.
  virtual Observation Reset(std::uint64_t seed) = 0;
  virtual Observation Observe() = 0;
  /// Applies one action: the commanded target is clipped to the workspace,
  /// the grasp reflex decides the gripper.
  virtual StepResult Step(const Action& action) = 0;
  virtual const Workspace& workspace() const = 0;
  virtual std::vector<std::string> camera_names() const = 0;
  virtual int image_height() const = 0;
  virtual int image_width() const = 0;
  /// "sim", "sawyer".
  virtual std::string name() const = 0;
  /// Simulation only; nullptr on a real robot.
  virtual SimPrivileged* privileged() { return nullptr; }
};

}  // namespace vmpc::robot
