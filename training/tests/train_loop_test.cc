#include "vmpc/training/train_loop.h"

#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/testing/field_list.h"
#include "vmpc/testing/file_size_limit.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::training {
namespace {

// y = 3x - 1 by SGD-with-Adam on data drawn from (step): deterministic.
class LineTask : public TrainTask {
 public:
  LineTask() : net_(torch::nn::Linear(1, 1)), opt_(net_->parameters(), torch::optim::AdamOptions(0.05)) {
    torch::NoGradGuard g;
    net_->weight.fill_(0.5);
    net_->bias.fill_(0.0);
  }
  std::string name() const override { return "line"; }
  torch::nn::Module& model() override { return *net_; }
  torch::optim::Optimizer& optimizer() override { return opt_; }
  Metrics TrainStep(std::int64_t step) override {
    auto gen = at::make_generator<at::CPUGeneratorImpl>(static_cast<uint64_t>(step));
    auto x = at::rand({8, 1}, gen);
    auto loss = (net_(x) - (3 * x - 1)).pow(2).mean();
    if (step == nan_at) loss = loss * std::nan("");
    if (step == nan_gradient_at) loss = loss + torch::sqrt(net_->bias * 0).sum();  // finite loss, NaN gradient
    if (!GuardedStep(loss, opt_)) return {{"loss", std::nan("")}};
    return {{"loss", loss.item<double>()}};
  }
  Metrics Evaluate(std::int64_t, const std::string&) override { return {{"w", net_->weight.item<double>()}}; }
  void Export(const std::string& dir) override { WriteTextFile(dir + "/exported.txt", "ok"); }
  torch::nn::Linear net_;
  torch::optim::Adam opt_;
  std::int64_t nan_at = -1, nan_gradient_at = -1;
};

// GuardedStep on loss = w · (3, 4) with plain SGD at rate 1: the gradient is (3, 4), its norm 5.
class StepProbe : public TrainTask {
 public:
  StepProbe() : net_(torch::nn::LinearOptions(2, 1).bias(false)), sgd_(net_->parameters(), torch::optim::SGDOptions(1.0)) {
    torch::NoGradGuard g;
    net_->weight.zero_();
  }
  std::optional<double> Step(double max_grad_norm, bool nan_loss = false) {
    auto loss = net_(torch::tensor({{3.0f, 4.0f}})).sum();
    if (nan_loss) loss = loss * std::nan("");
    return GuardedStep(loss, sgd_, max_grad_norm);
  }
  std::string name() const override { return "probe"; }
  torch::nn::Module& model() override { return *net_; }
  torch::optim::Optimizer& optimizer() override { return sgd_; }
  Metrics TrainStep(std::int64_t) override { return {}; }
  Metrics Evaluate(std::int64_t, const std::string&) override { return {}; }
  void Export(const std::string&) override {}
  torch::nn::Linear net_;
  torch::optim::SGD sgd_;
};

TEST(TrainLoop, AGuardedStepReportsTheGradientNormAndClipsIt) {
  StepProbe free, clipped, bad;
  EXPECT_NEAR(free.Step(0).value(), 5.0, 1e-6);  // not clipped: w = -(3, 4)
  EXPECT_NEAR(free.net_->weight[0][0].item<double>(), -3.0, 1e-6);
  EXPECT_NEAR(clipped.Step(1.0).value(), 5.0, 1e-6);  // the norm before clipping; the step has norm 1
  EXPECT_NEAR(clipped.net_->weight[0][0].item<double>(), -0.6, 1e-6);
  EXPECT_NEAR(clipped.net_->weight[0][1].item<double>(), -0.8, 1e-6);
  EXPECT_NEAR(clipped.Step(10.0).value(), 5.0, 1e-6);  // shorter than the bound: as it is
  EXPECT_NEAR(clipped.net_->weight[0][0].item<double>(), -3.6, 1e-6);
  EXPECT_FALSE(bad.Step(1.0, /*nan_loss=*/true).has_value());  // no step
  EXPECT_EQ(bad.net_->weight[0][0].item<double>(), 0.0);
}

TrainLoopOptions Options(const std::string& dir, std::int64_t steps) {
  TrainLoopOptions o;
  o.out_dir = dir;
  o.steps = steps;
  o.log_every = 1;
  o.eval_every = 1000;
  o.checkpoint_every = 3;
  o.show_progress = false;
  return o;
}

std::string TrainRows(const std::string& dir) {
  std::ifstream in(dir + "/metrics.csv");
  std::ostringstream rows;
  std::string line;
  while (std::getline(in, line))
    if (line.find(",train,loss,") != std::string::npos) rows << line << "\n";
  return rows.str();
}

TEST(TrainLoop, TheConfigKeysReadAndWriteThroughTheirOneFieldList) {
  TrainLoopOptions o;
  o.steps = 77;
  o.eval_every = 11;
  o.device = "cuda:1";
  vmpc::testing::ExpectFieldListRoundTrip(o, "train.device", "train.devices");
}

TEST(TrainLoop, ResumeContinuesTheSameCurve) {
  vmpc::testing::TempDir a, b;
  LineTask straight;
  RunTraining(straight, Options(a.path(), 10));
  // 4 steps, "killed", then resumed to 10 (the checkpoint at exit holds step 4)
  {
    LineTask first;
    const auto r = RunTraining(first, Options(b.path(), 4));
    EXPECT_EQ(r.last_step, 4);
  }
  LineTask resumed;
  auto o = Options(b.path(), 10);
  o.resume = true;
  const auto r = RunTraining(resumed, o);
  EXPECT_EQ(r.first_step, 4);
  EXPECT_EQ(r.last_step, 10);
  EXPECT_TRUE(torch::equal(straight.net_->weight, resumed.net_->weight));
  EXPECT_EQ(TrainRows(a.path()), TrainRows(b.path()));
  EXPECT_TRUE(std::filesystem::exists(b.path() + "/exported.txt"));
}

TEST(TrainLoop, RefusesToOverwriteARunWithoutResume) {
  vmpc::testing::TempDir dir;
  LineTask t;
  RunTraining(t, Options(dir.path(), 2));
  LineTask again;
  try {
    RunTraining(again, Options(dir.path(), 2));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir.path() + " already holds a training run (checkpoint.pt); pass --resume to "
                                                  "continue it, or choose a new --out");
  }
  auto o = Options(dir.path() + "/other", 2);
  o.resume = true;
  EXPECT_THROW(RunTraining(again, o), Error);
}

