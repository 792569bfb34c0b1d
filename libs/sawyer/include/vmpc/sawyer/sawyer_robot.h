#pragma once
/// The Sawyer backend of the robot interface (docs/design.md sections 2 and 8), over
/// ROS 1 to Intera.  Built with -DVMPC_WITH_ROS=ON; no ROS type leaks into
/// this header.
///
///   SawyerOptions o;                       // or ReadSawyerOptions from a config
///   o.cameras = {{"front", "/front_camera/image_raw"}, {"side", "/side_camera/image_raw"}};
///   auto robot = MakeSawyerRobot(o);       // connects; throws if Intera is not there
///   auto obs = robot->Reset(seed);         // drop, neutral, random start pose
///   auto r = robot->Step({0.02, 0, 0, 0}); // IK, joint targets streamed, fresh frames
///   if (r.status != StepStatus::kOk) ...   // ik_failed, stale_camera, disabled, ...: the arm holds
///
/// The arm: each action is one blocking Cartesian move of `move_duration`
/// seconds along the straight line from the measured pose to the target
/// (clipped to the workspace), the orientation held (yaw turning evenly): the
/// line's `path_waypoints` poses go to Intera's IK service in one request
/// seeded with the measured joints, and the joint targets along them are
/// streamed on a minimum-jerk profile as JointCommand POSITION_MODE at
/// `command_rate_hz`, also between actions (holding the last target).
/// Cameras: sensor_msgs/Image topics or V4L2 devices, cropped and
/// area-resized to the stored size; frames older than `max_frame_age` or
/// further apart than `max_frame_skew` end the episode (stale_camera).
#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "vmpc/core/image.h"
#include "vmpc/robot/reflex.h"
#include "vmpc/robot/robot.h"
#include "vmpc/robot/workspace.h"
#include "vmpc/viz/image.h"

namespace vmpc::sawyer {

struct CameraSource {
  std::string name;
  /// A sensor_msgs/Image topic (rgb8, bgr8 or mono8)...
  std::string topic;
  /// ... or, when `topic` is empty, a V4L2 device index (/dev/videoN).
  int device = -1;
  int capture_width = 640, capture_height = 480;  ///< V4L2 only
  /// x, y, width, height of the native frame that is kept; width 0 = all.
  std::array<int, 4> crop{0, 0, 0, 0};
  /// Applied before the crop: none, horizontal, vertical or both (a camera
  /// mounted upside down; the authors flip one of theirs).
  std::string flip = "none";
};

/// The keys of one `[sawyer.camera.<name>]` table (ReadFieldsAt); the name
/// is the table's.  A table that sets `device` and no `topic` reads V4L2
/// (the app clears a built-in topic then).
template <class V>
void VisitFields(V& v, CameraSource& c) {
  v("topic", c.topic);
  v("device", c.device);
  v("flip", c.flip);
  v("capture_width", c.capture_width);
  v("capture_height", c.capture_height);
  v("crop", c.crop);
}

/// The WSG-50 through its ROS driver (nalt/wsg50-ros-pkg: wsg_50_common Cmd
/// on goal_position, which the driver reads in script and auto_update mode
/// only, and Status), or none (pushing only: the reflex must be off).
/// Widths and speed are the authors' (wsg50_gripper.py: 6 / 96 mm, 300 mm/s).
struct GripperOptions {
  std::string type = "wsg50";  ///< wsg50 or none
  /// The driver's Status version: legacy (float32 width in mm; the release the
  /// authors ran) or current (float64 width in m); see msg/wsg_50_common/README.md.
  std::string driver = "legacy";
  std::string command_topic = "/wsg_50_driver/goal_position";
  std::string status_topic = "/wsg_50_driver/status";
  double open_width = 96;     ///< mm
  double closed_width = 6;    ///< mm
  double speed = 300;         ///< mm/s
  /// A command is done when the width is this close to it (mm) ...
  double width_tolerance = 1.0;
  /// ... or (closing) the fingers report grasp_min_force, or after this (s).
  double wait_timeout = 3.0;
  /// Closed on something: the fingers stopped wider than this (mm) and
  /// report at least grasp_min_force (N); or the driver says HOLDING (current).
  double grasp_min_width = 5;
  double grasp_min_force = 5;
};

struct SawyerOptions {
  std::string node_name = "vmpc";
  std::string joint_command_topic = "/robot/limb/right/joint_command";
  std::string endpoint_topic = "/robot/limb/right/endpoint_state";
  std::string joint_states_topic = "/robot/joint_states";
  std::string robot_state_topic = "/robot/state";
  std::string enable_topic = "/robot/set_super_enable";
  /// Intera's collision detection (intera_core_msgs/CollisionDetectionState):
  /// while it reports a collision the step ends with StepStatus::kCollision
  /// and the arm holds; empty = not watched.
  std::string collision_topic = "/robot/limb/right/collision_detection_state";
  std::string ik_service = "/ExternalTools/right/PositionKinematicsNode/IKService";
  std::string tip_name = "right_hand";
  std::string base_frame = "base";
  std::vector<std::string> joint_names = {"right_j0", "right_j1", "right_j2", "right_j3",
                                          "right_j4", "right_j5", "right_j6"};
  /// Intera's neutral pose (rad), the first move of every reset.
  std::vector<double> neutral_joints = {0.0, -1.18, 0.0, 2.18, 0.0, 0.57, 3.3161};
  /// The robot's own neutral pose (its named_poses parameter, the one
  /// intera_interface's move_to_neutral reads): when the master has it, it
  /// replaces neutral_joints at start-up; empty = neutral_joints only.
  std::string neutral_parameter = "/named_poses/right/poses/neutral";
  /// IK is biased towards this posture (Intera's nullspace goal; empty = the
  /// neutral joints) so that the 7-DoF arm does not drift over an episode,
  /// with this gain (intera_sdk's example: 0.4; 0 = no bias).
  std::vector<double> ik_posture;
  double ik_nullspace_gain = 0.4;
  /// (w, x, y, z) of the gripper pointing down at yaw 0, in the base frame.
  std::array<double, 4> down_quaternion = {0, 0, 1, 0};
  /// Per robot: the box every target is clipped to (base frame, m and rad).
  robot::Workspace workspace{{0.45, -0.18, 0.18, -1.5707963267948966},
                             {0.80, 0.18, 0.35, 1.5707963267948966},
                             robot::kActionLow, robot::kActionHigh};
  /// Reset: the start pose is drawn in this fraction of the x, y box around
  /// its centre, at the top of the z range, with |yaw| <= start_yaw.
  double start_spread = 0.8;
  double start_yaw = 0.785398163397448;

