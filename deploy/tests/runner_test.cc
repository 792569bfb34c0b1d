#include "vmpc/deploy/runner.h"

#include <torch/torch.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "test_doubles.h"
#include "vmpc/core/fs.h"
#include "vmpc/predictor/ensemble_predictor.h"
#include "vmpc/predictor/learned_predictor.h"
#include "vmpc/registration/learned_registration.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/field_list.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::deploy {
namespace {

using vmpc::testing::ErrorOf;
using vmpc::testing::TempDir;

// Every key of the deploy config ([deploy], [cem], [cost], [tracker],
// [registration], [sim_predictor]) through the one field list; a value of the wrong type is
// rejected with the key named.
TEST(Runner, TheOptionsRoundTripThroughTheirFieldList) {
  RunnerOptions o;
  o.episode.steps = 33;
  o.episode.success_px = 4.5;
  o.episode.seed = 12;
  o.episode.cem.samples = {60, 30};
  o.episode.cem.initial_std = {0.01, 0.02, 0.03, 0.04};
  o.episode.cem.full_covariance = true;
  o.episode.cost.batch = 50;
  o.tracker.upscale = 3;
  o.registration.epsilon = 0.25;
  o.device = "cuda:1";
  o.sim_predictor_workers = 3;
  vmpc::testing::ExpectFieldListRoundTrip(o, "cem.full_covariance", "cem.sampels");
  RunnerOptions back;
  auto wrong = ConfigReader::FromString("[tracker]\nupscale = \"two\"\n", "deploy.toml");
  EXPECT_NE(ErrorOf([&] { ReadFields(wrong, back); }).find("tracker.upscale"), std::string::npos);
}

TEST(Runner, RefusesModelsThatDoNotFitTheRobot) {
  auto robot = testing::SimRobotAwayFromTheObject();
  ModelSpec m{"predictor run runs/p", {"front"}, 48, 64, true};
  EXPECT_EQ(ErrorOf([&] { CheckModelMatchesRobot(m, *robot); }),
            "predictor run runs/p was trained on cameras [front] but the robot has [front, side]; train on data from "
            "this robot's cameras");
  m.cameras = {"front", "side"};
  m.image_height = 96;
  EXPECT_EQ(ErrorOf([&] { CheckModelMatchesRobot(m, *robot); }),
            "predictor run runs/p was trained on 96x64 images but the robot gives 48x64");
  m.image_height = 48;
  const robot::Workspace ws;
  for (int k = 0; k < 4; ++k) {
    m.action_low[k] = ws.action_low[k];
    m.action_high[k] = ws.action_high[k];
  }
  EXPECT_NO_THROW(CheckModelMatchesRobot(m, *robot));
  m.action_high[0] = 0.05;
  EXPECT_EQ(ErrorOf([&] { CheckModelMatchesRobot(m, *robot); }),
            "predictor run runs/p was trained with dx in [-0.07, 0.05] but the robot's action space has [-0.07, "
            "0.07]; use the workspace the data were collected with");
  EXPECT_EQ(ErrorOf([] { ParseCost("sift"); }),
            "--cost 'sift' is not a cost; valid costs are: registration, propagation, tracker, oracle, do-nothing");

  TempDir dir;
  testing::SaveTinyModels(dir.path(), {"front"});
  EXPECT_NE(ErrorOf([&] { LoadModels(dir.path() + "/pred", "", torch::kCPU, *robot); })
                .find("was trained on cameras [front] but the robot has [front, side]"),
            std::string::npos);
  testing::SaveTinyModels(dir.path());
  EXPECT_NO_THROW(LoadModels(dir.path() + "/pred", dir.path() + "/reg", torch::kCPU, *robot));
}

// --predictor A,B: the ensemble of the two run folders, each checked against the robot.
TEST(Runner, LoadsSeveralPredictorRunsAsTheirEnsemble) {
  auto robot = testing::SimRobotAwayFromTheObject();
  EXPECT_EQ(PredictorRunDirs("runs/a"), (std::vector<std::string>{"runs/a"}));
  EXPECT_EQ(PredictorRunDirs("runs/a,models/b"), (std::vector<std::string>{"runs/a", "models/b"}));
  EXPECT_EQ(ErrorOf([] { PredictorRunDirs("runs/a,"); }),
            "--predictor 'runs/a,': an empty run folder in the list; give one folder, or several separated by commas "
            "(an ensemble)");
  TempDir dir;
  testing::SaveTinyModels(dir.path());
  const std::string pred = dir.path() + "/pred";
  const Models one = LoadModels(pred, "", torch::kCPU, *robot);
  EXPECT_EQ(dynamic_cast<predictor::EnsemblePredictor*>(one.predictor.get()), nullptr);
  const Models two = LoadModels(pred + "," + pred, "", torch::kCPU, *robot);
  const auto* ensemble = dynamic_cast<predictor::EnsemblePredictor*>(two.predictor.get());
  ASSERT_NE(ensemble, nullptr);
  EXPECT_EQ(ensemble->size(), 2);
  TempDir other;
  testing::SaveTinyModels(other.path(), {"front"});
  EXPECT_NE(ErrorOf([&] { LoadModels(pred + "," + other.path() + "/pred", "", torch::kCPU, *robot); })
                .find("predictor run " + other.path() + "/pred was trained on cameras [front]"),
            std::string::npos);
}

// One row per cost, each name parsed back to its cost; what each needs.
TEST(Runner, EveryCostHasOneRow) {
  std::vector<std::string> names;
  for (const CostInfo& c : Costs()) {
    EXPECT_EQ(ParseCost(c.name), c.cost);
    EXPECT_EQ(&InfoOf(c.cost), &c);
    names.push_back(c.name);
  }
  EXPECT_EQ(names, CostNames());
  EXPECT_EQ(names, (std::vector<std::string>{"registration", "propagation", "tracker", "oracle", "do-nothing"}));
  EXPECT_TRUE(InfoOf(Cost::kRegistration).needs_registration);
  EXPECT_FALSE(InfoOf(Cost::kPropagation).needs_registration);
  EXPECT_TRUE(InfoOf(Cost::kOracle).needs_truth);
  EXPECT_TRUE(InfoOf(Cost::kDoNothing).needs_truth);
  EXPECT_FALSE(InfoOf(Cost::kDoNothing).plans);
  EXPECT_TRUE(InfoOf(Cost::kTracker).needs_tracker);
  EXPECT_EQ(ParseCosts({"oracle", "tracker"}), (std::vector<Cost>{Cost::kOracle, Cost::kTracker}));
  EXPECT_EQ(ErrorOf([] { ParseCosts({"oracle", "Oracle"}); }),
            "--cost 'Oracle' is not a cost; valid costs are: registration, propagation, tracker, oracle, do-nothing");
}

// The whole path with learned (untrained, tiny) models on a generated task:
// every cost runs, writes its folder and reports the true distance.
TEST(Runner, RunsEveryCostOnASimulatedTask) {
  TempDir dir;
  testing::SaveTinyModels(dir.path());
  auto robot = testing::SimRobotAwayFromTheObject();
  const Models models = LoadModels(dir.path() + "/pred", dir.path() + "/reg", torch::kCPU, *robot);
  const task::Task task = task::GenerateSimTask(*robot, 2, task::TaskSetByName("short", 5));
  RunnerOptions o;
  o.episode.steps = 4;
  o.episode.success_px = 5;  // the task's set was made for it: it starts >= 10 px from the goal
  o.episode.cem.samples = {20, 20};
  o.episode.cem.elite_fraction = 0.1;
  o.episode.plan_previews = 1;
  for (const CostInfo& info : Costs()) {
    const std::string cost = info.name;
    const std::string out = dir.path() + "/" + cost;
    const EpisodeResult r = RunTaskEpisode(*robot, models, info.cost, task, o, out);
    EXPECT_EQ(r.steps, 4) << cost;
    EXPECT_EQ(r.replans, cost == "do-nothing" ? 0 : 2) << cost;
    EXPECT_TRUE(r.final_px_true);
    EXPECT_NEAR(r.start_cm, 100 * task.sim.distance(), 1e-9);
    EXPECT_GE(r.final_cm, 0);
    EXPECT_TRUE(std::filesystem::exists(out + "/result.json")) << cost;
    EXPECT_NE(ReadTextFile(out + "/steps.csv").find(cost == "registration" ? "front_goal0_x" : "front_est0_x"),
              std::string::npos);
    if (cost == "do-nothing") {
      // zero actions: the object stays where it started, at least twice the threshold away
      EXPECT_NEAR(r.final_cm, r.start_cm, 0.5);
      EXPECT_GE(r.final_px[0], 10 - 0.5);
      EXPECT_FALSE(r.success);
      EXPECT_NE(ReadTextFile(out + "/steps.csv").find("\n3,0.00000,0.00000,0.00000,0.00000,0,"), std::string::npos);
    }
  }
  const Models no_reg{models.predictor, nullptr};
  EXPECT_EQ(ErrorOf([&] { RunTaskEpisode(*robot, no_reg, Cost::kRegistration, task, o, dir.path() + "/x"); }),
            "--cost registration needs a registration model: pass --registration runs/NAME (train one with `vmpc "
            "train-registration`)");
  // in simulation success comes from the true object position only: a task without its scene is refused
  task::Task no_scene = task;
  no_scene.sim = {};
  EXPECT_EQ(ErrorOf([&] { RunTaskEpisode(*robot, models, Cost::kRegistration, no_scene, o, dir.path() + "/y"); }),
            "the task has no [sim] table (the scene it was made in): a simulated robot could neither rebuild the "
            "scene nor judge success from the true object position; make the task with `vmpc make-task --robot "
            "sim`, or use --task-seed");
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/y"));
}

}  // namespace
}  // namespace vmpc::deploy
