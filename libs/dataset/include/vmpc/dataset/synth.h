#pragma once
/// Synthetic trajectories for tests and smoke runs (`vmpc synth`): coloured
/// squares on a textured background.  Square 0 is the "gripper" and moves by
/// the commanded (dx, dy); it pushes the other squares (the objects) it runs
/// into.  Same schema as simulated data, with the true object centres in
/// `obj_pixels`.  Deterministic: trajectory i depends only on (seed, i).
///
///   vmpc::dataset::SynthOptions opts;   // 31 frames, 1 camera, 48×64
///   auto traj = vmpc::dataset::SynthTrajectory(opts, 0);
#include <cstdint>
#include <string>

#include "vmpc/core/image.h"
#include "vmpc/dataset/schema.h"
#include "vmpc/robot/exploration.h"
#include "vmpc/robot/workspace.h"

namespace vmpc::dataset {

struct SynthOptions {
  std::uint64_t seed = 0;
  int num_cameras = 1;   ///< 1 or 2; camera 1 sees the scene mirrored left-right
  int image_height = kStoredImageHeight;
  int image_width = kStoredImageWidth;
  int num_objects = 2;     ///< squares besides the gripper
  double square_size_px = 7.0;
  double pixels_per_meter = 200.0;  ///< 0.035 m sigma ≈ 7 px per step
  /// The gripper's random actions, as collection draws them (10 × 3 = 30
  /// actions, 31 frames): the config's [explore] table, as `vmpc collect`'s.
  robot::ExplorationOptions explore;
  /// Workspace half-extent in metres (x, y) around the image centre.
  double workspace_x = 0.13;
  double workspace_y = 0.09;
};

/// The config's keys (`vmpc synth`'s [synth] table), once (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, SynthOptions& o) {
  v("synth.seed", o.seed);
  v("synth.num_cameras", o.num_cameras);
  v("synth.image_height", o.image_height);
  v("synth.image_width", o.image_width);
  v("synth.num_objects", o.num_objects);
  v("synth.square_size_px", o.square_size_px);
  v("synth.pixels_per_meter", o.pixels_per_meter);
  v("synth.workspace_x", o.workspace_x);
  v("synth.workspace_y", o.workspace_y);
  robot::VisitFields(v, o.explore);
}

/// Throws vmpc::Error naming the option when out of range.
void ValidateSynthOptions(const SynthOptions& options);

Trajectory SynthTrajectory(const SynthOptions& options, std::int64_t index);

/// A stable hash (hex) of the options that shape the data (not the count).
std::string SynthConfigHash(const SynthOptions& options);

}  // namespace vmpc::dataset
