#pragma once
/// The MuJoCo robot: the default backend of the Robot interface, with the
/// simulation's privileged calls.  Headless rendering through a GL context
/// the robot makes itself (EGL, OSMesa fallback).  A SimRobot is used from
/// the thread that created it (its GL context is current there); make one
/// per worker thread.
///
///   vmpc::sim::SimRobotOptions opts;          // scene, reflex, render settings
///   auto robot = vmpc::sim::MakeSimRobot(opts);
///   auto obs = robot->Reset(vmpc::DeriveSeed(seed, {i}));
#include <array>
#include <memory>
#include <vector>

#include "vmpc/core/image.h"
#include "vmpc/robot/reflex.h"
#include "vmpc/robot/robot.h"
#include "vmpc/sim/gl_context.h"
#include "vmpc/sim/scene.h"

struct mjModel_;  // MuJoCo's mjModel and mjData, declared here so that users of
struct mjData_;   // this header need not include MuJoCo

namespace vmpc::sim {

struct SimRobotOptions {
  SceneOptions scene;
  robot::ReflexOptions reflex;
  int image_height = kStoredImageHeight;  ///< stored size; the native render is area-resized to it
  int image_width = kStoredImageWidth;
  GlBackend backend = GlBackend::kAuto;
  bool render = true;  ///< false: observations carry no images (physics benchmarks)
  /// Physics sub-steps per action with the control target interpolated from
  /// the previous target, then steps with the target held so the scene settles.
  int substeps = 40;
  int settle_steps = 20;
  /// Probability that an episode starts with the gripper next to a random
  /// object (the authors did this so that random actions touch objects often).
  double start_near_object = 0.6;
  double start_near_spread = 0.03;  ///< m, around the object
  /// Height of the other starts, as fractions of the workspace's z range
  /// (0 = workspace.low z, 1 = high): [0.3, 1] starts above the objects;
  /// [0, 0.25] at their height, as a pusher (lifted over an object it would
  /// start inside).
  std::array<double, 2> start_height = {0.3, 1.0};
  double touch_threshold = 0.05;    ///< N on both fingers = grasping
};

/// The fields (vmpc/config/fields.h) but the cameras (SceneOptions) and
/// render.backend (a name the app parses), with the scene's and the reflex's.
template <class V>
void VisitFields(V& v, SimRobotOptions& o) {
  VisitFields(v, o.scene);
  v("sim.substeps", o.substeps);
  v("sim.settle_steps", o.settle_steps);
  v("sim.start_near_object", o.start_near_object);
  v("sim.start_near_spread", o.start_near_spread);
  v("sim.start_height", o.start_height);
  v("sim.touch_threshold", o.touch_threshold);
  v("image.height", o.image_height);
  v("image.width", o.image_width);
  robot::VisitFields(v, o.reflex);
}

/// The live simulation behind a SimRobot, for planning with the simulator as
/// the model (SimPredictor): the model and the data to copy, and the robot's
/// own step applied to a copy.  Read-only on the robot; thread-safe for
/// concurrent readers while the robot does not step.
class SimWorld {
 public:
  /// What a step starts from besides mjData: the commanded target and the reflex.
  struct Control {
    robot::Target target{};
    robot::GraspReflex reflex;
  };
  virtual ~SimWorld() = default;
  virtual const mjModel_* mj_model() const = 0;
  virtual const mjData_* mj_data() const = 0;
  virtual Control control() const = 0;
  /// Exactly SimRobot::Step's physics on `d` (action clipped to the action
  /// bounds, target to the workspace, interpolated sub-steps, the reflex,
  /// settle steps), no rendering.  Returns false when MuJoCo found the physics
  /// unstable (and reset `d`).
  virtual bool StepPhysics(mjData_* d, Control& control, const robot::Action& action) const = 0;
  /// The state (x, y, z, yaw, gripper) of `d`, as Observe reports it.
  virtual robot::State StateOf(const mjData_* d, const Control& control) const = 0;
  /// MuJoCo camera ids of the robot's cameras, in camera_names() order.
  virtual std::vector<int> camera_ids() const = 0;
};

/// The SimWorld of a robot made by MakeSimRobot; nullptr for any other robot.
const SimWorld* AsSimWorld(const robot::Robot& robot);

/// @throws vmpc::Error naming the option.
void ValidateSimRobotOptions(const SimRobotOptions& options);

/// Builds the model and the renderer.  @throws vmpc::Error on a bad option
/// or when no GL context can be made.
std::unique_ptr<robot::Robot> MakeSimRobot(const SimRobotOptions& options);

/// Projects a world point into a camera at an image of H×W pixels, in the
/// pixel coordinates of docs/design.md ((x, y), centre of the top-left pixel at (0, 0)).
/// `cam_pos` and `cam_xmat` as MuJoCo's mjData (row-major 3×3, columns the
/// camera axes; the camera looks along −z).  Returns false behind the camera.
bool ProjectPoint(const double point[3], const double cam_pos[3], const double cam_xmat[9], double fovy_deg, int H,
                  int W, double out_xy[2]);

}  // namespace vmpc::sim
