#pragma once
/// Training the registration network (docs/design.md section 5): pairs (t, t + h) from
/// one trajectory with h drawn from the curriculum, registered in both
/// directions; Charbonnier photometric loss + second-order smoothness
/// (+ forward–backward consistency with occlusion masking, optional).
/// Validation: the tracking error of `obj_pixels` registered across
/// h = 1, 2, 4, 8, 16 against the zero-flow baseline, and warped-frame strips.
#include <torch/optim/adam.h>

#include <memory>
#include <string>
#include <vector>

#include "vmpc/core/random.h"
#include "vmpc/dataset/loader.h"
#include "vmpc/registration/learned_registration.h"
#include "vmpc/registration/loss.h"
#include "vmpc/training/train_data.h"
#include "vmpc/training/train_loop.h"
#include "vmpc/training/train_options.h"

namespace vmpc::training {

struct RegistrationTrainOptions : TrainOptions {
  RegistrationTrainOptions() { learning_rate = 1e-4; }  // the paper's rate
  double smoothness_weight = 0.1;
  /// > 0: edge-aware smoothness, exp(−edge · |∇I|) per pixel (ours; 0 = the paper)
  double smoothness_edge_weight = 0;
  /// The data term: "charbonnier" (the paper) or "census" (UnFlow's ternary
  /// census transform, robust to lighting changes).
  std::string photometric = "charbonnier";
  int census_radius = 3;  ///< 7×7 neighbourhoods, as UnFlow
  /// The data term summed over this many pyramid levels (ours; 1 = full
  /// resolution only, the paper): images and flows average-pooled by 2, 4, …,
  /// so that a displacement larger than the object still has a gradient.
  int photometric_levels = 1;
  bool forward_backward = false;  ///< UnFlow's consistency term and occlusion masking
  double forward_backward_weight = 0.01;
  registration::CurriculumOptions curriculum;
  /// Which frame pairs an example trains on: "uniform" (the paper: t uniform,
  /// h uniform in {1..h_max}) or "object_motion" (ours, simulated data only):
  /// with probability object_motion_share, a pair drawn uniformly among those
  /// with h <= h_max in which a recorded object moved more than 1 px (the
  /// dataset's obj_pixels choose the pair; the loss never sees them).
  std::string pair_sampling = "uniform";
  /// > 0 (ours, simulated data only; 0 = the paper's self-supervised loss):
  /// adds this weight × the end-point error, in pixels, of the flow at each
  /// recorded object centre (obj_pixels) against where the simulator put that
  /// object in the other frame, in both directions, over the objects inside
  /// the image and in sight in both frames (the centre shows the same colour).
  /// A training aid of the simulated benchmark: the photometric term rewards
  /// the large, always-moving gripper and lets a pushed ~4 px object keep the
  /// zero flow; data without objects (the Sawyer's) cannot use it.
  double object_flow_weight = 0;
  /// A registration run folder to warm-start the weights from (ours; empty:
  /// the seeded initialisation): the same widths and kernel size, with or
  /// without skip connections (registration::WarmStart).  A resumed run's
  /// checkpoint replaces them.
  std::string init_from;
  int window = 0;  ///< the window each pair is drawn from (only its frames are read); 0 = the shortest trajectory
  std::vector<int> track_horizons = {1, 2, 4, 8, 16};
};

/// The config's keys, once (vmpc/config/fields.h); track_horizons is not one.
template <class V>
void VisitFields(V& v, RegistrationTrainOptions& o) {
  VisitFields(v, static_cast<TrainOptions&>(o));
  v("train.smoothness_weight", o.smoothness_weight);
  v("train.smoothness_edge_weight", o.smoothness_edge_weight);
  v("train.photometric", o.photometric);
  v("train.census_radius", o.census_radius);
  v("train.photometric_levels", o.photometric_levels);
  v("train.forward_backward", o.forward_backward);
  v("train.forward_backward_weight", o.forward_backward_weight);
  v("curriculum.h_start", o.curriculum.h_start);
  v("curriculum.h_max", o.curriculum.h_cap);
  v("curriculum.ramp_steps", o.curriculum.ramp_steps);
  v("train.pair_sampling", o.pair_sampling);
  v("train.object_flow_weight", o.object_flow_weight);
  v("train.init_from", o.init_from);
  v("train.window", o.window);
}

/// One example's frames: t and t + h of its window.
struct FramePair {
  int t = 0, h = 1;
};

/// Draws one example's pair: with probability `motion_share` uniformly among
/// the pairs (t, t + h), 1 <= h <= h_max, t + h < window, in which some object
/// of `obj_pixels` ([window, N, 2] pixels of one camera, CPU float) moved more
/// than 1 px, otherwise (or when none moved, or `obj_pixels` is undefined)
/// h uniform in {1..h_max} and t uniform in {0..window - 1 - h}.
FramePair DrawFramePair(Rng& rng, int window, int h_max, double motion_share, const at::Tensor& obj_pixels);

/// The learning rate at `step` (0-based) under RegistrationTrainOptions'
/// step decay: base · factor^(number of decay steps <= step).
double DecayedLearningRate(const RegistrationTrainOptions& options, std::int64_t step);

class RegistrationTask : public TrainTask {
 public:
  RegistrationTask(registration::RegistrationNetOptions model, RegistrationTrainOptions options,
                   std::vector<DataSource> data, torch::Device device);
  ~RegistrationTask() override;

  std::string name() const override { return "train-registration"; }
  torch::nn::Module& model() override { return *net_; }
  torch::optim::Optimizer& optimizer() override { return *optimizer_; }
  Metrics TrainStep(std::int64_t step) override;
  Metrics Evaluate(std::int64_t step, const std::string& out_dir) override;
  void Export(const std::string& out_dir) override;
  double loader_wait_seconds() const override;

  registration::RegistrationNet& net() { return net_; }
  const registration::RegistrationRunInfo& info() const { return info_; }

 private:
  registration::RegistrationNetOptions model_options_;
  RegistrationTrainOptions options_;
  torch::Device device_;
  TrainData data_;
  std::unique_ptr<dataset::SequenceLoader> train_loader_, val_loader_;
  registration::RegistrationRunInfo info_;
  registration::RegistrationNet net_{nullptr};
  std::unique_ptr<torch::optim::Adam> optimizer_;
  int window_ = 0;
};

}  // namespace vmpc::training
