#include "vmpc/deploy/estimators.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "test_doubles.h"
#include "vmpc/testing/error_of.h"

namespace vmpc::deploy {
namespace {

using vmpc::testing::ErrorOf;

TEST(Lambda, FollowsThePapersFormulaWithEpsilon) {
  // e = 0 (as at t = 0) stays finite
  const auto w = LambdaWeights({0.0, 0.1}, 1e-3);
  const double a = 1 / 1e-3, b = 1 / 0.101;
  EXPECT_NEAR(w[0], a / (a + b), 1e-12);
  EXPECT_NEAR(w[1], b / (a + b), 1e-12);
  EXPECT_NEAR(w[0], 0.990196, 1e-6);
  const auto eq = LambdaWeights({0.2, 0.2, 0.2, 0.2}, 1e-3);
  for (double x : eq) EXPECT_DOUBLE_EQ(x, 0.25);
  const auto three = LambdaWeights({0.1, 0.2, 0.4}, 1e-9);  // ∝ 10, 5, 2.5
  EXPECT_NEAR(three[0], 10 / 17.5, 1e-6);
  EXPECT_NEAR(three[2], 2.5 / 17.5, 1e-6);
  EXPECT_EQ(ErrorOf([] { LambdaWeights({0.1}, 0); }),
            "lambda: epsilon must be > 0 (it keeps the weights finite at zero error), got 0");
  EXPECT_EQ(ErrorOf([] { LambdaWeights({-1}, 1e-3); }), "lambda: photometric errors must be finite and >= 0, got -1");
}

task::Task GripperTask(robot::Robot& robot, const robot::Observation& first, std::array<double, 3> offset) {
  const auto d0 = testing::GripperPixels(robot, first.state);
  robot::State goal_state = first.state;
  for (int k = 0; k < 3; ++k) goal_state[k] += offset[k];
  const auto dg = testing::GripperPixels(robot, goal_state);
  task::Task t;
  for (size_t v = 0; v < d0.size(); ++v) {
    task::CameraTask c;
    c.name = first.cameras[v].name;
    c.goal_image = first.cameras[v].image;
    c.goal_points = {dg[v]};
    c.start_image = first.cameras[v].image;
    c.start_points = {d0[v]};
    t.cameras.push_back(c);
  }
  return t;
}

// With the true flow, registration finds the designated point exactly where
// the oracle says it is: both the start- and the goal-registered estimate.
TEST(RegistrationEstimator, WithTheTrueFlowEqualsTheOracle) {
  auto robot = testing::SimRobotAwayFromTheObject();
  const robot::Observation first = robot->Reset(3);
  const task::Task task = GripperTask(*robot, first, {0.06, -0.05, 0});
  robot::State now_state = first.state;
  testing::TrueFlowRegistration reg([&] {
    const auto p = testing::GripperPixels(*robot, now_state);
    std::vector<Point> f;
    for (size_t v = 0; v < p.size(); ++v) f.push_back({p[v][0] - task.cameras[v].start_points[0][0], p[v][1] - task.cameras[v].start_points[0][1]});
    for (size_t v = 0; v < p.size(); ++v) f.push_back({p[v][0] - task.cameras[v].goal_points[0][0], p[v][1] - task.cameras[v].goal_points[0][1]});
    return f;
  });
  auto registration = MakeRegistrationEstimator(reg);
  auto oracle = MakeOracleEstimator([&](const robot::Observation& o) {
    std::vector<std::vector<Point>> out;
    for (const auto& p : testing::GripperPixels(*robot, o.state)) out.push_back({p});
    return out;
  });
  registration->Begin(first, task);
  oracle->Begin(first, task);
  robot::Observation obs = first;
  for (int step = 0; step < 3; ++step) {
    obs = robot->Step({0.03, 0.02, 0.01, 0}).observation;
    now_state = obs.state;
    const Estimates r = registration->Estimate(obs), o = oracle->Estimate(obs);
    ASSERT_EQ(r.labels, (std::vector<std::string>{"start0", "goal0"}));
    for (int v = 0; v < 2; ++v) {
      for (int k = 0; k < 2; ++k) {
        EXPECT_NEAR(r.points[v][k][0], o.points[v][0][0], 1e-4) << "camera " << v << " estimate " << k;
        EXPECT_NEAR(r.points[v][k][1], o.points[v][0][1], 1e-4);
        EXPECT_NEAR(r.goals[v][k][0].item<double>(), task.cameras[v].goal_points[0][0], 1e-4);
      }
    }
    EXPECT_NEAR(r.weights.sum().item<double>(), 1, 1e-6);
    EXPECT_EQ(reg.calls, step + 1);  // one call per real step, all cameras and both targets
  }
}

TEST(RegistrationEstimator, LambdaFavoursTheTargetThatRegistersBetter) {
  // the current frame equals the goal image and differs from the start image:
  // with zero flow the goal pair's photometric error is 0, so its λ dominates
  task::Task t;
  task::CameraTask c;
  c.name = "front";
  c.goal_image = viz::Image(48, 64, {100, 100, 100});
  c.goal_points = {{30, 20}};
  c.start_image = viz::Image(48, 64, {10, 10, 10});
  c.start_points = {{10, 10}};
  t.cameras = {c};
  robot::Observation first, now;
  first.cameras = {{"front", c.start_image, {}, 0}};
  now.cameras = {{"front", c.goal_image, {}, 0}};
  testing::TrueFlowRegistration zero([] { return std::vector<Point>{{0, 0}, {0, 0}}; });
  auto est = MakeRegistrationEstimator(zero, {1e-3, 0});
  est->Begin(first, t);
  const Estimates e = est->Estimate(now);
  const double e_start = 90.0 / 255;
  EXPECT_NEAR(e.errors[0][0], e_start, 1e-5);
  EXPECT_NEAR(e.errors[0][1], 0, 1e-7);
  const double a = 1 / (e_start + 1e-3), b = 1 / 1e-3;
  EXPECT_NEAR(e.weights[0][0].item<double>(), a / (a + b), 1e-5);
  EXPECT_NEAR(e.weights[0][1].item<double>(), b / (a + b), 1e-5);
}

TEST(PropagationEstimator, CarriesTheDistributionWithThePredictor) {
  auto robot = testing::SimRobotAwayFromTheObject();
  const robot::Observation first = robot->Reset(4);
  const task::Task task = GripperTask(*robot, first, {0.05, 0.05, 0});
  testing::KnownDynamicsPredictor model(*robot);
  auto est = MakePropagationEstimator(model);
  est->Begin(first, task);
  EXPECT_NEAR(est->Estimate(first).points[0][0][0], task.cameras[0].start_points[0][0], 1e-4);
  robot::Observation obs = first;
  for (int step = 0; step < 3; ++step) {
    const robot::Action a{0.03, -0.02, 0, 0};
    obs = robot->Step(a).observation;
    est->Executed(a, obs);
  }
  const auto truth = testing::GripperPixels(*robot, obs.state);
  const Estimates e = est->Estimate(obs);
  for (int v = 0; v < 2; ++v) {
    EXPECT_NEAR(e.points[v][0][0], truth[v][0], 1.0) << "camera " << v;
    EXPECT_NEAR(e.points[v][0][1], truth[v][1], 1.0) << "camera " << v;
  }
  EXPECT_EQ(model.calls, 3);
}

TEST(TrackerEstimator, FollowsAMovingSquare) {
  // an L-shaped object of one colour on a plain background (like the sim's),
  // moving 4 native px (2 stored px) per frame
  auto frame = [](int dx) {
    robot::Observation o;
    viz::Image native(96, 128, {40, 60, 40});
    for (int y = 30; y < 54; ++y)
      for (int x = 30 + dx; x < 54 + dx; ++x)
        if ((y >= 36 && y < 48) || x < 40 + dx) {
          std::uint8_t* p = native.at(y, x);
          p[0] = 250;
          p[1] = 200;
          p[2] = 30;
        }
    o.cameras = {{"front", viz::ResizeArea(native, 48, 64), native, 0}};
    return o;
  };
  // MIL jitters: for some boxes it lags or jumps (about 1 in 6 here), so the
  // task designates 6 points around the object's centre, each tracked on its own
  task::Task t;
  task::CameraTask c;
  c.name = "front";
  c.goal_image = viz::Image(48, 64);
  for (double d : {-1.0, -0.5, 0.0, 0.5, 1.0, 1.5}) {
    c.start_points.push_back({20.75 + d, 20.75 - d});
    c.goal_points.push_back({50, 20});
  }
  t.cameras = {c};
  auto est = MakeTrackerEstimator({14, 2});
  est->Begin(frame(0), t);
  EXPECT_NEAR(est->Estimate(frame(0)).points[0][0][0], 19.75, 1e-9);
  Estimates e;
  for (int i = 1; i <= 5; ++i) e = est->Estimate(frame(4 * i));
  int within = 0;
  std::vector<double> dx;
  for (size_t k = 0; k < 6; ++k) {
    const double ex = e.points[0][k][0] - (c.start_points[k][0] + 10), ey = e.points[0][k][1] - c.start_points[k][1];
    within += std::hypot(ex, ey) <= 1.0;
    dx.push_back(e.points[0][k][0] - c.start_points[k][0]);
  }
  std::sort(dx.begin(), dx.end());
  EXPECT_GE(within, 4) << "of 6 points within 1 px after a 10 px motion";
  EXPECT_NEAR(0.5 * (dx[2] + dx[3]), 10, 1.0) << "median displacement";
}

// A one-camera 48x64 task with a goal point (and the start points given) and
// a blank first frame.
std::pair<task::Task, robot::Observation> OneCameraTask(const std::vector<Point>& start_points) {
  task::Task t;
  task::CameraTask c;
  c.name = "front";
  c.goal_image = viz::Image(48, 64);
  c.start_points = start_points;
  c.goal_points = {{50, 20}};
  t.cameras = {c};
  robot::Observation first;
  first.cameras = {{"front", viz::Image(48, 64), {}, 0}};
  return {t, first};
}

TEST(Estimators, NeedStartPoints) {
  const auto [t, first] = OneCameraTask({});
  auto est = MakeTrackerEstimator();
  EXPECT_EQ(ErrorOf([&] { est->Begin(first, t); }),
            "tracker: the task has no start_points (d_0); give them in the task file or with --point x,y on the first "
            "frame");
}

TEST(TrackerEstimator, ABoxLargerThanTheImageIsAClearError) {
  const auto [t, first] = OneCameraTask({{20, 20}});
  for (int box : {1000, 2}) {
    auto est = MakeTrackerEstimator({static_cast<double>(box), 2});
    EXPECT_EQ(ErrorOf([&] { est->Begin(first, t); }),
              "tracker.box must be 3 px to half the image's smaller side (24 px: the tracker samples patches around "
              "the box), got " + std::to_string(box));
  }
}

}  // namespace
}  // namespace vmpc::deploy
