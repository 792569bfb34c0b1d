#include "vmpc/training/registration_trainer.h"

#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "vmpc/dataset/io.h"
#include "vmpc/dataset/synth.h"
#include "vmpc/flow/warp.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::training {
namespace {

dataset::SynthOptions Squares() {
  dataset::SynthOptions s;  // one textured-background scene, the gripper square translating
  s.image_height = 24;
  s.image_width = 32;
  s.square_size_px = 8;
  s.pixels_per_meter = 50;  // ~1.75 px per step
  s.num_objects = 0;
  s.workspace_x = 0.2;
  s.workspace_y = 0.12;
  return s;
}

struct Tracking {
  double err = 0, zero = 0;  // mean px
  int n = 0;
};

/// Registers the square's centre from frame f + h back to f on unseen
/// trajectories: the net's error against the zero flow's.
Tracking TrackSquare(RegistrationTask& task, const dataset::SynthOptions& s, int h) {
  const double cx = (32 - 1) / 2.0, cy = (24 - 1) / 2.0;  // the square's centre in pixels, from the gripper state
  torch::NoGradGuard g;
  task.net()->eval();
  Tracking r;
  for (int i = 100; i < 110; ++i) {
    const auto t = dataset::SynthTrajectory(s, i);
    for (int f = 0; f + h < t.num_frames; f += 3) {
      const double x0 = cx + t.states[f * 5] * 50, y0 = cy + t.states[f * 5 + 1] * 50;
      const double x1 = cx + t.states[(f + h) * 5] * 50, y1 = cy + t.states[(f + h) * 5 + 1] * 50;
      if (std::hypot(x1 - x0, y1 - y0) < 1.0) continue;
      auto img = [&](int k) {
        return torch::from_blob(const_cast<uint8_t*>(&t.images[static_cast<size_t>(k) * 24 * 32 * 3]), {24, 32, 3}, torch::kUInt8)
            .permute({2, 0, 1}).to(torch::kFloat32).div(255).unsqueeze(0);
      };
      auto flow = task.net()->forward(img(f), img(f + h));
      auto found = flow::SampleAt(flow, torch::tensor({{{static_cast<float>(x1), static_cast<float>(y1)}}}));
      r.err += std::hypot(x1 + found[0][0][0].item<double>() - x0, y1 + found[0][0][1].item<double>() - y0);
      r.zero += std::hypot(x1 - x0, y1 - y0);
      ++r.n;
    }
  }
  if (r.n > 0) r.err /= r.n, r.zero /= r.n;
  return r;
}

// a metric by name; a missing one fails the test
double MetricOf(const Metrics& m, const std::string& name) {
  for (const auto& [k, v] : m)
    if (k == name) return v;
  ADD_FAILURE() << "no metric " << name;
  return -1.0;
}

RegistrationTrainOptions ShortRun() {
  RegistrationTrainOptions o;
  o.batch_size = 8;
  o.learning_rate = 1.5e-3;
  o.smoothness_weight = 0.05;
  o.curriculum.h_cap = 4;
  o.curriculum.ramp_steps = 150;
  o.loader_threads = 0;
  o.val_batches = 1;
  o.validation_fraction = 0.2;
  return o;
}

void Train(RegistrationTask& task, const std::string& out, int steps) {
  TrainLoopOptions lo;
  lo.out_dir = out;
  lo.steps = steps;
  lo.eval_every = 10000;
  lo.checkpoint_every = 10000;
  lo.show_progress = false;
  RunTraining(task, lo);
}

std::string SquaresData(const vmpc::testing::TempDir& dir, const dataset::SynthOptions& s) {
  for (int i = 0; i < 24; ++i)
    dataset::WriteTrajectory(dir.path() + "/" + dataset::TrajectoryFileName(i), dataset::SynthTrajectory(s, i));
  return dir.path();
}

// A short run (600 steps, batch 8, curriculum to h = 4 over the first 150; Adam 1.5e-3)
// recovers the square's translation within 1 px on average for h = 1..4,
// where the zero flow is off by the whole displacement.
TEST(RegistrationTrainer, ShortRunRecoversTranslations) {
  vmpc::testing::TempDir data, run;
  const auto s = Squares();
  RegistrationTask task(registration::RegistrationNetOptions().down_widths({16, 32, 32}).up_widths({32, 16, 16}),
                        ShortRun(), {{SquaresData(data, s), 1.0}}, torch::kCPU);
  Train(task, run.path(), 600);
  ASSERT_TRUE(std::filesystem::exists(run.path() + "/warped.png"));
  for (int h = 1; h <= 4; ++h) {
    const Tracking t = TrackSquare(task, s, h);
    ASSERT_GT(t.n, 5);
    std::printf("h=%d: mean error %.2f px over %d pairs (zero flow %.2f px)\n", h, t.err, t.n, t.zero);
    EXPECT_LT(t.err, 1.0) << "h=" << h;
    EXPECT_GT(t.zero, 1.5) << "h=" << h;
  }
}

// The data term over a pyramid: the same first step (same weights, batch and
// pairs) costs more with the pooled levels added, each level a positive term;
// more levels than the image size allows are refused, naming the key.
TEST(RegistrationTrainer, PyramidLevelsAddToTheDataTerm) {
  vmpc::testing::TempDir data;
  const auto s = Squares();  // 24x32
  const std::string dir = SquaresData(data, s);
  const auto net = registration::RegistrationNetOptions().down_widths({4, 4, 4}).up_widths({4, 4, 4});
  auto first_step = [&](int levels) {
    RegistrationTrainOptions o = ShortRun();
    o.photometric_levels = levels;
    RegistrationTask task(net, o, {{dir, 1.0}}, torch::kCPU);
    return MetricOf(task.TrainStep(0), "photometric");
  };
  const double one = first_step(1), four = first_step(4);
  EXPECT_GT(one, 0.0);
  EXPECT_GT(four, one * 1.5);
  RegistrationTrainOptions o = ShortRun();
  o.photometric_levels = 5;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { RegistrationTask(net, o, {{dir, 1.0}}, torch::kCPU); }),
            "train.photometric_levels must be >= 1 with the image size divisible by 2^(levels - 1); got 5 for 24x32 images");
  o.photometric_levels = 3;
  o.photometric = "census";
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { RegistrationTask(net, o, {{dir, 1.0}}, torch::kCPU); }),
            "train.photometric_levels = 3: the coarsest level (6x8) is too small for census windows of radius 3; use fewer "
            "levels or a smaller train.census_radius");
}

