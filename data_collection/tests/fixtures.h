#pragma once
// A small simulated robot for the collection tests.
#include "vmpc/sim/sim_robot.h"

namespace vmpc::data_collection::testing {

inline sim::SimRobotOptions TinySim() {
  sim::SimRobotOptions o;
  o.scene.objects.count = 2;
  o.scene.native_height = 48;  // render at the stored size: fast
  o.scene.native_width = 64;
  return o;
}

inline robot::ExplorationOptions ShortExploration() {
  robot::ExplorationOptions e;
  e.macro_actions = 4;  // 12 actions, 13 frames
  return e;
}

}  // namespace vmpc::data_collection::testing
