// The parts of the Sawyer backend that need no ROS: orientation, frame
// checks, crop and resize, joint interpolation, option checks.
#include <algorithm>
#include <cmath>

#include "vmpc/core/error.h"
#include "vmpc/sawyer/sawyer_robot.h"

namespace vmpc::sawyer {
namespace {

using Quat = std::array<double, 4>;  // (w, x, y, z)

Quat Multiply(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

Quat Conjugate(const Quat& q) { return {q[0], -q[1], -q[2], -q[3]}; }

Quat Normalised(const Quat& q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  VMPC_CHECK(n > 1e-9, "quaternion (", q[0], ", ", q[1], ", ", q[2], ", ", q[3], ") has zero length");
  return {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
}

}  // namespace

std::array<double, 4> YawToQuaternion(double yaw, const std::array<double, 4>& down) {
  const Quat qz{std::cos(0.5 * yaw), 0, 0, std::sin(0.5 * yaw)};
  return Multiply(qz, Normalised(down));
}

double QuaternionToYaw(const std::array<double, 4>& q, const std::array<double, 4>& down) {
  // q = q_z(yaw) * down  =>  q_z(yaw) = q * down^-1 (a rotation about z when the gripper points down)
  const Quat r = Multiply(Normalised(q), Conjugate(Normalised(down)));
  double yaw = 2.0 * std::atan2(r[3], r[0]);
  while (yaw > M_PI) yaw -= 2 * M_PI;
  while (yaw <= -M_PI) yaw += 2 * M_PI;
  return yaw;
}

std::string CheckFrames(const std::vector<std::string>& names, const std::vector<double>& stamps, double now,
                        double max_age, double max_skew) {
  VMPC_CHECK(names.size() == stamps.size(), "CheckFrames: ", names.size(), " names for ", stamps.size(), " stamps");
  for (size_t i = 0; i < stamps.size(); ++i) {
    if (stamps[i] < 0) return StrCat("camera '", names[i], "': no frame received");
    const double age = now - stamps[i];
    if (age > max_age)
      return StrCat("camera '", names[i], "': latest frame is ", std::round(age * 1000) / 1000, " s old (limit ",
                    max_age, " s)");
  }
  if (stamps.size() > 1) {
    const auto [lo, hi] = std::minmax_element(stamps.begin(), stamps.end());
    if (*hi - *lo > max_skew)
      return StrCat("cameras '", names[lo - stamps.begin()], "' and '", names[hi - stamps.begin()], "' are ",
                    std::round((*hi - *lo) * 1000) / 1000, " s apart (limit ", max_skew, " s)");
  }
  return "";
}

namespace {
bool IsFlip(const std::string& f) { return f == "none" || f == "horizontal" || f == "vertical" || f == "both"; }
constexpr const char* kFlips = "none, horizontal, vertical, both";
}  // namespace

viz::Image FlipFrame(const viz::Image& frame, const std::string& flip) {
  VMPC_CHECK(IsFlip(flip), "camera flip '", flip, "' is not a flip; valid values are: ", kFlips);
  if (flip == "none") return frame;
  const bool h = flip != "vertical", v = flip != "horizontal";
  viz::Image out(frame.height, frame.width);
  for (int r = 0; r < frame.height; ++r)
    for (int c = 0; c < frame.width; ++c)
      std::copy_n(frame.at(v ? frame.height - 1 - r : r, h ? frame.width - 1 - c : c), 3, out.at(r, c));
  return out;
}

viz::Image CropFrame(const viz::Image& native, const std::array<int, 4>& crop) {
  VMPC_CHECK(native.height > 0 && native.width > 0, "CropFrame: empty frame");
  if (crop[2] == 0 && crop[0] == 0 && crop[1] == 0) return native;
  const int x = crop[0], y = crop[1];
  const int w = crop[2] == 0 ? native.width - x : crop[2];
  const int h = crop[2] == 0 ? native.height - y : crop[3];
  VMPC_CHECK(x >= 0 && y >= 0 && w > 0 && h > 0 && x + w <= native.width && y + h <= native.height, "crop [", x,
             ", ", y, ", ", crop[2], ", ", crop[3], "] (x, y, width, height) leaves the ", native.width, "x",
             native.height, " camera frame; fix the camera's crop in the robot config");
  viz::Image cut(h, w);
  for (int r = 0; r < h; ++r) std::copy_n(native.at(y + r, x), static_cast<size_t>(w) * 3, cut.at(r, 0));
  return cut;
}

viz::Image CropAndResize(const viz::Image& native, const std::array<int, 4>& crop, int height, int width) {
  return viz::ResizeArea(CropFrame(native, crop), height, width);
}

std::vector<double> InterpolateJoints(const std::vector<double>& a, const std::vector<double>& b, double alpha) {
  VMPC_CHECK(a.size() == b.size(), "InterpolateJoints: ", a.size(), " joints against ", b.size());
  alpha = std::clamp(alpha, 0.0, 1.0);
  std::vector<double> q(a.size());
  for (size_t i = 0; i < a.size(); ++i) q[i] = a[i] + alpha * (b[i] - a[i]);
  return q;
}

double MinimumJerk(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * t * (10 + t * (-15 + 6 * t));
}

std::vector<double> InterpolatePath(const std::vector<std::vector<double>>& path, double u) {
  VMPC_CHECK(!path.empty(), "InterpolatePath: the path has no waypoints");
  const int segments = static_cast<int>(path.size()) - 1;
  if (segments == 0) return path[0];
  const double x = std::clamp(u, 0.0, 1.0) * segments;
  const int i = std::min(static_cast<int>(x), segments - 1);
  return InterpolateJoints(path[i], path[i + 1], x - i);
}

std::vector<robot::Target> StraightLine(const robot::Target& from, const robot::Target& to, int n) {
  VMPC_CHECK(n >= 1, "StraightLine: n must be >= 1, got ", n);
  const double turn = std::remainder(to[3] - from[3], 2 * M_PI);
  std::vector<robot::Target> line;
  for (int k = 1; k < n; ++k) {
    const double a = static_cast<double>(k) / n;
    line.push_back({from[0] + a * (to[0] - from[0]), from[1] + a * (to[1] - from[1]), from[2] + a * (to[2] - from[2]),
                    std::remainder(from[3] + a * turn, 2 * M_PI)});
  }
  line.push_back(to);
  return line;
}

void ValidateSawyerOptions(const SawyerOptions& o) {
  o.workspace.Validate();
  VMPC_CHECK(!o.cameras.empty(), "sawyer.cameras: at least one camera is needed");
  for (const CameraSource& c : o.cameras) {
    VMPC_CHECK(!c.name.empty(), "sawyer.cameras: a camera without a name");
    VMPC_CHECK(!c.topic.empty() || c.device >= 0, "sawyer.camera.", c.name,
               ": give either topic = \"/.../image_raw\" (a sensor_msgs/Image topic) or device = N (/dev/videoN)");
    VMPC_CHECK(c.crop[0] >= 0 && c.crop[1] >= 0 && c.crop[2] >= 0 && c.crop[3] >= 0 && (c.crop[2] > 0) == (c.crop[3] > 0),
               "sawyer.camera.", c.name, ".crop must be [x, y, width, height] >= 0 (width = height = 0: whole frame)");
    VMPC_CHECK(IsFlip(c.flip), "sawyer.camera.", c.name, ".flip '", c.flip, "' is not a flip; valid values are: ", kFlips);
  }
  VMPC_CHECK(o.joint_names.size() == o.neutral_joints.size(), "sawyer.neutral_joints has ", o.neutral_joints.size(),
             " values for ", o.joint_names.size(), " joint names");
  VMPC_CHECK(o.ik_posture.empty() || o.ik_posture.size() == o.joint_names.size(), "sawyer.ik_posture has ",
             o.ik_posture.size(), " values for ", o.joint_names.size(), " joint names (or leave it empty: the neutral joints)");
  VMPC_CHECK(o.ik_nullspace_gain >= 0 && o.ik_nullspace_gain <= 1, "sawyer.ik_nullspace_gain must be in [0, 1], got ",
             o.ik_nullspace_gain);
  VMPC_CHECK(o.command_rate_hz >= 5 && o.command_rate_hz <= 2000, "sawyer.command_rate_hz must be in [5, 2000], got ",
             o.command_rate_hz);
  VMPC_CHECK(o.move_duration > 0 && o.neutral_duration > 0, "sawyer.move_duration and sawyer.neutral_duration must be > 0");
  VMPC_CHECK(o.path_waypoints >= 1 && o.path_waypoints <= 100, "sawyer.path_waypoints must be in [1, 100], got ",
             o.path_waypoints);
  VMPC_CHECK(o.max_frame_age > 0 && o.max_frame_skew > 0, "sawyer.max_frame_age and sawyer.max_frame_skew must be > 0");
  VMPC_CHECK(o.max_frame_repeats >= 0, "sawyer.max_frame_repeats must be >= 0 (0 = no check), got ", o.max_frame_repeats);
  VMPC_CHECK(o.connection_timeout > 0 && o.startup_timeout > 0, "sawyer.connection_timeout and sawyer.startup_timeout must be > 0");
  VMPC_CHECK(o.start_spread > 0 && o.start_spread <= 1, "sawyer.start_spread must be in (0, 1], got ", o.start_spread);
  VMPC_CHECK(o.gripper.type == "wsg50" || o.gripper.type == "none", "sawyer.gripper.type '", o.gripper.type,
             "' is not a gripper; valid values are: wsg50, none");
  VMPC_CHECK(!(o.gripper.type == "none" && o.reflex.enabled),
             "reflex.enabled = true needs a gripper: set sawyer.gripper.type = \"wsg50\" or turn the reflex off");
  VMPC_CHECK(o.gripper.driver == "legacy" || o.gripper.driver == "current", "sawyer.gripper.driver '", o.gripper.driver,
             "' is not a wsg_50_driver version; valid values are: legacy (Status with float32 width in mm), current "
             "(float64 width in m); `rosmsg md5 wsg_50_common/Status` on the robot tells which");
  VMPC_CHECK(o.gripper.width_tolerance > 0 && o.gripper.wait_timeout > 0,
             "sawyer.gripper.width_tolerance and sawyer.gripper.wait_timeout must be > 0");
  VMPC_CHECK(o.image_height > 0 && o.image_width > 0, "image size must be > 0");
}

}  // namespace vmpc::sawyer
