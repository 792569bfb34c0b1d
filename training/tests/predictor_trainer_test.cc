#include "vmpc/training/predictor_trainer.h"

#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>

#include "vmpc/dataset/io.h"
#include "vmpc/dataset/synth.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/temp_dir.h"
#include "vmpc/viz/image.h"

namespace vmpc::training {
namespace {

// Synthetic squares at 24×32: the gripper square moves ~2 px per step by the action.
void WriteSquares(const std::string& dir, int n) {
  dataset::SynthOptions s;
  s.image_height = 24;
  s.image_width = 32;
  s.square_size_px = 5;
  s.pixels_per_meter = 80;
  s.num_objects = 1;
  s.workspace_x = 0.15;
  s.workspace_y = 0.1;
  for (int i = 0; i < n; ++i)
    dataset::WriteTrajectory(dir + "/" + dataset::TrajectoryFileName(i), dataset::SynthTrajectory(s, i));
}

// The same squares with no objects recorded (obj_pixels absent).
void WriteSquaresWithoutObjects(const std::string& dir, int n) {
  dataset::SynthOptions s;
  s.image_height = 24;
  s.image_width = 32;
  s.num_objects = 0;
  for (int i = 0; i < n; ++i)
    dataset::WriteTrajectory(dir + "/" + dataset::TrajectoryFileName(i), dataset::SynthTrajectory(s, i));
}

predictor::VideoPredictorOptions TinyModel() {
  return predictor::VideoPredictorOptions(1, 24, 32).encoder_widths({8, 16, 16}).decoder_widths({16, 8}).num_flows(1).nz(0);
}

/// A training loop into `dir` that only checkpoints at its end and evaluates never (short runs).
TrainLoopOptions QuietLoop(const std::string& dir, std::int64_t steps) {
  TrainLoopOptions lo;
  lo.out_dir = dir;
  lo.steps = steps;
  lo.eval_every = 1000;
  lo.checkpoint_every = 1000;
  lo.show_progress = false;
  return lo;
}

// A short training run on the synthetic squares beats copy-last on the
// validation L1: 500 Adam steps at 2e-3, batch 8, horizon 4; the margin is asserted.
TEST(PredictorTrainer, ShortRunBeatsCopyLast) {
  vmpc::testing::TempDir data, run;
  WriteSquares(data.path(), 24);
  PredictorTrainOptions o;
  o.horizon = 4;
  o.batch_size = 8;
  o.learning_rate = 2e-3;
  o.schedule_k = 0;
  o.loader_threads = 0;
  o.val_batches = 2;
  o.strip_samples = 1;
  o.validation_fraction = 0.25;
  PredictorTask task(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU);
  const auto before = task.ValidationL1();
  RunTraining(task, QuietLoop(run.path(), 500));
  const auto after = task.ValidationL1();
  EXPECT_LT(after.first, after.second * 0.85) << "model " << after.first << " vs copy-last " << after.second
                                             << " (before training: " << before.first << ")";
  EXPECT_TRUE(std::filesystem::exists(run.path() + "/model.pt"));
  EXPECT_TRUE(std::filesystem::exists(run.path() + "/strip.png"));
  EXPECT_TRUE(std::filesystem::exists(run.path() + "/validation.mp4"));
  auto loaded = predictor::LearnedPredictor::Load(run.path(), torch::kCPU);
  EXPECT_EQ(loaded->image_height(), 24);
}

/// Horizon 3, batch 4, one validation batch, one strip sample, in the caller's thread.
PredictorTrainOptions TinyRun() {
  PredictorTrainOptions o;
  o.horizon = 3;
  o.batch_size = 4;
  o.loader_threads = 0;
  o.val_batches = 1;
  o.strip_samples = 1;
  o.validation_fraction = 0.25;
  return o;
}

/// One evaluation of an untrained TinyModel() on 12 squares trajectories,
/// half of them for validation.
Metrics EvaluateUntrained(PredictorTrainOptions o, const std::string& run_dir) {
  vmpc::testing::TempDir data;
  WriteSquares(data.path(), 12);
  o.validation_fraction = 0.5;
  PredictorTask task(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU);
  torch::NoGradGuard g;
  return task.Evaluate(0, run_dir);
}

// The strips hold strip_sequences sequences, each the truth and
// strip_samples samples: 2 + horizon frames a row.
TEST(PredictorTrainer, StripsShowTheChosenSequences) {
  vmpc::testing::TempDir run;
  PredictorTrainOptions o = TinyRun();
  o.strip_samples = 2;
  o.strip_sequences = 3;
  EvaluateUntrained(o, run.path());
  viz::Image tile;
  tile.height = 24;
  tile.width = 32;
  tile.rgb.assign(24 * 32 * 3, 0);
  viz::TileOptions to;
  to.scale = 2;
  const viz::Image want = viz::Tile(std::vector<std::vector<viz::Image>>(3 * (1 + 2), std::vector<viz::Image>(2 + 3, tile)), to);
  const viz::Image got = viz::ReadImage(run.path() + "/strip.png");
  EXPECT_EQ(got.height, want.height);
  EXPECT_EQ(got.width, want.width);
}

// Simulated or synthetic data carry the objects' true pixels: a delta at each
// object's centre is moved with the frames and scored against the objects
// standing still, over the objects that moved more than 1 px (so standing
// still costs more than 1 px: the expected distance of a bilinear delta is at
// least the distance of its centre).
TEST(PredictorTrainer, ScoresTheMovedObjectDistributionsAgainstStandingStill) {
  vmpc::testing::TempDir run;
  PredictorTrainOptions o = TinyRun();
  o.batch_size = 16;
  const Metrics m = EvaluateUntrained(o, run.path());
  std::map<std::string, double> by_name(m.begin(), m.end());
  for (const char* t : {"t01", "t02", "t03"}) {
    const std::string suffix = t;
    ASSERT_TRUE(by_name.count("moved_objects_" + suffix)) << suffix;
    EXPECT_GT(by_name["moved_objects_" + suffix], 0) << suffix;
    EXPECT_GT(by_name["stay_put_obj_dist_" + suffix], 1.0) << suffix;
    EXPECT_GE(by_name["obj_dist_" + suffix], 0.0) << suffix;
  }
  EXPECT_FALSE(by_name.count("moved_objects_t04"));  // horizon 3: 1, 2 and the last step
  // the objects at rest, apart: counted, and an untrained model drags them less than a pixel at step 1
  ASSERT_TRUE(by_name.count("still_objects_t01"));
  EXPECT_GT(by_name["still_objects_t01"], 0);
  EXPECT_GE(by_name["still_obj_dist_t01"], 0.0);
  EXPECT_LT(by_name["still_obj_dist_t01"], 1.0);
  // a bilinear delta's spread (at most √2 / 2) plus the at most 1 px an object at rest may have moved
  EXPECT_LE(by_name["still_stay_put_obj_dist_t01"], 0.5 * std::sqrt(2.0) + 1.0);
  EXPECT_GE(by_name["still_dragged_share_t01"], 0.0);
  EXPECT_LE(by_name["still_dragged_share_t01"], 1.0);
  EXPECT_TRUE(by_name.count("train_still_obj_dist_t03"));
  // the same figures on as many training windows (other trajectories: other values)
  for (const char* t : {"t01", "t02", "t03"}) {
    const std::string suffix = t;
    ASSERT_TRUE(by_name.count("train_moved_objects_" + suffix)) << suffix;
    EXPECT_GT(by_name["train_moved_objects_" + suffix], 0) << suffix;
    EXPECT_GT(by_name["train_stay_put_obj_dist_" + suffix], 1.0) << suffix;
    EXPECT_GE(by_name["train_obj_dist_" + suffix], 0.0) << suffix;
    EXPECT_NE(by_name["train_stay_put_obj_dist_" + suffix], by_name["stay_put_obj_dist_" + suffix]) << suffix;
  }
}

// A task grown from a trained run predicts what that run predicts (its
// weights widened, its normalisation adopted) before its first step.
TEST(PredictorTrainer, GrowsFromATrainedRunWithoutChangingItsPredictions) {
  vmpc::testing::TempDir data, from;
  WriteSquares(data.path(), 12);
  PredictorTrainOptions o = TinyRun();
  o.validation_fraction = 0.5;
  {
    PredictorTask small(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU);
    RunTraining(small, QuietLoop(from.path(), 20));
  }
  const auto trained = predictor::LearnedPredictor::Load(from.path(), torch::kCPU);
  auto wide = TinyModel().encoder_widths({16, 32, 32}).decoder_widths({24, 8});
  PredictorTask grown(wide, o, {{data.path(), 1.0}}, torch::kCPU);
  PredictorTask fresh(wide, o, {{data.path(), 1.0}}, torch::kCPU);
  grown.GrowFrom(from.path());
  PredictorTask reference(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU);
  reference.GrowFrom(from.path());  // the same widths: the trained network itself
  const auto [grown_l1, copy_l1] = grown.ValidationL1();
  const auto [trained_l1, copy_l1b] = reference.ValidationL1();
  EXPECT_NEAR(grown_l1, trained_l1, 1e-6);
  EXPECT_GT(std::abs(fresh.ValidationL1().first - trained_l1), 1e-4) << "an untrained network predicts otherwise";
  EXPECT_EQ(grown.info().stats.action_mean, trained->info().stats.action_mean);
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { grown.GrowFrom(data.path()); }),
            data.path() + " is not a predictor run folder (needs model.pt and predictor.toml; train one with `vmpc "
                          "train-predictor`)");
}

