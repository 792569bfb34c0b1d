#pragma once
/// Where is the designated object now?  The four answers the paper compares
/// (docs/design.md section 6), behind one interface; the planning cost only sees the
/// distributions they produce.
///
///   registration  F_0 = R(I_t, I_0), F_g = R(I_t, I_g), one call for all
///                 cameras; d̂ = d + median of F over a 5×5 patch at d; λ from
///                 the photometric error of warp(I_t, F) around d (ours)
///   propagation   the distribution the predictor carried from the previous
///                 real step; no registration (prior work)
///   tracker       OpenCV's MIL tracker on the real frames
///   oracle        the simulator's true position (simulation only)
///
///   auto est = MakeRegistrationEstimator(registration, {});
///   est->Begin(first_observation, task);
///   for each real step t:  Estimates e = est->Estimate(obs_t);  ... plan ...
///                          est->Executed(action, obs_{t+1});
#include <ATen/core/Tensor.h>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vmpc/predictor/predictor.h"
#include "vmpc/registration/registration.h"
#include "vmpc/robot/robot.h"
#include "vmpc/task/task.h"

namespace vmpc::deploy {

using task::Point;

/// The estimates at one real step, per camera v and estimate k.
/// Registration's estimates come in two kinds (start-registered: I_0 → I_t,
/// d_0; goal-registered: I_g → I_t, d_g); the other estimators' are direct.
enum class EstimateRole { kStart, kGoal, kDirect };

struct Estimates {
  at::Tensor distributions;  ///< [V, K, H, W], each map summing to 1
  at::Tensor goals;          ///< [V, K, 2]  the goal point d_g each estimate is scored against
  at::Tensor weights;        ///< [V, K]     λ, summing to 1 over all (v, k)
  std::vector<std::vector<Point>> points;  ///< [V][K] the estimated (expected) positions
  std::vector<std::vector<double>> errors;  ///< [V][K] photometric error e (registration), else empty
  std::vector<std::string> labels;          ///< [K] "start0", "goal0", ... or "est0"
  std::vector<EstimateRole> roles;          ///< [K] what each estimate is registered to
};

class PointEstimator {
 public:
  virtual ~PointEstimator() = default;
  /// t = 0: the first frame (stored as I_0) and the task's d_0, I_g, d_g.
  /// @throws vmpc::Error if the task has no start points.
  virtual void Begin(const robot::Observation& first, const task::Task& task) = 0;
  /// The estimates at the current real frame (called once per real step).
  virtual Estimates Estimate(const robot::Observation& now) = 0;
  /// After a real step: the executed action and the new frame.
  virtual void Executed(const robot::Action& action, const robot::Observation& next) {}
  virtual std::string name() const = 0;
};

// --- the registration cost's pieces (docs/design.md section 6, steps 2 and 3) -------

// the patch median and patch error: vmpc/flow/patch.h
/// λ_j = (1 / (e_j + ε)) / Σ_i 1 / (e_i + ε).  @throws vmpc::Error on a negative error or ε <= 0.
std::vector<double> LambdaWeights(const std::vector<double>& errors, double epsilon);

struct RegistrationEstimatorOptions {
  double epsilon = 1e-3;
  int patch = 0;  ///< 0: flow::PatchSize(H)
};

/// The config's keys, once (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, RegistrationEstimatorOptions& o) {
  v("registration.epsilon", o.epsilon);
  v("registration.patch", o.patch);
}

/// Uses `registration` (not owned) once per Estimate: M = 2V pairs.
std::unique_ptr<PointEstimator> MakeRegistrationEstimator(registration::Registration& registration,
                                                          RegistrationEstimatorOptions options = {});
/// Uses `predictor` (not owned) once per executed step to carry the distribution.
std::unique_ptr<PointEstimator> MakePropagationEstimator(predictor::Predictor& predictor, std::uint64_t seed = 0);

struct TrackerOptions {
  double box = 12;  ///< box side at the stored size, px (scaled to the native frame)
  /// The native frame is enlarged this much before tracking: MIL's sampling
  /// radii suit larger images (at 96×128 it jitters by ~10 px; from 2× it
  /// follows a 4 px/frame motion to within 1 px).
  int upscale = 2;
};

/// The config's keys, once (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, TrackerOptions& o) {
  v("tracker.box", o.box);
  v("tracker.upscale", o.upscale);
}
std::unique_ptr<PointEstimator> MakeTrackerEstimator(TrackerOptions options = {});
/// The tracker's options against the robot's image size (H×W, stored px).
/// @throws vmpc::Error naming tracker.box or tracker.upscale when out of range.
void CheckTrackerOptions(const TrackerOptions& options, int height, int width);

/// The true pixels: observation -> [camera][point].
using TruthFunction = std::function<std::vector<std::vector<Point>>(const robot::Observation&)>;
std::unique_ptr<PointEstimator> MakeOracleEstimator(TruthFunction truth);
/// The truth of a simulated task: the task's object's projected centre.
/// @throws vmpc::Error on a real robot.
TruthFunction SimObjectTruth(robot::Robot& robot, int object);

/// Images of an observation as [V, 3, H, W] float in [0, 1].
at::Tensor ObservationTensor(const robot::Observation& obs);
at::Tensor ImageTensor(const viz::Image& image);

}  // namespace vmpc::deploy
