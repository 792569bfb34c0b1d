#include "vmpc/flow/patch.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "vmpc/core/error.h"

namespace vmpc::flow {
namespace {

struct Patch {
  int x0, x1, y0, y1;  // inclusive
};

Patch PatchAt(const std::array<double, 2>& p, int size, int H, int W) {
  const int cx = std::clamp(static_cast<int>(std::lround(p[0])), 0, W - 1);
  const int cy = std::clamp(static_cast<int>(std::lround(p[1])), 0, H - 1);
  const int r = size / 2;
  return {std::max(0, cx - r), std::min(W - 1, cx + r), std::max(0, cy - r), std::min(H - 1, cy + r)};
}

double Median(std::vector<float>& v) {
  const size_t n = v.size(), m = n / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  if (n % 2) return v[m];
  const float hi = v[m];
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + m));
}

}  // namespace

int PatchSize(int image_height) { return image_height >= 96 ? 11 : 5; }

std::array<double, 2> PatchMedian(const at::Tensor& flow, const std::array<double, 2>& p, int size) {
  VMPC_CHECK(flow.dim() == 3 && flow.size(0) == 2, "PatchMedian: flow must be [2, H, W]");
  const at::Tensor f = flow.to(torch::kCPU, torch::kFloat32).contiguous();
  const int H = static_cast<int>(f.size(1)), W = static_cast<int>(f.size(2));
  const Patch q = PatchAt(p, size, H, W);
  auto a = f.accessor<float, 3>();
  std::array<double, 2> out{};
  for (int c = 0; c < 2; ++c) {
    std::vector<float> v;
    for (int y = q.y0; y <= q.y1; ++y)
      for (int x = q.x0; x <= q.x1; ++x) v.push_back(a[c][y][x]);
    out[c] = Median(v);
  }
  return out;
}

double PatchError(const at::Tensor& a, const at::Tensor& b, const std::array<double, 2>& p, int size) {
  const int H = static_cast<int>(a.size(-2)), W = static_cast<int>(a.size(-1));
  const Patch q = PatchAt(p, size, H, W);
  using torch::indexing::Slice;
  const auto sa = a.index({Slice(), Slice(q.y0, q.y1 + 1), Slice(q.x0, q.x1 + 1)});
  const auto sb = b.index({Slice(), Slice(q.y0, q.y1 + 1), Slice(q.x0, q.x1 + 1)});
  return (sa - sb).abs().mean().item<double>();
}

}  // namespace vmpc::flow