// A run resumed on more data keeps the normalisation it was trained with.
TEST(PredictorTrainer, AResumedRunKeepsItsNormalisation) {
  vmpc::testing::TempDir data, more, run;
  WriteSquares(data.path(), 12);
  WriteSquares(more.path(), 24);
  PredictorTrainOptions o = TinyRun();
  PredictorTask first(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU);
  RunTraining(first, QuietLoop(run.path(), 2));
  PredictorTask resumed(TinyModel(), o, {{data.path(), 1.0}, {more.path(), 1.0}}, torch::kCPU);
  ASSERT_NE(resumed.info().stats.state_mean, first.info().stats.state_mean) << "the data must move the statistics";
  auto lo = QuietLoop(run.path(), 3);
  lo.resume = true;
  RunTraining(resumed, lo);
  EXPECT_EQ(resumed.info().stats.state_mean, first.info().stats.state_mean);
  EXPECT_EQ(resumed.info().stats.action_std, first.info().stats.action_std);
  const auto saved = predictor::LearnedPredictor::Load(run.path(), torch::kCPU);
  EXPECT_EQ(saved->info().stats.state_mean, first.info().stats.state_mean);
}

// The adversarial term: a discriminator trains alongside, its weights and
// optimiser are in the checkpoint, and a resumed run continues the same curve.
TEST(PredictorTrainer, GanTermResumesExactly) {
  vmpc::testing::TempDir data, straight, split;
  WriteSquares(data.path(), 12);
  PredictorTrainOptions o = TinyRun();
  o.gan_weight = 0.1;
  o.discriminator_widths = {4, 8};
  auto model = TinyModel().nz(2).prior("learned");
  PredictorTask a(model, o, {{data.path(), 1.0}}, torch::kCPU);
  ASSERT_EQ(a.extra_modules().size(), 1u);
  RunTraining(a, QuietLoop(straight.path(), 6));
  {
    PredictorTask b(model, o, {{data.path(), 1.0}}, torch::kCPU);
    RunTraining(b, QuietLoop(split.path(), 3));
  }
  PredictorTask c(model, o, {{data.path(), 1.0}}, torch::kCPU);
  auto resume = QuietLoop(split.path(), 6);
  resume.resume = true;
  RunTraining(c, resume);
  // the same weights, discriminator included, as the straight run
  auto pc = c.net()->named_parameters();
  for (const auto& p : a.net()->named_parameters())
    EXPECT_TRUE(torch::allclose(p.value(), pc[p.key()], 1e-6, 1e-6)) << p.key();
  auto da = a.extra_modules()[0].second->named_parameters(), dc = c.extra_modules()[0].second->named_parameters();
  for (const auto& p : da) EXPECT_TRUE(torch::allclose(p.value(), dc[p.key()], 1e-6, 1e-6)) << "discriminator " << p.key();
  std::ifstream metrics(split.path() + "/metrics.csv");
  const std::string text((std::istreambuf_iterator<char>(metrics)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find(",train,gan_d,"), std::string::npos) << "the discriminator's loss is logged";
  EXPECT_NE(text.find(",train,gan_g,"), std::string::npos);
}

// Step decay of the rate: set from the step at every training step, so a run
// resumed from a checkpoint written at the old rate (Adam's saved state holds
// it) continues the configured schedule; misconfigured schedules are refused.
TEST(PredictorTrainer, TheLearningRateFollowsItsStepDecayAcrossAResume) {
  vmpc::testing::TempDir data, run;
  WriteSquares(data.path(), 8);
  PredictorTrainOptions o = TinyRun();
  o.learning_rate = 1e-3;
  TrainLoopOptions lo = QuietLoop(run.path(), 2);
  {
    PredictorTask a(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU);
    RunTraining(a, lo);  // constant 1e-3, checkpointed at step 2
  }
  o.lr_decay_steps = {2, 3};
  o.lr_decay_factor = 0.1;
  PredictorTask b(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU);
  lo.steps = 4;
  lo.resume = true;
  RunTraining(b, lo);
  auto rate = [&] { return static_cast<torch::optim::AdamOptions&>(b.optimizer().param_groups()[0].options()).lr(); };
  EXPECT_NEAR(rate(), 1e-5, 1e-12);  // step 3: decayed twice
  auto logged = [](const Metrics& m) {
    for (const auto& [name, value] : m)
      if (name == "learning_rate") return value;
    return -1.0;
  };
  EXPECT_NEAR(logged(b.TrainStep(2)), 1e-4, 1e-12);
  EXPECT_NEAR(rate(), 1e-4, 1e-12);
  EXPECT_NEAR(logged(b.TrainStep(1)), 1e-3, 1e-12);

  o.lr_decay_steps = {0};
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { PredictorTask(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU); }),
            "train.lr_decay_steps must be increasing steps > 0, got 0 at position 0");
  o.lr_decay_steps = {5};
  o.lr_decay_factor = 0;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { PredictorTask(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU); }),
            "train.lr_decay_factor must be in (0, 1], got 0");
}

