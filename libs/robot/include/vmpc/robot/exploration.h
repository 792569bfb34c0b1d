#pragma once
/// Random exploration (docs/design.md section 2, the authors' code): a trajectory is
/// `macro_actions` Gaussian macro-actions, each repeated `repeat` times.
///
///   ExplorationOptions opts;                  // 10 × 3 = 30 actions
///   auto actions = SampleExploration(opts, rng);
#include <vector>

#include "vmpc/core/random.h"
#include "vmpc/robot/robot.h"

namespace vmpc::robot {

struct ExplorationOptions {
  int macro_actions = 10;
  int repeat = 3;
  double sigma_xy = 0.035;               ///< m
  double sigma_z = 0.08;                 ///< m
  double sigma_yaw = 0.17453292519943295;  ///< π/18
  double max_xy = robot::kActionHigh[0];   ///< clip, m (the robots' action space)
  double max_yaw = 0.7853981633974483;     ///< clip, π/4 (1 ulp above kActionHigh[3]; data hashes keep it)
};

/// The config's keys, once (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, ExplorationOptions& o) {
  v("explore.macro_actions", o.macro_actions);
  v("explore.repeat", o.repeat);
  v("explore.sigma_xy", o.sigma_xy);
  v("explore.sigma_z", o.sigma_z);
  v("explore.sigma_yaw", o.sigma_yaw);
  v("explore.max_xy", o.max_xy);
  v("explore.max_yaw", o.max_yaw);
}

/// @throws vmpc::Error naming the option (a negative sigma, zero repeats, ...).
void ValidateExploration(const ExplorationOptions& options);

std::vector<robot::Action> SampleExploration(const ExplorationOptions& options, Rng& rng);

}  // namespace vmpc::robot
