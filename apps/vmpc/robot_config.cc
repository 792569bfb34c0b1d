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
