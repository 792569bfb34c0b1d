#include "vmpc/training/tracking_metrics.h"

#include <torch/torch.h>

#include "vmpc/core/error.h"
#include "vmpc/flow/warp.h"

namespace vmpc::training {

namespace {

void CheckShapes(const char* what, const at::Tensor& moved, const at::Tensor& start, const at::Tensor& truth) {
  VMPC_CHECK(moved.dim() == 5 && start.dim() == 3 && truth.dim() == 4 && start.size(2) == 2 && truth.size(3) == 2 &&
                 moved.size(0) == start.size(0) && truth.size(0) == start.size(0) && moved.size(1) == truth.size(1) &&
                 moved.size(2) == start.size(1) && truth.size(2) == start.size(1),
             what, ": expected moved [N, T, K, H, W], start [N, K, 2], truth [N, T, K, 2]; got ", moved.sizes(), ", ",
             start.sizes(), ", ", truth.sizes());
}

// points [..., 2] (x, y) inside an H×W image
at::Tensor Inside(const at::Tensor& p, int64_t H, int64_t W) {
  auto x = p.select(-1, 0), y = p.select(-1, 1);
  return (x >= 0).logical_and(x <= W - 1).logical_and(y >= 0).logical_and(y <= H - 1);
}

}  // namespace

at::Tensor ObjectTrackingLoss(const at::Tensor& moved, const at::Tensor& start, const at::Tensor& truth,
                              ObjectPairs pairs, double min_motion) {
  CheckShapes("ObjectTrackingLoss", moved, start, truth);
  const int64_t N = moved.size(0), T = moved.size(1), K = moved.size(2), H = moved.size(3), W = moved.size(4);
  // [N, T, K]: counted pairs
  const auto inside = Inside(start, H, W).unsqueeze(1).logical_and(Inside(truth, H, W));
  const auto dist = flow::ExpectedDistance(moved.reshape({N * T, K, H, W}), truth.reshape({N * T, K, 2})).view({N, T, K});
  if (pairs == ObjectPairs::kAll) {
    const auto counted = inside.to(moved.scalar_type());
    return (dist * counted).sum() / counted.sum().clamp_min(1);
  }
  const auto has_moved = (truth - start.unsqueeze(1)).norm(2, -1) > min_motion;
  const auto in_motion = inside.logical_and(has_moved).to(moved.scalar_type());
  const auto at_rest = inside.logical_and(has_moved.logical_not()).to(moved.scalar_type());
  const auto n_motion = in_motion.sum(), n_rest = at_rest.sum();
  const auto groups = (n_motion > 0).to(moved.scalar_type()) + (n_rest > 0).to(moved.scalar_type());
  const auto weight = in_motion / n_motion.clamp_min(1) + at_rest / n_rest.clamp_min(1);
  return (dist * weight).sum() / groups.clamp_min(1);
}

void AddPixelTracking(const at::Tensor& moved, const at::Tensor& start, const at::Tensor& truth, PixelTrackingSums& sums,
                      double min_motion, double drag_px, const at::Tensor& before) {
  CheckShapes("AddPixelTracking", moved, start, truth);
  VMPC_CHECK(!before.defined() || before.sizes() == start.sizes(), "AddPixelTracking: expected before ", start.sizes(),
             " like start; got ", before.sizes());
  const int64_t T = moved.size(1), H = moved.size(3), W = moved.size(4);
  if (sums.model.empty())
    for (auto* v : {&sums.model, &sums.mean, &sums.stay_put, &sums.count, &sums.still, &sums.still_stay_put,
                    &sums.still_count, &sums.dragged, &sums.motion, &sums.along, &sums.across, &sums.onset,
                    &sums.onset_stay_put, &sums.onset_count})
      v->assign(T, 0);
  VMPC_CHECK(static_cast<int64_t>(sums.model.size()) == T, "AddPixelTracking: the sums are for ", sums.model.size(),
             " steps, the rollout has ", T);
  auto inside = [&](const at::Tensor& p) { return Inside(p, H, W); };
  const auto left_in_place = flow::SplatPoints(start, H, W);  // [N, K, H, W]: what stay-put predicts
  const auto start_inside = inside(start);
  const auto rested = before.defined() ? ((start - before).norm(2, -1) <= min_motion / 2).to(torch::kFloat64)
                                       : torch::zeros(start.sizes().slice(0, 2), start.options().dtype(torch::kFloat64));
  for (int64_t t = 0; t < T; ++t) {
    const auto d = truth.select(1, t);
    const auto both_inside = start_inside.logical_and(inside(d));
    const auto has_moved = (d - start).norm(2, -1) > min_motion;
    const auto counted = both_inside.logical_and(has_moved).to(torch::kFloat64);
    const auto at_rest = both_inside.logical_and(has_moved.logical_not()).to(torch::kFloat64);
    const auto maps = moved.select(1, t);
    const auto expected = flow::ExpectedDistance(maps, d).to(torch::kFloat64);
    const auto standing = flow::ExpectedDistance(left_in_place, d).to(torch::kFloat64);
    sums.model[t] += (expected * counted).sum().item<double>();
    const auto mean = flow::ExpectedPosition(maps).to(torch::kFloat64);
    sums.mean[t] += ((mean - d).norm(2, -1) * counted).sum().item<double>();
    // the mean's motion along the true motion and across it
    const auto truth_motion = (d - start).to(torch::kFloat64), made = mean - start.to(torch::kFloat64);
    const auto length = truth_motion.norm(2, -1);
    const auto along = (made * truth_motion).sum(-1) / length.clamp_min(1e-9);
    const auto cross = made.select(-1, 0) * truth_motion.select(-1, 1) - made.select(-1, 1) * truth_motion.select(-1, 0);
    const auto across = cross.abs() / length.clamp_min(1e-9);
    sums.motion[t] += (length * counted).sum().item<double>();
    sums.along[t] += (along * counted).sum().item<double>();
    sums.across[t] += (across * counted).sum().item<double>();
    sums.stay_put[t] += (standing * counted).sum().item<double>();
    sums.still[t] += (expected * at_rest).sum().item<double>();
    sums.still_stay_put[t] += (standing * at_rest).sum().item<double>();
    sums.still_count[t] += at_rest.sum().item<double>();
    sums.dragged[t] += ((expected > standing + drag_px).to(torch::kFloat64) * at_rest).sum().item<double>();
    sums.count[t] += counted.sum().item<double>();
    sums.onset[t] += (expected * counted * rested).sum().item<double>();
    sums.onset_stay_put[t] += (standing * counted * rested).sum().item<double>();
    sums.onset_count[t] += (counted * rested).sum().item<double>();
  }
}

}  // namespace vmpc::training