// Window picking for object_motion: the windows whose objects move furthest
// after the last context frame first (share · keep of them, only those that
// move more than 1 px), then the rest in order; motion within the context
// does not count.
TEST(PredictorTrainer, PicksTheWindowsWhereObjectsMove) {
  // 5 windows of 6 frames, 2 cameras, 1 object
  auto p = torch::full({5, 6, 2, 1, 2}, 8.0f);
  p[3].narrow(0, 2, 4).select(1, 0).fill_(13.0f);   // window 3: 7 px after frame 1, camera 0
  p[1].narrow(0, 4, 2).select(1, 1).fill_(10.0f);   // window 1: 2.8 px, camera 1
  p[2].narrow(0, 1, 5).fill_(30.0f);                // window 2: moves in the context only
  p[4].narrow(0, 3, 3).select(0, 1).fill_(8.5f);    // window 4: 0.7 px, too little
  using V = std::vector<int64_t>;
  EXPECT_EQ(PickTrainingWindows(p, 2, 0.5, 2), (V{0, 3}));
  EXPECT_EQ(PickTrainingWindows(p, 2, 1.0, 2), (V{1, 3}));
  EXPECT_EQ(PickTrainingWindows(p, 4, 1.0, 2), (V{0, 1, 2, 3}));  // only two move: the others in order
  EXPECT_EQ(PickTrainingWindows(p, 3, 0.0, 2), (V{0, 1, 2}));
  EXPECT_EQ(PickTrainingWindows(p, 5, 0.5, 2), (V{0, 1, 2, 3, 4}));
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { PickTrainingWindows(p, 6, 0.5, 2); }),
            "PickTrainingWindows: keep must be in [1, 5], got 6");
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { PickTrainingWindows(p.select(4, 0), 2, 0.5, 2); }),
            "PickTrainingWindows: obj_pixels must be [B, L > context, V, N, 2], got [5, 6, 2, 1]");
}

