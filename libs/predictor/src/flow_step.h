#pragma once
// The flow transform's per-pixel chain of one predicted step in one pass over
// memory (issue "Throughput"): the mask and flow heads up-sampled from half
// resolution, the softmax over the masks, the bilinear samples of the current
// and the previous frame (with their distributions) moved by each flow, and
// the composite with the first and the current frame as backgrounds, the way
// video_predictor.cc's unfused branch computes them with ATen (up-sampling,
// softmax, sampling grids, grid_sample, addcmul) and with its roundings.
// Differentiable: where a gradient is wanted the step is one autograd node
// whose backward is one pass too (the masks and samples recomputed from the
// saved inputs), with the gradients of ATen's chain within float rounding.
#include <ATen/core/Tensor.h>

#include <cstdint>

namespace vmpc::predictor::detail {

/// True where this build has the AVX2 kernel and the CPU runs it.
bool FusedFlowStepAvailable();

/// How many threads the kernels' at::parallel_for runs on now: up to
/// at::get_num_threads() where this library is compiled with OpenMP, 1 where
/// it is not (ATen's parallel_for is an inline template that runs serially in
/// a translation unit compiled without OpenMP; the CMakeLists adds it).
int KernelThreads();

/// True where FusedFlowStep computes this call: available, float32 CPU
/// tensors, heads [N, M + 4·nf, H/2, W/2] beside
/// first / cur / prev [N, C, H, W] with W a multiple of 8, and `residual`
/// undefined or [N, M + 4·nf, H, W].
bool FusedFlowStepApplies(const at::Tensor& heads, const at::Tensor& first, const at::Tensor& cur,
                          const at::Tensor& prev, int64_t num_masks, int64_t num_flows,
                          const at::Tensor& residual = {});

/// The composite [N, C, H, W]: first · m[M-2] + cur · m[M-1] + Σ_k m[k] ·
/// sample(k < nf ? cur : prev, flow k), m = softmax of the up-sampled logits
/// (the heads up-sampled, plus `residual` where it is defined: the
/// full-resolution head's refinement). Call where FusedFlowStepApplies;
/// at::parallel_for over the samples. With grad mode on and an input that
/// requires a gradient, an autograd node.
at::Tensor FusedFlowStep(const at::Tensor& heads, const at::Tensor& first, const at::Tensor& cur,
                         const at::Tensor& prev, int64_t num_masks, int64_t num_flows,
                         const at::Tensor& residual = {});

}  // namespace vmpc::predictor::detail
