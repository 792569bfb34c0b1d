#include "vmpc/robot/workspace.h"

#include <algorithm>

#include "vmpc/core/error.h"

namespace vmpc::robot {
namespace {
const char* kAxis[] = {"x", "y", "z", "yaw"};
}

void Workspace::Validate() const {
  for (int k = 0; k < 4; ++k) {
    VMPC_CHECK(low[k] < high[k], "workspace ", kAxis[k], ": low (", low[k], ") must be below high (", high[k], ")");
    VMPC_CHECK(action_low[k] <= 0 && action_high[k] >= 0 && action_low[k] < action_high[k], "workspace action bound d",
               kAxis[k], ": [", action_low[k], ", ", action_high[k], "] must contain 0");
  }
}

Target Workspace::Clip(const Target& t) const {
  Target out;
  for (int k = 0; k < 4; ++k) out[k] = std::clamp(t[k], low[k], high[k]);
  return out;
}

std::array<double, 4> Workspace::ClipAction(const std::array<double, 4>& action) const {
  std::array<double, 4> out;
  for (int k = 0; k < 4; ++k) out[k] = std::clamp(action[k], action_low[k], action_high[k]);
  return out;
}

Target Workspace::Apply(const Target& current, const std::array<double, 4>& action) const {
  const std::array<double, 4> a = ClipAction(action);
  Target next;
  for (int k = 0; k < 4; ++k) next[k] = current[k] + a[k];
  return Clip(next);
}

bool Workspace::Contains(const Target& t, double tol) const {
  for (int k = 0; k < 4; ++k)
    if (t[k] < low[k] - tol || t[k] > high[k] + tol) return false;
  return true;
}

double Workspace::NormalizedHeight(double z) const { return (z - low[2]) / (high[2] - low[2]); }

Target Workspace::Normalize(const Target& t) const {
  Target out;
  for (int k = 0; k < 4; ++k) out[k] = (t[k] - low[k]) / (high[k] - low[k]);
  return out;
}

}  // namespace vmpc::robot