// object_motion trains a step on data with objects; the bad values and data
// without objects are refused, naming the key.
TEST(PredictorTrainer, ObjectMotionWindowsNeedObjects) {
  vmpc::testing::TempDir data, plain;
  WriteSquares(data.path(), 12);
  WriteSquaresWithoutObjects(plain.path(), 12);
  PredictorTrainOptions o = TinyRun();
  o.window_sampling = "object_motion";
  PredictorTask task(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU);
  const Metrics m = task.TrainStep(0);
  std::map<std::string, double> by_name(m.begin(), m.end());
  EXPECT_GT(by_name.at("l1"), 0.0);
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { PredictorTask(TinyModel(), o, {{plain.path(), 1.0}}, torch::kCPU); }),
            "train.window_sampling = object_motion needs obj_pixels in the data (simulated datasets record them); these "
            "trajectories have none: use window_sampling = \"uniform\"");
  o.window_sampling = "moving";
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { PredictorTask(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU); }),
            "train.window_sampling 'moving' is not a window sampling; valid values are: uniform, object_motion");
  o.window_sampling = "object_motion";
  o.object_motion_share = -0.5;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { PredictorTask(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU); }),
            "train.object_motion_share must be in [0, 1], got -0.5");
}

// train.object_weight: the term's gradient reaches the weights (one step from
// the same initial weights and batch ends elsewhere than without it), training
// on it brings the designated pixels closer to the objects, and it needs
// objects in the data.
TEST(PredictorTrainer, TheObjectTermTrainsTheDesignatedPixelsToFollowTheObjects) {
  vmpc::testing::TempDir data, plain;
  WriteSquares(data.path(), 16);
  auto task_with = [&](double weight) {
    PredictorTrainOptions o = TinyRun();
    o.batch_size = 8;
    o.learning_rate = 3e-3;
    o.schedule_k = 0;
    o.object_weight = weight;
    return std::make_unique<PredictorTask>(TinyModel(), o, std::vector<DataSource>{{data.path(), 1.0}}, torch::kCPU);
  };
  auto flat = [](PredictorTask& t) {
    std::vector<torch::Tensor> p;
    for (const auto& q : t.net()->parameters()) p.push_back(q.detach().flatten());
    return torch::cat(p);
  };
  auto plain_task = task_with(0), with = task_with(1.0);
  ASSERT_TRUE(flat(*plain_task).equal(flat(*with)));  // the same initial weights
  std::map<std::string, double> m0, m1;
  for (const auto& [k, v] : plain_task->TrainStep(0)) m0[k] = v;
  for (const auto& [k, v] : with->TrainStep(0)) m1[k] = v;
  EXPECT_EQ(m0.count("obj_dist"), 0u);
  ASSERT_EQ(m1.count("obj_dist"), 1u);
  EXPECT_NEAR(m1["l1"], m0["l1"], 1e-6);                     // the same batch
  EXPECT_NEAR(m1["loss"], m0["loss"] + m1["obj_dist"], 1e-4);  // weight 1
  EXPECT_GT((flat(*plain_task) - flat(*with)).abs().max().item<double>(), 1e-6);
  // 40 steps on the term: the designated pixels end closer to the objects
  double first = m1["obj_dist"], last = 0, sum_first = 0, sum_last = 0;
  for (int step = 1; step <= 40; ++step) {
    std::map<std::string, double> m;
    for (const auto& [k, v] : with->TrainStep(step)) m[k] = v;
    last = m["obj_dist"];
    if (step <= 10) sum_first += last;
    if (step > 30) sum_last += last;
  }
  EXPECT_LT(sum_last, sum_first) << "obj_dist at step 0: " << first << ", at 40: " << last;

  WriteSquaresWithoutObjects(plain.path(), 12);
  PredictorTrainOptions o = TinyRun();
  o.object_weight = 0.1;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { PredictorTask(TinyModel(), o, {{plain.path(), 1.0}}, torch::kCPU); }),
            "train.object_weight > 0 needs obj_pixels in the data (simulated datasets record them); these trajectories "
            "have none: set train.object_weight = 0");
  o.object_weight = -1;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { PredictorTask(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU); }),
            "train.object_weight must be >= 0, got -1");
  o.object_weight = 0.1;
  o.object_pairs = "moved";
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { PredictorTask(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU); }),
            "train.object_pairs 'moved' is not a way to average the object term; valid values are: all, balanced");
  o.object_pairs = "all";
  o.object_weight = 0;
  o.max_grad_norm = -2;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { PredictorTask(TinyModel(), o, {{data.path(), 1.0}}, torch::kCPU); }),
            "train.max_grad_norm must be >= 0 (0 = no clipping), got -2");
}

