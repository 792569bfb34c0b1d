#include "vmpc/deploy/episode.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "test_doubles.h"
#include "vmpc/core/fs.h"
#include "vmpc/sim/sim_robot.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::deploy {
namespace {

// The closed loop in simulation with the known-dynamics predictor: the task
// is to bring a point on the gripper to a goal point 10 cm away (24 steps), seen in both
// cameras.  With the oracle and with registration (the true-flow double) the
// planner gets there within a few pixels.
class ClosedLoop : public ::testing::TestWithParam<std::string> {};

TEST_P(ClosedLoop, BringsTheGripperToTheGoalPoint) {
  sim::SimRobotOptions so;
  so.start_near_object = 0;
  so.scene.objects.count = 1;
  auto robot = sim::MakeSimRobot(so);
  robot::Observation first = robot->Reset(11);
  // a start high above the table, away from the object
  for (int i = 0; i < 3 && first.state[2] < 0.1; ++i) first = robot->Step({0, 0, 0.05, 0}).observation;
  const auto d0 = testing::GripperPixels(*robot, first.state);
  robot::State goal_state = first.state;
  goal_state[0] += first.state[0] > 0 ? -0.08 : 0.08;
  goal_state[1] += first.state[1] > 0 ? -0.06 : 0.06;
  const auto dg = testing::GripperPixels(*robot, goal_state);
  task::Task task;
  for (size_t v = 0; v < d0.size(); ++v)
    task.cameras.push_back({first.cameras[v].name, first.cameras[v].image, {dg[v]}, first.cameras[v].image, {d0[v]}});

  testing::KnownDynamicsPredictor model(*robot);
  robot::State now = first.state;
  testing::TrueFlowRegistration reg([&] {
    const auto p = testing::GripperPixels(*robot, now);
    std::vector<Point> f;
    for (size_t v = 0; v < p.size(); ++v) f.push_back({p[v][0] - d0[v][0], p[v][1] - d0[v][1]});
    for (size_t v = 0; v < p.size(); ++v) f.push_back({p[v][0] - dg[v][0], p[v][1] - dg[v][1]});
    return f;
  });
  auto truth = [&](const robot::Observation& o) {
    now = o.state;  // the registration double reads the state of the frame it registers
    std::vector<std::vector<Point>> out;
    for (const auto& p : testing::GripperPixels(*robot, o.state)) out.push_back({p});
    return out;
  };
  std::unique_ptr<PointEstimator> est;
  if (GetParam() == "oracle") est = MakeOracleEstimator(truth);
  if (GetParam() == "registration") {
    // the double must see the state of the frame being registered: wrap the estimator
    struct Wrapped : PointEstimator {
      std::unique_ptr<PointEstimator> inner;
      std::function<void(const robot::Observation&)> see;
      void Begin(const robot::Observation& f, const task::Task& t) override { inner->Begin(f, t); }
      Estimates Estimate(const robot::Observation& o) override {
        see(o);
        return inner->Estimate(o);
      }
      std::string name() const override { return "registration"; }
    };
    auto w = std::make_unique<Wrapped>();
    w->inner = MakeRegistrationEstimator(reg);
    w->see = [&](const robot::Observation& o) { now = o.state; };
    est = std::move(w);
  }

  vmpc::testing::TempDir dir;
  EpisodeRun run;
  run.robot = robot.get();
  run.predictor = &model;
  run.estimator = est.get();
  run.task = &task;
  run.first = first;
  run.out_dir = dir.path() + "/episode";
  run.truth = truth;
  EpisodeOptions o;
  o.steps = 24;
  o.plan_previews = 1;
  o.seed = 5;
  const EpisodeResult r = RunEpisode(run, o);
  EXPECT_EQ(r.end, EpisodeEnd::kSteps);
  EXPECT_EQ(r.EndName(), "steps");
  EXPECT_EQ(r.steps, 24);
  EXPECT_EQ(r.replans, 8);
  ASSERT_EQ(r.final_px.size(), 2u);
  // registration weighs the cameras by λ (from the photometric errors), the
  // oracle equally: both get there, the oracle more tightly
  const double tolerance = GetParam() == "oracle" ? 1.5 : 4.0;
  EXPECT_LT(r.final_px[0], tolerance) << GetParam();
  EXPECT_LT(r.final_px[1], tolerance) << GetParam();
  EXPECT_EQ(r.start_cm, -1);  // not a simulated task: no distance in cm
  EXPECT_TRUE(r.success);
  // the episode folder
  for (const char* f : {"steps.csv", "result.json", "episode.mp4", "strip.png", "task.toml", "i0_front.png", "i0_side.png",
                        "frames/000.png", "frames/023.png", "frames/final.png", "plans/000.png"})
    EXPECT_TRUE(std::filesystem::exists(run.out_dir + "/" + f)) << f;
  const std::string csv = ReadTextFile(run.out_dir + "/steps.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 25);
  EXPECT_NE(csv.find(GetParam() == "oracle" ? "front_est0_x" : "side_goal0_lambda"), std::string::npos);
  EXPECT_NE(ReadTextFile(run.out_dir + "/result.json").find("\"success\": true"), std::string::npos);
}

// The small episodes below: a task whose goal and start images are the first
// frame's (points at (30, 20) and (10, 10)), and a CEM of 20 samples.
task::Task FirstFrameTask(const robot::Observation& first) {
  task::Task task;
  for (const auto& c : first.cameras) task.cameras.push_back({c.name, c.image, {{30, 20}}, c.image, {{10, 10}}});
  return task;
}

EpisodeOptions SmallEpisode(int steps) {
  EpisodeOptions o;
  o.steps = steps;
  o.cem.samples = {20, 20};
  o.cem.elite_fraction = 0.1;
  o.write_frames = false;
  return o;
}

// Success is the first camera's true final distance under 15 px; the other
// cameras do not count.
TEST(Episode, SuccessIsUnder15PxInTheFirstCamera) {
  sim::SimRobotOptions so;
  so.start_near_object = 0;
  auto robot = sim::MakeSimRobot(so);
  const robot::Observation first = robot->Reset(2);
  const task::Task task = FirstFrameTask(first);
  testing::KnownDynamicsPredictor model(*robot);
  for (const auto& [dy, expect] : {std::pair{12.0, false}, std::pair{11.9, true}}) {
    const double offset = dy;
    auto truth = [offset](const robot::Observation&) {
      return std::vector<std::vector<Point>>{{{30 + 9, 20 + offset}}, {{63, 47}}};
    };
    auto est = MakeOracleEstimator(truth);
    vmpc::testing::TempDir dir;
    EpisodeRun run{robot.get(), &model, est.get(), &task, first, dir.path(), truth, {}};
    const EpisodeResult r = RunEpisode(run, SmallEpisode(1));
    EXPECT_NEAR(r.final_px[0], std::hypot(9, offset), 1e-9);
    EXPECT_EQ(r.success, expect) << "final " << r.final_px[0] << " px";
  }
}

// The planner samples in the robot's action space (robot.workspace(), the one
// source): with bounds of ±1 cm in x and y no planned action leaves them
// (the planner once kept its own ±7 cm).
TEST(Episode, PlansInTheRobotsActionSpace) {
  sim::SimRobotOptions so;
  so.start_near_object = 0;
  so.scene.workspace.action_low[0] = so.scene.workspace.action_low[1] = -0.01;
  so.scene.workspace.action_high[0] = so.scene.workspace.action_high[1] = 0.01;
  auto robot = sim::MakeSimRobot(so);
  const robot::Observation first = robot->Reset(2);
  const task::Task task = FirstFrameTask(first);
  testing::KnownDynamicsPredictor model(*robot);
  auto truth = [](const robot::Observation&) { return std::vector<std::vector<Point>>{{{12, 12}}, {{12, 12}}}; };
  auto est = MakeOracleEstimator(truth);
  vmpc::testing::TempDir dir;
  EpisodeRun run{robot.get(), &model, est.get(), &task, first, dir.path(), truth, {}};
  RunEpisode(run, SmallEpisode(3));
  std::istringstream csv(ReadTextFile(dir.path() + "/steps.csv"));
  std::string line;
  std::getline(csv, line);  // header: step,dx,dy,...
  int rows = 0;
  while (std::getline(csv, line)) {
    double step = 0, dx = 0, dy = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &step, &dx, &dy), 3) << line;
    EXPECT_LE(std::abs(dx), 0.01 + 1e-9) << line;
    EXPECT_LE(std::abs(dy), 0.01 + 1e-9) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 3);
}