// Step decay: the rate at each step from the options alone (so a resumed run
// continues the same schedule), set on the optimiser by every training step.
TEST(RegistrationTrainer, StepDecayOfTheLearningRate) {
  RegistrationTrainOptions o;
  o.learning_rate = 1e-3;
  EXPECT_EQ(DecayedLearningRate(o, 5000), 1e-3);  // no decay steps: constant
  o.lr_decay_steps = {10, 20};
  o.lr_decay_factor = 0.5;
  EXPECT_DOUBLE_EQ(DecayedLearningRate(o, 0), 1e-3);
  EXPECT_DOUBLE_EQ(DecayedLearningRate(o, 9), 1e-3);
  EXPECT_DOUBLE_EQ(DecayedLearningRate(o, 10), 5e-4);
  EXPECT_DOUBLE_EQ(DecayedLearningRate(o, 19), 5e-4);
  EXPECT_DOUBLE_EQ(DecayedLearningRate(o, 25), 2.5e-4);

  vmpc::testing::TempDir data;
  const std::string dir = SquaresData(data, Squares());
  const auto net = registration::RegistrationNetOptions().down_widths({4, 4, 4}).up_widths({4, 4, 4});
  RegistrationTrainOptions r = ShortRun();
  r.learning_rate = 1e-3;
  r.lr_decay_steps = {1};
  r.lr_decay_factor = 0.1;
  RegistrationTask task(net, r, {{dir, 1.0}}, torch::kCPU);
  auto rate = [&] {
    return static_cast<torch::optim::AdamOptions&>(task.optimizer().param_groups()[0].options()).lr();
  };
  auto logged = [](const Metrics& m) { return MetricOf(m, "learning_rate"); };
  EXPECT_DOUBLE_EQ(logged(task.TrainStep(0)), 1e-3);
  EXPECT_DOUBLE_EQ(rate(), 1e-3);
  EXPECT_DOUBLE_EQ(logged(task.TrainStep(1)), 1e-4);
  EXPECT_DOUBLE_EQ(rate(), 1e-4);

  r.lr_decay_steps = {20, 10};
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { RegistrationTask(net, r, {{dir, 1.0}}, torch::kCPU); }),
            "train.lr_decay_steps must be increasing steps > 0, got 10 at position 1");
  r.lr_decay_steps = {};
  r.lr_decay_factor = 1.5;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { RegistrationTask(net, r, {{dir, 1.0}}, torch::kCPU); }),
            "train.lr_decay_factor must be in (0, 1], got 1.5");
}

