#pragma once
/// The training loop shared by the predictor and registration trainers:
/// progress, metrics.csv, atomic checkpoints (model, optimiser, step) every N
/// steps and at exit, exact resume, Ctrl-C = save and exit, a NaN/Inf loss
/// stops the run and keeps the last good checkpoint.
///
/// Determinism: a task draws everything random for step s from (seed, s) —
/// the data loader's batch s, latent noise, scheduled-sampling coins — so a
/// resumed run continues exactly where it stopped.
#include <torch/nn/module.h>
#include <functional>
#include <torch/optim/optimizer.h>

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vmpc::training {

using Metrics = std::vector<std::pair<std::string, double>>;

class TrainTask {
 public:
  virtual ~TrainTask() = default;
  virtual std::string name() const = 0;
  virtual torch::nn::Module& model() = 0;
  virtual torch::optim::Optimizer& optimizer() = 0;
  /// One optimisation step at `step` (0-based); the first entry is the total loss.
  virtual Metrics TrainStep(std::int64_t step) = 0;
  /// Validation metrics; may write images into `out_dir`.
  virtual Metrics Evaluate(std::int64_t step, const std::string& out_dir) = 0;
  /// Writes the files deploy loads (weights and their description).
  virtual void Export(const std::string& out_dir) = 0;
  /// Called before a resumed run loads its checkpoint: takes from the run
  /// folder what the run was trained with besides the checkpoint (the
  /// predictor's input normalisation), so that new data does not change it.
  virtual void Resume(const std::string& out_dir) { (void)out_dir; }
  /// More modules and optimisers a checkpoint must hold (e.g. a GAN's
  /// discriminator), by name; saved and restored with model() and optimizer().
  virtual std::vector<std::pair<std::string, torch::nn::Module*>> extra_modules() { return {}; }
  virtual std::vector<std::pair<std::string, torch::optim::Optimizer*>> extra_optimizers() { return {}; }
  /// Seconds the training steps have spent so far waiting for their data
  /// (dataset::SequenceLoader::wait_seconds); the loop writes the share of
  /// each logging interval as the metric loader_wait_share.
  virtual double loader_wait_seconds() const { return 0; }

  /// Data-parallel training: at step s this process trains batch
  /// s·count + rank of the loader (disjoint shards), and `after_backward`
  /// (the gradient all-reduce) runs between backward and the optimiser step.
  void SetDataParallel(int rank, int count, std::function<void()> after_backward) {
    shard_rank_ = rank;
    shard_count_ = count;
    after_backward_ = std::move(after_backward);
  }

 protected:
  void AfterBackward() {
    if (after_backward_) after_backward_();
  }
  /// zero_grad, backward, the all-reduce and the optimiser step, guarded: a
  /// non-finite loss is never back-propagated (NaN sampling coordinates crash
  /// grid_sampler's backward) and a non-finite gradient never applied.  Both
  /// return false; the step then reports its loss as NaN and RunTraining
  /// stops the run with the last good checkpoint.  The all-reduce runs on
  /// every rank either way (zero gradients where the loss was not finite).
  /// Returns the gradient's norm over every parameter (after the all-reduce,
  /// before clipping), nullopt where it was not finite (no step taken);
  /// `max_grad_norm` > 0 first scales a gradient longer than that down to it.
  std::optional<double> GuardedStep(const at::Tensor& loss, torch::optim::Optimizer& optimizer,
                                    double max_grad_norm = 0);
  int shard_rank_ = 0, shard_count_ = 1;

 private:
  std::function<void()> after_backward_;
};

}  // namespace vmpc::training
namespace vmpc::distributed {
class ProcessGroup;
}
namespace vmpc::training {

struct TrainLoopOptions {
  std::string out_dir;
  std::int64_t steps = 1000;
  std::int64_t log_every = 25;
  std::int64_t eval_every = 500;
  std::int64_t checkpoint_every = 500;
  bool resume = false;
  bool show_progress = true;
  /// Wall-clock budget of this run in minutes (0 = none): when it is spent the
  /// loop stops after the step in flight and exits as at the last step
  /// (checkpoint, evaluation, the deployable files), so a campaign can train
  /// for a fixed time a day and resume the next.
  double max_minutes = 0;
  /// Where the task's model trains: cpu, cuda, cuda:N (ParseDevice; the loop
  /// itself runs wherever the task put its model).
  std::string device = "cpu";
  /// Data parallel: rank 0's weights are broadcast at the start (after a
  /// resume), every rank stops at the same step (Ctrl-C or a NaN anywhere),
  /// and only rank 0 writes checkpoints, metrics, images and the model.
  distributed::ProcessGroup* group = nullptr;
};

/// The config's keys, once (vmpc/config/fields.h); the rest come from flags.
template <class V>
void VisitFields(V& v, TrainLoopOptions& o) {
  v("train.steps", o.steps);
  v("train.log_every", o.log_every);
  v("train.eval_every", o.eval_every);
  v("train.checkpoint_every", o.checkpoint_every);
  v("train.device", o.device);
}

struct TrainResult {
  std::int64_t first_step = 0;  ///< where this run started (after a resume)
  std::int64_t last_step = 0;   ///< steps completed in all
  bool interrupted = false;
  bool timed_out = false;       ///< stopped because max_minutes was spent
  bool diverged = false;        ///< stopped on a NaN/Inf loss
  double steps_per_second = 0;
};

/// @throws vmpc::Error on bad options, a checkpoint that does not load, or
/// an output folder that holds a run but --resume was not given.
TrainResult RunTraining(TrainTask& task, const TrainLoopOptions& options, const std::atomic<bool>* stop = nullptr);

/// Writes `<dir>/checkpoint.pt` (the task's model and optimiser state, and
/// `steps_done`) atomically, as the loop does every checkpoint_every steps.
void SaveCheckpoint(TrainTask& task, const std::string& dir, std::int64_t steps_done);

/// The steps done that `<dir>/checkpoint.pt` records.
/// @throws vmpc::Error naming the file if it is missing or unreadable.
std::int64_t CheckpointSteps(const std::string& dir);

/// Parses "cpu", "cuda", "cuda:1".  @throws vmpc::Error if CUDA is asked for
/// but this LibTorch has none.
torch::Device ParseDevice(const std::string& name);

/// docs/design.md section 4: probability of feeding the truth at `step`,
/// k / (k + exp(step / k)) (inverse sigmoid decay); k <= 0 disables it.
double TeacherForcingProbability(std::int64_t step, double k);

/// Step decay of a learning rate (ours): base · factor^(number of entries of
/// `at` that are <= step).  The trainers set it on their optimiser at every
/// step from the step alone, so a resumed run continues the same schedule.
double StepDecay(double base, const std::vector<std::int64_t>& at, double factor, std::int64_t step);

/// @throws vmpc::Error unless `at` holds increasing steps > 0 and factor is
/// in (0, 1] (the message names train.lr_decay_steps / train.lr_decay_factor).
void CheckStepDecay(const std::vector<std::int64_t>& at, double factor);

/// @throws vmpc::Error unless `max_grad_norm` (train.max_grad_norm) is finite and >= 0.
void CheckMaxGradNorm(double max_grad_norm);

/// Sets the learning rate of every parameter group of an Adam optimiser.
void SetAdamLearningRate(torch::optim::Optimizer& optimizer, double lr);

}  // namespace vmpc::training
