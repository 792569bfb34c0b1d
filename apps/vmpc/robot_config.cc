#include "robot_config.h"

#include "sim_config.h"
#include "vmpc/core/error.h"
#include "vmpc/sim/sim_robot.h"
#ifdef VMPC_WITH_ROS
#include "vmpc/sawyer/sawyer_robot.h"
#endif

namespace vmpc::app {
namespace {

#ifdef VMPC_WITH_ROS
sawyer::SawyerOptions ReadSawyerOptions(ConfigReader& cfg) {
  sawyer::SawyerOptions o;
  auto str = [&](const char* key, std::string& v) { v = cfg.Get<std::string>(std::string("sawyer.") + key, v); };
  auto num = [&](const char* key, double& v) { v = cfg.Get(std::string("sawyer.") + key, v); };
  str("node_name", o.node_name);
  str("joint_command_topic", o.joint_command_topic);
  str("endpoint_topic", o.endpoint_topic);
  str("joint_states_topic", o.joint_states_topic);
  str("robot_state_topic", o.robot_state_topic);
  str("enable_topic", o.enable_topic);
  str("collision_topic", o.collision_topic);
  str("reset_topic", o.reset_topic);
  str("ik_service", o.ik_service);
  str("tip_name", o.tip_name);
  str("base_frame", o.base_frame);
  o.joint_names = cfg.Get("sawyer.joint_names", o.joint_names);
  o.neutral_joints = cfg.Get("sawyer.neutral_joints", o.neutral_joints);
  str("neutral_parameter", o.neutral_parameter);
  o.ik_posture = cfg.Get("sawyer.ik_posture", o.ik_posture);
  num("ik_nullspace_gain", o.ik_nullspace_gain);
  o.down_quaternion = Get4(cfg, "sawyer.down_quaternion", o.down_quaternion);
  num("start_spread", o.start_spread);
  num("start_yaw", o.start_yaw);
  num("command_rate_hz", o.command_rate_hz);
  num("move_duration", o.move_duration);
  num("neutral_duration", o.neutral_duration);
  num("settle_timeout", o.settle_timeout);
  num("position_tolerance", o.position_tolerance);
  num("max_frame_age", o.max_frame_age);
  num("max_frame_skew", o.max_frame_skew);
  o.max_frame_repeats = cfg.Get("sawyer.max_frame_repeats", o.max_frame_repeats);
  num("connection_timeout", o.connection_timeout);
  num("startup_timeout", o.startup_timeout);
  o.auto_enable = cfg.Get("sawyer.auto_enable", o.auto_enable);
  o.reset_when_stopped = cfg.Get("sawyer.reset_when_stopped", o.reset_when_stopped);

  robot::Workspace& ws = o.workspace;
  ws.low = Get4(cfg, "sawyer.workspace.low", ws.low);
  ws.high = Get4(cfg, "sawyer.workspace.high", ws.high);
  ws.action_low = Get4(cfg, "sawyer.workspace.action_low", ws.action_low);
  ws.action_high = Get4(cfg, "sawyer.workspace.action_high", ws.action_high);

  std::vector<std::string> default_names;
  for (const auto& c : o.cameras) default_names.push_back(c.name);
  const auto names = cfg.Get<std::vector<std::string>>("sawyer.cameras", default_names);
  std::vector<sawyer::CameraSource> cams;
  for (const auto& name : names) {
    const std::string p = "sawyer.camera." + name;
    sawyer::CameraSource c;
    c.name = name;
    for (const auto& d : o.cameras)
      if (d.name == name) c = d;
    c.topic = cfg.Get<std::string>(p + ".topic", c.topic);
    c.device = cfg.Get(p + ".device", c.device);
    if (cfg.Has(p + ".device") && !cfg.Has(p + ".topic")) c.topic.clear();
    c.flip = cfg.Get<std::string>(p + ".flip", c.flip);
    c.capture_width = cfg.Get(p + ".capture_width", c.capture_width);
    c.capture_height = cfg.Get(p + ".capture_height", c.capture_height);
    const auto crop = cfg.Get<std::vector<std::int64_t>>(p + ".crop", {c.crop[0], c.crop[1], c.crop[2], c.crop[3]});
    VMPC_CHECK(crop.size() == 4, cfg.source(), ": key '", p, ".crop' must be [x, y, width, height], got ", crop.size(),
               " values");
    for (int i = 0; i < 4; ++i) c.crop[i] = static_cast<int>(crop[i]);
    cams.push_back(c);
  }
  o.cameras = cams;

  sawyer::GripperOptions& g = o.gripper;
  g.type = cfg.Get<std::string>("sawyer.gripper.type", g.type);
  g.driver = cfg.Get<std::string>("sawyer.gripper.driver", g.driver);
  g.command_topic = cfg.Get<std::string>("sawyer.gripper.command_topic", g.command_topic);
  g.status_topic = cfg.Get<std::string>("sawyer.gripper.status_topic", g.status_topic);
  g.open_width = cfg.Get("sawyer.gripper.open_width", g.open_width);
  g.closed_width = cfg.Get("sawyer.gripper.closed_width", g.closed_width);
  g.speed = cfg.Get("sawyer.gripper.speed", g.speed);
  g.width_tolerance = cfg.Get("sawyer.gripper.width_tolerance", g.width_tolerance);
  g.wait_timeout = cfg.Get("sawyer.gripper.wait_timeout", g.wait_timeout);
  g.grasp_min_width = cfg.Get("sawyer.gripper.grasp_min_width", g.grasp_min_width);
  g.grasp_min_force = cfg.Get("sawyer.gripper.grasp_min_force", g.grasp_min_force);

  o.image_height = cfg.Get("image.height", o.image_height);
  o.image_width = cfg.Get("image.width", o.image_width);
  o.reflex = ReadReflex(cfg, o.reflex);
  sawyer::ValidateSawyerOptions(o);
  return o;
}
#endif

}  // namespace

RobotSetup ReadRobot(ConfigReader& cfg, const std::string& key, const std::atomic<bool>* stop) {
  RobotSetup s;
  s.name = ReadRobotName(cfg, key);
  if (s.name == "sim") {
    VMPC_CHECK(!cfg.Has("sawyer"), cfg.source(), " has a [sawyer] section but the robot is sim; pass --robot sawyer "
               "(or remove the section)");
    const sim::SimRobotOptions o = ReadSimRobotOptions(cfg);
    s.reflex = o.reflex.enabled;
    s.make = [o] { return sim::MakeSimRobot(o); };
    return s;
  }
#ifdef VMPC_WITH_ROS
  VMPC_CHECK(!cfg.Has("sim"), cfg.source(), " describes the simulation ([sim]); --robot sawyer needs a Sawyer config, "
             "e.g. --config configs/collect/sawyer.toml or configs/deploy/sawyer.toml");
  sawyer::SawyerOptions o = ReadSawyerOptions(cfg);
  o.stop = stop;
  s.reflex = o.reflex.enabled;
  s.make = [o] { return sawyer::MakeSawyerRobot(o); };
  return s;
#else
  (void)stop;
  Fail("--robot sawyer: this vmpc was built without the Sawyer backend; rebuild with ROS: "
       "VMPC_WITH_ROS=ON tools/setup.sh && cmake -B build -DVMPC_WITH_ROS=ON && cmake --build build");
#endif
}

}  // namespace vmpc::app
