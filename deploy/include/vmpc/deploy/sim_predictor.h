#pragma once
/// The simulator as the model (docs/design.md section 10): a Predictor that answers
/// "what would happen" by running MuJoCo itself from the live state of a
/// SimRobot — the benchmark's upper bound (in deploy, not in libs/sim, so that
/// the simulator does not depend on the predictor's library), against which every learned model
/// is measured (the authors' `mj_gtruth_plan`).
///
///   auto robot = sim::MakeSimRobot(options);
///   deploy::SimPredictor model(*robot, {.workers = 2});
///   PredictorOutput out = model.Predict(input);   // the planner's call
///
/// Contract, beyond the Predictor interface's shapes:
/// - each of the B samples starts from a copy of the robot's live mjData
///   (mj_copyData; never re-simulated from the episode start) and its
///   controller state, and each action goes through exactly SimRobot::Step's
///   pipeline (SimWorld::StepPhysics); the robot itself is never touched;
/// - pixel distributions move the way the world moves them: every pixel that
///   carries mass (in any sample) is cast into the scene once per call
///   (mj_ray through the pixel centre) to find the body and the point on it
///   that the camera sees there; after each predicted step that point moves
///   with its body, is projected into the camera and its mass is splatted
///   there bilinearly (mass that leaves the image is dropped and each map
///   renormalised, as the learned model does).  Pixels on the table or on
///   nothing stay where they are.  Rays pass through the robot's own bodies
///   (the gripper): the designated points are on objects, and an arm in front
///   of an object must not carry the object's mass away with it.  Occlusion
///   is not modelled otherwise: a point moved behind another body keeps its mass;
/// - frames are NOT rendered: the costs read only distributions, so `frames`
///   is the last context frame repeated over the horizon (an expanded view,
///   no copy), and `states` are the simulated (x, y, z, yaw, gripper);
/// - `input.context`, `state` and `seed` are not used (the simulator is
///   deterministic and knows its own state);
/// - samples run in parallel on `workers` threads, each with its own mjData;
///   the output does not depend on the worker count.
#include <memory>
#include <string>
#include <vector>

#include "vmpc/predictor/predictor.h"
#include "vmpc/robot/robot.h"

namespace vmpc::deploy {

struct SimPredictorOptions {
  int workers = 1;
};

/// Seconds of one Predict call by part (for tools/bench): copying the live
/// data, physics, ray casts, projection + splatting.
struct SimPredictorTimes {
  double copy = 0, physics = 0, rays = 0, splat = 0;
};

class SimPredictor : public predictor::Predictor {
 public:
  /// @throws vmpc::Error if `robot` is not a simulated robot (MakeSimRobot),
  /// naming it, or if workers is outside [1, 64].  `robot` must outlive this.
  SimPredictor(const robot::Robot& robot, SimPredictorOptions options = {});
  ~SimPredictor() override;

  predictor::PredictorOutput Predict(const predictor::PredictorInput& input) override;
  std::vector<std::string> camera_names() const override;
  int image_height() const override;
  int image_width() const override;
  /// Of the last Predict call (summed over workers).
  const SimPredictorTimes& last_times() const { return times_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  SimPredictorTimes times_;
};

}  // namespace vmpc::deploy
