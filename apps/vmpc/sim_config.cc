#include "sim_config.h"

#include <map>

#include "vmpc/config/fields.h"
#include "vmpc/core/error.h"

namespace vmpc::app {
namespace {

std::array<double, 3> Get3(ConfigReader& cfg, const std::string& key, const std::array<double, 3>& fallback) {
  const auto v = cfg.Get<std::vector<double>>(key, {fallback.begin(), fallback.end()});
  VMPC_CHECK(v.size() == 3, cfg.source(), ": key '", key, "' must have 3 values (x, y, z), got ", v.size());
  return {v[0], v[1], v[2]};
}

}  // namespace

std::array<double, 4> Get4(ConfigReader& cfg, const std::string& key, const std::array<double, 4>& fallback) {
  const auto v = cfg.Get<std::vector<double>>(key, {fallback.begin(), fallback.end()});
  VMPC_CHECK(v.size() == 4, cfg.source(), ": key '", key, "' must have 4 values, got ", v.size());
  return {v[0], v[1], v[2], v[3]};
}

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
    c.position = Get3(cfg, prefix + ".position", c.position);
    c.lookat = Get3(cfg, prefix + ".lookat", c.lookat);
    c.fovy_deg = cfg.Get(prefix + ".fovy", c.fovy_deg);
    s.cameras.push_back(c);
  }

  robot::Workspace& ws = s.workspace;
  ws.low = Get4(cfg, "sim.workspace.low", ws.low);
  ws.high = Get4(cfg, "sim.workspace.high", ws.high);
  ws.action_low = Get4(cfg, "sim.workspace.action_low", ws.action_low);
  ws.action_high = Get4(cfg, "sim.workspace.action_high", ws.action_high);

  ReadFields(cfg, s.objects);

  s.timestep = cfg.Get("sim.timestep", s.timestep);
  s.gripper_kp = cfg.Get("sim.gripper_kp", s.gripper_kp);
  s.yaw_kp = cfg.Get("sim.yaw_kp", s.yaw_kp);
  s.finger_kp = cfg.Get("sim.finger_kp", s.finger_kp);
  s.table_friction = cfg.Get("sim.table_friction", s.table_friction);
  s.finger_open = cfg.Get("sim.finger_open", s.finger_open);
  s.finger_closed = cfg.Get("sim.finger_closed", s.finger_closed);
  o.substeps = cfg.Get("sim.substeps", o.substeps);
  o.settle_steps = cfg.Get("sim.settle_steps", o.settle_steps);
  o.start_near_object = cfg.Get("sim.start_near_object", o.start_near_object);
  o.start_near_spread = cfg.Get("sim.start_near_spread", o.start_near_spread);
  const auto height = cfg.Get<std::vector<double>>("sim.start_height", {o.start_height[0], o.start_height[1]});
  VMPC_CHECK(height.size() == 2, cfg.source(), ": key 'sim.start_height' must have 2 values [low, high], got ",
             height.size());
  o.start_height = {height[0], height[1]};
  o.touch_threshold = cfg.Get("sim.touch_threshold", o.touch_threshold);

  o.backend = sim::ParseGlBackend(cfg.Get<std::string>("render.backend", "auto"));
  s.native_height = cfg.Get("render.native_height", s.native_height);
  s.native_width = cfg.Get("render.native_width", s.native_width);
  s.shadows = cfg.Get("render.shadows", s.shadows);
  s.multisamples = cfg.Get("render.multisamples", s.multisamples);
  o.image_height = cfg.Get("image.height", o.image_height);
  o.image_width = cfg.Get("image.width", o.image_width);

  o.reflex = ReadReflex(cfg, o.reflex);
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
