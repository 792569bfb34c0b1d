// fake_sawyer: a ROS node that stands in for Intera, a WSG-50 driver and two
// webcams, so that the Sawyer backend (and `vmpc collect/deploy --robot
// sawyer`) can run without a robot.  Tests start it against a real rosmaster.
//
//   fake_sawyer [_down_w:=0 _down_x:=0 _down_y:=1 _down_z:=0] [_joint_speed:=1.0]
//               [_wsg_driver:=legacy|current] [_gripper_max_speed:=420] [_software_version:=<build's>.0]
//               [_ik_latency:=0.02] [_kinematics:=cartesian|polar]
//
// Kinematics are made up: joints right_j0..right_j3 *are* x, y, z, yaw of
// the end effector (j4..j6 stay 0), so IK and FK are exact and trivial.
// With _kinematics:=polar, j0 and j1 are the radius and the base angle of
// (x, y) instead (j2, j3 still z and yaw): the arm then turns about its base
// as a real one does, and joint-space interpolation bows away from the
// straight line between two poses (x 0.62, y 0 is the same joints in both).  What
// is real is the ROS side: the topic names and message types (generated from
// vmpc's .msg files, whose MD5s tools/check_msgs.py holds to the robot's: the
// fake talks only to a client with the real definitions), the IK service with
// its checksum, position-mode joint commands that the arm follows at a
// limited speed, /robot/state of the build's Intera version, the
// set_super_enable handshake, sensor_msgs/Image cameras, and a WSG-50 driver
// of either Status version (_wsg_driver) whose fingers move at the commanded
// speed, at most the WSG-50's 420 mm/s (_gripper_max_speed).  The two cameras
// run on clocks of their own: the front at ~29 Hz, the side at ~25 Hz, so the
// frames of one observation never carry the same stamp.
//
// As Intera does, the arm stops following position commands that arrive
// slower than 5 Hz (it holds where it is); /fake_sawyer/command_timeouts
// (std_msgs/Int32, 20 Hz) counts how often that happened.
//
// Faults for the safety tests (std_msgs/Bool, latched or not):
//   /fake_sawyer/ik_fail          every IK request fails (IK_FAILED)
//   /fake_sawyer/ik_fail_measured_seed  IK seeded with the arm's current
//                                 joints fails; any other seed works
//   /fake_sawyer/ik_in_collision  every IK request fails with IK_IN_COLLISION
//   /fake_sawyer/invalid_endpoint the endpoint state says valid = false (Intera's
//                                 pose of an arm it cannot place)
// IK: targets over 1.2 m from the base fail (IK_FAILED), and with a nullspace
// goal the redundant joints j4..j6 of the solution are the goal's; each call
// answers after _ik_latency seconds (a stand-in figure, not one measured on a
// robot), without holding up the arm's command stream.
//   /fake_sawyer/disable          the robot disables itself (stays so while true)
//   /fake_sawyer/freeze_cameras   the cameras stop publishing
//   /fake_sawyer/repeat_frames    the cameras re-send their last image with new stamps
//   /fake_sawyer/collision        the collision detection fires and the arm
//                                 holds (ignores commands) while true, as
//                                 Intera's collision reaction does
//   /fake_sawyer/object_in_gripper  std_msgs/Float32: an object of this width
//                                 (mm; 0 = none) stands between the fingers: a
//                                 close stops on it and the driver reports the
//                                 grip force (legacy: force; current:
//                                 current_force and HOLDING), as a WSG-50 does
//   /fake_sawyer/estop            true: the e-stop is pressed (disabled, stopped);
//                                 false: released, the robot stays stopped until
//                                 /robot/set_super_reset, as Intera does
#include <signal.h>
#include <sys/prctl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include <intera_core_msgs/CollisionDetectionState.h>
#include <intera_core_msgs/EndpointState.h>
#include <intera_core_msgs/JointCommand.h>
#include <intera_core_msgs/SolvePositionIK.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Empty.h>
#include <std_msgs/Float32.h>
#include <std_msgs/Int32.h>

#include "ros_msgs.h"
#include "vmpc/sawyer/sawyer_robot.h"

