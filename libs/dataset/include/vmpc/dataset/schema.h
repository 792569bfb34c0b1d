#pragma once
/// The trajectory format (docs/design.md section 3), declared once.  The writer, the
/// reader, the synthetic generator and the tests all use these declarations:
/// add a field here and every one of them knows its name, dtype and shape.
///
/// One HDF5 file per trajectory (`traj_000042.h5`).  T = frames recorded,
/// C = cameras, H×W = image size, N = objects (simulation only).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vmpc/core/image.h"

namespace vmpc::dataset {

inline constexpr int kSchemaVersion = 1;
inline constexpr int kActionDim = 4;  ///< (dx, dy, dz, dyaw)
inline constexpr int kStateDim = 5;   ///< (x, y, z, yaw, gripper)
inline constexpr int kPoseDim = 7;    ///< position + quaternion (w, x, y, z)

/// The sizes a trajectory's shapes are made of.
struct Dims {
  int T = 0;  ///< frames
  int C = 0;  ///< cameras
  int H = 0;  ///< image height
  int W = 0;  ///< image width
  int N = 0;  ///< objects (0 when the robot has no privileged object state)
};

enum class DType { kUInt8, kFloat32 };
/// kObjects: present exactly when the data comes with object ground truth
/// (simulation); never a training input.
enum class Presence { kRequired, kObjects };

#define VMPC_UNPACK(...) __VA_ARGS__
/// X(name, C++ type, dtype, presence, (shape in terms of Dims d))
#define VMPC_TRAJECTORY_FIELDS(X)                                                                    \
  X(images, std::uint8_t, DType::kUInt8, Presence::kRequired, (d.T, d.C, d.H, d.W, 3))               \
  X(actions, float, DType::kFloat32, Presence::kRequired, (d.T - 1, ::vmpc::dataset::kActionDim))   \
  X(states, float, DType::kFloat32, Presence::kRequired, (d.T, ::vmpc::dataset::kStateDim))         \
  X(gripper_closed, std::uint8_t, DType::kUInt8, Presence::kRequired, (d.T))                         \
  X(obj_pixels, float, DType::kFloat32, Presence::kObjects, (d.T, d.C, d.N, 2))                      \
  X(obj_poses, float, DType::kFloat32, Presence::kObjects, (d.T, d.N, ::vmpc::dataset::kPoseDim))

/// One field of the schema.
struct FieldSpec {
  const char* name;
  DType dtype;
  Presence presence;
  std::vector<std::uint64_t> (*shape)(const Dims&);
};

#define VMPC_COUNT_FIELD(name, type, dtype, presence, shape) +1
inline constexpr int kNumFields = 0 VMPC_TRAJECTORY_FIELDS(VMPC_COUNT_FIELD);
#undef VMPC_COUNT_FIELD

/// Every field, in file order.
const std::array<FieldSpec, kNumFields>& Fields();

/// Shape rendered as "31×2×48×64×3".
std::string ShapeString(const std::vector<std::uint64_t>& shape);
const char* DTypeName(DType dtype);

/// File attributes (docs/design.md section 3).  No time stamp or host name: equal
/// inputs give equal bytes.
struct TrajectoryMeta {
  int schema_version = kSchemaVersion;
  std::string robot;                      ///< "sim", "sawyer", "synthetic"
  std::vector<std::string> camera_names;  ///< C names
  int image_height = kStoredImageHeight;
  int image_width = kStoredImageWidth;
  std::array<float, kActionDim> action_low{};
  std::array<float, kActionDim> action_high{};
  bool reflex = false;     ///< grasp reflex on during collection
  std::uint64_t seed = 0;  ///< collection seed
  std::string config_hash;  ///< hash of the collection config (resume check)
  std::string created_by;   ///< program and version
};

/// One trajectory in memory, row-major arrays in the shapes of Fields().
struct Trajectory {
  TrajectoryMeta meta;
  int num_frames = 0;   ///< T
  int num_objects = 0;  ///< N (0: no object fields)
#define VMPC_DECLARE_FIELD(name, type, dtype, presence, shape) std::vector<type> name;
  VMPC_TRAJECTORY_FIELDS(VMPC_DECLARE_FIELD)
#undef VMPC_DECLARE_FIELD

  Dims dims() const;
};

/// Raw view of field `i` (index into Fields()) of a trajectory.
struct FieldBuffer {
  void* data;
  std::size_t count;  ///< elements
};
FieldBuffer GetField(Trajectory& traj, int i);
std::size_t FieldSize(const Trajectory& traj, int i);

/// Checks that every field has the size its shape rule asks for.
/// @throws vmpc::Error naming `where` and the field.
void ValidateTrajectory(const Trajectory& traj, const std::string& where);

/// The stored file name of trajectory `index`: traj_000042.h5.
std::string TrajectoryFileName(std::int64_t index);
/// The index of a `traj_NNNNNN.h5` name, or -1 if the name is not one.
std::int64_t TrajectoryIndexFromName(const std::string& file_name);

}  // namespace vmpc::dataset
