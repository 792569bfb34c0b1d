#include "robot_config.h"

#include "sim_config.h"
#include "vmpc/config/fields.h"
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
  ReadFields(cfg, o);  // the arm's, the workspace's, the gripper's and the reflex's fields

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
    const bool v4l2 = cfg.Has(p + ".device") && !cfg.Has(p + ".topic");
    ReadFieldsAt(cfg, p, c);
    if (v4l2) c.topic.clear();
    cams.push_back(c);
  }
  o.cameras = cams;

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
    s.scene = SceneLines(o.scene);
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
