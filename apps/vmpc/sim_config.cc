#include "sim_config.h"

#include <map>

#include "vmpc/config/fields.h"
#include "vmpc/core/error.h"

namespace vmpc::app {

sim::SimRobotOptions ReadSimRobotOptions(ConfigReader& cfg) {
  sim::SimRobotOptions o;
  sim::SceneOptions& s = o.scene;

  // cameras: a list of names; front and side have built-in poses
  std::map<std::string, sim::CameraSpec> known;
  for (const auto& c : s.cameras) known[c.name] = c;
  std::vector<std::string> default_names;
  for (const auto& c : s.cameras) default_names.push_back(c.name);
  const auto names = cfg.Get<std::vector<std::string>>("sim.cameras", default_names);
  s.cameras.clear();
  for (const auto& name : names) {
    const std::string prefix = "sim.camera." + name;
    const bool builtin = known.count(name) > 0;
    VMPC_CHECK(builtin || (cfg.Has(prefix + ".position") && cfg.Has(prefix + ".lookat")), cfg.source(),
               ": unknown camera name '", name, "' in sim.cameras; define ", prefix, ".position and ", prefix,
               ".lookat, or use one of: front, side");
    sim::CameraSpec c = builtin ? known[name] : sim::CameraSpec{name, {}, {}, 45.0};
    ReadFieldsAt(cfg, prefix, c);
    s.cameras.push_back(c);
  }

  ReadFields(cfg, o);  // the scene's, the robot's and the reflex's fields

  o.backend = sim::ParseGlBackend(cfg.Get<std::string>("render.backend", "auto"));
  sim::ValidateSimRobotOptions(o);
  return o;
}

robot::ReflexOptions ReadReflex(ConfigReader& cfg, robot::ReflexOptions r) {
  ReadFields(cfg, r);
  return r;
}

data_collection::ExplorationOptions ReadExploration(ConfigReader& cfg) {
  data_collection::ExplorationOptions e;
  ReadFields(cfg, e);
  data_collection::ValidateExploration(e);
  return e;
}

std::string ReadRobotName(ConfigReader& cfg, const std::string& key) {
  const std::string name = cfg.Get<std::string>(key, "sim");
  VMPC_CHECK(name == "sim" || name == "sawyer", "--robot '", name, "' is not a robot; valid values are: sim, sawyer");
  return name;
}

}  // namespace vmpc::app