// A robot that counts its steps (the simulated arm underneath).
class CountingRobot : public robot::Robot {
 public:
  explicit CountingRobot(robot::Robot& inner) : inner_(inner) {}
  robot::Observation Reset(std::uint64_t seed) override { return inner_.Reset(seed); }
  robot::Observation Observe() override { return inner_.Observe(); }
  robot::StepResult Step(const robot::Action& a) override {
    ++steps;
    return inner_.Step(a);
  }
  const robot::Workspace& workspace() const override { return inner_.workspace(); }
  std::vector<std::string> camera_names() const override { return inner_.camera_names(); }
  int image_height() const override { return inner_.image_height(); }
  int image_width() const override { return inner_.image_width(); }
  std::string name() const override { return "counting"; }
  int steps = 0;

 private:
  robot::Robot& inner_;
};

// The early stop is decided on the frame the arm would act from: the object
// is 2 px from the goal after steps 1, 2 and 3 and knocked 20 px away by any
// later step, so with early_stop_steps = 3 the episode ends after 3 steps,
// before a 4th action could undo it (it once acted once more and failed).
TEST(Episode, EarlyStopActsOnNoFrameAfterTheOnesThatStoppedIt) {
  sim::SimRobotOptions so;
  so.start_near_object = 0;
  auto sim = sim::MakeSimRobot(so);
  CountingRobot robot(*sim);
  const robot::Observation first = robot.Reset(2);
  const task::Task task = FirstFrameTask(first);
  testing::KnownDynamicsPredictor model(*sim);
  auto truth = [&robot](const robot::Observation&) {
    const double d = robot.steps >= 1 && robot.steps <= 3 ? 2 : 20;
    return std::vector<std::vector<Point>>{{{30 + d, 20}}, {{30 + d, 20}}};
  };
  auto est = MakeOracleEstimator(truth);
  vmpc::testing::TempDir dir;
  EpisodeRun run{&robot, &model, est.get(), &task, first, dir.path(), truth, {}};
  EpisodeOptions o = SmallEpisode(10);
  o.success_px = 5;
  o.early_stop_steps = 3;
  const EpisodeResult r = RunEpisode(run, o);
  EXPECT_EQ(r.end, EpisodeEnd::kEarlyStop);
  EXPECT_EQ(r.steps, 3);
  EXPECT_EQ(robot.steps, 3);
  EXPECT_NEAR(r.final_px[0], 2, 1e-9);
  EXPECT_TRUE(r.success);
  // the first frame counts: a start under the threshold needs two more frames
  robot.steps = 1;  // every estimate from now on reads 2 px until the 3rd step
  const robot::Observation again = robot.Reset(2);
  run.first = again;
  const EpisodeResult r2 = RunEpisode(run, o);
  EXPECT_EQ(r2.end, EpisodeEnd::kEarlyStop);
  EXPECT_EQ(r2.steps, 2);
  EXPECT_TRUE(r2.success);
}

INSTANTIATE_TEST_SUITE_P(Costs, ClosedLoop, ::testing::Values("oracle", "registration"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace vmpc::deploy
