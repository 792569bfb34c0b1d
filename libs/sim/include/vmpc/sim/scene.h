#pragma once
/// The simulated scene, described rather than hand-written as XML (the
/// paper's appendix; the authors' cartgripper scene): a table, a Cartesian
/// gripper on slide joints x, y, z and a yaw hinge with two position-
/// controlled fingers with touch sensors, N L-shaped objects of two boxes,
/// and cameras.  `SceneXml` turns the description into MJCF once; each
/// episode re-randomises the objects in place (`SampleObjects`), so the model
/// and the renderer's GPU context are built once per robot.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vmpc/core/random.h"
#include "vmpc/robot/workspace.h"

namespace vmpc::sim {

struct CameraSpec {
  std::string name;
  std::array<double, 3> position{};
  std::array<double, 3> lookat{};
  double fovy_deg = 45;
};

/// The keys of one `[sim.camera.<name>]` table (ReadFieldsAt); the name is
/// the table's.
template <class V>
void VisitFields(V& v, CameraSpec& c) {
  v("position", c.position);
  v("lookat", c.lookat);
  v("fovy", c.fovy_deg);
}

struct ObjectOptions {
  int count = 2;
  double length_min = 0.03;   ///< each box of the L: 0.03–0.1 m (docs/design.md section 2)
  double length_max = 0.10;
  double width = 0.025;       ///< box cross-section, m
  double height = 0.04;
  double colour_min = 0.3;    ///< each channel uniform in [0.3, 1]
  double colour_max = 1.0;
  double mass = 0.1;          ///< kg, the whole L
  double friction = 0.6;
  double min_separation = 0.10;  ///< between object centres, m
  /// Objects are placed within the workspace shrunk by this margin.
  double placement_margin = 0.04;
};

/// The config's keys, once (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, ObjectOptions& o) {
  v("sim.objects.count", o.count);
  v("sim.objects.length_min", o.length_min);
  v("sim.objects.length_max", o.length_max);
  v("sim.objects.width", o.width);
  v("sim.objects.height", o.height);
  v("sim.objects.colour_min", o.colour_min);
  v("sim.objects.colour_max", o.colour_max);
  v("sim.objects.mass", o.mass);
  v("sim.objects.friction", o.friction);
  v("sim.objects.min_separation", o.min_separation);
  v("sim.objects.placement_margin", o.placement_margin);
}

struct SceneOptions {
  std::vector<CameraSpec> cameras = {
      {"front", {0.0, -0.46, 0.46}, {0.0, 0.0, 0.0}, 42.0},
      {"side", {0.46, 0.0, 0.46}, {0.0, 0.0, 0.0}, 42.0},
  };
  ObjectOptions objects;
  robot::Workspace workspace;
  double timestep = 0.002;
  double gripper_kp = 1500;   ///< slide position gains, N/m
  double yaw_kp = 5;
  double finger_kp = 300;
  /// Finger joint targets, m (0 = wide open, 0.034 = touching).  With the
  /// reflex off the fingers stay at finger_open: set it near finger_closed
  /// for a solid pusher (sim.finger_open).
  double finger_open = 0.0;
  double finger_closed = 0.03;
  double table_friction = 0.5;
  /// Render settings that cost a lot at this size (PLATFORM.md).
  bool shadows = false;
  int multisamples = 0;
  int native_height = 96;
  int native_width = 128;
};

/// The fields (vmpc/config/fields.h) but the cameras, a list of named tables
/// that the app reads (sim.cameras, sim.camera.<name>.*).
template <class V>
void VisitFields(V& v, SceneOptions& s) {
  robot::VisitWorkspaceFields(v, s.workspace, "sim.workspace");
  VisitFields(v, s.objects);
  v("sim.timestep", s.timestep);
  v("sim.gripper_kp", s.gripper_kp);
  v("sim.yaw_kp", s.yaw_kp);
  v("sim.finger_kp", s.finger_kp);
  v("sim.table_friction", s.table_friction);
  v("sim.finger_open", s.finger_open);
  v("sim.finger_closed", s.finger_closed);
  v("render.native_height", s.native_height);
  v("render.native_width", s.native_width);
  v("render.shadows", s.shadows);
  v("render.multisamples", s.multisamples);
}

/// @throws vmpc::Error naming the option (zero objects, a camera with no
/// name or looking straight down its up axis, lengths out of order, ...).
void ValidateScene(const SceneOptions& options);

/// The MJCF of the scene with nominal object sizes.
std::string SceneXml(const SceneOptions& options);

/// One object's randomised shape, colour and pose.
struct ObjectSample {
  double length_a = 0, length_b = 0;      ///< the two boxes of the L
  std::array<double, 3> rgb_a{}, rgb_b{};
  double x = 0, y = 0, yaw = 0;
};

/// Draws object shapes, colours and non-overlapping poses.
std::vector<ObjectSample> SampleObjects(const SceneOptions& options, Rng& rng);

}  // namespace vmpc::sim