namespace {

const std::vector<std::string> kJoints = {"right_j0", "right_j1", "right_j2", "right_j3", "right_j4", "right_j5", "right_j6"};

struct Fake {
  std::mutex mu;
  std::array<double, 4> down{0, 0, 1, 0};
  std::vector<double> joints{0.6, 0.0, 0.3, 0.0, 0, 0, 0};
  std::vector<double> target = joints;
  bool enabled = false, disabled_fault = false, ik_fail = false, freeze = false, ik_fail_measured_seed = false;
  bool estop = false, stopped = false, repeat_frames = false;  // button pressed; robot stopped (until reset)
  bool collision = false, ik_in_collision = false, invalid_endpoint = false;
  double ik_latency = 0.02;  // s per IK call
  bool polar = false;        // _kinematics:=polar
  double last_command = 0;  // wall time of the last position command
  bool timed_out = false;
  int command_timeouts = 0;
  double joint_speed = 1.0;  // units/s for every joint
  float width = 100, width_target = 100, width_speed = 100, width_max_speed = 420;  // mm, mm/s
  float object_width = 0;  // mm between the fingers; 0 = nothing
  int commands = 0;
};

/// The end effector's x, y of the joints, and back.
std::array<double, 2> ForwardXy(const Fake& f, const std::vector<double>& q) {
  if (!f.polar) return {q[0], q[1]};
  return {q[0] * std::cos(q[1]), q[0] * std::sin(q[1])};
}
std::array<double, 2> InverseXy(const Fake& f, double x, double y) {
  if (!f.polar) return {x, y};
  return {std::hypot(x, y), std::atan2(y, x)};
}

/// A camera: table, a fixed object, the gripper as a disk whose size shows z,
/// and sensor noise (no two frames of a real camera are the same image).
sensor_msgs::Image Render(const Fake& f, int camera, const ros::Time& stamp, long tick) {
  const int H = 120, W = 160;
  sensor_msgs::Image img;
  img.header.stamp = stamp;
  img.header.frame_id = camera == 0 ? "front_camera" : "side_camera";
  img.height = H;
  img.width = W;
  img.encoding = "rgb8";
  img.step = W * 3;
  img.data.assign(static_cast<size_t>(H) * W * 3, 0);
  // camera 0 looks along -x (image u ~ y), camera 1 along +y (image u ~ x)
  auto project = [&](double x, double y) -> std::array<double, 2> {
    const double u = camera == 0 ? (y + 0.25) / 0.5 : (x - 0.4) / 0.45;
    const double v = camera == 0 ? (x - 0.4) / 0.45 : (0.25 - y) / 0.5;
    return {u * W, v * H};
  };
  const auto obj = project(0.62, 0.05);
  const auto xy = ForwardXy(f, f.joints);
  const auto grip = project(xy[0], xy[1]);
  const double radius = 4 + 20 * std::clamp(0.4 - f.joints[2], 0.0, 0.4);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      std::uint8_t* p = &img.data[(static_cast<size_t>(y) * W + x) * 3];
      p[0] = 150, p[1] = 120, p[2] = 90;  // table
      if (std::abs(x - obj[0]) < 8 && std::abs(y - obj[1]) < 8) p[0] = 40, p[1] = 170, p[2] = 60;
      if (std::hypot(x - grip[0], y - grip[1]) < radius) p[0] = 200, p[1] = 200, p[2] = 210;
    }
  std::uint32_t noise = static_cast<std::uint32_t>(tick * 2654435761u + camera);
  for (auto& v : img.data) {
    noise = noise * 1664525u + 1013904223u;
    v = static_cast<std::uint8_t>(std::clamp(static_cast<int>(v) + static_cast<int>(noise >> 30) - 1, 0, 255));
  }
  return img;
}

}  // namespace

