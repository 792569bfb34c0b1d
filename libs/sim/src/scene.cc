#include "vmpc/sim/scene.h"

#include <cmath>
#include <set>
#include <utility>
#include <sstream>

#include "vmpc/core/error.h"

namespace vmpc::sim {
namespace {

std::array<double, 3> Sub(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
std::array<double, 3> Cross(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
std::array<double, 3> Unit(const std::array<double, 3>& a) {
  const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  return {a[0] / n, a[1] / n, a[2] / n};
}

}  // namespace

void ValidateScene(const SceneOptions& o) {
  VMPC_CHECK(!o.cameras.empty(), "scene.cameras is empty; list at least one camera");
  std::set<std::string> names;
  for (const auto& c : o.cameras) {
    VMPC_CHECK(!c.name.empty(), "scene.cameras: a camera has an empty name");
    VMPC_CHECK(names.insert(c.name).second, "scene.cameras: camera '", c.name, "' is listed twice");
    const auto f = Unit(Sub(c.lookat, c.position));
    VMPC_CHECK(std::abs(f[2]) < 0.999, "camera '", c.name, "' looks straight along the vertical; tilt it a little");
    VMPC_CHECK(c.fovy_deg > 1 && c.fovy_deg < 170, "camera '", c.name, "': fovy must be in (1, 170) degrees, got ",
               c.fovy_deg);
  }
  for (const auto& [key, q] : {std::pair{"sim.finger_open", o.finger_open}, std::pair{"sim.finger_closed", o.finger_closed}})
    VMPC_CHECK(q >= 0 && q <= 0.034, key, " must be in [0, 0.034] m (0 = wide open, 0.034 = touching), got ", q);
  const ObjectOptions& b = o.objects;
  VMPC_CHECK(b.count >= 1 && b.count <= 8, "scene.objects.count must be in [1, 8], got ", b.count);
  VMPC_CHECK(b.length_min > 0 && b.length_min <= b.length_max, "scene.objects: need 0 < length_min <= length_max, got ",
             b.length_min, " and ", b.length_max);
  VMPC_CHECK(b.width > 0 && b.height > 0 && b.mass > 0 && b.friction > 0,
             "scene.objects: width, height, mass and friction must be > 0");
  VMPC_CHECK(b.colour_min >= 0 && b.colour_min <= b.colour_max && b.colour_max <= 1,
             "scene.objects: need 0 <= colour_min <= colour_max <= 1");
  VMPC_CHECK(b.min_separation >= 0, "scene.objects.min_separation must be >= 0");
  VMPC_CHECK(o.timestep > 0 && o.timestep <= 0.01, "scene.timestep must be in (0, 0.01] s, got ", o.timestep);
  VMPC_CHECK(o.native_height >= 8 && o.native_width >= 8, "render native size must be at least 8×8");
  VMPC_CHECK(o.multisamples >= 0 && o.multisamples <= 16, "render.multisamples must be in [0, 16]");
  o.workspace.Validate();
}

std::string SceneXml(const SceneOptions& o) {
  ValidateScene(o);
  const robot::Workspace& ws = o.workspace;
  std::ostringstream x;
  x.precision(6);
  x << "<mujoco model=\"vmpc_cartgripper\">\n"
    << "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
    << "  <option timestep=\"" << o.timestep << "\" cone=\"elliptic\" impratio=\"3\"/>\n"
    << "  <visual>\n"
    << "    <global offwidth=\"" << o.native_width << "\" offheight=\"" << o.native_height << "\"/>\n"
    << "    <quality shadowsize=\"" << (o.shadows ? 1024 : 0) << "\" offsamples=\"" << o.multisamples << "\"/>\n"
    << "    <headlight ambient=\"0.45 0.45 0.45\" diffuse=\"0.5 0.5 0.5\" specular=\"0.05 0.05 0.05\"/>\n"
    << "  </visual>\n"
    << "  <asset>\n"
    << "    <texture name=\"wood\" type=\"2d\" builtin=\"checker\" rgb1=\"0.62 0.55 0.45\" rgb2=\"0.56 0.5 0.41\""
       " width=\"32\" height=\"32\"/>\n"
    << "    <material name=\"table\" texture=\"wood\" texrepeat=\"8 8\"/>\n"
    << "  </asset>\n"
    << "  <worldbody>\n"
    << "    <light directional=\"true\" pos=\"0.2 -0.3 1.5\" dir=\"-0.1 0.2 -1\" castshadow=\""
    << (o.shadows ? "true" : "false") << "\"/>\n"
    << "    <geom name=\"table\" type=\"box\" pos=\"0 0 -0.02\" size=\"0.5 0.5 0.02\" material=\"table\" friction=\""
    << o.table_friction << " 0.005 0.0001\"/>\n";
  for (const CameraSpec& c : o.cameras) {
    // image x to the right, y up; the camera looks along -z
    const auto back = Unit(Sub(c.position, c.lookat));
    const auto right = Unit(Cross({0, 0, 1}, back));
    const auto up = Cross(back, right);
    x << "    <camera name=\"" << c.name << "\" pos=\"" << c.position[0] << " " << c.position[1] << " " << c.position[2]
      << "\" xyaxes=\"" << right[0] << " " << right[1] << " " << right[2] << " " << up[0] << " " << up[1] << " " << up[2]
      << "\" fovy=\"" << c.fovy_deg << "\"/>\n";
  }
  // the gripper: body origin at the fingertips, so its z is the tip height
  const double damping = 2 * std::sqrt(o.gripper_kp * 0.5);
  x << "    <body name=\"gripper\" pos=\"0 0 0\">\n"
    << "      <joint name=\"slide_x\" type=\"slide\" axis=\"1 0 0\" range=\"" << ws.low[0] - 0.05 << " " << ws.high[0] + 0.05
    << "\" damping=\"" << damping << "\"/>\n"
    << "      <joint name=\"slide_y\" type=\"slide\" axis=\"0 1 0\" range=\"" << ws.low[1] - 0.05 << " " << ws.high[1] + 0.05
    << "\" damping=\"" << damping << "\"/>\n"
    << "      <joint name=\"slide_z\" type=\"slide\" axis=\"0 0 1\" range=\"" << ws.low[2] - 0.05 << " " << ws.high[2] + 0.05
    << "\" damping=\"" << damping << "\"/>\n"
    << "      <joint name=\"yaw\" type=\"hinge\" axis=\"0 0 1\" armature=\"0.01\" damping=\"" << 2 * std::sqrt(o.yaw_kp * 0.0104)
    << "\"/>\n"
    << "      <geom name=\"palm\" type=\"box\" pos=\"0 0 0.075\" size=\"0.018 0.048 0.012\" rgba=\"0.15 0.15 0.18 1\" mass=\"0.3\"/>\n"
    << "      <geom name=\"wrist\" type=\"cylinder\" pos=\"0 0 0.16\" size=\"0.014 0.075\" rgba=\"0.3 0.3 0.34 1\" mass=\"0.1\""
       " contype=\"0\" conaffinity=\"0\"/>\n";
  for (int side : {1, -1}) {
    const char* n = side > 0 ? "l" : "r";
    x << "      <body name=\"finger_" << n << "\" pos=\"0 " << side * 0.036 << " 0\">\n"
      << "        <joint name=\"finger_" << n << "\" type=\"slide\" axis=\"0 " << -side << " 0\" range=\"0 0.034\" damping=\"4\"/>\n"
      << "        <geom name=\"finger_" << n << "\" type=\"box\" pos=\"0 0 0.034\" size=\"0.012 0.005 0.034\""
         " rgba=\"0.75 0.75 0.78 1\" mass=\"0.05\" friction=\"1.2 0.005 0.0001\"/>\n"
      << "        <site name=\"touch_" << n << "\" type=\"box\" pos=\"0 " << -side * 0.005 << " 0.034\" size=\"0.013 0.003 0.035\""
         " rgba=\"0 0 0 0\"/>\n"
      << "      </body>\n";
  }
  x << "    </body>\n";
  const ObjectOptions& b = o.objects;
  for (int i = 0; i < b.count; ++i) {
    // nominal shape; SampleObjects/the robot resize and recolour in place
    x << "    <body name=\"obj" << i << "\" pos=\"" << 0.1 * i << " 0.3 " << b.height / 2 << "\">\n"
      << "      <freejoint name=\"obj" << i << "\"/>\n"
      << "      <geom name=\"obj" << i << "_a\" type=\"box\" size=\"0.03 " << b.width / 2 << " " << b.height / 2
      << "\" rgba=\"0.8 0.3 0.3 1\" mass=\"" << b.mass / 2 << "\" friction=\"" << b.friction << " 0.005 0.0001\"/>\n"
      << "      <geom name=\"obj" << i << "_b\" type=\"box\" pos=\"0 0.03 0\" size=\"" << b.width / 2 << " 0.03 " << b.height / 2
      << "\" rgba=\"0.8 0.3 0.3 1\" mass=\"" << b.mass / 2 << "\" friction=\"" << b.friction << " 0.005 0.0001\"/>\n"
      << "    </body>\n";
  }
  x << "  </worldbody>\n"
    << "  <actuator>\n"
    << "    <position name=\"act_x\" joint=\"slide_x\" kp=\"" << o.gripper_kp << "\"/>\n"
    << "    <position name=\"act_y\" joint=\"slide_y\" kp=\"" << o.gripper_kp << "\"/>\n"
    << "    <position name=\"act_z\" joint=\"slide_z\" kp=\"" << o.gripper_kp << "\"/>\n"
    << "    <position name=\"act_yaw\" joint=\"yaw\" kp=\"" << o.yaw_kp << "\"/>\n"
    << "    <position name=\"act_finger_l\" joint=\"finger_l\" kp=\"" << o.finger_kp << "\"/>\n"
    << "    <position name=\"act_finger_r\" joint=\"finger_r\" kp=\"" << o.finger_kp << "\"/>\n"
    << "  </actuator>\n"
    << "  <sensor>\n"
    << "    <touch name=\"touch_l\" site=\"touch_l\"/>\n"
    << "    <touch name=\"touch_r\" site=\"touch_r\"/>\n"
    << "  </sensor>\n"
    << "</mujoco>\n";
  return x.str();
}

std::vector<ObjectSample> SampleObjects(const SceneOptions& o, Rng& rng) {
  const ObjectOptions& b = o.objects;
  const robot::Workspace& ws = o.workspace;
  std::vector<ObjectSample> out;
  for (int i = 0; i < b.count; ++i) {
    ObjectSample s;
    s.length_a = rng.Uniform(b.length_min, b.length_max);
    s.length_b = rng.Uniform(b.length_min, b.length_max);
    for (auto& c : s.rgb_a) c = rng.Uniform(b.colour_min, b.colour_max);
    for (auto& c : s.rgb_b) c = rng.Uniform(b.colour_min, b.colour_max);
    s.yaw = rng.Uniform(-M_PI, M_PI);
    // rejection sampling for the minimum separation; give up gracefully
    for (int attempt = 0; attempt < 200; ++attempt) {
      s.x = rng.Uniform(ws.low[0] + b.placement_margin, ws.high[0] - b.placement_margin);
      s.y = rng.Uniform(ws.low[1] + b.placement_margin, ws.high[1] - b.placement_margin);
      bool clear = true;
      for (const auto& other : out) clear = clear && std::hypot(s.x - other.x, s.y - other.y) >= b.min_separation;
      if (clear) break;
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace vmpc::sim
