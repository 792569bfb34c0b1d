#include "vmpc/robot/exploration.h"

#include <algorithm>
#include <cmath>

#include "vmpc/core/error.h"

namespace vmpc::robot {

void ValidateExploration(const ExplorationOptions& o) {
  VMPC_CHECK(o.macro_actions >= 1 && o.macro_actions <= 10000, "explore.macro_actions must be in [1, 10000], got ",
             o.macro_actions);
  VMPC_CHECK(o.repeat >= 1 && o.repeat <= 1000, "explore.repeat must be in [1, 1000], got ", o.repeat);
  VMPC_CHECK(static_cast<std::int64_t>(o.macro_actions) * o.repeat < 100000, "explore.macro_actions × explore.repeat "
             "must be < 100000 actions (a trajectory holds at most 100000 frames), got ", o.macro_actions, " × ", o.repeat);
  VMPC_CHECK(o.sigma_xy >= 0, "explore.sigma_xy must be >= 0, got ", o.sigma_xy);
  VMPC_CHECK(o.sigma_z >= 0, "explore.sigma_z must be >= 0, got ", o.sigma_z);
  VMPC_CHECK(o.sigma_yaw >= 0, "explore.sigma_yaw must be >= 0, got ", o.sigma_yaw);
  VMPC_CHECK(o.max_xy > 0, "explore.max_xy must be > 0, got ", o.max_xy);
  VMPC_CHECK(o.max_yaw > 0, "explore.max_yaw must be > 0, got ", o.max_yaw);
  VMPC_CHECK(o.aim_at_object >= 0 && o.aim_at_object <= 1, "explore.aim_at_object must be a probability (0 to 1), got ",
             o.aim_at_object);
  VMPC_CHECK(o.aim_through >= 0, "explore.aim_through must be >= 0 m, got ", o.aim_through);
  VMPC_CHECK(o.aim_sigma >= 0, "explore.aim_sigma must be >= 0 m, got ", o.aim_sigma);
}

robot::Action SampleMacroAction(const ExplorationOptions& o, Rng& rng, const AimPoints* aim) {
  robot::Action a{};
  if (aim) {
    const double dx = aim->object[0] - aim->gripper[0], dy = aim->object[1] - aim->gripper[1];
    const double d = std::hypot(dx, dy);
    // through the object's centre and aim_through past it; at the centre already: no direction, no mean
    const double scale = d > 1e-9 ? (d + o.aim_through) / d / o.repeat : 0.0;
    const double dz = aim->object[2] - aim->gripper[2];
    a = {dx * scale + rng.Normal(0, o.aim_sigma), dy * scale + rng.Normal(0, o.aim_sigma),
         dz / o.repeat + rng.Normal(0, o.aim_sigma), rng.Normal(0, o.sigma_yaw)};
  } else {
    a = {rng.Normal(0, o.sigma_xy), rng.Normal(0, o.sigma_xy), rng.Normal(0, o.sigma_z), rng.Normal(0, o.sigma_yaw)};
  }
  a[0] = std::clamp(a[0], -o.max_xy, o.max_xy);
  a[1] = std::clamp(a[1], -o.max_xy, o.max_xy);
  a[3] = std::clamp(a[3], -o.max_yaw, o.max_yaw);
  return a;
}

std::vector<robot::Action> SampleExploration(const ExplorationOptions& o, Rng& rng) {
  ValidateExploration(o);
  std::vector<robot::Action> actions;
  actions.reserve(static_cast<size_t>(o.macro_actions) * o.repeat);
  for (int m = 0; m < o.macro_actions; ++m) {
    const robot::Action a = SampleMacroAction(o, rng);
    for (int r = 0; r < o.repeat; ++r) actions.push_back(a);
  }
  return actions;
}

}  // namespace vmpc::robot
