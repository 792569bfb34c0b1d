#pragma once
/// The self-supervised registration losses (UnFlow, Meister et al. 2018;
/// docs/design.md section 5) and the temporal-distance curriculum (the paper).
#include <ATen/core/Tensor.h>

#include <cstdint>

namespace vmpc::registration {

/// Generalised Charbonnier ρ(x) = (x² + ε²)^α − (ε²)^α, elementwise; zero at
/// x = 0 (the constant is subtracted so that a perfect match costs nothing).
at::Tensor Charbonnier(const at::Tensor& x, double alpha = 0.45, double eps = 1e-3);

/// mean ρ(warp(a, F) − b) over pixels (and over `mask` [M, 1, H, W] where given).
at::Tensor PhotometricLoss(const at::Tensor& a, const at::Tensor& b, const at::Tensor& flow,
                           const at::Tensor& mask = {});

/// An image pyramid level (ours, for a multi-scale data term): `image`
/// [M, C, H, W] average-pooled by 2^level.  The pooled pixel grid keeps the
/// docs/design.md convention (pixel centres at integers), so a point x of the full grid
/// is at (x − (2^level − 1)/2) / 2^level on it.
at::Tensor PoolImage(const at::Tensor& image, int level);

/// A flow [M, 2, H, W] at pyramid level `level`: average-pooled by 2^level and
/// divided by 2^level, in pixels of the pooled grid, so that
/// warp(PoolImage(a), PoolFlow(F)) ≈ PoolImage(warp(a, F)) for smooth F.
at::Tensor PoolFlow(const at::Tensor& flow, int level);

/// UnFlow's census (ternary) loss: the census transforms of warp(a, F) and b
/// over a (2r+1)² neighbourhood (grey levels × 255, t / sqrt(0.81 + t²)),
/// their soft Hamming distance Σ d² / (0.1 + d²), then ρ; mean over pixels at
/// least r from the border (and over `mask` where given).  Unlike the
/// Charbonnier data term it ignores brightness offsets (lighting changes).
at::Tensor CensusLoss(const at::Tensor& a, const at::Tensor& b, const at::Tensor& flow, const at::Tensor& mask = {},
                      int radius = 3);

/// Second-order smoothness: ρ of the second differences of the flow along x,
/// y and both diagonals, averaged.  Zero for any affine flow.
///
/// Edge-aware (ours; `edge_weight` > 0 with the `image` [M, 3, H, W] the flow
/// is defined on, i.e. the target): each pixel's term is weighted by
/// exp(−edge_weight · |∇image|), |∇| the channel-mean absolute central
/// differences in x plus y, so that the flow may break where the image does
/// (an object's edge next to the moving gripper).
at::Tensor SecondOrderSmoothness(const at::Tensor& flow, const at::Tensor& image = {}, double edge_weight = 0);

/// UnFlow's forward–backward occlusion test: 1 where
/// |F_ab + warp(F_ba, F_ab)|² < α₁(|F_ab|² + |warp(F_ba, F_ab)|²) + α₂, else 0
/// (α₁ = 0.01, α₂ = 0.5).  [M, 1, H, W], no gradient.
at::Tensor NonOccludedMask(const at::Tensor& flow_ab, const at::Tensor& flow_ba);

/// Mean squared forward–backward inconsistency over non-occluded pixels.
at::Tensor ForwardBackwardLoss(const at::Tensor& flow_ab, const at::Tensor& flow_ba, const at::Tensor& mask);

/// The curriculum: h_max(step) = min(h_cap, h_start + floor((h_cap − h_start) · step / ramp_steps))
/// — with the paper's numbers (1, 8, 20,000): 1 at step 0, 4 at 10k, 8 from 20k.
struct CurriculumOptions {
  int h_start = 1;
  int h_cap = 8;
  std::int64_t ramp_steps = 20000;
};
int HMax(const CurriculumOptions& options, std::int64_t step);

}  // namespace vmpc::registration
