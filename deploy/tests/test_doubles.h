#pragma once
// Test doubles of the predictor and the registration network, for closed-loop
// tests whose outcome is known in advance.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vmpc/core/image.h"
#include "vmpc/predictor/predictor.h"
#include "vmpc/registration/registration.h"
#include "vmpc/robot/robot.h"
#include "vmpc/task/task.h"

namespace vmpc::deploy::testing {

/// The simulated arm with its default scene, started away from the object.
std::unique_ptr<robot::Robot> SimRobotAwayFromTheObject();

/// The known-dynamics predictor: a designated point on the gripper itself
/// moves by the commanded action (clipped to the workspace), seen through the
/// simulator's camera projection; distributions are shifted by that point's
/// pixel displacement, frames repeat the last context frame.
class KnownDynamicsPredictor : public predictor::Predictor {
 public:
  KnownDynamicsPredictor(robot::Robot& robot) : robot_(robot) {}
  predictor::PredictorOutput Predict(const predictor::PredictorInput& input) override;
  std::vector<std::string> camera_names() const override { return robot_.camera_names(); }
  int image_height() const override { return robot_.image_height(); }
  int image_width() const override { return robot_.image_width(); }
  int calls = 0;

 private:
  robot::Robot& robot_;
};

/// The true flow: for each pair j of a Register call a constant flow, from
/// `flows()` (one (x, y) per pair, in the call's order).
class TrueFlowRegistration : public registration::Registration {
 public:
  explicit TrueFlowRegistration(std::function<std::vector<task::Point>()> flows, int H = kStoredImageHeight,
                                 int W = kStoredImageWidth)
      : flows_(std::move(flows)), H_(H), W_(W) {}
  at::Tensor Register(const at::Tensor& sources, const at::Tensor& targets) override;
  int image_height() const override { return H_; }
  int image_width() const override { return W_; }
  int calls = 0;

 private:
  std::function<std::vector<task::Point>()> flows_;
  int H_, W_;
};

/// Tiny untrained run folders <dir>/pred and <dir>/reg with the sim's
/// default cameras (or `cameras`) and action space.
void SaveTinyModels(const std::string& dir, std::vector<std::string> cameras = {"front", "side"},
                    int H = kStoredImageHeight);

/// The gripper's pixel in every camera, from the robot's state.
std::vector<task::Point> GripperPixels(robot::Robot& robot, const robot::State& state);

}  // namespace vmpc::deploy::testing