// The validation bookkeeping on squares that the gripper pushes: with a net
// that outputs the zero flow, the tracking error (mean and median) is the zero
// flow's at every h, over every moved object, and none is tracked better; the
// visible pairs are a subset of them.
TEST(RegistrationTrainer, EvaluationTracksMovedObjectsOverEveryPairOfTheWindow) {
  vmpc::testing::TempDir data, run;
  auto s = Squares();
  s.num_objects = 2;
  s.square_size_px = 6;
  RegistrationTrainOptions o = ShortRun();
  o.val_batches = 2;
  o.track_horizons = {1, 4};
  RegistrationTask task(registration::RegistrationNetOptions().down_widths({4, 4, 4}).up_widths({4, 4, 4}), o,
                        {{SquaresData(data, s), 1.0}}, torch::kCPU);
  {
    torch::NoGradGuard g;
    task.net()->head->weight.zero_();
    task.net()->head->bias.zero_();
  }
  torch::NoGradGuard g;
  const Metrics m = task.Evaluate(0, run.path());
  auto get = [&](const std::string& name) { return MetricOf(m, name); };
  EXPECT_NEAR(get("photometric_h1"), get("zero_flow_photometric_h1"), 1e-9);
  for (const char* h : {"01", "04"}) {
    const std::string hh = h;
    EXPECT_GT(get("moving_pairs_h" + hh), 5) << h;  // the squares were pushed
    EXPECT_NEAR(get("track_err_h" + hh), get("zero_flow_track_err_h" + hh), 1e-6) << h;
    EXPECT_GT(get("zero_flow_track_err_h" + hh), 1.0) << h;  // only objects that moved more than 1 px count
    EXPECT_LE(get("moving_visible_pairs_h" + hh), get("moving_pairs_h" + hh)) << h;
    EXPECT_NEAR(get("track_err_visible_h" + hh), get("zero_flow_track_err_visible_h" + hh), 1e-6) << h;
    EXPECT_NEAR(get("track_err_median_h" + hh), get("zero_flow_track_err_median_h" + hh), 1e-6) << h;
    EXPECT_GT(get("zero_flow_track_err_median_h" + hh), 1.0) << h;
    EXPECT_EQ(get("tracked_better_share_h" + hh), 0.0) << h;  // the zero flow is never better than itself
    // the planner's patch-median estimate of a zero flow is the zero flow too
    EXPECT_NEAR(get("track_err_patch_h" + hh), get("zero_flow_track_err_h" + hh), 1e-6) << h;
    EXPECT_NEAR(get("track_err_patch_median_h" + hh), get("zero_flow_track_err_median_h" + hh), 1e-6) << h;
    EXPECT_EQ(get("tracked_better_share_patch_h" + hh), 0.0) << h;
    std::printf("h=%s: %.0f moved pairs, %.0f of them visible in both frames\n", h, get("moving_pairs_h" + hh),
                get("moving_visible_pairs_h" + hh));
  }
  EXPECT_TRUE(std::filesystem::exists(run.path() + "/warped.png"));
  // a constant flow c: every pixel's flow is c, so the patch median is c and
  // both estimates find d + c — the same error, and not the zero flow's
  {
    torch::NoGradGuard g2;
    task.net()->head->bias[0] = 1.5;
    task.net()->head->bias[1] = -2.0;
  }
  const Metrics shifted = task.Evaluate(0, run.path());
  auto get2 = [&](const std::string& name) { return MetricOf(shifted, name); };
  for (const char* h : {"01", "04"}) {
    const std::string hh = h;
    EXPECT_NEAR(get2("track_err_patch_h" + hh), get2("track_err_h" + hh), 1e-4) << h;
    EXPECT_GT(std::abs(get2("track_err_h" + hh) - get2("zero_flow_track_err_h" + hh)), 0.1) << h;
  }
}

// obj_pixels [window, N, 2] of one camera: object 1 stands still, object 0
// jumps 3 px between frames 5 and 6 and stands still before and after.
torch::Tensor OneJump(int window) {
  auto p = torch::full({window, 2, 2}, 10.0f);
  p.narrow(0, 6, window - 6).select(1, 0).select(1, 0).fill_(13.0f);
  return p;
}

