#pragma once
/// The one warping convention (docs/design.md "Conventions"), used by the predictor,
/// the registration network and the planner:
///
///   flows are [..., 2, H, W], channel 0 = x, channel 1 = y, in pixels;
///   warping is backward: warp(I, F)(p) = I(p + F(p)), bilinear, border padding.
///
/// So a constant flow F = (a, b) moves image content by (−a, −b), and if
/// R(I_a, I_b) = F reproduces I_b from I_a, a pixel d of I_b is at d + F(d) in I_a.
/// Pixel (x, y) = (column, row), the centre of the top-left pixel at (0, 0).
#include <ATen/core/Tensor.h>

namespace vmpc::flow {

/// warp(I, F)(p) = I(p + F(p)).  image [N, C, H, W], flow [N, 2, H, W].
at::Tensor Warp(const at::Tensor& image, const at::Tensor& flow);

/// Warp in two halves, for warping several maps with one flow:
/// Warp(I, F) == Sample(I, SamplingGrid(F)).  The grid is [N, H, W, 2] in
/// grid_sample's normalised coordinates.
at::Tensor SamplingGrid(const at::Tensor& flow);
at::Tensor Sample(const at::Tensor& image, const at::Tensor& grid);

/// The pixel coordinates of an H×W image, [2, H, W] (x then y).
at::Tensor PixelGrid(int64_t H, int64_t W, const at::TensorOptions& options);

/// Bilinear delta distributions: points [N, K, 2] (x, y) -> [N, K, H, W],
/// each map summing to 1 (points outside the image are clamped to it).
at::Tensor SplatPoints(const at::Tensor& points, int64_t H, int64_t W);

/// Bilinear sample of a [N, C, H, W] map at points [N, K, 2] -> [N, K, C].
at::Tensor SampleAt(const at::Tensor& map, const at::Tensor& points);

/// Σ_p P(p) p, the mean pixel: distributions [..., H, W] -> [..., 2] (x, y).
at::Tensor ExpectedPosition(const at::Tensor& distributions);

/// Σ_p P(p) ‖p − g‖₂: distributions [N, K, H, W], goals [N, K, 2] -> [N, K].
at::Tensor ExpectedDistance(const at::Tensor& distributions, const at::Tensor& goals);

/// Each H×W map rescaled to sum to 1 (maps summing to ~0 become uniform).
at::Tensor Renormalize(const at::Tensor& distributions);

}  // namespace vmpc::flow