  double command_rate_hz = 200;
  double move_duration = 1.0;       ///< s per action (authors: 0.75-1.5)
  /// IK solutions along each move's straight line (the last at the target);
  /// 1 = joint-space interpolation to the target, whose Cartesian path bows
  /// (on a Sawyer by millimetres to centimetres, growing with the base turn).
  int path_waypoints = 10;
  double neutral_duration = 3.0;    ///< s for the move to neutral
  double settle_timeout = 1.0;      ///< s to wait for the endpoint to reach the target
  double position_tolerance = 0.01; ///< m
  double max_frame_age = 0.6;       ///< s (docs/design.md section 2)
  double max_frame_skew = 0.06;     ///< s between the cameras' frames
  /// A camera whose last this many frames were the same image is frozen
  /// (a driver that re-sends its last frame with new stamps); 0 = no check.
  int max_frame_repeats = 15;
  /// No endpoint state for this long, a dead IK service or master: connection lost.
  double connection_timeout = 1.0;
  double startup_timeout = 10.0;    ///< s to wait for Intera and the cameras at start
  /// Enable the arm at start-up, never later: an arm that an operator
  /// disabled stays disabled (the next step or reset reports it).
  bool auto_enable = true;
  /// At start-up, a robot left stopped by a released e-stop is reset
  /// (reset_topic) before enabling; off, it is reported and left alone.
  bool reset_when_stopped = false;
  std::string reset_topic = "/robot/set_super_reset";

  std::vector<CameraSource> cameras = {{"front", "/front_camera/image_raw"}, {"side", "/side_camera/image_raw"}};
  int image_height = kStoredImageHeight, image_width = kStoredImageWidth;
  GripperOptions gripper;
  robot::ReflexOptions reflex;
  /// Set (e.g. by Ctrl-C): the step in progress ends with kStopped, the arm holds.
  const std::atomic<bool>* stop = nullptr;
};

/// The fields (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, GripperOptions& g) {
  v("sawyer.gripper.type", g.type);
  v("sawyer.gripper.driver", g.driver);
  v("sawyer.gripper.command_topic", g.command_topic);
  v("sawyer.gripper.status_topic", g.status_topic);
  v("sawyer.gripper.open_width", g.open_width);
  v("sawyer.gripper.closed_width", g.closed_width);
  v("sawyer.gripper.speed", g.speed);
  v("sawyer.gripper.width_tolerance", g.width_tolerance);
  v("sawyer.gripper.wait_timeout", g.wait_timeout);
  v("sawyer.gripper.grasp_min_width", g.grasp_min_width);
  v("sawyer.gripper.grasp_min_force", g.grasp_min_force);
}