// object_motion sampling: every pair it draws spans the jump (t <= 5 < t + h),
// with every h of the curriculum and every such t; share 0, no motion or no
// obj_pixels give the paper's uniform pairs, which mostly do not.
TEST(RegistrationTrainer, ObjectMotionPairsSpanAnObjectsMotion) {
  const int window = 20, h_max = 4;
  auto spans = [](const FramePair& p) { return p.t <= 5 && p.t + p.h >= 6; };
  Rng rng(3);
  std::set<std::pair<int, int>> seen;
  for (int i = 0; i < 400; ++i) {
    const FramePair p = DrawFramePair(rng, window, h_max, 1.0, OneJump(window));
    ASSERT_TRUE(spans(p)) << p.t << " " << p.h;
    ASSERT_TRUE(p.h >= 1 && p.h <= h_max) << p.h;
    seen.insert({p.t, p.h});
  }
  EXPECT_EQ(seen.size(), 1u + 2u + 3u + 4u);  // h pairs straddle the jump for each h
  auto share_spanning = [&](double share, const torch::Tensor& obj) {
    Rng r(4);
    int n = 0;
    for (int i = 0; i < 400; ++i) {
      const FramePair p = DrawFramePair(r, window, h_max, share, obj);
      EXPECT_TRUE(p.h >= 1 && p.h <= h_max && p.t >= 0 && p.t + p.h < window) << p.t << " " << p.h;
      n += spans(p);
    }
    return n / 400.0;
  };
  EXPECT_LT(share_spanning(0.0, OneJump(window)), 0.3);
  EXPECT_LT(share_spanning(1.0, torch::full({window, 2, 2}, 10.0f)), 0.3);  // nothing moved
  EXPECT_LT(share_spanning(1.0, torch::Tensor()), 0.3);
  const double half = share_spanning(0.5, OneJump(window));
  EXPECT_GT(half, 0.5);
  EXPECT_LT(half, 0.75);
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { DrawFramePair(rng, window, h_max, 1.0, torch::zeros({window, 2})); }),
            "DrawFramePair: obj_pixels must be [window, N, 2], got [20, 2]");
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { DrawFramePair(rng, window, window, 1.0, OneJump(window)); }),
            "DrawFramePair: h_max must be in [1, window - 1], got 20 for a window of 20");
}

// The trainer with object_motion sampling trains on data with objects; its
// option errors name the key.
TEST(RegistrationTrainer, ObjectMotionSamplingNeedsObjects) {
  vmpc::testing::TempDir with, without;
  auto s = Squares();
  const std::string plain = SquaresData(without, s);  // no objects
  s.num_objects = 2;
  const std::string objects = SquaresData(with, s);
  const auto net = registration::RegistrationNetOptions().down_widths({4, 4, 4}).up_widths({4, 4, 4});
  RegistrationTrainOptions o = ShortRun();
  o.pair_sampling = "object_motion";
  RegistrationTask task(net, o, {{objects, 1.0}}, torch::kCPU);
  EXPECT_GT(MetricOf(task.TrainStep(0), "photometric"), 0.0);
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { RegistrationTask(net, o, {{plain, 1.0}}, torch::kCPU); }),
            "train.pair_sampling = object_motion needs obj_pixels in the data (simulated datasets record them); these "
            "trajectories have none: use pair_sampling = \"uniform\"");
  o.pair_sampling = "moving";
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { RegistrationTask(net, o, {{objects, 1.0}}, torch::kCPU); }),
            "train.pair_sampling 'moving' is not a pair sampling; valid values are: uniform, object_motion");
  o.pair_sampling = "object_motion";
  o.object_motion_share = 1.5;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { RegistrationTask(net, o, {{objects, 1.0}}, torch::kCPU); }),
            "train.object_motion_share must be in [0, 1], got 1.5");
}

// train.object_flow_weight: the same short run on squares the gripper pushes,
// with the objects' recorded motion added to the loss, tracks the pushed
// squares better than without it (a wrong sign or direction would track them
// worse); the term is logged, and its errors name the key.
TEST(RegistrationTrainer, ObjectFlowTermTeachesTheObjectsMotion) {
  vmpc::testing::TempDir data, without, run_a, run_b;
  auto s = Squares();
  s.num_objects = 2;
  s.square_size_px = 6;
  const std::string objects = SquaresData(data, s);
  const auto net = registration::RegistrationNetOptions().down_widths({8, 8, 8}).up_widths({8, 8, 8});
  RegistrationTrainOptions o = ShortRun();
  o.pair_sampling = "object_motion";
  o.object_motion_share = 1.0;
  o.track_horizons = {2};
  auto tracked = [&](double weight, const std::string& out) {
    RegistrationTrainOptions w = o;
    w.object_flow_weight = weight;
    RegistrationTask task(net, w, {{objects, 1.0}}, torch::kCPU);
    const Metrics first = task.TrainStep(0);
    bool logged = false;
    for (const auto& kv : first) logged |= kv.first == "object_flow";
    EXPECT_EQ(logged, weight > 0);
    Train(task, out, 250);
    torch::NoGradGuard g;
    const Metrics m = task.Evaluate(250, out);
    std::printf("object_flow_weight %.1f: h=2 tracking %.2f px (zero flow %.2f) over %.0f moved pairs\n", weight,
                MetricOf(m, "track_err_h02"), MetricOf(m, "zero_flow_track_err_h02"), MetricOf(m, "moving_pairs_h02"));
    return MetricOf(m, "track_err_h02");
  };
  const double plain = tracked(0.0, run_a.path()), taught = tracked(1.0, run_b.path());
  EXPECT_LT(taught, 0.8 * plain);

  o.object_flow_weight = -1;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { RegistrationTask(net, o, {{objects, 1.0}}, torch::kCPU); }),
            "train.object_flow_weight must be >= 0, got -1");
  o.object_flow_weight = 0.5;
  o.pair_sampling = "uniform";
  s.num_objects = 0;
  const std::string plain_data = SquaresData(without, s);
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { RegistrationTask(net, o, {{plain_data, 1.0}}, torch::kCPU); }),
            "train.object_flow_weight > 0 needs obj_pixels in the data (simulated datasets record them); these "
            "trajectories have none: set train.object_flow_weight = 0");
}

