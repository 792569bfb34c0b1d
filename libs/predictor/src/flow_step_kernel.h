#pragma once
// The fused flow step's kernel interface (flow_step.h): raw pointers only, so
// that flow_step_avx2.cc, compiled for AVX2, includes nothing from ATen.
#include <cstdint>

namespace vmpc::predictor::detail {

struct FlowStepArgs {
  const float* heads = nullptr;  ///< [N, M + 4·nf, h, w] mask logits, then the flows (x, y) at half resolution
  const float* first = nullptr;  ///< [N, C, H, W] the first-frame background (and its distributions)
  const float* cur = nullptr;    ///< [N, C, H, W] the current frame (and distributions)
  const float* prev = nullptr;   ///< [N, C, H, W] the one before
  float* out = nullptr;          ///< [N, C, H, W] the composite
  /// [N, M + 4·nf, H, W] added to the up-sampled heads (model.full_res_head's
  /// refinement; flows in full-resolution pixels); nullptr: none
  const float* residual = nullptr;
  int64_t channels = 0, height = 0, width = 0, half_height = 0, half_width = 0;
  int64_t num_masks = 0, num_flows = 0;
};

/// Where the step's backward writes (flow_step.h's differentiable step): the
/// gradients of its inputs from `out`, the gradient of the composite.
struct FlowStepGrads {
  const float* out = nullptr;  ///< [N, C, H, W] the loss's gradient with respect to the composite
  float* heads = nullptr;      ///< [N, M + 4·nf, h, w] written
  float* first = nullptr;      ///< [N, C, H, W] written; nullptr: not wanted
  float* cur = nullptr;        ///< [N, C, H, W] written
  float* prev = nullptr;       ///< [N, C, H, W] written
  float* residual = nullptr;   ///< [N, M + 4·nf, H, W] written where FlowStepArgs::residual is set
};

inline constexpr int64_t kMaxFlowStepMasks = 130;    ///< 2 · 64 flows + 2 backgrounds (model.num_flows <= 64)
inline constexpr int64_t kMaxFlowStepChannels = 64;  ///< 3 colours + up to 61 distributions

/// Samples [n_begin, n_end) of the step, on a CPU with AVX2 and FMA; H = 2h,
/// W = 2w, W a multiple of 8, M and C within the bounds above.
void FlowStepAvx2(const FlowStepArgs& args, int64_t n_begin, int64_t n_end);

/// The backward of FlowStepAvx2 for samples [n_begin, n_end): recomputes the
/// step's masks and samples and writes the gradients of its four inputs in
/// one pass (grid_sample's border rule: a clamped coordinate passes none).
void FlowStepBackwardAvx2(const FlowStepArgs& args, const FlowStepGrads& grads, int64_t n_begin, int64_t n_end);

}  // namespace vmpc::predictor::detail