// The config's keys, once: every field written and read back equal, an
// unknown key named.
TEST(PredictorTrainer, TheOptionsRoundTripThroughTheirFieldList) {
  PredictorTrainOptions o;
  o.horizon = 9;
  o.learning_rate = 1.0 / 3.0;
  o.seed = 7;
  o.window_sampling = "object_motion";
  o.object_weight = 0.005;
  o.object_pairs = "balanced";
  o.lr_decay_steps = {100, 250};
  o.lr_decay_factor = 0.25;
  o.discriminator_widths = {4, 8};
  const std::string toml = FieldsToml(o);
  auto cfg = ConfigReader::FromString(toml, "train.toml");
  PredictorTrainOptions back;
  ReadFields(cfg, back);
  EXPECT_NO_THROW(cfg.CheckAllUsed());
  EXPECT_EQ(FieldsToml(back), toml);
  EXPECT_EQ(back.learning_rate, o.learning_rate);
  EXPECT_EQ(back.lr_decay_steps, o.lr_decay_steps);
  EXPECT_NE(FieldsToml(PredictorTrainOptions()), toml);
  auto unknown = ConfigReader::FromString("[train]\nhorizon = 4\nhorizn = 5\n", "train.toml");
  ReadFields(unknown, back);
  EXPECT_NE(vmpc::testing::ErrorOf([&] { unknown.CheckAllUsed(); }).find("train.toml: unknown key 'train.horizn'"),
            std::string::npos);
}

}  // namespace
}  // namespace vmpc::training