// train.init_from: the task starts from a saved run's weights (here adding
// skip connections, which leaves the flow unchanged); another image size is
// refused, naming the key.
TEST(RegistrationTrainer, WarmStartsFromARunFolder) {
  vmpc::testing::TempDir data, from, other;
  const std::string dir = SquaresData(data, Squares());  // 24x32
  const auto widths = registration::RegistrationNetOptions().down_widths({4, 4, 4}).up_widths({4, 4, 4});
  torch::manual_seed(5);
  registration::RegistrationNet saved(widths);
  {
    torch::NoGradGuard g;
    saved->head->weight.normal_(0, 0.5);
  }
  registration::RegistrationRunInfo info;
  info.camera_names = {"cam0"};
  info.image_height = 24;
  info.image_width = 32;
  registration::LearnedRegistration::Save(from.path(), saved, info);
  RegistrationTrainOptions o = ShortRun();
  o.init_from = from.path();
  RegistrationTask task(registration::RegistrationNetOptions(widths).skip_connections(true), o, {{dir, 1.0}},
                        torch::kCPU);
  torch::NoGradGuard g;
  const auto a = torch::rand({1, 3, 24, 32}), b = torch::rand({1, 3, 24, 32});
  const auto want = saved->forward(a, b);
  EXPECT_GT(want.abs().max().item<double>(), 0.1);
  EXPECT_TRUE(torch::allclose(task.net()->forward(a, b), want, 1e-5, 1e-6));
  info.image_height = 48;
  info.image_width = 64;
  registration::LearnedRegistration::Save(other.path(), saved, info);
  o.init_from = other.path();
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { RegistrationTask(widths, o, {{dir, 1.0}}, torch::kCPU); }),
            "train.init_from: " + other.path() + " was trained on 48x64 images, this data is 24x32");
  o.init_from = data.path();  // trajectories, not a registration run
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { RegistrationTask(widths, o, {{dir, 1.0}}, torch::kCPU); }),
            "train.init_from: " + data.path() +
                " is not a registration run folder (needs model.pt and registration.toml; train one with `vmpc "
                "train-registration`)");
}

// The config's keys, once: every field written and read back equal (the
// curriculum in its own table), a value of the wrong type named.
TEST(RegistrationTrainer, TheOptionsRoundTripThroughTheirFieldList) {
  RegistrationTrainOptions o;
  o.lr_decay_steps = {100, 200};
  o.photometric = "census";
  o.forward_backward = true;
  o.curriculum.h_cap = 12;
  o.curriculum.ramp_steps = 5000;
  o.init_from = "runs/r";
  o.object_flow_weight = 0.25;
  o.seed = 3;
  const std::string toml = FieldsToml(o);
  EXPECT_NE(toml.find("[curriculum]\nh_start = 1\nh_max = 12\nramp_steps = 5000\n"), std::string::npos) << toml;
  auto cfg = ConfigReader::FromString(toml, "reg.toml");
  RegistrationTrainOptions back;
  ReadFields(cfg, back);
  EXPECT_NO_THROW(cfg.CheckAllUsed());
  EXPECT_EQ(FieldsToml(back), toml);
  auto bad = ConfigReader::FromString("[train]\nforward_backward = 1\n", "reg.toml");
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { ReadFields(bad, back); }),
            "reg.toml: key 'train.forward_backward' must be a boolean, got an integer 1");
}

}  // namespace
}  // namespace vmpc::training
