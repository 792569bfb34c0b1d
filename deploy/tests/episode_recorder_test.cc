#include "vmpc/deploy/episode_recorder.h"

#include <torch/torch.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "vmpc/core/fs.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::deploy {
namespace {

TEST(EpisodeRecorder, WritesTheStepsTableAndTheResult) {
  vmpc::testing::TempDir dir;
  const std::string out = dir.path() + "/ep";
  task::Task task;
  task.cameras.push_back({"front", viz::Image(48, 64), {{50, 20}}, viz::Image(48, 64), {{10, 20}}});
  EpisodeOptions o;
  o.write_frames = false;
  EpisodeRecorder rec(out, task, o, /*with_truth=*/true);
  robot::Observation obs;
  obs.cameras = {{"front", viz::Image(48, 64), {}, 0}};
  Estimates e;
  e.points = {{{10, 20}}};
  e.goals = torch::tensor({50.0, 20.0}).view({1, 1, 2});
  e.weights = torch::ones({1, 1});
  e.labels = {"est0"};
  e.roles = {EstimateRole::kDirect};
  EXPECT_DOUBLE_EQ(EstimatedDistance(e, 0), 40.0);
  EXPECT_FALSE(rec.WantsPreview()) << "no frames, no previews";
  rec.Begin(obs, e);
  StepTiming replan;
  replan.replanned = true;
  replan.best_cost = 12.5;
  replan.expected_px = 41;
  replan.promised_next_px = 38.5;
  replan.promised_end_px = 20.25;
  replan.plan_s = 1.25;
  rec.Step(0, obs, e, {0.01, -0.02, 0, 0.1}, replan, 40.0);
  rec.Step(1, obs, e, {0, 0, 0, 0}, StepTiming{}, std::nullopt);
  EpisodeResult r;
  r.steps = 2;
  r.end = EpisodeEnd::kRobotStopped;
  r.robot_status = robot::StepStatus::kIkFailed;
  r.final_px = {40};
  rec.Finish(obs, e, r);
  EXPECT_EQ(ReadTextFile(out + "/steps.csv"),
            "step,dx,dy,dz,dyaw,replanned,best_cost,expected_px,promised_next_px,promised_end_px,plan_s,estimate_s,"
            "predict_s,cost_s,est_dist_px,front_est0_x,front_est0_y,front_est0_lambda,true_px\n"
            "0,0.01000,-0.02000,0.00000,0.10000,1,12.500,41.000,38.500,20.250,1.2500,0.0000,0.0000,0.0000,40.000,"
            "10.000,20.000,1.0000,40.000\n"
            "1,0.00000,0.00000,0.00000,0.00000,0,,,,,0.0000,0.0000,0.0000,0.0000,40.000,10.000,20.000,1.0000,\n");
  EXPECT_NE(ReadTextFile(out + "/result.json").find("\"end\": \"ik_failed\""), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out + "/i0_front.png"));
  EXPECT_TRUE(std::filesystem::exists(out + "/task.toml"));
  EXPECT_FALSE(std::filesystem::exists(out + "/frames"));
  EXPECT_FALSE(std::filesystem::exists(out + "/episode.mp4"));
}

}  // namespace
}  // namespace vmpc::deploy
