#pragma once
// The bilinear up-sampling's weights and the ×2 kernels (upsample.h), raw
// pointers only, so that the AVX2 files (upsample_avx2.cc, flow_step_avx2.cc)
// include nothing from ATen.
#include <algorithm>
#include <cstdint>
#include <vector>

namespace vmpc::predictor::detail {

struct Linear {  // one output coordinate of the bilinear up-sampling
  int64_t i0, i1;
  float w0, w1;
};

// ATen's area_pixel_compute_source_index + compute_indices_weights_linear
// (align_corners = false, sizes given, no scale)
inline std::vector<Linear> UpsampleWeights(int64_t in, int64_t out) {
  std::vector<Linear> r(static_cast<size_t>(out));
  const float scale = static_cast<float>(in) / static_cast<float>(out);
  for (int64_t d = 0; d < out; ++d) {
    float src = scale * (static_cast<float>(d) + 0.5f) - 0.5f;
    if (src < 0) src = 0;
    const auto i0 = static_cast<int64_t>(src);
    const float lambda = std::min(std::max(src - static_cast<float>(i0), 0.0f), 1.0f);
    r[static_cast<size_t>(d)] = {i0, i0 + (i0 < in - 1 ? 1 : 0), 1.0f - lambda, lambda};
  }
  return r;
}

/// Planes [begin, end) of in [planes, h, w] -> out [planes, 2h, 2w], ATen's
/// numbers bit for bit (its AVX2 kernel: each t0·w0 + t1·w1 as fma(t0, w0, t1·w1),
/// along the width, then the height). A CPU with AVX2 and FMA.
void Upsample2xAvx2(const float* in, float* out, int64_t h, int64_t w, int64_t begin, int64_t end);

/// Its backward: grad [planes, 2h, 2w] -> out [planes, h, w], summed in ATen's
/// order (output pixels in raster order, each adding wy·wx·g to its four taps
/// with a fused multiply-add), so again bit for bit.
void Upsample2xBackwardAvx2(const float* grad, float* out, int64_t h, int64_t w, int64_t begin, int64_t end);

}  // namespace vmpc::predictor::detail
