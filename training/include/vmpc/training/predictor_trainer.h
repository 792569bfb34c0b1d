#pragma once
/// Training the video predictor (docs/design.md section 4): windows of context 2 +
/// horizon 15 frames, L1 + flow total variation + KL + state MSE, Adam,
/// scheduled sampling with inverse-sigmoid decay; validation PSNR/SSIM per
/// predicted step against copy-last-frame, image strips and a video.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "vmpc/dataset/loader.h"
#include "vmpc/predictor/learned_predictor.h"
#include "vmpc/predictor/video_discriminator.h"
#include <torch/optim/adam.h>

#include "vmpc/training/train_data.h"
#include "vmpc/training/train_loop.h"
#include "vmpc/training/train_options.h"

namespace vmpc::training {

struct PredictorTrainOptions : TrainOptions {
  int context = 2;
  int horizon = 15;
  double kl_weight = 1e-3;
  double tv_weight = 1e-3;
  double state_weight = 1e-3;
  double schedule_k = 900;  ///< scheduled sampling decay; <= 0: always feed predictions
  int strip_samples = 3;
  /// validation sequences in the strips and the video: those of the first
  /// validation batch whose frames change the most over the horizon
  int strip_sequences = 2;
  /// SAVP's adversarial term: > 0 trains a video discriminator (LSGAN) on
  /// the last context frame + the predicted clip and adds gan_weight × its
  /// generator loss; 0 = off (no discriminator).
  double gan_weight = 0;
  double gan_learning_rate = 1e-4;
  std::vector<int64_t> discriminator_widths = {16, 32, 64};
  /// Which windows a step trains on: "uniform" (every window of the data
  /// equally likely) or "object_motion" (ours, simulated data only): each
  /// step reads 2 × batch_size windows and keeps, for object_motion_share of
  /// the batch, those in which a recorded object moves the most (the dataset's
  /// obj_pixels choose the windows; only object_weight puts them in the loss), the rest in
  /// the order read.  Validation is unchanged.
  std::string window_sampling = "uniform";
  /// Ours, simulated data only: > 0 adds object_weight × the mean expected
  /// distance (px) of each recorded object's designated pixel from the object
  /// — a delta at its centre in the last context frame, moved by the model
  /// over the horizon (docs/design.md section 6, the planner's cost; validation's
  /// obj_dist) — from its true centre at every predicted step, for every
  /// object inside the image.  Supervision the simulator records and a real
  /// robot does not (the Sawyer recipes leave it at 0).  0 = off.
  double object_weight = 0;
  /// Which pairs the object term averages: "all" (every object inside the
  /// image at every step, equally) or "balanced" (those that moved more than
  /// 1 px and those at rest averaged apart, the two means weighted equally).
  std::string object_pairs = "all";
};

/// The config's keys, once (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, PredictorTrainOptions& o) {
  VisitFields(v, static_cast<TrainOptions&>(o));
  v("train.context", o.context);
  v("train.horizon", o.horizon);
  v("train.kl_weight", o.kl_weight);
  v("train.tv_weight", o.tv_weight);
  v("train.state_weight", o.state_weight);
  v("train.schedule_k", o.schedule_k);
  v("train.strip_samples", o.strip_samples);
  v("train.strip_sequences", o.strip_sequences);
  v("train.window_sampling", o.window_sampling);
  v("train.object_weight", o.object_weight);
  v("train.object_pairs", o.object_pairs);
  v("train.gan_weight", o.gan_weight);
  v("train.gan_learning_rate", o.gan_learning_rate);
  v("train.discriminator_widths", o.discriminator_widths);
}

/// The `keep` windows of a batch of candidates (obj_pixels [B, L, V, N, 2],
/// B >= keep) that a step trains on: first the round(motion_share · keep)
/// windows whose objects move furthest from where they are in frame
/// `context - 1` (over every camera, object and later frame; only windows
/// with a motion of more than 1 px), then the other windows in order.
/// Returns indices into the batch, in increasing order.
std::vector<int64_t> PickTrainingWindows(const at::Tensor& obj_pixels, int64_t keep, double motion_share, int context);

class PredictorTask : public TrainTask {
 public:
  /// Indexes and splits the data, computes the normalisation statistics.
  /// @throws vmpc::Error if a directory has no usable trajectories, cameras
  /// or image sizes differ, or the model's cameras do not match the data.
  PredictorTask(predictor::VideoPredictorOptions model, PredictorTrainOptions options, std::vector<DataSource> data,
                torch::Device device);
  ~PredictorTask() override;

  std::string name() const override { return "train-predictor"; }
  torch::nn::Module& model() override { return *net_; }
  torch::optim::Optimizer& optimizer() override { return *optimizer_; }
  Metrics TrainStep(std::int64_t step) override;
  Metrics Evaluate(std::int64_t step, const std::string& out_dir) override;
  void Export(const std::string& out_dir) override;
  /// Keeps the normalisation of the run in `out_dir` (its predictor.toml, where
  /// there is one) instead of the one computed from this run's data: the
  /// network was trained on inputs scaled by it (a grown run keeps its
  /// source's; a run resumed on more data keeps its own).
  void Resume(const std::string& out_dir) override;
  double loader_wait_seconds() const override;
  std::vector<std::pair<std::string, torch::nn::Module*>> extra_modules() override;
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> extra_optimizers() override;

  const predictor::PredictorRunInfo& info() const { return info_; }
  predictor::VideoPredictor& net() { return net_; }
  /// Validation L1 of the model and of copy-last on the validation batches.
  std::pair<double, double> ValidationL1();
  /// Sets the model to the trained predictor in run folder `dir` grown to this
  /// task's model options (vmpc/predictor/grow.h), and adopts that run's
  /// normalisation statistics (so that it predicts what the trained one does).
  /// @throws vmpc::Error naming `dir` if it does not load, its cameras or image
  /// size differ from the data's, or the options are not a growth of its own.
  void GrowFrom(const std::string& dir);

 private:
  struct Prepared;
  Prepared Prepare(const dataset::Batch& batch) const;
  /// each sequence's objects: centres in the last context frame [N, K, 2] and
  /// over the horizon [N, T, K, 2]; undefined without obj_pixels
  struct ObjectTracks {
    at::Tensor start, truth, before;  // before: one frame before start (undefined with one context frame)
  };
  ObjectTracks Tracks(const dataset::Batch& batch) const;

  predictor::VideoPredictorOptions model_options_;
  PredictorTrainOptions options_;
  torch::Device device_;
  TrainData data_;
  /// val_loader_: validation windows; train_sample_loader_: as many training
  /// windows, drawn as the validation ones are (uniformly), for the same
  /// figures on data the model trains on
  std::unique_ptr<dataset::SequenceLoader> train_loader_, val_loader_, train_sample_loader_;
  predictor::PredictorRunInfo info_;
  predictor::VideoPredictor net_{nullptr};
  std::unique_ptr<torch::optim::Adam> optimizer_;
  predictor::VideoDiscriminator disc_{nullptr};  ///< only with gan_weight > 0
  std::unique_ptr<torch::optim::Adam> disc_optimizer_;
};

}  // namespace vmpc::training
