#pragma once
// The decoder's ×2 bilinear up-sampling (align_corners = false) forward and
// backward for plain-layout float32 CPU tensors (the trainer's path), from
// tables of the taps and weights where ATen's kernels compute them anew for
// every element (docs/design.md, "Speed"); ATen's numbers bit for bit
// (upsample_kernel.h).
#include <ATen/core/Tensor.h>

namespace vmpc::predictor::detail {

/// True where Upsample2x computes x [N, C, h, w]: a build and CPU with the
/// AVX2 kernels, a float32 CPU tensor in the plain layout (or a slice of one),
/// C >= 2 (one channel is channels-last too, and ATen takes that kernel), h >= 2
/// and w a multiple of 8.
bool Upsample2xApplies(const at::Tensor& x);

/// x [N, C, h, w] -> [N, C, 2h, 2w]; an autograd node where x requires a gradient.
at::Tensor Upsample2x(const at::Tensor& x);

}  // namespace vmpc::predictor::detail
