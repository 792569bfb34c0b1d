#pragma once
/// What both trainers' steps share: the batch, Adam's rate and its step
/// decay, the seed, the loader and the validation split.  Each trainer's
/// options extend it (PredictorTrainOptions, RegistrationTrainOptions); the
/// keys are declared once, here.
#include <cstdint>
#include <vector>

namespace vmpc::training {

struct TrainOptions {
  int batch_size = 16;
  double learning_rate = 1e-3;
  /// Step decay (ours; none in the anchors' or the paper's configs): from
  /// each of these steps on (increasing), the rate is multiplied by lr_decay_factor.
  std::vector<std::int64_t> lr_decay_steps;
  double lr_decay_factor = 0.5;
  std::uint64_t seed = 0;
  int loader_threads = 2;
  double validation_fraction = 0.1;
  int val_batches = 4;
  /// The share of windows (predictor) or pairs (registration) picked for a
  /// moving object, with train.window_sampling / train.pair_sampling = object_motion.
  double object_motion_share = 0.5;
  /// > 0: a step's gradient longer than this (its norm over every parameter)
  /// is scaled down to it; 0: never clipped.  Every step logs the norm (grad_norm).
  double max_grad_norm = 0;
};

/// The config's keys, once (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, TrainOptions& o) {
  v("train.batch_size", o.batch_size);
  v("train.learning_rate", o.learning_rate);
  v("train.lr_decay_steps", o.lr_decay_steps);
  v("train.lr_decay_factor", o.lr_decay_factor);
  v("train.seed", o.seed);
  v("train.loader_threads", o.loader_threads);
  v("train.validation_fraction", o.validation_fraction);
  v("train.val_batches", o.val_batches);
  v("train.object_motion_share", o.object_motion_share);
  v("train.max_grad_norm", o.max_grad_norm);
}

}  // namespace vmpc::training