TEST(TrainLoop, NanStopsAndKeepsTheLastGoodCheckpoint) {
  vmpc::testing::TempDir dir;
  LineTask t;
  t.nan_at = 4;  // after the checkpoint at step 3
  const auto r = RunTraining(t, Options(dir.path(), 10));
  EXPECT_TRUE(r.diverged);
  EXPECT_EQ(r.last_step, 4);
  LineTask resumed;
  auto o = Options(dir.path(), 3);
  o.resume = true;
  EXPECT_EQ(RunTraining(resumed, o).first_step, 3);
  EXPECT_TRUE(std::isfinite(resumed.net_->weight.item<double>()));
}

// A non-finite loss is never back-propagated and a non-finite gradient never
// applied (a NaN once reached grid_sampler's backward and crashed the run):
// the weights stay those of the last good step and the run stops.
TEST(TrainLoop, NonFiniteGradientIsNeverApplied) {
  vmpc::testing::TempDir dir;
  LineTask t;
  t.nan_gradient_at = 2;
  const auto r = RunTraining(t, Options(dir.path(), 10));
  EXPECT_TRUE(r.diverged);
  EXPECT_EQ(r.last_step, 2);
  LineTask reference;  // two good steps
  RunTraining(reference, Options(dir.path() + "/ref", 2));
  EXPECT_EQ(t.net_->weight.item<double>(), reference.net_->weight.item<double>());
  EXPECT_EQ(t.net_->bias.item<double>(), reference.net_->bias.item<double>());
}

// A full disk while a checkpoint is written (here: a file-size limit, the
// same failure of write(2)) is an error naming the file, never an abort, and
// the previous checkpoint survives.
TEST(TrainLoop, FullDiskWhileCheckpointingIsAClearError) {
  vmpc::testing::TempDir dir;
  {
    LineTask t;
    RunTraining(t, Options(dir.path(), 3));
  }
  const std::string checkpoint = dir.path() + "/checkpoint.pt";
  const std::string before = ReadTextFile(checkpoint);
  EXPECT_EQ(vmpc::testing::WithFileSizeLimit(before.size() / 2, [&] {
              LineTask t;
              auto o = Options(dir.path(), 6);
              o.resume = true;
              try {
                RunTraining(t, o);
              } catch (const Error& e) {
                return std::string(e.what()) == "writing " + checkpoint + " failed: File too large" ? 0 : 4;
              }
              return 5;
            }),
            0);  // an abort in LibTorch's writer would end the test binary
  EXPECT_EQ(ReadTextFile(checkpoint), before);
}

TEST(TrainLoop, StopFlagSavesAndExits) {
  vmpc::testing::TempDir dir;
  std::atomic<bool> stop{true};
  LineTask t;
  const auto r = RunTraining(t, Options(dir.path(), 10), &stop);
  EXPECT_TRUE(r.interrupted);
  EXPECT_TRUE(std::filesystem::exists(dir.path() + "/checkpoint.pt"));
}

