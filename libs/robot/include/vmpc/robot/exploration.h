#pragma once
/// Random exploration (docs/design.md section 2, the authors' code): a trajectory is
/// `macro_actions` Gaussian macro-actions, each repeated `repeat` times.
///
///   ExplorationOptions opts;                  // 10 × 3 = 30 actions
///   auto actions = SampleExploration(opts, rng);
///
/// With aim_at_object > 0 (simulation only: it needs the objects' positions)
/// a macro-action is, with that probability, aimed: it carries the gripper to
/// an object's centre height and through the object (docs/design.md, "Aimed
/// exploration"), so that a trajectory holds more pushes.  The recorder draws those one at a time
/// (SampleMacroAction) from where the gripper is.
#include <array>
#include <vector>

#include "vmpc/config/fields.h"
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
  double aim_at_object = 0;  ///< probability that a macro-action heads through an object (0: the Gaussian walk alone)
  double aim_through = 0.03;   ///< m: how far past the object's centre an aimed macro-action ends
  double aim_sigma = 0.01;     ///< m: the noise on an aimed step's x, y and z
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
  v("explore.aim_at_object", o.aim_at_object, kOmittedUnlessSet);
  v("explore.aim_through", o.aim_through, kOmittedUnlessSet);
  v("explore.aim_sigma", o.aim_sigma, kOmittedUnlessSet);
}

/// @throws vmpc::Error naming the option (a negative sigma, zero repeats, ...).
void ValidateExploration(const ExplorationOptions& options);

/// Every macro-action of a trajectory, unaimed, repeated (aim_at_object is not applied).
std::vector<robot::Action> SampleExploration(const ExplorationOptions& options, Rng& rng);

/// Where an aimed macro-action heads: the gripper's (fingertips') and an
/// object's centre (x, y, z), m, in the same frame.
struct AimPoints {
  std::array<double, 3> gripper{};
  std::array<double, 3> object{};
};

/// One macro-action (each step of it the same): SampleExploration's draw, or
/// with `aim` one whose (x, y) per step is (object − gripper) extended by
/// aim_through past the object, and whose z reaches the object's centre
/// height, over `repeat` steps, each plus N(0, aim_sigma); yaw as unaimed.
/// Clipped like SampleExploration's.
robot::Action SampleMacroAction(const ExplorationOptions& options, Rng& rng, const AimPoints* aim = nullptr);

}  // namespace vmpc::robot
