#pragma once
/// Reading and writing trajectory files (HDF5, docs/design.md section 3).
///
///   vmpc::dataset::WriteTrajectory(dir + "/" + TrajectoryFileName(42), traj);
///   auto info = vmpc::dataset::ReadTrajectoryInfo(path);   // validates, reads no pixels
///   auto traj = vmpc::dataset::ReadTrajectory(path);
///
/// Every reader checks the schema version, the presence, dtype and shape of
/// every field and fails with a vmpc::Error that names the file and the field.
#include <functional>
#include <string>
#include <vector>

#include "vmpc/dataset/schema.h"

namespace vmpc::dataset {

struct WriteOptions {
  /// gzip level for the per-frame image chunks (0 = uncompressed).
  int compression_level = 4;
  /// Called after each field is written (progress, fault injection in tests).
  std::function<void(const char* field)> on_field_written;
};

/// Writes `traj` to `path` atomically: a hidden temporary beside it, renamed
/// when complete, so that a crash never leaves a half trajectory under a
/// `traj_*.h5` name.  Equal trajectories give byte-identical files.
/// @throws vmpc::Error if the trajectory does not match the schema.
void WriteTrajectory(const std::string& path, const Trajectory& traj, const WriteOptions& options = {});

/// What a file holds, validated, without its arrays.
struct TrajectoryInfo {
  std::string path;
  TrajectoryMeta meta;
  Dims dims;
  bool has_objects = false;  ///< obj_pixels and obj_poses present
};

TrajectoryInfo ReadTrajectoryInfo(const std::string& path);
Trajectory ReadTrajectory(const std::string& path);

/// A window of frames [t0, t0 + length) of one file, row-major, in the
/// schema's dtypes: images length×C×H×W×3, actions (length−1)×4,
/// states length×5, gripper_closed length, obj_pixels length×C×N×2 (empty
/// without objects).
struct TrajectoryWindow {
  std::vector<std::uint8_t> images;
  std::vector<float> actions;
  std::vector<float> states;
  std::vector<std::uint8_t> gripper_closed;
  std::vector<float> obj_pixels;
};
/// Reads a window; `info` must come from ReadTrajectoryInfo of the same file.
/// With `with_images` false only the small arrays are read (statistics).
void ReadWindow(const TrajectoryInfo& info, int t0, int length, TrajectoryWindow& out, bool with_images = true);
/// Reads the images of the frames `frames` (each in [0, T), any order,
/// repeats allowed) into `images`, frames.size()×C×H×W×3 in that order —
/// for readers that need a few frames of a window, not all of them.
void ReadFrames(const TrajectoryInfo& info, const std::vector<int>& frames, std::vector<std::uint8_t>& images);

}  // namespace vmpc::dataset
