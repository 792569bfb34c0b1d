#include "vmpc/training/image_metrics.h"

#include <torch/torch.h>

#include <algorithm>

namespace vmpc::training {

at::Tensor Psnr(const at::Tensor& a, const at::Tensor& b) {
  auto mse = (a - b).pow(2).mean({1, 2, 3}).clamp_min(1e-10);
  return -10.0 * torch::log10(mse);
}

at::Tensor Ssim(const at::Tensor& a, const at::Tensor& b) {
  const int64_t N = a.size(0), C = a.size(1), H = a.size(2), W = a.size(3);
  // the usual 11x11 Gaussian window (sigma 1.5), narrowed to an odd size
  // that fits images smaller than 11 px
  int64_t k = std::min<int64_t>({11, H, W});
  k -= 1 - k % 2;
  auto g = torch::arange(k, a.options()) - (k - 1) / 2.0;
  g = torch::exp(-g.pow(2) / (2 * 1.5 * 1.5));
  g = g / g.sum();
  auto window = (g.unsqueeze(1) * g.unsqueeze(0)).view({1, 1, k, k});
  auto x = a.reshape({N * C, 1, H, W}), y = b.reshape({N * C, 1, H, W});
  auto blur = [&](const at::Tensor& t) { return torch::conv2d(t, window); };
  auto mx = blur(x), my = blur(y);
  auto sxx = blur(x * x) - mx * mx, syy = blur(y * y) - my * my, sxy = blur(x * y) - mx * my;
  const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
  auto map = ((2 * mx * my + c1) * (2 * sxy + c2)) / ((mx * mx + my * my + c1) * (sxx + syy + c2));
  return map.view({N, C, -1}).mean({1, 2});
}

}  // namespace vmpc::training