/// The fields but the cameras, a list of named tables that the app reads
/// (sawyer.cameras, sawyer.camera.<name>.*), and `stop`; with the
/// workspace's, the gripper's and the reflex's.
template <class V>
void VisitFields(V& v, SawyerOptions& o) {
  v("sawyer.node_name", o.node_name);
  v("sawyer.joint_command_topic", o.joint_command_topic);
  v("sawyer.endpoint_topic", o.endpoint_topic);
  v("sawyer.joint_states_topic", o.joint_states_topic);
  v("sawyer.robot_state_topic", o.robot_state_topic);
  v("sawyer.enable_topic", o.enable_topic);
  v("sawyer.collision_topic", o.collision_topic);
  v("sawyer.reset_topic", o.reset_topic);
  v("sawyer.ik_service", o.ik_service);
  v("sawyer.tip_name", o.tip_name);
  v("sawyer.base_frame", o.base_frame);
  v("sawyer.joint_names", o.joint_names);
  v("sawyer.neutral_joints", o.neutral_joints);
  v("sawyer.neutral_parameter", o.neutral_parameter);
  v("sawyer.ik_posture", o.ik_posture);
  v("sawyer.ik_nullspace_gain", o.ik_nullspace_gain);
  v("sawyer.down_quaternion", o.down_quaternion);
  robot::VisitWorkspaceFields(v, o.workspace, "sawyer.workspace");
  v("sawyer.start_spread", o.start_spread);
  v("sawyer.start_yaw", o.start_yaw);
  v("sawyer.command_rate_hz", o.command_rate_hz);
  v("sawyer.move_duration", o.move_duration);
  v("sawyer.path_waypoints", o.path_waypoints);
  v("sawyer.neutral_duration", o.neutral_duration);
  v("sawyer.settle_timeout", o.settle_timeout);
  v("sawyer.position_tolerance", o.position_tolerance);
  v("sawyer.max_frame_age", o.max_frame_age);
  v("sawyer.max_frame_skew", o.max_frame_skew);
  v("sawyer.max_frame_repeats", o.max_frame_repeats);
  v("sawyer.connection_timeout", o.connection_timeout);
  v("sawyer.startup_timeout", o.startup_timeout);
  v("sawyer.auto_enable", o.auto_enable);
  v("sawyer.reset_when_stopped", o.reset_when_stopped);
  VisitFields(v, o.gripper);
  v("image.height", o.image_height);
  v("image.width", o.image_width);
  robot::VisitFields(v, o.reflex);
}

/// @throws vmpc::Error naming the option (empty camera list, bad crop, ...).
void ValidateSawyerOptions(const SawyerOptions& options);

/// Initialises this process's ROS node once (anonymous name from
/// `node_name`, no SIGINT handler: vmpc's own Ctrl-C handling stays) and
/// checks that the master answers.  @throws vmpc::Error naming ROS_MASTER_URI.
void StartRos(const std::string& node_name);

/// Connects to ROS (ROS_MASTER_URI), waits up to startup_timeout for the
/// endpoint state, the joint states, every camera and the IK service.
/// @throws vmpc::Error naming what did not answer and how to check it.
std::unique_ptr<robot::Robot> MakeSawyerRobot(const SawyerOptions& options);

// --- pieces without ROS, tested on their own ---

/// The end-effector orientation for `yaw` about the base z axis: q_z(yaw) * down.
std::array<double, 4> YawToQuaternion(double yaw, const std::array<double, 4>& down);
/// The inverse: the yaw of q relative to `down`, in (-pi, pi].
double QuaternionToYaw(const std::array<double, 4>& q, const std::array<double, 4>& down);

/// Whether the latest frames are fresh and together: every stamp within
/// max_age of `now`, and all within max_skew of each other.  Empty when
/// fine, else why (naming the camera).
std::string CheckFrames(const std::vector<std::string>& names, const std::vector<double>& stamps, double now,
                        double max_age, double max_skew);

/// Mirrors a frame: none, horizontal (left-right), vertical (up-down) or both.
/// @throws vmpc::Error for another value.
viz::Image FlipFrame(const viz::Image& frame, const std::string& flip);

/// Crops (x, y, w, h; w = 0 keeps all).  @throws vmpc::Error if the crop leaves the frame.
viz::Image CropFrame(const viz::Image& native, const std::array<int, 4>& crop);
/// Crops (x, y, w, h; w = 0 keeps all) and area-resizes to height × width.
/// @throws vmpc::Error if the crop leaves the frame.
viz::Image CropAndResize(const viz::Image& native, const std::array<int, 4>& crop, int height, int width);

/// Joint targets a fraction `alpha` in [0, 1] of the way from a to b.
std::vector<double> InterpolateJoints(const std::vector<double>& a, const std::vector<double>& b, double alpha);

/// The minimum-jerk profile 10t³ − 15t⁴ + 6t⁵ of a move's time fraction t
/// (clamped to [0, 1]): starts and ends at rest, no velocity steps.
double MinimumJerk(double t);

/// The joint targets at the fraction u in [0, 1] (clamped) of a path of
/// waypoints (path[0] the start, equal spacing in u): linear between
/// neighbours.  One waypoint: that one.
std::vector<double> InterpolatePath(const std::vector<std::vector<double>>& path, double u);

/// n poses evenly spaced on the straight line from `from` to `to`, `to` the
/// last of them, the yaw turning the shorter way round (n >= 1).
std::vector<robot::Target> StraightLine(const robot::Target& from, const robot::Target& to, int n);

}  // namespace vmpc::sawyer
