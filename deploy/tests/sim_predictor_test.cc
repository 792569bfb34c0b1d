#include "vmpc/deploy/sim_predictor.h"

#include <mujoco/mujoco.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/flow/warp.h"
#include "vmpc/sim/sim_robot.h"

namespace vmpc::deploy {
namespace {

sim::SimRobotOptions OneObject() {
  sim::SimRobotOptions o;
  o.scene.objects.count = 1;
  // a 4 cm cube (both boxes of the L 4 × 4 cm): its centre of mass lies on it, so
  // the rays through the delta at its projected centre all hit it (an L's may not)
  o.scene.objects.width = 0.04;
  o.scene.objects.length_min = o.scene.objects.length_max = 0.04;
  o.start_near_object = 0;
  return o;
}

// Actions that take the gripper from `from` through each waypoint (x, y, z,
// yaw), in steps inside the action bounds (6 cm in x, y, 15 cm in z, 0.7 rad).
std::vector<robot::Action> Through(robot::Target from, const std::vector<robot::Target>& waypoints) {
  std::vector<robot::Action> actions;
  for (const auto& w : waypoints) {
    const double d[4] = {w[0] - from[0], w[1] - from[1], w[2] - from[2], w[3] - from[3]};
    const int n = std::max({1, static_cast<int>(std::ceil(std::max(std::abs(d[0]), std::abs(d[1])) / 0.06)),
                            static_cast<int>(std::ceil(std::abs(d[2]) / 0.15)),
                            static_cast<int>(std::ceil(std::abs(d[3]) / 0.7))});
    for (int i = 0; i < n; ++i) actions.push_back({d[0] / n, d[1] / n, d[2] / n, d[3] / n});
    from = w;
  }
  return actions;
}

// The scene of the push tests: object 0 at (0, 0.02), the gripper wherever seed 7 put it.
robot::Observation SetUpPush(robot::Robot& robot) {
  robot.Reset(7);
  robot::Pose pose;
  pose.position = {0.0, 0.02, 0.021};
  return robot.privileged()->PlaceObject(0, pose);
}

std::vector<robot::Action> PushActions(const robot::Observation& obs) {
  // up with the fingers side by side along x (yaw 0), behind the object, down
  // to the table, then through it along +y: the leading finger pushes it
  return Through({obs.state[0], obs.state[1], obs.state[2], obs.state[3]},
                 {{obs.state[0], obs.state[1], 0.12, 0}, {0.0, -0.14, 0.12, 0}, {0.0, -0.14, 0.015, 0},
                  {0.0, 0.06, 0.015, 0}});
}

predictor::PredictorInput Input(const robot::Robot& robot, const std::vector<robot::Action>& actions,
                                const at::Tensor& distributions, int64_t B = 1) {
  const int V = static_cast<int>(robot.camera_names().size()), H = robot.image_height(), W = robot.image_width();
  predictor::PredictorInput in;
  in.context = torch::zeros({1, 2, V, 3, H, W}).expand({B, 2, V, 3, H, W});
  in.state = torch::zeros({B, 5});
  auto a = torch::zeros({1, static_cast<int64_t>(actions.size()), 4}, torch::kFloat64);
  for (size_t t = 0; t < actions.size(); ++t)
    for (int k = 0; k < 4; ++k) a[0][static_cast<int64_t>(t)][k] = actions[t][k];
  in.actions = a.to(torch::kFloat32).expand({B, -1, 4}).contiguous();
  in.distributions = distributions;
  return in;
}

TEST(SimPredictor, DeltaOnAPushedObjectFollowsItAndTheTableStaysPut) {
  auto robot = sim::MakeSimRobot(OneObject());
  const auto obs = SetUpPush(*robot);
  const auto actions = PushActions(obs);
  auto* sim = robot->privileged();
  const auto start = sim->ObjectPixels();  // [camera][object]
  const int V = 2, H = 48, W = 64;
  // map 0: a delta at the object's projected centre; map 1: one at a table pixel far from the push
  auto points = torch::zeros({V, 2, 2});
  for (int c = 0; c < V; ++c) {
    points[c][0][0] = start[c][0][0];
    points[c][0][1] = start[c][0][1];
    points[c][1][0] = 4.0;
    points[c][1][1] = 44.0;
  }
  const auto dist = flow::SplatPoints(points, H, W).unsqueeze(0);  // [1, V, 2, H, W]

  SimPredictor model(*robot);
  const auto out = model.Predict(Input(*robot, actions, dist));
  const int64_t T = static_cast<int64_t>(actions.size());
  ASSERT_EQ(out.distributions.sizes(), (std::vector<int64_t>{1, T, V, 2, H, W}));
  ASSERT_EQ(out.states.sizes(), (std::vector<int64_t>{1, T, 5}));

  // the truth: a second robot through the same actions
  auto truth = sim::MakeSimRobot(OneObject());
  SetUpPush(*truth);
  for (const auto& a : actions) truth->Step(a);
  const auto end = truth->privileged()->ObjectPixels();
  const auto mean = flow::ExpectedPosition(out.distributions[0][T - 1]);  // [V, 2, 2]
  for (int c = 0; c < V; ++c) {
    const double moved = std::hypot(end[c][0][0] - start[c][0][0], end[c][0][1] - start[c][0][1]);
    EXPECT_GT(moved, 4.0) << "camera " << c << ": the scripted push should move the object";
    EXPECT_NEAR(mean[c][0][0].item<double>(), end[c][0][0], 1.0) << "camera " << c;
    EXPECT_NEAR(mean[c][0][1].item<double>(), end[c][0][1], 1.0) << "camera " << c;
    EXPECT_TRUE(torch::equal(out.distributions[0][T - 1][c][1], dist[0][c][1])) << "the table delta moved";
  }
  EXPECT_TRUE(torch::allclose(out.distributions.sum({-2, -1}), torch::ones({1, T, V, 2}), 1e-5, 1e-5));
  // the states are the simulated robot's
  const auto s = truth->Observe().state;
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(out.states[0][T - 1][k].item<double>(), s[k], 1e-5);
}

TEST(SimPredictor, AnArmInFrontOfAnObjectDoesNotCarryItsMass) {
  sim::SimRobotOptions o = OneObject();
  o.scene.cameras.resize(1);  // front, at (0, -0.46, 0.46) looking at the origin
  auto robot = sim::MakeSimRobot(o);
  auto obs = SetUpPush(*robot);
  // the palm (tip + 7.5 cm) on the camera's ray to the object's centre (0, 0.02, 0.02)
  for (const auto& a : Through({obs.state[0], obs.state[1], obs.state[2], obs.state[3]},
                               {{obs.state[0], obs.state[1], 0.12, 0}, {0, -0.073, 0.12, 0}, {0, -0.073, 0.03, 0}}))
    obs = robot->Step(a).observation;
  auto* sim = robot->privileged();
  const auto px = sim->ObjectPixels()[0][0];
  // the premise: the camera sees the gripper at the object's pixel
  const auto* world = sim::AsSimWorld(*robot);
  const mjModel* m = world->mj_model();
  const mjData* d = world->mj_data();
  const int cam = world->camera_ids()[0];
  const auto body = [&](const char* name) { return mj_name2id(m, mjOBJ_BODY, name); };
  const double* object = &d->xpos[3 * body("obj0")];
  mjtNum dir[3];
  for (int i = 0; i < 3; ++i) dir[i] = object[i] - d->cam_xpos[3 * cam + i];
  int geom = -1;
  mj_ray(m, d, &d->cam_xpos[3 * cam], dir, nullptr, 1, -1, &geom);
  ASSERT_GE(geom, 0);
  const int seen = m->geom_bodyid[geom];
  ASSERT_TRUE(seen == body("gripper") || seen == body("finger_l") || seen == body("finger_r"))
      << "the test needs the gripper in front of the object; the ray hits body " << seen;
  // the gripper moves away sideways: the object's delta stays with the object
  const auto actions = Through({obs.state[0], obs.state[1], obs.state[2], obs.state[3]}, {{0.15, -0.073, 0.03, 0}});
  auto points = torch::tensor({px[0], px[1]}, torch::kFloat32).reshape({1, 1, 2});
  const auto dist = flow::SplatPoints(points, 48, 64).unsqueeze(0);
  const auto out = SimPredictor(*robot).Predict(Input(*robot, actions, dist));
  const auto mean = flow::ExpectedPosition(out.distributions[0][static_cast<int64_t>(actions.size()) - 1][0][0]);
  EXPECT_NEAR(mean[0].item<double>(), px[0], 0.3);
  EXPECT_NEAR(mean[1].item<double>(), px[1], 0.3);
}

TEST(SimPredictor, MassThatLeavesTheImageIsDropped) {
  sim::SimRobotOptions o = OneObject();
  o.scene.cameras = {{"narrow", {0.0, -0.46, 0.46}, {0.0, 0.02, 0.0}, 8.0}};  // sees ~6 cm around the object
  auto robot = sim::MakeSimRobot(o);
  const auto obs = SetUpPush(*robot);
  const auto actions = PushActions(obs);  // pushes the object ~10 cm along +y, out of this view
  const auto start = robot->privileged()->ObjectPixels()[0][0];
  // half on the object, half on the table
  auto points = torch::tensor({start[0], start[1], 4.0, 44.0}, torch::kFloat32).reshape({1, 2, 2});
  const auto dist = (0.5 * flow::SplatPoints(points, 48, 64).sum(1, true)).unsqueeze(0);  // [1, 1, 1, H, W]
  const auto out = SimPredictor(*robot).Predict(Input(*robot, actions, dist));
  auto truth = sim::MakeSimRobot(o);
  SetUpPush(*truth);
  for (const auto& a : actions) truth->Step(a);
  const auto end = truth->privileged()->ObjectPixels()[0][0];
  ASSERT_TRUE(end[0] < -0.5 || end[0] > 63.5 || end[1] < -0.5 || end[1] > 47.5)
      << "the test needs the object pushed out of the image; it ends at (" << end[0] << ", " << end[1] << ")";
  const auto last = out.distributions[0][static_cast<int64_t>(actions.size()) - 1][0][0];
  auto table = torch::zeros({48, 64});
  table[44][4] = 1.0;
  EXPECT_TRUE(torch::allclose(last, table, 1e-6, 1e-6)) << "only the table's mass should be left, renormalised";
}

TEST(SimPredictor, LeavesTheLiveRobotUntouchedAndDoesNotDependOnTheWorkers) {
  auto robot = sim::MakeSimRobot(OneObject());
  const auto obs = SetUpPush(*robot);
  const auto* world = sim::AsSimWorld(*robot);
  ASSERT_NE(world, nullptr);
  const mjModel* m = world->mj_model();
  const mjData* d = world->mj_data();
  const std::vector<double> qpos(d->qpos, d->qpos + m->nq), qvel(d->qvel, d->qvel + m->nv);
  // 5 samples, each a different push (scaled actions)
  const auto actions = PushActions(obs);
  auto in = Input(*robot, actions, flow::SplatPoints(torch::tensor({{{20.0f, 30.0f}}}), 48, 64)
                                       .unsqueeze(0)
                                       .expand({5, 2, 1, 48, 64})
                                       .contiguous(),
                  5);
  in.actions = in.actions * torch::linspace(0.6, 1.0, 5).reshape({5, 1, 1});
  const auto one = SimPredictor(*robot, {1}).Predict(in);
  const auto two = SimPredictor(*robot, {2}).Predict(in);
  EXPECT_TRUE(torch::equal(one.distributions, two.distributions));
  EXPECT_TRUE(torch::equal(one.states, two.states));
  EXPECT_FALSE(torch::equal(one.states[0], one.states[4])) << "the samples should differ";
  EXPECT_EQ(std::memcmp(qpos.data(), d->qpos, sizeof(double) * m->nq), 0) << "qpos changed";
  EXPECT_EQ(std::memcmp(qvel.data(), d->qvel, sizeof(double) * m->nv), 0) << "qvel changed";
  EXPECT_EQ(robot->Observe().state, obs.state);
}

TEST(SimPredictor, NeedsTheSimulatedRobot) {
  class NotSim : public robot::Robot {
   public:
    robot::Observation Reset(std::uint64_t) override { return {}; }
    robot::Observation Observe() override { return {}; }
    robot::StepResult Step(const robot::Action&) override { return {}; }
    const robot::Workspace& workspace() const override { return ws_; }
    std::vector<std::string> camera_names() const override { return {"front"}; }
    int image_height() const override { return 48; }
    int image_width() const override { return 64; }
    std::string name() const override { return "sawyer"; }

   private:
    robot::Workspace ws_;
  } sawyer;
  try {
    SimPredictor model(sawyer);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "--predictor sim needs the simulated robot, but the robot is 'sawyer'; use a learned "
                           "predictor run folder with --robot sawyer");
  }
}

}  // namespace
}  // namespace vmpc::deploy