TEST(TrainLoop, MaxMinutesCheckpointsExportsAndResumes) {
  vmpc::testing::TempDir dir;
  struct SlowLine : LineTask {
    Metrics TrainStep(std::int64_t step) override {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      return LineTask::TrainStep(step);
    }
  } t;
  auto o = Options(dir.path(), 100000);
  o.checkpoint_every = 100000;  // only the exit writes one
  o.max_minutes = 0.002;        // 120 ms: a handful of 20 ms steps
  const auto r = RunTraining(t, o);
  EXPECT_TRUE(r.timed_out);
  EXPECT_FALSE(r.interrupted);
  EXPECT_GE(r.last_step, 2);
  EXPECT_LT(r.last_step, 100);
  EXPECT_TRUE(std::filesystem::exists(dir.path() + "/checkpoint.pt"));
  EXPECT_EQ(ReadTextFile(dir.path() + "/exported.txt"), "ok");
  LineTask resumed;
  o.resume = true;
  o.max_minutes = 0;
  o.steps = r.last_step + 2;
  const auto r2 = RunTraining(resumed, o);
  EXPECT_EQ(r2.first_step, r.last_step);
  EXPECT_EQ(r2.last_step, r.last_step + 2);
  EXPECT_FALSE(r2.timed_out);
  o.max_minutes = -1;
  try {
    RunTraining(resumed, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "--max-minutes must be in [0, 527040] (0 = no limit), got -1");
  }
}

TEST(TrainLoop, TheShareOfTimeSpentWaitingForDataIsAMetric) {
  // a step that "waits for its batch" 20 ms (counted as the loader would) and then trains
  struct WaitingLine : LineTask {
    Metrics TrainStep(std::int64_t step) override {
      const auto start = std::chrono::steady_clock::now();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      waited += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return LineTask::TrainStep(step);
    }
    double loader_wait_seconds() const override { return waited; }
    double waited = 0;
  };
  const auto shares = [](const std::string& dir) {
    std::ifstream in(dir + "/metrics.csv");
    std::vector<double> v;
    std::string line;
    while (std::getline(in, line))
      if (line.find(",train,loader_wait_share,") != std::string::npos) v.push_back(std::stod(line.substr(line.rfind(',') + 1)));
    return v;
  };
  vmpc::testing::TempDir waiting, plain;
  WaitingLine w;
  RunTraining(w, Options(waiting.path(), 6));
  LineTask t;
  RunTraining(t, Options(plain.path(), 6));
  const auto ws = shares(waiting.path()), ps = shares(plain.path());
  ASSERT_EQ(ws.size(), 6u);  // one per logged step (log_every = 1)
  ASSERT_EQ(ps.size(), 6u);
  for (size_t i = 1; i < ws.size(); ++i) {  // the first interval also holds the loop's start
    EXPECT_GT(ws[i], 0.5) << i;
    EXPECT_LE(ws[i], 1.0) << i;
  }
  for (double s : ps) EXPECT_EQ(s, 0.0);
}

TEST(TrainLoop, ALoggedRowHoldsTheLargestGradientNormSinceTheLastOne) {
  // steps report gradient norms 1, 7, 2 | 3, 4, 5 | 9: rows every 3 steps and at the last
  struct NormLine : LineTask {
    Metrics TrainStep(std::int64_t step) override {
      Metrics m = LineTask::TrainStep(step);
      m.emplace_back("grad_norm", std::vector<double>{1, 7, 2, 3, 4, 5, 9}.at(static_cast<size_t>(step)));
      return m;
    }
  };
  vmpc::testing::TempDir dir, plain;
  NormLine t;
  TrainLoopOptions o = Options(dir.path(), 7);
  o.log_every = 3;
  RunTraining(t, o);
  std::ifstream in(dir.path() + "/metrics.csv");
  std::string rows, line;
  while (std::getline(in, line))
    if (line.find(",grad_norm") != std::string::npos) rows += line + "\n";
  EXPECT_EQ(rows, "3,train,grad_norm,2\n3,train,grad_norm_max,7\n6,train,grad_norm,5\n6,train,grad_norm_max,5\n"
                  "7,train,grad_norm,9\n7,train,grad_norm_max,9\n");
  LineTask no_norm;  // a task that reports none gets no such row
  RunTraining(no_norm, Options(plain.path(), 2));
  std::ifstream plain_in(plain.path() + "/metrics.csv");
  const std::string plain_rows((std::istreambuf_iterator<char>(plain_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(plain_rows.find(",train,loss,"), std::string::npos);
  EXPECT_EQ(plain_rows.find("grad_norm"), std::string::npos);
}

TEST(TrainLoop, TeacherForcingScheduleAndDevices) {
  EXPECT_NEAR(TeacherForcingProbability(0, 900), 900.0 / 901.0, 1e-12);
  EXPECT_NEAR(TeacherForcingProbability(6122, 900), 0.5, 1e-3);  // 900 ln 900 ≈ 6122
  EXPECT_EQ(TeacherForcingProbability(100, 0), 0.0);
  EXPECT_EQ(ParseDevice("cpu"), torch::Device(torch::kCPU));
  EXPECT_THROW(ParseDevice("gpu"), Error);
  if (!torch::cuda::is_available()) {
    EXPECT_THROW(ParseDevice("cuda"), Error);
  }
}

}  // namespace
}  // namespace vmpc::training
