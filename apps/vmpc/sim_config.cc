#include "sim_config.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <map>
#include <type_traits>

#include "vmpc/config/fields.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"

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

namespace {

// TOML for a value, each number in the fewest digits that read back equal (for people reading a mismatch)
template <typename T>
std::string Shortest(const T& v) {
  if constexpr (std::is_floating_point_v<T>) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof(buf), v);
    std::string out(buf, r.ptr);
    if (out.find_first_of(".eEn") == std::string::npos) out += ".0";
    return out;
  } else if constexpr (std::is_same_v<T, bool> || std::is_integral_v<T> || std::is_same_v<T, std::string>) {
    return fields_detail::Value(v);
  } else {
    std::string out = "[";
    for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Shortest(v[i]);
    return out + "]";
  }
}

}  // namespace

std::vector<std::string> SceneLines(const sim::SceneOptions& scene) {
  std::vector<std::string> lines;
  std::vector<std::string> names;
  for (const auto& c : scene.cameras) names.push_back(c.name);
  lines.push_back("sim.cameras = " + Shortest(names));
  for (auto c : scene.cameras) {
    auto camera = [&](const char* key, const auto& f, unsigned = 0) {
      lines.push_back("sim.camera." + c.name + "." + key + " = " + Shortest(f));
    };
    sim::VisitFields(camera, c);
  }
  sim::SceneOptions s = scene;
  auto field = [&](const char* key, const auto& f, unsigned = 0) {
    lines.push_back(std::string(key) + " = " + Shortest(f));
  };
  sim::VisitFields(field, s);
  return lines;
}

namespace {

std::string KeyOf(const std::string& line) { return line.substr(0, line.find(" = ")); }
std::string ValueOf(const std::string& line) {
  const auto eq = line.find(" = ");
  return eq == std::string::npos ? "" : line.substr(eq + 3);
}

}  // namespace

void RecordDataScene(const std::vector<std::string>& data_dirs, const std::string& run_dir) {
  std::vector<std::string> scene;
  std::string first;
  for (const auto& dir : data_dirs) {
    const std::string path = (std::filesystem::path(dir) / "config.toml").string();
    if (!std::filesystem::is_regular_file(path)) return;
    ConfigReader cfg = ConfigReader::FromFile(path);
    if (!cfg.Has("collect") || cfg.Get<std::string>("collect.robot", "sim") != "sim") return;
    std::vector<std::string> lines = SceneLines(ReadSimRobotOptions(cfg).scene);
    if (!scene.empty() && lines != scene) {
      std::printf("the data directories were collected in different scenes (%s, %s): the run folder records none\n",
                  first.c_str(), path.c_str());
      return;
    }
    scene = std::move(lines);
    if (first.empty()) first = path;
  }
  if (scene.empty()) return;
  std::string text = "# The scene the training data were collected in (" + first +
                     "): deploy and benchmark refuse a simulated robot in another.\n";
  for (const auto& line : scene) text += line + "\n";
  WriteTextFile((std::filesystem::path(run_dir) / kSceneFile).string(), text);
}

void CheckRunScene(const std::vector<std::string>& scene, const std::string& config_source,
                   const std::string& run_dir, const std::string& what) {
  const std::string path = (std::filesystem::path(run_dir) / kSceneFile).string();
  if (scene.empty() || !std::filesystem::exists(path)) return;
  ConfigReader cfg = ConfigReader::FromFile(path);
  const std::vector<std::string> trained = SceneLines(ReadSimRobotOptions(cfg).scene);
  for (size_t i = 0; i < std::max(trained.size(), scene.size()); ++i) {
    const std::string a = i < trained.size() ? trained[i] : "", b = i < scene.size() ? scene[i] : "";
    if (a == b) continue;
    const std::string key = KeyOf(a.empty() ? b : a);
    Fail(what, " ", run_dir, " was trained on data collected in another scene: ", key, " is ", ValueOf(a), " there (",
         path, ") but ", KeyOf(b) == key ? ValueOf(b) : "something else", " in ", config_source,
         "; use the [sim] table of the data's collect config, or train on data of this scene");
  }
}

robot::ReflexOptions ReadReflex(ConfigReader& cfg, robot::ReflexOptions r) {
  ReadFields(cfg, r);
  return r;
}

robot::ExplorationOptions ReadExploration(ConfigReader& cfg) {
  robot::ExplorationOptions e;
  ReadFields(cfg, e);
  robot::ValidateExploration(e);
  return e;
}

std::string ReadRobotName(ConfigReader& cfg, const std::string& key) {
  const std::string name = cfg.Get<std::string>(key, "sim");
  VMPC_CHECK(name == "sim" || name == "sawyer", "--robot '", name, "' is not a robot; valid values are: sim, sawyer");
  return name;
}

}  // namespace vmpc::app
