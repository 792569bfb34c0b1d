#include "vmpc/flow/warp.h"

#include <torch/torch.h>

#include "vmpc/core/error.h"

namespace vmpc::flow {
namespace F = torch::nn::functional;

at::Tensor PixelGrid(int64_t H, int64_t W, const at::TensorOptions& options) {
  auto ys = torch::arange(H, options).view({H, 1}).expand({H, W});
  auto xs = torch::arange(W, options).view({1, W}).expand({H, W});
  return torch::stack({xs, ys}, 0);
}

at::Tensor SamplingGrid(const at::Tensor& flow) {
  VMPC_CHECK(flow.dim() == 4 && flow.size(1) == 2, "SamplingGrid: flow must be [N, 2, H, W], got ", flow.sizes());
  const int64_t H = flow.size(2), W = flow.size(3);
  // p + F(p), normalised so that -1 and 1 are the centres of the border pixels;
  // a [N, H, W, 2] view of [N, 2, H, W] memory: grid_sample reads strides, and
  // making it contiguous is a transposing copy that cost 20 % of a planner call
  // (issue "Throughput": 17 ms per 400 flows of 48x64 on one core)
  const auto scale = torch::tensor({2.0 / std::max<int64_t>(W - 1, 1), 2.0 / std::max<int64_t>(H - 1, 1)}, flow.options());
  return (PixelGrid(H, W, flow.options()).unsqueeze(0) + flow).permute({0, 2, 3, 1}) * scale - 1.0;
}

at::Tensor Sample(const at::Tensor& image, const at::Tensor& grid) {
  VMPC_CHECK(image.dim() == 4 && grid.dim() == 4 && grid.size(3) == 2 && image.size(0) == grid.size(0),
             "Sample: image [N, C, H, W] and grid [N, H, W, 2] must match, got ", image.sizes(), " and ", grid.sizes());
  return F::grid_sample(image, grid,
                        F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kBorder).align_corners(true));
}

at::Tensor Warp(const at::Tensor& image, const at::Tensor& flow) {
  VMPC_CHECK(image.dim() == 4 && flow.dim() == 4 && flow.size(1) == 2 && image.size(0) == flow.size(0) &&
                 image.size(2) == flow.size(2) && image.size(3) == flow.size(3),
             "Warp: image [N, C, H, W] and flow [N, 2, H, W] must match, got ", image.sizes(), " and ", flow.sizes());
  return Sample(image, SamplingGrid(flow));
}

at::Tensor SplatPoints(const at::Tensor& points, int64_t H, int64_t W) {
  VMPC_CHECK(points.dim() == 3 && points.size(2) == 2, "SplatPoints: points must be [N, K, 2], got ", points.sizes());
  const int64_t N = points.size(0), K = points.size(1);
  auto x = points.select(2, 0).clamp(0, W - 1), y = points.select(2, 1).clamp(0, H - 1);
  auto x0 = x.floor().clamp(0, W - 1), y0 = y.floor().clamp(0, H - 1);
  auto x1 = (x0 + 1).clamp_max(W - 1), y1 = (y0 + 1).clamp_max(H - 1);
  auto wx = x - x0, wy = y - y0;
  auto out = torch::zeros({N, K, H * W}, points.options());
  auto add = [&](const at::Tensor& xi, const at::Tensor& yi, const at::Tensor& w) {
    out.scatter_add_(2, (yi * W + xi).to(torch::kLong).unsqueeze(2), w.unsqueeze(2));
  };
  add(x0, y0, (1 - wx) * (1 - wy));
  add(x1, y0, wx * (1 - wy));
  add(x0, y1, (1 - wx) * wy);
  add(x1, y1, wx * wy);
  return out.view({N, K, H, W});
}

at::Tensor SampleAt(const at::Tensor& map, const at::Tensor& points) {
  VMPC_CHECK(map.dim() == 4 && points.dim() == 3 && points.size(2) == 2 && map.size(0) == points.size(0),
             "SampleAt: map [N, C, H, W] and points [N, K, 2] must match, got ", map.sizes(), " and ", points.sizes());
  const int64_t H = map.size(2), W = map.size(3);
  auto gx = points.select(2, 0) * (2.0 / std::max<int64_t>(W - 1, 1)) - 1.0;
  auto gy = points.select(2, 1) * (2.0 / std::max<int64_t>(H - 1, 1)) - 1.0;
  auto grid = torch::stack({gx, gy}, -1).unsqueeze(1);  // [N, 1, K, 2]
  auto s = F::grid_sample(map, grid,
                          F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kBorder).align_corners(true));
  return s.squeeze(2).transpose(1, 2);  // [N, K, C]
}

at::Tensor ExpectedPosition(const at::Tensor& distributions) {
  const auto grid = PixelGrid(distributions.size(-2), distributions.size(-1), distributions.options());  // [2, H, W]
  return (distributions.unsqueeze(-3) * grid).sum({-2, -1});
}

at::Tensor ExpectedDistance(const at::Tensor& distributions, const at::Tensor& goals) {
  const int64_t H = distributions.size(-2), W = distributions.size(-1);
  auto grid = PixelGrid(H, W, distributions.options());                      // [2, H, W]
  auto dx = grid[0].view({1, 1, H, W}) - goals.select(2, 0).unsqueeze(-1).unsqueeze(-1);
  auto dy = grid[1].view({1, 1, H, W}) - goals.select(2, 1).unsqueeze(-1).unsqueeze(-1);
  return (distributions * (dx * dx + dy * dy).sqrt()).sum({-2, -1});
}

at::Tensor Renormalize(const at::Tensor& d) {
  const int64_t H = d.size(-2), W = d.size(-1);
  auto sum = d.sum({-2, -1}, /*keepdim=*/true);
  // d / sum where a map has mass and uniform where it has none, in one pass over
  // the maps: d · scale + offset with the per-map scale and offset
  const auto has_mass = sum > 1e-12;
  const auto none = torch::zeros_like(sum);
  const auto scale = torch::where(has_mass, sum.clamp_min(1e-12).reciprocal(), none);
  const auto offset = torch::where(has_mass, none, torch::full_like(sum, 1.0 / static_cast<double>(H * W)));
  return torch::addcmul(offset, d, scale);
}

}  // namespace vmpc::flow
