#pragma once
/// How well a video predictor moves the planner's pixel distributions: a
/// delta at each object's true centre in the last context frame, moved by the
/// model over the horizon, scored at every predicted step by its expected
/// distance Σ_p P(p)‖p − d_t‖ to the object's true centre d_t (the planner's
/// cost, docs/design.md section 6), against the same delta left where it started (the
/// objects standing still, what copy-last predicts).
#include <ATen/core/Tensor.h>

#include <vector>

namespace vmpc::training {

/// Per predicted step t: sums over the counted objects, and their number.
/// Counted: inside the image at the start and at t, and moved more than
/// `min_motion` px since the start (the others cost nothing to stand still).
/// `mean`: the distance ‖E[p] − d_t‖ of the distribution's mean alone — at most
/// `model`; the gap between the two is how far the distribution has spread.
/// `still` / `still_count`: the same expected distance for the objects that did
/// *not* move more than `min_motion` px (inside the image at the start and at t):
/// what the model drags along that stays where it is — motion the planner would
/// be promised and not get; `still_stay_put` its baseline (a bilinear delta's
/// own spread), `dragged` the number of them whose expected distance exceeds
/// that baseline by more than `drag_px`.
/// `motion`, `along`, `across`: for the counted objects, the true motion ‖d_t − d_0‖
/// and the mean's motion E[p] − d_0 split along that direction (signed) and across
/// it (‖·‖): along / motion is the share of the true motion the model makes, so a
/// model that hedges between "moved" and "stayed" has it under 1 while across
/// stays small, an imprecise one has it near 1 and across large (docs/design.md section 6).
/// `onset`, `onset_stay_put`, `onset_count`: the counted objects that were at rest
/// over the context (moved at most `min_motion` / 2 px from the frame before the
/// last into the last; only with `before`): a motion the frames do not show yet,
/// which the model has to foresee from the contact to come.
struct PixelTrackingSums {
  std::vector<double> model, mean, stay_put, count, still, still_stay_put, still_count, dragged, motion, along, across,
      onset, onset_stay_put, onset_count;
};

/// moved [N, T, K, H, W] (the model's distributions), start [N, K, 2] and
/// truth [N, T, K, 2] (x, y) pixels; `before` [N, K, 2] (optional: undefined
/// leaves the onset sums 0) the centres one frame before `start`.  Adds into
/// `sums` (sized T on first use).
void AddPixelTracking(const at::Tensor& moved, const at::Tensor& start, const at::Tensor& truth, PixelTrackingSums& sums,
                      double min_motion = 1.0, double drag_px = 2.0, const at::Tensor& before = {});

/// Which (object, step) pairs the training loss averages over, and how.
enum class ObjectPairs {
  kAll,       ///< every pair inside the image, moved or not, equally
  kBalanced,  ///< the moved pairs' mean and the resting pairs' mean, weighted equally
};

/// The same expected distance as a training loss: its mean over every step and
/// every object inside the image at the start and at that step, moved or not
/// (an object at rest should stay put too); differentiable in `moved`.
/// kBalanced: the pairs that moved more than `min_motion` px from the start
/// (those the evaluation's obj_dist counts) and the others are averaged
/// apart and the two means weighted equally (one group alone when the other
/// is empty), so that the few moved pairs weigh as much as the many at rest
/// (docs/design.md section 4, the loss).
/// 0 when no object is inside.  Shapes as AddPixelTracking.
at::Tensor ObjectTrackingLoss(const at::Tensor& moved, const at::Tensor& start, const at::Tensor& truth,
                              ObjectPairs pairs = ObjectPairs::kAll, double min_motion = 1.0);

}  // namespace vmpc::training