int main(int argc, char** argv) {
  prctl(PR_SET_PDEATHSIG, SIGTERM);  // a test that dies takes its fake with it
  ros::init(argc, argv, "fake_sawyer");
  ros::NodeHandle nh, pnh("~");
  Fake f;
  pnh.param("down_w", f.down[0], 0.0);
  pnh.param("down_x", f.down[1], 0.0);
  pnh.param("down_y", f.down[2], 1.0);
  pnh.param("down_z", f.down[3], 0.0);
  pnh.param("joint_speed", f.joint_speed, 1.0);
  pnh.param("ik_latency", f.ik_latency, 0.02);
  std::string kinematics;
  pnh.param<std::string>("kinematics", kinematics, "cartesian");
  f.polar = kinematics == "polar";
  std::string wsg_driver;
  pnh.param<std::string>("wsg_driver", wsg_driver, "legacy");
  pnh.param("gripper_max_speed", f.width_max_speed, 420.f);
  std::string software_version;  // what the robot announces, as Intera does
  pnh.param<std::string>("software_version", software_version, VMPC_INTERA_VERSION ".0");
  nh.setParam("/manifest/robot_software/version/HLR_VERSION_STRING", software_version);
  // the named neutral pose, as a robot has it: the fake's neutral, x 0.62, z 0.3
  nh.setParam("/named_poses/right/poses/neutral", std::vector<double>{0.62, 0.0, 0.3, 0.0, 0.0, 0.0, 0.0});
  // private parameters (_name:=value) live on the master after this node: a
  // fake restarted without them must start from the defaults, not from these
  for (const char* name : {"down_w", "down_x", "down_y", "down_z", "joint_speed", "wsg_driver", "gripper_max_speed",
                           "software_version", "ik_latency", "kinematics"})
    pnh.deleteParam(name);
  if (kinematics != "cartesian" && kinematics != "polar") {
    ROS_FATAL("fake_sawyer: _kinematics must be cartesian or polar, not '%s'", kinematics.c_str());
    return 2;
  }
  if (wsg_driver != "legacy" && wsg_driver != "current") {
    ROS_FATAL("fake_sawyer: _wsg_driver must be legacy or current, not '%s'", wsg_driver.c_str());
    return 2;
  }

  auto ik = nh.advertiseService<intera_core_msgs::SolvePositionIK::Request, intera_core_msgs::SolvePositionIK::Response>(
      "/ExternalTools/right/PositionKinematicsNode/IKService",
      [&](intera_core_msgs::SolvePositionIK::Request& req, intera_core_msgs::SolvePositionIK::Response& res) {
        double latency = 0;
        {
          std::lock_guard<std::mutex> lock(f.mu);
          latency = f.ik_latency;
        }
        ros::WallDuration(latency).sleep();  // the lock is free meanwhile: the arm keeps following commands
        std::lock_guard<std::mutex> lock(f.mu);
        for (size_t k = 0; k < req.pose_stamp.size(); ++k) {
          const auto& ps = req.pose_stamp[k];
          sensor_msgs::JointState js;
          js.name = kJoints;
          const auto& o = ps.pose.orientation;
          const double yaw = vmpc::sawyer::QuaternionToYaw({o.w, o.x, o.y, o.z}, f.down);
          const auto q01 = InverseXy(f, ps.pose.position.x, ps.pose.position.y);
          js.position = {q01[0], q01[1], ps.pose.position.z, yaw, 0, 0, 0};
          auto joint_of = [](const sensor_msgs::JointState& s, const std::string& name, double& v) {
            auto it = std::find(s.name.begin(), s.name.end(), name);
            if (it == s.name.end() || static_cast<size_t>(it - s.name.begin()) >= s.position.size()) return false;
            v = s.position[it - s.name.begin()];
            return true;
          };
          if (k < req.use_nullspace_goal.size() && req.use_nullspace_goal[k] && k < req.nullspace_goal.size())
            for (int j = 4; j < 7; ++j) joint_of(req.nullspace_goal[k], kJoints[j], js.position[j]);
          bool measured_seed = k < req.seed_angles.size();
          for (int j = 0; j < 7 && measured_seed; ++j) {
            double v = 0;
            measured_seed = joint_of(req.seed_angles[k], kJoints[j], v) && std::abs(v - f.joints[j]) < 1e-3;
          }
          const double reach = std::hypot(ps.pose.position.x, ps.pose.position.y, ps.pose.position.z);
          const bool fail = f.ik_fail || reach > 1.2 || (f.ik_fail_measured_seed && measured_seed);
          res.joints.push_back(js);
          res.result_type.push_back(f.ik_in_collision ? intera_core_msgs::SolvePositionIKResponse::IK_IN_COLLISION
                                    : fail              ? intera_core_msgs::SolvePositionIKResponse::IK_FAILED
                                                        : 1);
        }
        return true;
      });
  auto command_sub = nh.subscribe<intera_core_msgs::JointCommand>(
      "/robot/limb/right/joint_command", 10, [&](const intera_core_msgs::JointCommandConstPtr& m) {
        std::lock_guard<std::mutex> lock(f.mu);
        if (!f.enabled || m->mode != intera_core_msgs::JointCommand::POSITION_MODE) return;
        f.last_command = ros::WallTime::now().toSec();
        f.timed_out = false;
        for (size_t i = 0; i < m->names.size() && i < m->position.size(); ++i) {
          auto it = std::find(kJoints.begin(), kJoints.end(), m->names[i]);
          if (it != kJoints.end()) f.target[it - kJoints.begin()] = m->position[i];
        }
        ++f.commands;
      });
  auto enable_sub = nh.subscribe<std_msgs::Bool>("/robot/set_super_enable", 1, [&](const std_msgs::BoolConstPtr& m) {
    std::lock_guard<std::mutex> lock(f.mu);
    f.enabled = m->data && !f.disabled_fault && !f.stopped;
  });
  auto flag = [&](const std::string& topic, bool Fake::*member) {
    return nh.subscribe<std_msgs::Bool>(topic, 1, [&f, member](const std_msgs::BoolConstPtr& m) {
      std::lock_guard<std::mutex> lock(f.mu);
      f.*member = m->data;
      if (member == &Fake::disabled_fault && m->data) f.enabled = false;
    });
  };
  auto s1 = flag("/fake_sawyer/ik_fail", &Fake::ik_fail);
  auto s2 = flag("/fake_sawyer/disable", &Fake::disabled_fault);
  auto s3 = flag("/fake_sawyer/freeze_cameras", &Fake::freeze);
  auto s5 = flag("/fake_sawyer/ik_fail_measured_seed", &Fake::ik_fail_measured_seed);
  auto s6 = flag("/fake_sawyer/repeat_frames", &Fake::repeat_frames);
  auto s7 = flag("/fake_sawyer/collision", &Fake::collision);
  auto s8 = flag("/fake_sawyer/ik_in_collision", &Fake::ik_in_collision);
  auto s9 = flag("/fake_sawyer/invalid_endpoint", &Fake::invalid_endpoint);
  auto s4 = nh.subscribe<std_msgs::Bool>("/fake_sawyer/estop", 1, [&](const std_msgs::BoolConstPtr& m) {
    std::lock_guard<std::mutex> lock(f.mu);
    f.estop = m->data;
    if (m->data) f.stopped = true, f.enabled = false;
  });
  auto reset_sub = nh.subscribe<std_msgs::Empty>("/robot/set_super_reset", 1, [&](const std_msgs::EmptyConstPtr&) {
    std::lock_guard<std::mutex> lock(f.mu);
    if (!f.estop) f.stopped = false;
  });
  auto object_sub = nh.subscribe<std_msgs::Float32>("/fake_sawyer/object_in_gripper", 1, [&](const std_msgs::Float32ConstPtr& m) {
    std::lock_guard<std::mutex> lock(f.mu);
    f.object_width = std::max(0.f, m->data);
  });
  auto grip_sub = nh.subscribe<wsg_50_common::Cmd>("/wsg_50_driver/goal_position", 1, [&](const wsg_50_common::CmdConstPtr& m) {
    std::lock_guard<std::mutex> lock(f.mu);
    f.width_target = std::clamp(m->pos, 0.f, 110.f);
    f.width_speed = std::clamp(m->speed, 1.f, f.width_max_speed);
  });

  auto joint_pub = nh.advertise<sensor_msgs::JointState>("/robot/joint_states", 1);
  auto endpoint_pub = nh.advertise<intera_core_msgs::EndpointState>("/robot/limb/right/endpoint_state", 1);
  auto state_pub = nh.advertise<vmpc::sawyer::RobotStateMsg>("/robot/state", 1);
  auto timeouts_pub = nh.advertise<std_msgs::Int32>("/fake_sawyer/command_timeouts", 1);
  auto collision_pub =
      nh.advertise<intera_core_msgs::CollisionDetectionState>("/robot/limb/right/collision_detection_state", 1);
  auto grip_pub = wsg_driver == "legacy" ? nh.advertise<wsg_50_common_legacy::Status>("/wsg_50_driver/status", 1)
                                         : nh.advertise<wsg_50_common_current::Status>("/wsg_50_driver/status", 1);
  auto front_pub = nh.advertise<sensor_msgs::Image>("/front_camera/image_raw", 1);
  auto side_pub = nh.advertise<sensor_msgs::Image>("/side_camera/image_raw", 1);

  ros::AsyncSpinner spinner(2);
  spinner.start();
  const double dt = 1.0 / 200;
  ros::WallRate rate(1.0 / dt);
  sensor_msgs::Image last_front, last_side;
  bool side_due = false;
  double last_tick = ros::WallTime::now().toSec();
  for (long tick = 0; ros::ok(); ++tick) {
    sensor_msgs::JointState js;
    intera_core_msgs::EndpointState ep;
    vmpc::sawyer::RobotStateMsg st;
    intera_core_msgs::CollisionDetectionState collision;
    std_msgs::Int32 timeouts;
    wsg_50_common_legacy::Status legacy;
    wsg_50_common_current::Status current;
    bool front = false, side = false;
    Fake snapshot;
    {
      std::lock_guard<std::mutex> lock(f.mu);
      // Intera's command timeout: position commands slower than 5 Hz and the
      // arm stops following them (it holds where it is until the next one)
      // (not when this loop itself was starved: the commands may be queued)
      const double wall = ros::WallTime::now().toSec(), since_command = wall - f.last_command;
      const bool loop_on_time = wall - last_tick < 0.05;
      last_tick = wall;
      if (f.commands > 0 && since_command > 0.2 && loop_on_time && !f.timed_out) {
        f.timed_out = true;
        ++f.command_timeouts;
        f.target = f.joints;
        ROS_WARN("fake_sawyer: no joint command for %.2f s (> 0.2 s): the arm holds", since_command);
      }
      if (f.enabled && !f.collision)
        for (size_t i = 0; i < f.joints.size(); ++i) {
          const double step = f.joint_speed * dt;
          f.joints[i] += std::clamp(f.target[i] - f.joints[i], -step, step);
        }
      const float dw = f.width_speed * static_cast<float>(dt);
      f.width += std::clamp(f.width_target - f.width, -dw, dw);
      // closing on an object: the fingers stop at its width and press on it
      const bool gripping = f.object_width > 0 && f.width_target < f.object_width && f.width <= f.object_width;
      if (gripping) f.width = f.object_width;
      constexpr float kGripForce = 20;  // N: a stand-in for the driver's configured grasping force
      js.name = kJoints;
      js.position = f.joints;
      const auto xy = ForwardXy(f, f.joints);
      ep.pose.position.x = xy[0];
      ep.pose.position.y = xy[1];
      ep.pose.position.z = f.joints[2];
      const auto q = vmpc::sawyer::YawToQuaternion(f.joints[3], f.down);
      ep.pose.orientation.w = q[0], ep.pose.orientation.x = q[1], ep.pose.orientation.y = q[2], ep.pose.orientation.z = q[3];
      ep.valid = !f.invalid_endpoint;
      collision.collision_state = f.collision;
      timeouts.data = f.command_timeouts;
      st.enabled = f.enabled;
      st.ready = f.enabled;
      st.stopped = f.stopped;
      st.estop_button = f.estop ? 1 : f.stopped ? 3 : 0;  // PRESSED, RELEASED, UNPRESSED
      st.estop_source = f.stopped ? 1 : 0;                 // USER
      legacy.width = f.width;  // mm
      legacy.force = gripping ? kGripForce : 0;
      legacy.status = gripping ? "holding" : "idle";
      current.width = f.width / 1000.0;  // m
      current.current_force = gripping ? kGripForce : 0;
      current.connection_state = wsg_50_common_current::Status::CONNECTED;
      current.grasping_state_id = gripping ? wsg_50_common_current::Status::HOLDING : wsg_50_common_current::Status::IDLE;
      current.grasping_state = gripping ? "HOLDING" : "IDLE";
      front = !f.freeze && tick % 7 == 0;  // ~29 Hz
      // ~25 Hz, on another clock (a frame due with the front's goes out a tick
      // later: no two frames of the fake share a stamp)
      side_due = side_due || tick % 8 == 3;
      side = !f.freeze && side_due && !front;
      if (side || f.freeze) side_due = false;
      if (front || side) snapshot.joints = f.joints, snapshot.repeat_frames = f.repeat_frames, snapshot.polar = f.polar;
    }
    const ros::Time now = ros::Time::now();
    js.header.stamp = ep.header.stamp = collision.header.stamp = now;
    if (tick % 2 == 0) {
      joint_pub.publish(js);
      endpoint_pub.publish(ep);
      collision_pub.publish(collision);
    }
    if (tick % 10 == 0) {
      state_pub.publish(st);
      timeouts_pub.publish(timeouts);
      if (wsg_driver == "legacy")
        grip_pub.publish(legacy);
      else
        grip_pub.publish(current);
    }
    auto publish_camera = [&](int camera, sensor_msgs::Image& last, ros::Publisher& pub) {
      if (!snapshot.repeat_frames || last.data.empty()) last = Render(snapshot, camera, now, tick);
      last.header.stamp = now;
      pub.publish(last);
    };
    if (front) publish_camera(0, last_front, front_pub);
    if (side) publish_camera(1, last_side, side_pub);
    rate.sleep();
  }
  return 0;
}
