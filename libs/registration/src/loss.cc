#include "vmpc/registration/loss.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "vmpc/core/error.h"
#include "vmpc/flow/warp.h"

namespace vmpc::registration {

at::Tensor Charbonnier(const at::Tensor& x, double alpha, double eps) {
  // t^alpha as exp(alpha · log t), t >= eps² > 0: Sleef's pow was 7 % of a
  // registration training step (it runs again in pow's backward); exp and
  // log cost less and their backward is a product and a quotient
  return ((x * x + eps * eps).log() * alpha).exp() - std::pow(eps * eps, alpha);
}

at::Tensor PhotometricLoss(const at::Tensor& a, const at::Tensor& b, const at::Tensor& flow, const at::Tensor& mask) {
  auto r = Charbonnier(flow::Warp(a, flow) - b);
  if (!mask.defined()) return r.mean();
  auto m = mask.expand_as(r);
  return (r * m).sum() / (m.sum() + 1e-6);
}

at::Tensor PoolImage(const at::Tensor& image, int level) {
  VMPC_CHECK(level >= 0 && image.size(2) % (int64_t{1} << level) == 0 && image.size(3) % (int64_t{1} << level) == 0,
             "PoolImage: ", image.size(2), "x", image.size(3), " images do not divide into pyramid level ", level,
             " (need the size divisible by 2^level)");
  if (level == 0) return image;
  const int64_t s = int64_t{1} << level;
  return torch::avg_pool2d(image, {s, s});
}

at::Tensor PoolFlow(const at::Tensor& flow, int level) {
  if (level == 0) return flow;
  return PoolImage(flow, level) / static_cast<double>(int64_t{1} << level);
}

namespace {

/// [M, 3, H, W] in [0, 1] -> [M, (2r+1)², H, W] normalised differences to the centre.
at::Tensor CensusTransform(const at::Tensor& image, int radius) {
  const auto w = torch::tensor({0.2989, 0.5870, 0.1140}, image.options()).view({1, 3, 1, 1});
  const auto grey = (image * w).sum(1, true) * 255.0;  // [M, 1, H, W]
  const int64_t k = 2 * radius + 1, H = image.size(2), W = image.size(3);
  namespace F = torch::nn::functional;
  const auto patches = F::unfold(grey, F::UnfoldFuncOptions(k).padding(radius)).view({image.size(0), k * k, H, W});
  const auto t = patches - grey;
  return t / torch::sqrt(0.81 + t * t);
}

}  // namespace

at::Tensor CensusLoss(const at::Tensor& a, const at::Tensor& b, const at::Tensor& flow, const at::Tensor& mask,
                      int radius) {
  VMPC_CHECK(radius >= 1 && 2 * radius + 1 < std::min(a.size(2), a.size(3)), "CensusLoss: radius ", radius,
             " does not fit ", a.size(2), "x", a.size(3), " images (need 2r+1 < the smaller side)");
  const auto d = CensusTransform(flow::Warp(a, flow), radius) - CensusTransform(b, radius);
  const auto d2 = d * d;
  auto hamming = (d2 / (0.1 + d2)).sum(1, true);  // [M, 1, H, W]
  const int64_t H = a.size(2), W = a.size(3);
  auto r = Charbonnier(hamming).narrow(2, radius, H - 2 * radius).narrow(3, radius, W - 2 * radius);
  if (!mask.defined()) return r.mean();
  auto m = mask.narrow(2, radius, H - 2 * radius).narrow(3, radius, W - 2 * radius).expand_as(r);
  return (r * m).sum() / (m.sum() + 1e-6);
}

at::Tensor SecondOrderSmoothness(const at::Tensor& f, const at::Tensor& image, double edge_weight) {
  const int64_t H = f.size(2), W = f.size(3);
  // x shifted by (dy, dx) over the pixels at least 1 from the border
  auto inner = [&](const at::Tensor& x, int64_t dy, int64_t dx) { return x.narrow(2, 1 + dy, H - 2).narrow(3, 1 + dx, W - 2); };
  auto second = [&](int64_t dy, int64_t dx) { return Charbonnier(inner(f, -dy, -dx) - 2 * inner(f, 0, 0) + inner(f, dy, dx)); };
  auto term = second(0, 1) + second(1, 0) + second(1, 1) + second(1, -1);  // x, y and both diagonals
  if (edge_weight <= 0) return term.mean() / 4.0;
  VMPC_CHECK(image.defined() && image.dim() == 4 && image.size(0) == f.size(0) && image.size(2) == H && image.size(3) == W,
             "SecondOrderSmoothness: edge-aware smoothness needs the image the flow is defined on, [", f.size(0), ", C, ",
             H, ", ", W, "]");
  const at::Tensor weight = [&] {
    torch::NoGradGuard g;  // a weight from the image, not a path for gradients
    return torch::exp(-edge_weight * 0.5 *
                      ((inner(image, 0, 1) - inner(image, 0, -1)).abs() + (inner(image, 1, 0) - inner(image, -1, 0)).abs()).mean(1, true));
  }();
  return (term * weight).mean() / 4.0;
}

at::Tensor NonOccludedMask(const at::Tensor& fab, const at::Tensor& fba) {
  torch::NoGradGuard g;
  auto back = flow::Warp(fba, fab);  // F_ba at the point F_ab leads to
  auto sum = (fab + back).pow(2).sum(1, true);
  auto mag = fab.pow(2).sum(1, true) + back.pow(2).sum(1, true);
  return (sum < 0.01 * mag + 0.5).to(fab.dtype());
}

at::Tensor ForwardBackwardLoss(const at::Tensor& fab, const at::Tensor& fba, const at::Tensor& mask) {
  auto d = (fab + flow::Warp(fba, fab)).pow(2).sum(1, true);
  return (d * mask).sum() / (mask.sum() + 1e-6);
}

int HMax(const CurriculumOptions& o, std::int64_t step) {
  VMPC_CHECK(o.h_start >= 1 && o.h_cap >= o.h_start && o.ramp_steps >= 1, "curriculum: need 1 <= h_start <= h_cap and "
                                                                           "ramp_steps >= 1");
  const std::int64_t h = o.h_start + (static_cast<std::int64_t>(o.h_cap - o.h_start) * std::max<std::int64_t>(step, 0)) / o.ramp_steps;
  return static_cast<int>(std::min<std::int64_t>(o.h_cap, h));
}

}  // namespace vmpc::registration
