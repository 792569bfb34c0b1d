#pragma once
/// The suite every Robot backend must pass (the simulation here, the Sawyer
/// against its fake).  Include in one test file of the backend and
/// instantiate with a factory:
///
///   INSTANTIATE_TEST_SUITE_P(Sim, RobotConformance, ::testing::Values(RobotFactory{"sim", [] { return MakeIt(); }}));
#include <cmath>
#include <functional>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "vmpc/robot/robot.h"

namespace vmpc::robot::testing {

struct RobotFactory {
  std::string name;
  std::function<std::unique_ptr<Robot>()> make;
};
inline std::ostream& operator<<(std::ostream& os, const RobotFactory& f) { return os << f.name; }

class RobotConformance : public ::testing::TestWithParam<RobotFactory> {
 protected:
  void SetUp() override { robot_ = GetParam().make(); }
  void ExpectWellFormed(const Observation& obs) {
    ASSERT_EQ(obs.cameras.size(), robot_->camera_names().size());
    for (size_t c = 0; c < obs.cameras.size(); ++c) {
      const CameraFrame& f = obs.cameras[c];
      EXPECT_EQ(f.name, robot_->camera_names()[c]);
      EXPECT_EQ(f.image.height, robot_->image_height());
      EXPECT_EQ(f.image.width, robot_->image_width());
      EXPECT_EQ(f.image.rgb.size(), static_cast<size_t>(f.image.height) * f.image.width * 3);
      EXPECT_GE(f.native.height, f.image.height);
    }
    const Target t{obs.state[0], obs.state[1], obs.state[2], obs.state[3]};
    EXPECT_TRUE(robot_->workspace().Contains(t, 0.01)) << "state outside the workspace";
    EXPECT_EQ(obs.state[4] > 0.5, obs.gripper_closed);
  }
  std::unique_ptr<Robot> robot_;
};

TEST_P(RobotConformance, ResetAndObserveAreWellFormed) {
  EXPECT_NO_THROW(robot_->workspace().Validate());
  ExpectWellFormed(robot_->Reset(1));
  ExpectWellFormed(robot_->Observe());
}

TEST_P(RobotConformance, StepMovesByTheActionAndReportsOk) {
  const Observation start = robot_->Reset(2);
  const Workspace& ws = robot_->workspace();
  // a small move towards the centre of the workspace in x
  const double centre = 0.5 * (ws.low[0] + ws.high[0]);
  const double dx = start.state[0] < centre ? 0.02 : -0.02;
  const StepResult r = robot_->Step({dx, 0, 0, 0});
  ASSERT_EQ(r.status, StepStatus::kOk) << r.detail;
  ExpectWellFormed(r.observation);
  EXPECT_NEAR(r.observation.state[0] - start.state[0], dx, 0.006);
  EXPECT_NEAR(r.observation.state[1], start.state[1], 0.006);
}

TEST_P(RobotConformance, TargetsStayInTheWorkspace) {
  robot_->Reset(3);
  const Workspace& ws = robot_->workspace();
  Observation obs;
  for (int i = 0; i < 8; ++i) {
    const StepResult r = robot_->Step({1.0, -1.0, 1.0, 3.0});  // far beyond every bound
    ASSERT_EQ(r.status, StepStatus::kOk) << r.detail;
    obs = r.observation;
  }
  const Target t{obs.state[0], obs.state[1], obs.state[2], obs.state[3]};
  EXPECT_TRUE(ws.Contains(t, 0.01)) << "x " << t[0] << " y " << t[1] << " z " << t[2] << " yaw " << t[3];
  EXPECT_NEAR(t[0], ws.high[0], 0.01);
  EXPECT_NEAR(t[1], ws.low[1], 0.01);
}

}  // namespace vmpc::robot::testing
