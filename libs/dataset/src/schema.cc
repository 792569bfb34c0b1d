#include "vmpc/dataset/schema.h"

#include <cstdio>
#include <sstream>

#include "vmpc/core/error.h"

namespace vmpc::dataset {

const std::array<FieldSpec, kNumFields>& Fields() {
#define VMPC_FIELD_SPEC(name, type, dtype, presence, shape) \
  FieldSpec{#name, dtype, presence, [](const Dims& d) { return std::vector<std::uint64_t>{VMPC_UNPACK shape}; }},
  static const std::array<FieldSpec, kNumFields> kFields = {{VMPC_TRAJECTORY_FIELDS(VMPC_FIELD_SPEC)}};
#undef VMPC_FIELD_SPEC
  return kFields;
}

std::string ShapeString(const std::vector<std::uint64_t>& shape) {
  std::ostringstream os;
  for (size_t i = 0; i < shape.size(); ++i) os << (i ? "×" : "") << shape[i];
  return shape.empty() ? "scalar" : os.str();
}

const char* DTypeName(DType dtype) { return dtype == DType::kUInt8 ? "uint8" : "float32"; }

Dims Trajectory::dims() const {
  return Dims{num_frames, static_cast<int>(meta.camera_names.size()), meta.image_height, meta.image_width,
              num_objects};
}

FieldBuffer GetField(Trajectory& traj, int i) {
  int k = 0;
#define VMPC_FIELD_BUFFER(name, type, dtype, presence, shape) \
  if (k++ == i) return FieldBuffer{traj.name.data(), traj.name.size()};
  VMPC_TRAJECTORY_FIELDS(VMPC_FIELD_BUFFER)
#undef VMPC_FIELD_BUFFER
  Fail("GetField: no field ", i);
}

std::size_t FieldSize(const Trajectory& traj, int i) { return GetField(const_cast<Trajectory&>(traj), i).count; }

void ValidateTrajectory(const Trajectory& traj, const std::string& where) {
  const Dims d = traj.dims();
  VMPC_CHECK(d.T >= 2, where, ": a trajectory needs at least 2 frames, got ", d.T);
  VMPC_CHECK(d.C >= 1, where, ": camera_names is empty; a trajectory needs at least one camera");
  VMPC_CHECK(d.H > 0 && d.W > 0, where, ": image size must be positive, got ", d.H, "×", d.W);
  VMPC_CHECK(d.N >= 0, where, ": num_objects must be >= 0, got ", d.N);
  for (int i = 0; i < kNumFields; ++i) {
    const FieldSpec& f = Fields()[i];
    const std::size_t have = FieldSize(traj, i);
    if (f.presence == Presence::kObjects && d.N == 0) {
      VMPC_CHECK(have == 0, where, ": field '", f.name, "' has ", have, " values but num_objects is 0");
      continue;
    }
    std::size_t want = 1;
    const auto shape = f.shape(d);
    for (auto s : shape) want *= s;
    VMPC_CHECK(have == want, where, ": field '", f.name, "' has ", have, " values, expected ", want, " (",
               ShapeString(shape), ")");
  }
}

std::string TrajectoryFileName(std::int64_t index) {
  VMPC_CHECK(index >= 0, "trajectory index must be >= 0, got ", index);
  char buf[32];
  std::snprintf(buf, sizeof(buf), "traj_%06lld.h5", static_cast<long long>(index));
  return buf;
}

std::int64_t TrajectoryIndexFromName(const std::string& name) {
  if (name.size() < 9 || name.compare(0, 5, "traj_") != 0 || name.compare(name.size() - 3, 3, ".h5") != 0)
    return -1;
  const std::string digits = name.substr(5, name.size() - 8);
  if (digits.size() < 6 || digits.size() > 12) return -1;  // not a name vmpc writes
  for (char c : digits)
    if (c < '0' || c > '9') return -1;
  return std::stoll(digits);
}

}  // namespace vmpc::dataset
